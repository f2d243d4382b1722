"""hmem.sweep: input order, per-point failures, threads, columns, callbacks, the GIL;
hmem.table; hmem.grid."""

from __future__ import annotations

import json

import numpy as np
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


# The GIL test runs in a child process: if a sweep kept the GIL while it solved, the
# solving thread's callback could never take it and the child would hang (and be killed by
# the timeout) instead of failing.
GIL_CHILD = r"""
import json, sys, threading
import hmem

started, released = threading.Event(), threading.Event()
progress = []

def other_thread():
    # Python code that must run while the sweep is solving: the sweep waits for it.
    started.wait()
    progress.append(sum(range(1000)))
    released.set()

def callback(done, total):
    # Called from the solving thread, with the GIL taken for the call only.
    started.set()
    if not released.wait(timeout=60):
        raise AssertionError("the other Python thread did not run during the sweep")

t = threading.Thread(target=other_thread)
t.start()
out = hmem.sweep([{"pressure": 0.3}, {"pressure": 0.6}], threads=1, callback=callback)
t.join()
print(json.dumps({"ok": [r.ok for r in out], "progress": progress}))
"""


def test_sweep_releases_the_gil_while_it_solves():
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-c", GIL_CHILD], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout) == {"ok": [True, True], "progress": [499500]}


def test_columns_hold_the_full_values_and_nothing_else():
    base = {"pressure": 0.1, "magnet": {"model": "qu2024", "coupling": 0.0}}
    scenes = hmem.grid(base, pressure=[0.2, 0.9, 5.0], coupling=[-0.05, 0.05])
    full = hmem.sweep(scenes)
    for columns in (["volume"], ["pole_height", "limit_pressure", "error_estimate"]):
        fast = hmem.sweep(scenes, columns=columns)
        assert [r.ok for r in fast] == [r.ok for r in full]
        for f, r in zip(fast, full):
            if r.ok:
                assert f.to_dict() == {c: r.to_dict()[c] for c in columns}
                assert f.fields is None and f.history is None
            else:
                assert type(f.error) is type(r.error) and f.index == r.index
    assert set(hmem.scalar_columns()) >= {"volume", "limit_pressure", "instability_time"}
    with pytest.raises(ValueError, match="no column `bogus`"):
        hmem.sweep(scenes, columns=["bogus"])


def test_history_columns():
    scene = json.loads((SCENES / "creep_p10.json").read_text())
    full = hmem.run(scene)
    (fast,) = hmem.sweep([scene], columns=["instability_time", "final_pole_height", "volume"])
    assert fast.to_dict() == {
        "instability_time": full.instability_time,
        "final_pole_height": full.to_dict()["final"]["pole_height"],
        "volume": full.volume,
    }


def test_callback_reports_every_point_and_its_errors_stop_the_sweep():
    calls = []
    scenes = [{"pressure": p} for p in (0.2, 0.4, 0.6)]
    hmem.sweep(scenes, callback=lambda done, total: calls.append((done, total)))
    assert calls[0] == (0, 3) and calls[-1] == (3, 3)
    assert all(0 <= d <= t == 3 for d, t in calls)

    def bad(done, total):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        hmem.sweep(scenes, callback=bad)


def test_progress_without_tqdm_is_a_stderr_line(capsys):
    hmem.sweep([{"pressure": 0.2}, {"pressure": 0.4}], progress=True)
    err = capsys.readouterr().err
    assert "hmem.sweep: 2 of 2 points" in err


def test_table_has_numpy_columns_and_failures_as_nan():
    out = hmem.sweep([{"pressure": 0.3}, {"pressure": 5.0}, {"pressure": 0.6, "bogus": 1}])
    t = hmem.table(out)
    assert t["pole_height"].dtype == np.float64
    assert t["pole_height"][0] == out[0].pole_height
    assert np.isnan(t["pole_height"][1:]).all()
    assert list(t["status"]) == ["ok", "AboveLimitPressure", "SceneError"]
    assert t["error"][0] == "" and "limit pressure" in t["error"][1]
    assert len({len(v) for v in t.values()}) == 1
    fast = hmem.table(hmem.sweep([{"pressure": 0.3}, {"pressure": 5.0}], columns=["volume"]))
    assert set(fast) == {"volume", "status", "error"}
    h = hmem.table([hmem.run(SCENES / "creep_p10.json")])
    assert h["status"][0] == "instability" and h["final_time"][0] == h["instability_time"][0]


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
