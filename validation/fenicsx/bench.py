#!/usr/bin/env python3
"""Work-precision benchmark of the FEniCSx membrane model (membrane.py), for `cargo xtask bench`.

    python bench.py [--out FILE] [--quick] [--repeats N] [--only CASE ...]

For each case a ladder of discretisations (element degree x cells, and the RK4 step for
creep) is solved; each point reports the computed quantity, the median wall time of the
solve alone over `repeats` runs, and the form-compilation / model set-up cost measured
separately (the first construction of the model for that discretisation).  Import time of
dolfinx is reported once.  Output: one JSON file (schema in README.md); progress on stderr.
Exit status: 0 OK, 2 if a solve fails (the message names case and point), 1 on bad arguments.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import pathlib
import statistics
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent
sys.dont_write_bytecode = True   # keep __pycache__ out of the source tree
sys.path.insert(0, str(HERE))

# A point whose first solve takes longer than this is not repeated.
SINGLE_RUN_SECONDS = 20.0

# Case definitions (non-dimensional, docs/model.md).  k = 1 everywhere; one Maxwell branch
# of fraction 0.5 and relaxation time 1 for the creep cases (ga = gb = 0.5).
K = 1.0
MAXWELL = ((0.5, 1.0),)
ALPHA = 10.0          # instability_alpha of cases.json: arclength of (t, ALPHA h)
T_END = 40.0


def _equilibrium_field(m, dt):
    return m.equilibrium(0.6)


def _limit_pressure(m, dt):
    return m.limit_point()[0]


def _creep_p09(m, dt):
    return m.creep(0.9, [T_END], dt)[T_END][0]


def _creep_p10(m, dt):
    return m.instability_time(1.0, dt, alpha=ALPHA)[0]


# name: (quantity, Membrane keyword arguments, solve(m, dt) -> value, step name or None)
CASES = {
    "equilibrium_field": ("pole_height", {"magnet": "qu2024", "coupling": 0.1},
                          _equilibrium_field, None),
    "limit_pressure": ("limit_pressure", {}, _limit_pressure, None),
    "creep_p09": (f"pole_height@t={T_END:g}", {"branches": MAXWELL}, _creep_p09, "dt"),
    "creep_p10": ("instability_time", {"branches": MAXWELL}, _creep_p10, "ds"),
}

# Ladders: (degree, cells, step).  Coarse to fine; the last point is the finest (the fixture
# level, P4 with 64 cells).  Errors of each point (measured when the ladders were chosen,
# against the finest point, or against the given reference for limit_pressure / creep_p10)
# are in the comments.  For creep_p09 the step is the RK4 time step dt (it must divide 40);
# for creep_p10 it is the RK4 step ds in the arclength of (t, 10 h) (membrane.py).  RK4 is
# so accurate here that dt = 0.5 already gives 1e-9: the coarse end is set by the mesh, and
# the steps are refined only as far as the mesh error asks for.
FULL = {
    "equilibrium_field": [(1, 4, None),      # 1.7e-2
                          (1, 16, None),     # 1.4e-3
                          (1, 64, None),     # 1.1e-4
                          (2, 4, None),      # 6.6e-6
                          (2, 16, None),     # 3.0e-8
                          (4, 8, None),      # 2.9e-10
                          (4, 16, None),     # 4.8e-12
                          (4, 64, None)],    # reference (P4 32 -> 64 changes 7e-14)
    "limit_pressure": [(1, 4, None),         # 1.2e-2
                       (1, 16, None),        # 8.3e-4
                       (2, 8, None),         # 2.0e-5
                       (2, 16, None),        # 1.3e-6
                       (2, 32, None),        # 8.2e-8
                       (4, 8, None),         # 1.4e-10
                       (4, 16, None),        # round-off floor
                       (4, 64, None)],
    "creep_p09": [(1, 4, 2.0),               # 4.4e-2
                  (1, 16, 2.0),              # 4.0e-3
                  (2, 4, 2.0),               # 6.2e-4
                  (2, 8, 1.0),               # 4.9e-5
                  (2, 32, 1.0),              # 2.0e-7
                  (4, 8, 0.5),               # 4.6e-8
                  (4, 16, 0.25),             # 7.9e-10
                  (4, 32, 0.1),              # 1.3e-11
                  (4, 64, 0.025)],           # reference (dt 0.05 -> 0.025 changes 1e-13)
    "creep_p10": [(1, 16, 0.8),              # 6.8e-2
                  (2, 8, 0.4),               # 1.9e-3
                  (2, 16, 0.4),              # 1.4e-4
                  (4, 16, 0.4),              # 1.2e-5
                  (4, 16, 0.2),              # 9.2e-7
                  (4, 16, 0.1),              # 6.1e-8
                  (4, 32, 0.05),             # ~4e-9
                  (4, 64, 0.025)],           # fixture level (order ~3.9 in ds)
}
QUICK = {
    "equilibrium_field": [(2, 8, None), (4, 16, None)],
    "limit_pressure": [(2, 8, None), (4, 16, None)],
    "creep_p09": [(2, 8, 1.0), (4, 16, 0.25)],
    "creep_p10": [(2, 8, 0.4), (4, 16, 0.2)],
}


class ArgumentError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):          # argparse would exit 2; bad arguments are exit 1
        raise ArgumentError(message)


class PointFailure(Exception):
    pass


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def label(degree, cells, step_name, step):
    s = f"P{degree}, {cells} cells"
    if step_name is not None:
        s += f", {step_name} {step:g}"
    return s


def run_point(M, name, degree, cells, step, repeats):
    """(value, median solve seconds, compile seconds, number of timed runs) of one point."""
    _, kw, solve, _ = CASES[name]

    def build():
        return M.Membrane(cells, degree=degree, k=K, **kw)

    gc.collect()
    t0 = time.perf_counter()
    m = build()                       # form JIT (or its cache) + set-up, not timed as solve
    compile_seconds = time.perf_counter() - t0
    times, value = [], None
    for i in range(repeats):
        if i > 0:
            m = build()               # fresh state for every run; construction not timed
        gc.collect()
        t0 = time.perf_counter()
        v = float(solve(m, step))
        times.append(time.perf_counter() - t0)
        if not math.isfinite(v):
            raise PointFailure(f"non-finite value {v!r}")
        if i == 0:
            value = v
            if times[0] > SINGLE_RUN_SECONDS:
                break
        elif abs(v - value) > 1e-12 * max(1.0, abs(value)):
            log(f"bench: warning: {name} {label(degree, cells, None, None)}: repeat {i + 1} "
                f"gave {v!r}, first run {value!r}")
        del m
    return value, statistics.median(times), compile_seconds, len(times)


def main(argv=None):
    ap = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=pathlib.Path, default=REPO / "target" / "bench" / "fenicsx.json",
                    help="output JSON (default: <repo>/target/bench/fenicsx.json)")
    ap.add_argument("--quick", action="store_true",
                    help="2 points per case, 1 repeat (smoke test)")
    ap.add_argument("--repeats", type=int, default=None,
                    help="timed runs per point (default 3, or 1 with --quick)")
    ap.add_argument("--only", nargs="+", metavar="CASE", help=f"cases: {', '.join(CASES)}")
    try:
        a = ap.parse_args(argv)
        repeats = a.repeats if a.repeats is not None else (1 if a.quick else 3)
        if repeats < 1:
            raise ArgumentError(f"--repeats must be >= 1 (got {repeats})")
        if a.only:
            unknown = [c for c in a.only if c not in CASES]
            if unknown:
                raise ArgumentError(f"unknown case(s) {unknown}; known: {list(CASES)}")
    except ArgumentError as e:
        ap.print_usage(sys.stderr)
        log(f"bench.py: error: {e}")
        return 1
    except SystemExit as e:            # --help
        return e.code if isinstance(e.code, int) else 0

    wall0 = time.perf_counter()
    t0 = time.perf_counter()
    import common  # noqa: F401  (imports mpi4py before dolfinx)
    import membrane as M
    import_seconds = time.perf_counter() - t0
    log(f"bench: import {import_seconds:.2f} s, repeats {repeats}"
        f"{', quick ladder' if a.quick else ''}, JIT cache {common.jit_dir()}")

    ladders = QUICK if a.quick else FULL
    names = [n for n in CASES if not a.only or n in a.only]
    doc = {"import_seconds": import_seconds, "cases": {}}
    for name in names:
        quantity, _, _, step_name = CASES[name]
        points = []
        for degree, cells, step in ladders[name]:
            lab = label(degree, cells, step_name, step)
            try:
                value, solve_s, comp_s, n = run_point(M, name, degree, cells, step, repeats)
            except Exception as e:     # SolveError, PETSc errors, non-finite values, ...
                log(f"bench: solve failed: case {name}, point {lab}: {type(e).__name__}: {e}")
                return 2
            points.append({"label": lab, "cells": cells, "degree": degree, "dt": step,
                           "value": value, "solve_seconds": solve_s,
                           "compile_seconds": comp_s, "repeats": n})
            log(f"bench: {name:17s} {lab:26s} {quantity} = {value!r:20s} "
                f"solve {solve_s:.4f} s (median of {n}), compile {comp_s:.3f} s")
        doc["cases"][name] = {"quantity": quantity, "points": points}

    a.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = a.out.with_name(a.out.name + f".tmp{os.getpid()}")
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    os.replace(tmp, a.out)
    log(f"bench: wrote {a.out} ({time.perf_counter() - wall0:.1f} s after the imports started)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
