"""Shared helpers for the FEniCSx validation models of hmem.

Import this module before dolfinx: it imports mpi4py first (the wheel's dolfinx
fails with ``libmpi.so.12`` otherwise) and points the FFCx/CFFI JIT cache into
the build folder (``<repo>/target/fenicsx-jit`` unless ``HMEM_FENICSX_JIT_DIR``
is set).
"""

from __future__ import annotations

import os
import pathlib

from mpi4py import MPI  # noqa: F401  (must precede dolfinx)

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent


def jit_dir() -> pathlib.Path:
    d = os.environ.get("HMEM_FENICSX_JIT_DIR")
    p = pathlib.Path(d) if d else REPO / "target" / "fenicsx-jit"
    p.mkdir(parents=True, exist_ok=True)
    return p


def jit_options() -> dict:
    return {"cache_dir": str(jit_dir()), "cffi_extra_compile_args": ["-O2"]}


class SolveError(RuntimeError):
    """Raised whenever a PETSc SNES solve (or an outer iteration) fails."""


SNES_OPTIONS = {
    "snes_type": "newtonls",
    "snes_linesearch_type": "basic",
    "snes_atol": 1e-15,
    "snes_rtol": 1e-15,
    "snes_stol": 1e-12,
    "snes_force_iteration": True,
    "snes_max_it": 60,
    "snes_divergence_tolerance": 1e300,
    "ksp_type": "preonly",
    "pc_type": "lu",
}

# Relaxed wrinkling (membrane.py): the relaxed energy is only C1 and has no stiffness at a
# slack point, which a Newton iterate far from the solution can reach in whole cells (a
# zero pivot). A shifted LU factorization survives it; the converged state is the root of
# the same residual (the shift only changes the steps).
RELAXED_SNES_OPTIONS = {**SNES_OPTIONS, "pc_factor_shift_type": "nonzero"}
