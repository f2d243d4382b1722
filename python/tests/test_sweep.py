"""hmem.sweep: input order, per-point failures, threads; hmem.grid."""

from __future__ import annotations

import json
import threading
import time

import pytest

import hmem

from conftest import SCENES


def test_sweep_order_and_failures(cli_summary):
    scenes = [
        {"pressure": 0.3},
        {"pressure": 5.0},  # above the limit pressure
        {"pressure": 0.6, "bogus": True},  # bad scene
        str(SCENES / "hyper_p06.json"),
        hmem.Scene({"pressure": 0.9}),
        {"pressure": 0.6},
    ]
    out = hmem.sweep(scenes, threads=2)
    assert len(out) == len(scenes)
    assert [x.ok for x in out] == [True, False, False, True, True, True]
    assert [x.pressure for x in out if x.ok] == [0.3, 0.6, 0.9, 0.6]
    assert isinstance(out[1], hmem.Failure) and out[1].index == 1
    assert isinstance(out[1].error, hmem.AboveLimitPressure)
    assert out[1].error.pressure == 5.0 and out[1].error.limit_pressure > 1.8
    assert isinstance(out[2].error, hmem.SceneError) and out[2].error.path == "bogus"
    with pytest.raises(hmem.AboveLimitPressure):
        out[1].raise_error()
    assert out[3].to_dict() == cli_summary(SCENES / "hyper_p06.json")
    assert out[5].to_dict() == hmem.run({"pressure": 0.6}).to_dict()


def test_sweep_matches_run_for_every_thread_count():
    scenes = [{"pressure": p} for p in (0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 5.0)]
    serial = [hmem.run(s).to_dict() if s["pressure"] < 2 else None for s in scenes]
    for threads in (None, 1, 2, 3, 16):
        got = hmem.sweep(scenes, threads=threads)
        assert [g.to_dict() if g.ok else None for g in got] == serial, threads


def test_sweep_edge_cases():
    assert hmem.sweep([]) == []
    with pytest.raises(ValueError):
        hmem.sweep([{"pressure": 0.5}], threads=0)
    out = hmem.sweep(iter([{"pressure": 0.5}]))
    assert out[0].ok


def test_sweep_releases_the_gil():
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        # Enough work to span many ticks however fast the solver gets: four creep histories
        # at a tight tolerance (about 0.2 s each when this was written).
        scene = json.loads((SCENES / "creep_p10.json").read_text())
        scene["tolerance"] = 1e-8
        start = time.perf_counter()
        hmem.sweep([scene] * 4, threads=2)
        end = time.perf_counter()
    finally:
        stop.set()
        t.join()
    during = [x for x in ticks if start < x < end]
    # The ticker thread kept running while the sweep solved.
    assert end - start > 0.05
    assert len(during) >= 3


def test_grid():
    base = {"pressure": 0.1, "magnet": {"model": "qu2024", "coupling": 0.0}}
    g = hmem.grid(base, pressure=[0.2, 0.4], coupling=[0.0, 0.1, 0.2])
    assert len(g) == 6
    assert [(s["pressure"], s["magnet"]["coupling"]) for s in g] == [
        (0.2, 0.0), (0.2, 0.1), (0.2, 0.2), (0.4, 0.0), (0.4, 0.1), (0.4, 0.2)]
    assert base == {"pressure": 0.1, "magnet": {"model": "qu2024", "coupling": 0.0}}
    out = hmem.sweep(g)
    assert all(r.ok for r in out)
    assert [r.pressure for r in out] == [0.2] * 3 + [0.4] * 3
    assert hmem.grid({"pressure": 0.1}, pressure=[0.3]) == [{"pressure": 0.3}]
    with pytest.raises(ValueError):
        hmem.grid({"pressure": 0.1}, coupling=[0.1])
