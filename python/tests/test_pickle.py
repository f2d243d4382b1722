"""Scenes, results, histories, failures and curves pickle and come back equal."""

from __future__ import annotations

import pickle

import numpy as np

import hmem

from conftest import SCENES


def same_arrays(a, b):
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], np.ndarray):
            assert a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k]), k
        else:
            assert a[k] == b[k], k


def test_scene_round_trip_keeps_the_file_and_the_scene():
    s = hmem.Scene(str(SCENES / "creep_p10.json"))
    back = pickle.loads(pickle.dumps(s))
    assert isinstance(back, hmem.Scene)
    assert back.to_dict() == s.to_dict() and back.file == s.file and back.is_history
    assert hmem.run(back).to_dict() == hmem.run(s).to_dict()


def test_equilibrium_result_round_trip():
    r = hmem.run(SCENES / "yan2023_p06.json")
    back = pickle.loads(pickle.dumps(r))
    assert back.to_dict() == r.to_dict() and back.pole_height == r.pole_height
    same_arrays(back.fields, r.fields)
    assert back.history is None and back.snapshots is None


def test_history_round_trip():
    scene = {
        "pressure": 0.8,
        "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1.0}]},
        "time": {"end": 5.0, "outputs": [1.0, 5.0]},
        "tolerance": 1e-6,
    }
    r = hmem.run(scene)
    back = pickle.loads(pickle.dumps(r, protocol=pickle.HIGHEST_PROTOCOL))
    assert back.to_dict() == r.to_dict() and back.is_history
    same_arrays(back.history, r.history)
    assert [t for t, _ in back.snapshots] == [t for t, _ in r.snapshots] == [1.0, 5.0]
    for (_, a), (_, b) in zip(back.snapshots, r.snapshots):
        same_arrays(a, b)


def test_failures_keep_their_error_and_its_attributes():
    out = hmem.sweep([{"pressure": 5.0}, {"pressure": 0.6, "material": {"maxwell": [{"fraction": 2, "relaxation_time": 1}]}}])
    back = pickle.loads(pickle.dumps(out))
    assert [type(f) for f in back] == [hmem.Failure, hmem.Failure]
    assert [f.index for f in back] == [0, 1]
    a, b = back[0].error, back[1].error
    assert isinstance(a, hmem.AboveLimitPressure) and a.pressure == 5.0
    assert a.limit_pressure == out[0].error.limit_pressure and str(a) == str(out[0].error)
    assert isinstance(b, hmem.SceneError) and b.path == out[1].error.path == "material.maxwell[0].fraction"
    assert b.message == out[1].error.message


def test_columns_results_and_curves_round_trip():
    (r,) = hmem.sweep([{"pressure": 0.6}], columns=["volume", "limit_pressure"])
    back = pickle.loads(pickle.dumps(r))
    assert back.to_dict() == r.to_dict() and back.volume == r.volume
    c = hmem.curve({"pressure": 0.6}, points=9)
    cb = pickle.loads(pickle.dumps(c))
    assert len(cb) == 9 and cb.limit == c.limit and cb.limit_pressure == c.limit_pressure
    assert np.array_equal(cb.pressure, c.pressure) and np.array_equal(cb.volume, c.volume)
