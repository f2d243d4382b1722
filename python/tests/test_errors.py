"""Error mapping: SceneError (.path, .message) and solver errors, as the `hmem` command says."""

from __future__ import annotations

import json

import pytest

import hmem

from conftest import SCENES

# (scene text, expected JSON path): parse, type, unknown-key and validation errors.
BAD = [
    ('{"pressure": "x"}', "pressure"),
    ('{"pressure": 0.5, "bogus": 1}', "bogus"),
    ('{"pressure": 0.5, "material": {"maxwell": [{"fraction": 2.0, "relaxation_time": 1.0}]}}',
     "material.maxwell[0].fraction"),
    ('{"pressure": 0.5, "pole_stretch": 1.2}', None),
    ('{"pressure": 0.5, "magnet": {"model": "nope", "coupling": 0.1}}', "magnet.model"),
    ('{"pressure": 0.5, "tolerance": 0.5}', "tolerance"),
    ('{"pressure": 0.5', None),
    ('{"pressure": 0.5} trailing', ""),
]


def cli_error(cli, path):
    p = cli("run", "--summary", str(path))
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    line = p.stderr.strip()
    assert line.startswith("error: ")
    return line[len("error: "):]


@pytest.mark.parametrize("text,json_path", BAD)
def test_scene_errors_match_cli(text, json_path, cli, tmp_path):
    f = tmp_path / "bad.json"
    f.write_text(text)
    want = cli_error(cli, f)
    # From the file: the very same message as the command's stderr.
    with pytest.raises(hmem.SceneError) as e:
        hmem.Scene(str(f))
    err = e.value
    assert isinstance(err, ValueError)
    assert str(err) == want
    assert err.file == str(f)
    if json_path is not None:
        assert err.path == json_path
    where = f"at `{err.path}`: " if err.path else "at top level: "
    assert want == f"{f}: {where}{err.message}"
    # From the same JSON text: the message without the file name.
    with pytest.raises(hmem.SceneError) as e2:
        hmem.Scene(text)
    assert e2.value.path == err.path and e2.value.message == err.message
    assert e2.value.file is None
    assert str(e2.value) == f"{where}{err.message}"
    # hmem.run raises the same
    with pytest.raises(hmem.SceneError):
        hmem.run(str(f))


def test_dict_errors_carry_the_path():
    with pytest.raises(hmem.SceneError) as e:
        hmem.Scene({"pressure": 0.5, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": -1.0}]}})
    assert e.value.path == "material.maxwell[0].relaxation_time"
    assert e.value.message


def test_missing_file_is_oserror():
    with pytest.raises(OSError) as e:
        hmem.Scene("/nonexistent/scene.json")
    assert "cannot read the scene" in str(e.value)
    assert not isinstance(e.value, hmem.SceneError)


def test_above_limit_pressure_matches_cli(cli, tmp_path):
    f = tmp_path / "p5.json"
    f.write_text(json.dumps({"pressure": 5.0}))
    want = cli_error(cli, f)
    with pytest.raises(hmem.AboveLimitPressure) as e:
        hmem.run(str(f))
    err = e.value
    assert isinstance(err, hmem.SolverError) and isinstance(err, RuntimeError)
    assert want == f"{f}: {err}"
    assert err.pressure == 5.0
    limit = hmem.run(SCENES / "hyper_p06.json").limit_pressure
    assert err.limit_pressure == limit
    # The message quotes the limit short (12 significant digits); the attribute is exact.
    quoted = str(err).split("limit pressure ")[1].split()[0]
    assert len(quoted) <= 14 and abs(float(quoted) - limit) <= 1e-11 * limit


def test_other_solver_error_is_solver_error(cli, tmp_path):
    # A pole stretch not above the pre-stretch is rejected by the solver, not the scene check,
    # or by the scene check: either way the class and message follow the command.
    f = tmp_path / "ps.json"
    f.write_text(json.dumps({"pole_stretch": 1.0}))
    want = cli_error(cli, f)
    with pytest.raises((hmem.SceneError, hmem.SolverError)) as e:
        hmem.run(str(f))
    assert want.endswith(str(e.value))
