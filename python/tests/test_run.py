"""hmem.run / hmem.Scene against the `hmem` command, shapes and dtypes."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import hmem

from conftest import ROOT, SCENES

FIELDS = ["R", "r", "z", "phi", "lambda1", "lambda2", "lambda3", "s1", "s2", "sigma1", "sigma2"]


@pytest.mark.parametrize("name", ["hyper_p06.json", "pole_stretch_1p5.json", "yan2023_p06.json"])
def test_equilibrium_summary_equals_cli(name, cli_summary):
    path = SCENES / name
    r = hmem.run(str(path))
    assert r.to_dict() == cli_summary(path)
    assert json.loads(r.to_json()) == cli_summary(path)


def test_history_summary_equals_cli(cli_summary):
    path = SCENES / "creep_p10.json"
    r = hmem.run(path)  # os.PathLike
    want = cli_summary(path)
    assert r.to_dict() == want
    assert r.is_history
    assert r.status == want["status"] == "instability"
    assert r.instability_time == want["instability_time"]
    assert math.isclose(r.instability_time, 12.75, rel_tol=1e-2)


def test_dict_json_and_path_sources_agree(cli_summary):
    path = SCENES / "hyper_p06.json"
    text = path.read_text()
    want = cli_summary(path)
    assert hmem.run(json.loads(text)).to_dict() == want
    assert hmem.run(text).to_dict() == want
    assert hmem.run(hmem.Scene(path)).to_dict() == want


def test_attributes_are_the_summary_values():
    r = hmem.run(SCENES / "hyper_p06.json")
    d = r.to_dict()
    for key in ["pole_height", "pole_stretch", "volume", "limit_pressure", "wrinkled", "error_estimate",
                "pressure", "title", "limit_pole_stretch"]:
        assert getattr(r, key) == d[key], key
    assert r.status is None and r.instability_time is None and r.history is None
    assert r.ok is True
    # to_dict() is a fresh copy
    d["pressure"] = -1
    assert r.to_dict()["pressure"] == 0.6


def test_field_arrays_shapes_dtypes():
    scene = json.loads((SCENES / "hyper_p06.json").read_text())
    scene["output_points"] = 37
    r = hmem.run(scene)
    assert sorted(r.fields) == sorted(FIELDS)
    for name in FIELDS:
        a = r.fields[name]
        assert isinstance(a, np.ndarray), name
        assert a.dtype == np.float64, name
        assert a.shape == (37,), name
    assert r.fields["R"][0] == 0.0 and r.fields["R"][-1] == 1.0
    assert math.isclose(r.fields["z"][0], r.pole_height, rel_tol=1e-9)
    assert math.isclose(r.fields["lambda1"][0], r.pole_stretch, rel_tol=1e-9)


def test_history_arrays():
    r = hmem.run(SCENES / "creep_p10.json")
    h = r.history
    n = len(h["time"])
    assert n > 2
    # Named as the columns of history.csv, with the dashpot stretches of the one branch.
    for key in ["time", "pressure", "pole_stretch", "pole_height", "volume", "limit_pressure",
                "min_dissipation_rate", "pole_xi1_0", "pole_xi2_0"]:
        assert h[key].dtype == np.float64 and h[key].shape == (n,), key
    assert h["pole_xi1_0"][0] == 1.0 and h["pole_xi1_0"][-1] > 1.0, "the dashpot creeps"
    assert sorted(r.fields) == sorted(FIELDS + ["xi1_0", "xi2_0"])
    assert np.all(r.fields["xi1_0"] == 1.0), "unrelaxed at t = 0"
    assert len(h["wrinkled"]) == n and len(h["slack"]) == n
    assert np.all(np.diff(h["time"]) > 0)
    assert h["time"][0] == 0.0
    assert r.fields is not None and r.fields["z"].shape == (101,)
    for t, f in r.snapshots:
        assert isinstance(t, float) and f["r"].dtype == np.float64


def test_a_value_the_method_does_not_compute_is_none():
    scene = json.loads((SCENES / "creep_p10.json").read_text())
    scene["time"] = {"end": 2.0, "method": "paper", "time_step": 0.5, "radial_steps": 20}
    h = hmem.run(scene).history
    assert h["limit_pressure"] is None and h["min_dissipation_rate"] is None
    assert h["pole_height"].shape == (5,)


def test_history_above_limit_at_t0_is_an_outcome(cli):
    scene = {"pressure": 5.0, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1.0}]},
             "time": {"end": 1.0}}
    r = hmem.run(scene)
    assert r.status == "instability" and r.instability_time == 0.0
    assert r.fields is None and r.pole_stretch is None


def test_scene_object():
    s = hmem.Scene(SCENES / "hyper_p06.json")
    assert s.title.startswith("Hyperelastic")
    assert s.file == str(SCENES / "hyper_p06.json")
    assert not s.is_history
    assert hmem.Scene(s.to_dict()).to_dict() == s.to_dict()
    assert hmem.Scene(SCENES / "creep_p10.json").is_history
    with pytest.raises(TypeError):
        hmem.Scene(42)


def test_curve_equals_cli(cli, tmp_path):
    path = SCENES / "hyper_p06.json"
    c = hmem.curve(path, points=41, overshoot=1.2)
    p = cli("curve", str(path), "--points", "41", "--overshoot", "1.2", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    want = json.loads((tmp_path / "curve.json").read_text())
    assert len(c) == 41
    for key in ["pole_stretch", "pressure", "pole_height", "volume"]:
        a = getattr(c, key)
        assert a.dtype == np.float64 and a.shape == (41,)
    assert c.limit == want["limit"]
    assert c.limit_pressure == want["limit"]["pressure"]
    assert c.limit_pole_stretch == want["limit"]["pole_stretch"]
    for key in ["pole_stretch", "pressure", "pole_height", "volume"]:
        assert getattr(c, key).tolist() == want["points"][key], key
    default = hmem.curve(path)
    assert len(default) == 81
    with pytest.raises(ValueError):
        hmem.curve(path, points=1)
    with pytest.raises(ValueError):
        hmem.curve(path, overshoot=0.0)


def test_relaxed_wrinkling_adds_the_tension_state():
    scene = json.loads((SCENES / "wrinkled_qu2024_p02.json").read_text())
    flagged = hmem.run(scene)
    relaxed = hmem.run({**scene, "wrinkling": "relaxed"})
    assert flagged.to_dict()["wrinkling"] == "flagged"
    assert relaxed.to_dict()["wrinkling"] == "relaxed"
    assert relaxed.slack == [] and len(relaxed.wrinkled) == 1
    assert relaxed.wrinkled[0][0] < flagged.wrinkled[0][0]
    f = relaxed.fields
    assert sorted(f) == sorted(FIELDS + ["tension_state", "lambda2_material"])
    assert np.all(f["sigma2"] >= 0.0) and np.min(flagged.fields["sigma2"]) < 0.0
    wrinkled = f["tension_state"] == 1.0
    assert wrinkled.any() and np.all(f["lambda2_material"][wrinkled] > f["lambda2"][wrinkled])
    with pytest.raises(ValueError, match="wrinkling"):
        hmem.run({**scene, "wrinkling": "ignored"})
