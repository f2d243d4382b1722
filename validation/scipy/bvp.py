#!/usr/bin/env python3
"""The axisymmetric membrane as a two-point BVP for scipy.integrate.solve_bvp: a peer of
hmem in `cargo xtask bench` on the equilibrium and limit-pressure cases.

    python bvp.py [--out FILE] [--quick] [--only CASE ...] [--jacobian fd|complex]

Written from docs/model.md sections 2-4 alone (it does not import hmem); the derivation of
the equations, the pole conditions and the limit-point system is in derivation.md beside
this file.  Hyperelastic neo-Hookean membrane at t = 0 with the `qu2024` term (kappa/2)
l3^2, k = 1; in the log reference radius sigma = ln R on [ln EPS, 0], state
y = (l1, l2, phi, z):

    l2' = l1 cos(phi) - l2
    l1' = (s2 cos(phi) - s1 - s1_2 (l1 cos(phi) - l2)) / s1_1
    phi' = -(P R l1 l2 + s2 sin(phi)) / s1
    z'  = R l1 sin(phi)                              (' = d/dsigma, R = e^sigma)

with s_i = dW/dl_i, W = 1/2 (l1^2 + l2^2 + (1 + kappa) l1^-2 l2^-2 - 3).  Boundary
conditions: at R = EPS the regular pole, l1 = l2 and phi = -P EPS l1 l2 / (2 s1); at R = 1,
l2 = k and z = 0.  Pole height z(EPS) + P l0^3 EPS^2 / (4 s1).  The limit pressure is one
solve of the extended system (the state, its null vector v and P as an unknown parameter).

For each tolerance of a ladder, each case reports the value and the median wall time of
repeated runs of the whole solve (the initial guess included) measured with timeit.  Output:
one JSON file (schema in README.md beside this file); progress on stderr.  Exit status: 0 OK,
2 if a solve fails (the message names case and tolerance), 1 on bad arguments.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import statistics
import sys
import time
import timeit

import numpy as np
import scipy
from scipy.integrate import solve_bvp

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent
sys.dont_write_bytecode = True   # keep __pycache__ out of the source tree

# The bench scenes (crates/hmem-bench/src/cases.rs): k = 1; equilibrium_field at P = 0.6
# with qu2024 kappa = 0.1; limit_pressure without a field.
K = 1.0
EQUILIBRIUM_PRESSURE = 0.6
EQUILIBRIUM_KAPPA = 0.1

# The pole is cut out at R = EPS; the neglected terms are O(EPS^2) relative (derivation.md,
# "The pole"), 1e-12 here, below the tightest tolerance of the ladder.
EPS = 1e-6
SIGMA0 = math.log(EPS)

# Tolerances of solve_bvp (its `tol`, the relative collocation residual, and `bc_tol`).
FULL_TOLERANCES = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
# The quick ladder's finest point is the CI check against hmem (to 1e-6, README.md).
QUICK_TOLERANCES = [1e-4, 1e-8]
MAX_NODES = 100_000

# Timing: repeat until this much time is spent, at least MIN and at most MAX runs, as
# hmem-bench does; a first run longer than SINGLE is not repeated.
BUDGET_SECONDS = 0.5
MIN_REPEATS = 3
MAX_REPEATS = 200
SINGLE_SECONDS = 3.0


class SolveFailure(Exception):
    pass


# ---------------------------------------------------------------------------------------
# The membrane equations (derivation.md).  Every function works on arrays (solve_bvp
# evaluates the whole mesh at once) and is holomorphic, so a complex step differentiates it.


class Membrane:
    """The neo-Hookean membrane with the qu2024 term, at t = 0, on the ring k."""

    def __init__(self, kappa: float = 0.0, k: float = K):
        self.c = 1.0 + kappa     # the l3^2 coefficient: elastic 1 plus qu2024's kappa
        self.k = k

    def stresses(self, l1, l2):
        """s1, s2 and the derivatives s1_1 = ds1/dl1, s1_2 = ds1/dl2."""
        c = self.c
        q = c / (l1 * l1 * l2 * l2)          # c l1^-2 l2^-2
        s1 = l1 - q / l1
        s2 = l2 - q / l2
        s11 = 1.0 + 3.0 * q / (l1 * l1)
        s12 = 2.0 * q / (l1 * l2)
        return s1, s2, s11, s12

    def rhs(self, sigma, y, p):
        """d y / d sigma for y = (l1, l2, phi, z) at pressure p."""
        l1, l2, phi, _ = y
        R = np.exp(sigma)
        s1, s2, s11, s12 = self.stresses(l1, l2)
        cph, sph = np.cos(phi), np.sin(phi)
        dl2 = l1 * cph - l2
        dl1 = (s2 * cph - s1 - s12 * dl2) / s11
        dphi = -(p * R * l1 * l2 + s2 * sph) / s1
        dz = R * l1 * sph
        return np.array([dl1, dl2, dphi, dz])

    def pole(self, y0, p):
        """The two pole conditions at R = EPS (zero on the regular solution to O(EPS^2))."""
        l1, l2, phi, _ = y0
        s1 = self.stresses(l1, l2)[0]
        return np.array([l1 - l2, phi + p * EPS * l1 * l2 / (2.0 * s1)])

    def rim(self, y1):
        """r(1) = k and z(1) = 0."""
        return np.array([y1[1] - self.k, y1[3]])

    def pole_height(self, y0, p):
        """z(0) - z(1): z at EPS plus the cap of radius EPS cut out (its O(EPS^2) term)."""
        l1, l2, _, z = y0
        s1 = self.stresses(l1, l2)[0]
        return float(z + p * l1 ** 3 * EPS ** 2 / (4.0 * s1))


def complex_step_jacobian(f, n_y, args_count=0):
    """The Jacobian of f(sigma, y, *p) with respect to y (and p) by complex steps, for
    solve_bvp's fun_jac: exact to rounding, n_y (+ n_p) complex evaluations of f."""
    h = 1e-30

    def jac(sigma, y, *p):
        m = y.shape[1]
        dfdy = np.empty((n_y, n_y, m))
        yc = y.astype(complex)
        for j in range(n_y):
            yc[j] += 1j * h
            dfdy[:, j, :] = f(sigma, yc, *p).imag / h
            yc[j] = y[j]
        if not args_count:
            return dfdy
        pc = np.asarray(p[0], dtype=complex)
        dfdp = np.empty((n_y, args_count, m))
        for j in range(args_count):
            pc[j] += 1j * h
            dfdp[:, j, :] = f(sigma, y, pc).imag / h
            pc[j] = p[0][j]
        return dfdy, dfdp

    return jac


def cap_guess(sigma, height, k=K):
    """A spherical cap of the given pole height over the ring k, its polar angle uniform in
    R: the initial guess (l1, l2, phi, z) on the mesh sigma."""
    R = np.exp(sigma)
    rho = (k * k + height * height) / (2.0 * height)
    alpha = math.asin(min(1.0, k / rho))
    if height > rho:                     # past the hemisphere: the cap overhangs the ring
        alpha = math.pi - alpha
    theta = alpha * R
    l1 = np.full_like(R, rho * alpha)
    l2 = rho * np.sinc(theta / math.pi) * alpha          # rho sin(theta) / R
    phi = -theta
    z = rho * (np.cos(theta) - math.cos(alpha))
    return np.array([l1, l2, phi, z])


def initial_mesh(n=24):
    """Uniform in sigma: the pole region (sigma -> ln EPS) is where the solution is flat."""
    return np.linspace(SIGMA0, 0.0, n)


# ---------------------------------------------------------------------------------------
# The two bench quantities.


def equilibrium(m: Membrane, p: float, tol: float, jacobian: str = "fd"):
    """The pole height at pressure p (load control), and the solve_bvp result."""
    sigma = initial_mesh()
    # The guess: a cap of the Foppl-Hencky height 0.41 P^(1/3) (docs/model.md section 4,
    # "Small pressures"), which is within 20 % of the solution up to P ~ 1.
    y = cap_guess(sigma, 0.412 * p ** (1.0 / 3.0), m.k)

    def fun(s, yy):
        return m.rhs(s, yy, p)

    def bc(ya, yb):
        return np.concatenate([m.pole(ya, p), m.rim(yb)])

    kw = {}
    if jacobian == "complex":
        jf = complex_step_jacobian(lambda s, yy: m.rhs(s, yy, p), 4)
        kw["fun_jac"] = jf
    sol = solve_bvp(fun, bc, sigma, y, tol=tol, bc_tol=tol, max_nodes=MAX_NODES, **kw)
    if sol.status != 0:
        raise SolveFailure(f"equilibrium at P = {p}, tol {tol:g}: {sol.message}")
    return m.pole_height(sol.y[:, 0], p), sol


def displacement_controlled(m: Membrane, l0: float, tol: float, guess=None, jacobian="fd"):
    """The pressure at pole stretch l0 (P an unknown parameter, l1(EPS) = l0 one more
    condition); `guess` is an earlier solution (its sol) to start from."""
    if guess is None:
        sigma = initial_mesh()
        y = cap_guess(sigma, 1.0, m.k)
        p0 = np.array([1.5])
    else:
        sigma, y, p0 = guess.x, guess.y, guess.p

    def bc(ya, yb, pp):
        return np.concatenate([m.pole(ya, pp[0]), [ya[0] - l0], m.rim(yb)])

    kw = {}
    if jacobian == "complex":
        kw["fun_jac"] = complex_step_jacobian(lambda s, yy, pp: m.rhs(s, yy, pp[0]), 4, 1)
    sol = solve_bvp(lambda s, yy, pp: m.rhs(s, yy, pp[0]), bc, sigma, y, p=p0,
                    tol=tol, bc_tol=tol, max_nodes=MAX_NODES, **kw)
    if sol.status != 0:
        raise SolveFailure(f"pole stretch {l0}, tol {tol:g}: {sol.message}")
    return sol


def limit_point(m: Membrane, tol: float, jacobian: str = "fd"):
    """The limit (maximum) pressure: one solve of the extended system
    (y, v, P) with v' = J(y) v, the linearised boundary conditions on v, v_l1(EPS) = 1
    (derivation.md, "The limit point").  Its guess: two displacement-controlled solves at a
    loose tolerance near the fold (pole stretches 2.1 and 2.1 + 1e-3), their difference
    quotient the null vector."""
    guess_tol = max(tol, 1e-3)
    l0, dl = 2.1, 1e-3
    a = displacement_controlled(m, l0, guess_tol, jacobian=jacobian)
    b = displacement_controlled(m, l0 + dl, guess_tol, guess=a, jacobian=jacobian)
    sigma = a.x
    ya = a.y
    v = (b.sol(sigma) - ya) / dl
    y0 = np.vstack([ya, v])
    p0 = np.array([a.p[0]])
    h = 1e-30

    def fun(s, yv, pp):
        y, v = yv[:4], yv[4:]
        p = pp[0]
        f = m.rhs(s, y, p)
        # J v by a complex step (exact to rounding: every term is holomorphic).
        jv = m.rhs(s, y + 1j * h * v, p).imag / h
        return np.vstack([f, jv])

    def bc(ya_, yb_, pp):
        p = pp[0]
        y0_, v0 = ya_[:4], ya_[4:]
        y1, v1 = yb_[:4], yb_[4:]
        dpole = m.pole(y0_ + 1j * h * v0, p).imag / h
        return np.concatenate([m.pole(y0_, p), m.rim(y1),
                               dpole, [v1[1], v1[3]],      # the rim conditions are linear
                               [v0[0] - 1.0]])

    # fun already takes a complex step, so its own Jacobian is solve_bvp's finite differences.
    sol = solve_bvp(fun, bc, sigma, y0, p=p0, tol=tol, bc_tol=tol, max_nodes=MAX_NODES)
    if sol.status != 0:
        raise SolveFailure(f"limit point, tol {tol:g}: {sol.message}")
    return float(sol.p[0]), sol


# ---------------------------------------------------------------------------------------
# The bench driver.


def _equilibrium_field(tol, jacobian):
    m = Membrane(kappa=EQUILIBRIUM_KAPPA)
    return equilibrium(m, EQUILIBRIUM_PRESSURE, tol, jacobian)[0]


def _limit_pressure(tol, jacobian):
    return limit_point(Membrane(), tol, jacobian)[0]


# name: (quantity, solve(tol, jacobian) -> value)
CASES = {
    "equilibrium_field": ("pole_height", _equilibrium_field),
    "limit_pressure": ("limit_pressure", _limit_pressure),
}


class ArgumentError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):          # argparse would exit 2; bad arguments are exit 1
        raise ArgumentError(message)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def timed(solve, single_run: bool):
    """(value, median seconds, runs): timeit of the whole solve, repeated within the budget."""
    holder = {}

    def once():
        holder["v"] = solve()

    timer = timeit.Timer(once)
    times = [timer.timeit(number=1)]
    value = holder["v"]
    if not single_run and times[0] <= SINGLE_SECONDS:
        while len(times) < MAX_REPEATS and (len(times) < MIN_REPEATS
                                            or sum(times) < BUDGET_SECONDS):
            times.append(timer.timeit(number=1))
            if holder["v"] != value:
                log(f"bvp: warning: a repeat gave {holder['v']!r}, the first run {value!r}")
    return value, statistics.median(times), len(times)


def main(argv=None):
    ap = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=pathlib.Path,
                    default=REPO / "target" / "bench" / "solve_bvp.json",
                    help="output JSON (default: <repo>/target/bench/solve_bvp.json)")
    ap.add_argument("--quick", action="store_true",
                    help=f"tolerances {QUICK_TOLERANCES}, one run each (smoke test)")
    ap.add_argument("--only", nargs="+", metavar="CASE", help=f"cases: {', '.join(CASES)}")
    ap.add_argument("--jacobian", choices=["fd", "complex"], default="fd",
                    help="the Jacobian of the equations: solve_bvp's own finite differences "
                         "(default, the faster) or complex steps given as fun_jac")
    try:
        a = ap.parse_args(argv)
        if a.only:
            unknown = [c for c in a.only if c not in CASES]
            if unknown:
                raise ArgumentError(f"unknown case(s) {unknown}; known: {list(CASES)}")
    except ArgumentError as e:
        ap.print_usage(sys.stderr)
        log(f"bvp.py: error: {e}")
        return 1
    except SystemExit as e:            # --help
        return e.code if isinstance(e.code, int) else 0

    tolerances = QUICK_TOLERANCES if a.quick else FULL_TOLERANCES
    names = [n for n in CASES if not a.only or n in a.only]
    doc = {"scipy": scipy.__version__, "numpy": np.__version__, "jacobian": a.jacobian,
           "pole_cut": EPS, "cases": {}}
    wall0 = time.perf_counter()
    for name in names:
        quantity, solve = CASES[name]
        points = []
        # One untimed solve first: a single timed run (--quick) would otherwise also time
        # the first calls into scipy (cold caches, lazy imports).
        try:
            solve(tolerances[0], a.jacobian)
        except SolveFailure as e:
            log(f"bvp: solve failed: case {name}, warm-up: {e}")
            return 2
        for tol in tolerances:
            label = f"tol {tol:.0e}"
            try:
                value, seconds, runs = timed(lambda: solve(tol, a.jacobian), a.quick)
            except (SolveFailure, FloatingPointError, ValueError, np.linalg.LinAlgError) as e:
                log(f"bvp: solve failed: case {name}, {label}: {type(e).__name__}: {e}")
                return 2
            if not math.isfinite(value):
                log(f"bvp: solve failed: case {name}, {label}: value {value!r}")
                return 2
            points.append({"label": label, "tolerance": tol, "value": value,
                           "solve_seconds": seconds, "repeats": runs})
            log(f"bvp: {name:17s} {label:10s} {quantity} = {value!r:22s} "
                f"{seconds * 1e3:9.3f} ms (median of {runs})")
        doc["cases"][name] = {"quantity": quantity, "points": points}

    a.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = a.out.with_name(a.out.name + f".tmp{os.getpid()}")
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    os.replace(tmp, a.out)
    log(f"bvp: wrote {a.out} ({time.perf_counter() - wall0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
