"""`hmem sweep`: the table, its exit statuses, and an interrupted sweep resumed.

The interruption is made deterministic without depending on the solver's speed: with
`--progress lines` the sweep prints a line per written row to a stderr pipe shrunk to one
page, and the test stops reading it, so the sweep is held (at most a page of lines and its
rows in flight ahead) until the SIGINT has been delivered."""

from __future__ import annotations

import csv
import fcntl
import json
import os
import signal
import subprocess
import time

import pytest

from conftest import cli_path

GRID = ["--vary", "pressure=0.1:1.2:41", "--vary", "magnet.coupling=-0.1:0.1:41"]
BASE = {"pressure": 0.1, "magnet": {"model": "qu2024", "coupling": 0.0}, "tolerance": 1e-6}


@pytest.fixture()
def base(tmp_path):
    path = tmp_path / "base.json"
    path.write_text(json.dumps(BASE))
    return path


def sweep(*args, cwd=None):
    return subprocess.run([str(cli_path()), "sweep", *args], capture_output=True, text=True, cwd=cwd)


def rows(path):
    with path.open() as f:
        return list(csv.DictReader(f))


def interrupt_after(args, lines):
    """Runs `hmem sweep ARGS --progress lines --threads 1`, sends SIGINT after reading
    `lines` progress lines, and returns the exit status."""
    p = subprocess.Popen(
        [str(cli_path()), "sweep", *args, "--progress", "lines", "--threads", "1"],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
    )
    try:
        fcntl.fcntl(p.stderr.fileno(), fcntl.F_SETPIPE_SZ, 4096)
        for _ in range(lines):
            assert p.stderr.readline(), "the sweep ended before it was interrupted"
        os.kill(p.pid, signal.SIGINT)
        # The sweep is blocked writing to the full pipe; the signal handler sets the stop
        # flag as soon as the process runs again, which it does when we read.
        time.sleep(0.2)
        rest = p.stderr.read().decode()
        return p.wait(timeout=60), rest
    finally:
        p.kill()
        p.wait()


def test_an_interrupted_41_by_41_sweep_resumes_to_the_same_csv(base, tmp_path):
    ref = tmp_path / "ref"
    p = sweep(str(base), *GRID, "--columns", "volume", "--out", str(ref))
    assert p.returncode == 0, p.stderr
    table = rows(ref / "sweep.csv")
    assert len(table) == 41 * 41
    assert list(table[0]) == ["index", "pressure", "magnet.coupling", "volume", "status", "error"]
    assert [int(r["index"]) for r in table] == list(range(41 * 41))
    assert table[-1]["pressure"] == "1.2" and table[-1]["magnet.coupling"] == "0.1"

    out = tmp_path / "int"
    args = [str(base), *GRID, "--columns", "volume", "--out", str(out)]
    status, rest = interrupt_after(args, 400)
    assert status == 130, rest
    assert "interrupted" in rest and "run the same command again" in rest
    partial = rows(out / "sweep.csv")
    assert 400 <= len(partial) < 41 * 41
    # The partial table is whole rows of the finished points.
    assert all(r["status"] == "ok" and r["volume"] for r in partial)

    # A torn last line (a crash mid-write) is found and its point solved again.
    with (out / "sweep.csv").open("a") as f:
        f.write("1680,1.2,0.1,0.99")
    p = sweep(*args)
    assert p.returncode == 0, p.stderr
    assert (out / "sweep.csv").read_bytes() == (ref / "sweep.csv").read_bytes()
    # Running it again solves nothing and changes nothing.
    p = sweep(*args)
    assert p.returncode == 0 and (out / "sweep.csv").read_bytes() == (ref / "sweep.csv").read_bytes()


def test_failed_points_are_rows_and_exit_3(base, tmp_path):
    p = sweep(str(base), "--vary", "pressure=0.5,5.0", "--out", str(tmp_path / "o"))
    assert p.returncode == 3, p.stderr
    table = rows(tmp_path / "o" / "sweep.csv")
    assert [r["status"] for r in table] == ["ok", "no_equilibrium"]
    assert "above the limit pressure" in table[1]["error"] and table[1]["volume"] == ""
    summary = json.loads(subprocess.run([str(cli_path()), "run", "--summary", "-"], input=json.dumps(dict(BASE, pressure=0.5)), capture_output=True, text=True).stdout)
    for key in ("pole_stretch", "pole_height", "volume", "limit_pressure", "error_estimate"):
        assert float(table[0][key]) == summary[key], key


@pytest.mark.parametrize(
    "vary, message",
    [
        ("presure=0.1:1:3", "--vary presure: not a key of a scene"),
        ("magnet.cupling=0,0.1", "--vary magnet.cupling: not a key of a scene"),
        ("tolerance=1e-6,5", "point 1 (tolerance = 5.0): "),
        ("material.maxwell[0].fraction=0.5", "--vary material.maxwell[0].fraction: [0] indexes a value that is not an array"),
        ("pressure=1:2", "give START:STOP:N or a list"),
        ("pressure", "give KEY=START:STOP:N"),
    ],
)
def test_a_bad_key_or_value_exits_2_before_anything_runs(base, tmp_path, vary, message):
    p = sweep(str(base), "--vary", vary, "--out", str(tmp_path / "o"))
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert not (tmp_path / "o").exists()


def test_a_table_of_another_sweep_is_not_overwritten(base, tmp_path):
    out = tmp_path / "o"
    assert sweep(str(base), "--vary", "pressure=0.2,0.4", "--out", str(out)).returncode == 0
    before = (out / "sweep.csv").read_bytes()
    p = sweep(str(base), "--vary", "pressure=0.2,0.4", "--columns", "volume", "--out", str(out))
    assert p.returncode == 2 and "not the table of this sweep" in p.stderr
    p = sweep(str(base), "--vary", "pressure=0.2,0.5", "--out", str(out))
    assert p.returncode == 2 and "other values" in p.stderr
    assert (out / "sweep.csv").read_bytes() == before


def test_unknown_and_history_columns_are_refused(base, tmp_path):
    p = sweep(str(base), "--vary", "pressure=0.2", "--columns", "volum")
    assert p.returncode == 2 and "no column `volum`" in p.stderr
    p = sweep(str(base), "--vary", "pressure=0.2", "--columns", "instability_time")
    assert p.returncode == 2 and "history" in p.stderr
