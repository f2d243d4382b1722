"""The package ships its stub and py.typed, and has docstrings."""

from __future__ import annotations

from pathlib import Path

import hmem


def test_stub_and_py_typed_shipped():
    pkg = Path(hmem.__file__).parent
    assert (pkg / "py.typed").exists()
    stub = (pkg / "__init__.pyi").read_text()
    for name in hmem.__all__:
        assert name in stub, name


def test_docstrings():
    for obj in [hmem.run, hmem.curve, hmem.sweep, hmem.grid, hmem.Scene, hmem.Result, hmem.Failure,
                hmem.Curve, hmem.SceneError, hmem.SolverError, hmem.AboveLimitPressure]:
        assert obj.__doc__ and obj.__doc__.strip(), obj


def test_exception_hierarchy():
    assert issubclass(hmem.SceneError, ValueError)
    assert issubclass(hmem.SolverError, RuntimeError)
    assert issubclass(hmem.AboveLimitPressure, hmem.SolverError)
    assert hmem.SceneError.__module__ == "hmem"
