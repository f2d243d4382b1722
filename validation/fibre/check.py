#!/usr/bin/env python3
"""Checks of the free-fibre membrane limits of zhao2019 / yan2023 / qu2024 (derivation.md).

Run from this directory (see README.md):  .venv/bin/python check.py   (about 90 s, 1 core;
`--quick` for a shorter run). Writes results.json (all check numbers) and reference.json
(brute-force fixtures) next to this file.
"""
import json
import math
import os
import sys
import time

import mpmath as mp
import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.linalg import polar
from scipy.optimize import minimize

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from fibre import FIBRE, yan_fibre, yan_parts, zhao_fibre  # noqa: E402

rng = np.random.default_rng(20240611)
OUT = {}


def log(*a):
    print(*a, flush=True)


# ---------------------------------------------------------------- kinematics (float)
def frame(phi):
    """t1, e_theta, n in (r, theta, z) components."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([c, 0.0, s]), np.array([0.0, 1.0, 0.0]), np.array([-s, 0.0, c])


def Fmat(l1, l2, phi, d):
    t1, et, _ = frame(phi)
    return np.column_stack([l1 * t1, l2 * et, d])


def zeeman(model, F, m):
    if model == "zhao2019":
        return -m * F[2, 2]                       # -m (F N3).e_z
    if model == "yan2023":
        R, _ = polar(F)                           # F = R U
        return -m * R[2, 2]                       # -m (R N3).e_z
    raise ValueError(model)


def rand_state():
    return (rng.uniform(0.8, 3.0), rng.uniform(0.8, 3.0), rng.uniform(-2.0, 2.0),
            rng.choice([-0.5, -0.3, -0.1, 0.1, 0.3, 0.5]))


def relerr(a, b, scale=1.0):
    return abs(a - b) / max(abs(b), scale)


# ================================================================ 1. full-d minimisation
def check_full_d(model, n=40, mu=1.0):
    """min over all d in R^3 with det F = 1 (SLSQP, linear constraint d.n = l3), several
    starts, against the 1D closed form/Newton.  mu != 1 is not a 3D neo-Hookean; n = 1."""
    err_w, max_eta, max_dn = 0.0, 0.0, 0.0
    for _ in range(n):
        l1, l2, phi, m = rand_state()
        l3 = 1.0 / (l1 * l2)
        t1, et, nn = frame(phi)

        def E(d):
            F = Fmat(l1, l2, phi, d)
            return 0.5 * (np.sum(F * F) - 3.0) + zeeman(model, F, m)

        cons = [{"type": "eq", "fun": lambda d: np.linalg.det(Fmat(l1, l2, phi, d)) - 1.0}]
        best = None
        for _k in range(4):
            d0 = l3 * nn + rng.normal(scale=0.5) * t1 + rng.normal(scale=0.5) * et
            r = minimize(E, d0, method="SLSQP", constraints=cons,
                         options={"ftol": 1e-15, "maxiter": 500})
            if best is None or r.fun < best.fun:
                best = r
        d = best.x
        closed = FIBRE[model](l1, l2, phi, m, mu)
        wn = 0.5 * (l1**2 + l2**2 + l3**2 - 3.0)
        err_w = max(err_w, relerr(best.fun, wn + closed["w"]))
        max_eta = max(max_eta, abs(d @ et))
        max_dn = max(max_dn, abs(d @ nn - l3))
    return dict(max_rel_err_energy=err_w, max_abs_hoop_component=max_eta,
                max_abs_dn_minus_l3=max_dn, states=n)


# ================================================================ 2. flow rule
def flow_rule_checks():
    res = {}
    # (i) principal frame, symbolic: Cv' = (C - I1e/3 Cv)/tau gives the membrane law
    l1, l2, x1, x2, tau = sp.symbols("l1 l2 xi1 xi2 tau", positive=True)
    l3 = 1 / (l1 * l2)
    e1, e2, e3 = l1**2 / x1**2, l2**2 / x2**2, l3**2 * x1**2 * x2**2
    I = e1 + e2 + e3
    C = sp.diag(l1**2, l2**2, l3**2)
    Cv = sp.diag(x1**2, x2**2, 1 / (x1**2 * x2**2))
    Cvdot = (C - I / 3 * Cv) / tau
    x1dot = Cvdot[0, 0] / (2 * x1)
    x2dot = Cvdot[1, 1] / (2 * x2)
    res["principal_frame_xi1"] = str(sp.simplify(x1dot - x1 / (6 * tau) * (2 * e1 - e2 - e3)))
    res["principal_frame_xi2"] = str(sp.simplify(x2dot - x2 / (6 * tau) * (2 * e2 - e1 - e3)))
    # the third component is consistent with det Cv = 1
    res["principal_frame_xi3"] = str(sp.simplify(
        Cvdot[2, 2] - sp.diff(1 / (x1**2 * x2**2), x1) * 2 * x1 * x1dot / (2 * x1)
        - sp.diff(1 / (x1**2 * x2**2), x2) * x2dot))
    # (ii) general (non-coaxial) state, numerically: three forms of the isotropic law
    def rand_F():
        A = np.eye(3) + 0.4 * rng.normal(size=(3, 3))
        if np.linalg.det(A) < 0:
            A[:, 0] *= -1
        return A / np.cbrt(np.linalg.det(A))
    dmax_int, dmax_spat, dmax_lit, dlit = 0.0, 0.0, 0.0, 0.0
    for _ in range(20):
        F, Fv, tau_ = rand_F(), rand_F(), 1.3
        C = F.T @ F
        Cv = Fv.T @ Fv
        Cvi = np.linalg.inv(Cv)
        I1e = np.trace(C @ Cvi)
        ref = (C - I1e / 3 * Cv) / tau_                                 # Cv form
        Fvi = np.linalg.inv(Fv)
        Ce = Fvi.T @ C @ Fvi
        Dv = (Ce - np.trace(Ce) / 3 * np.eye(3)) / (2 * tau_)          # intermediate, Mandel
        W = rng.normal(size=(3, 3)); W = W - W.T                        # any plastic spin
        Fvdot = (Dv + W) @ Fv
        a = Fvdot.T @ Fv + Fv.T @ Fvdot
        dmax_int = max(dmax_int, np.abs(a - ref).max())
        # spatial (Reese-Govindjee): -1/2 F (Cv^-1)' F^T be^-1 = dev(be)/(2 tau)
        be = F @ Cvi @ F.T
        rhs = -(be - np.trace(be) / 3 * np.eye(3)) / tau_ @ be          # F (Cv^-1)' F^T
        Cvi_dot = np.linalg.inv(F) @ rhs @ np.linalg.inv(F).T
        b = -Cv @ Cvi_dot @ Cv
        dmax_spat = max(dmax_spat, np.abs(b - ref).max())
        # literal reading sym(Fv' Fv^-1) = dev(Be)/(2 tau) with the spatial Be
        Dl = (be - np.trace(be) / 3 * np.eye(3)) / (2 * tau_)
        c = Fv.T @ (2 * Dl) @ Fv
        dlit = max(dlit, np.abs(c - ref).max() / np.abs(ref).max())
    res["max_diff_intermediate_form"] = dmax_int
    res["max_diff_spatial_form"] = dmax_spat
    res["literal_spatial_Be_in_intermediate_law_rel_diff"] = dlit
    return res


# ------------------------------------------------ single material point, (a) vs (b)
GA, GB, TAU = 0.5, 0.5, 1.0


def mag_model_fn(model):
    return FIBRE[model]


def state_a(model, l1, l2, phi, m, y):
    x1, x2 = y
    l3 = 1 / (l1 * l2)
    mu = GA + GB * x1**2 * x2**2
    f = FIBRE[model](l1, l2, phi, m, mu)
    g = f["gamma"]
    e1, e2, e3 = (l1 / x1)**2, (l2 / x2)**2, (l3 * x1 * x2)**2
    e3p = e3 + g * g * x1**2 * x2**2
    rate = [x1 / (6 * TAU) * (2 * e1 - e2 - e3p), x2 / (6 * TAU) * (2 * e2 - e1 - e3p)]
    Wn = 0.5 * GA * (l1**2 + l2**2 + l3**2 - 3) + 0.5 * GB * (e1 + e2 + e3 - 3)
    d1 = GA * (l1 - l3**2 / l1) + GB * (l1 / x1**2 - e3 / l1) + f["grad"][0]
    return dict(W=Wn + f["w"], gamma=g, rate=rate, s1=d1, wphi=f["grad"][2], mu=mu,
                dWdxi=[GB * (e3 - e1) / x1 + GB * g * g * x1 * x2**2,
                       GB * (e3 - e2) / x2 + GB * g * g * x1**2 * x2])


def state_b(model, l1, l2, phi, m, y):
    x1, x2, s = y
    l3 = 1 / (l1 * l2)
    mu = GA + GB * x1**2 * x2**2
    bb, cc = GB * x1 * x2**2 * s, 0.5 * GB * x2**2 * s * s
    f = FIBRE[model](l1, l2, phi, m, mu, bb, cc)
    g = f["gamma"]
    e1, e2, e3 = (l1 / x1)**2, (l2 / x2)**2, (l3 * x1 * x2)**2
    fe13 = x2 * (x1 * g - l1 * s)
    I = e1 + e2 + e3 + fe13**2
    rate = [x1 / (2 * TAU) * (e1 - I / 3), x2 / (2 * TAU) * (e2 - I / 3),
            (l1 * g / x1 - s * (e1 / 2 + I / 6)) / TAU]
    Wn = 0.5 * GA * (l1**2 + l2**2 + l3**2 - 3) + 0.5 * GB * (e1 + e2 + e3 - 3)
    d1 = GA * (l1 - l3**2 / l1) + GB * (l1 / x1**2 - e3 / l1) + f["grad"][0]
    dW = [GB * ((e3 - e1) / x1 + fe13 * x2 * g), GB * ((e3 - e2) / x2 + fe13**2 / x2),
          -GB * fe13 * x2 * l1]
    return dict(W=Wn + f["w"], gamma=g, rate=rate, s1=d1, wphi=f["grad"][2], mu=mu,
                dWdq=dW, I=I, fe13=fe13)


def state_normal(model, l1, l2, phi, m, y):
    x1, x2 = y
    l3 = 1 / (l1 * l2)
    e1, e2, e3 = (l1 / x1)**2, (l2 / x2)**2, (l3 * x1 * x2)**2
    rate = [x1 / (6 * TAU) * (2 * e1 - e2 - e3), x2 / (6 * TAU) * (2 * e2 - e1 - e3)]
    Wn = 0.5 * GA * (l1**2 + l2**2 + l3**2 - 3) + 0.5 * GB * (e1 + e2 + e3 - 3)
    wm = (-m * l3 * math.cos(phi)) if model == "zhao2019" else -m * math.cos(phi)
    wphi = (m * l3 * math.sin(phi)) if model == "zhao2019" else m * math.sin(phi)
    d1 = GA * (l1 - l3**2 / l1) + GB * (l1 / x1**2 - e3 / l1) + (
        m * l3 * math.cos(phi) / l1 if model == "zhao2019" else 0.0)
    return dict(W=Wn + wm, gamma=0.0, rate=rate, s1=d1, wphi=wphi)


def threed_rate(model, l1, l2, phi, m, Cv, diag_only):
    """3D material point: d minimised numerically (tangential part gamma t1 + eta e_theta,
    d.n = l3 fixed), then the isotropic 3D law Cv' = (C - I1e/3 Cv)/tau (or its diagonal
    projection, assumption (a))."""
    l3 = 1 / (l1 * l2)
    t1, et, nn = frame(phi)
    Cvi = np.linalg.inv(Cv)

    def E(p):
        F = Fmat(l1, l2, phi, l3 * nn + p[0] * t1 + p[1] * et)
        C = F.T @ F
        return 0.5 * GA * (np.trace(C) - 3) + 0.5 * GB * (np.trace(C @ Cvi) - 3) + \
            zeeman(model, F, m)
    g0 = m * math.sin(phi)
    r = minimize(E, [g0, 0.0], method="BFGS", options={"gtol": 1e-11, "xrtol": 1e-13})
    F = Fmat(l1, l2, phi, l3 * nn + r.x[0] * t1 + r.x[1] * et)
    C = F.T @ F
    I1e = np.trace(C @ Cvi)
    Cvd = (C - I1e / 3 * Cv) / TAU
    if diag_only:
        Cvd = np.diag(np.diag(Cvd))
    return Cvd, r.x, r.fun


def point_experiment(model, l1=1.3, l2=1.3, phi=0.5, m=0.1, T=5.0, Tinf=80.0):
    res = {}
    fib = 0.5 * m * m * math.sin(phi)**2
    res["fibre_effect_m2_sin2_over_2"] = fib
    sols = {}
    rtol = dict(rtol=1e-11, atol=1e-13, method="DOP853")
    for name, fn, y0 in [("normal", state_normal, [1.0, 1.0]), ("a", state_a, [1.0, 1.0]),
                         ("b", state_b, [1.0, 1.0, 0.0])]:
        rhs = (lambda t, y, fn=fn: fn(model, l1, l2, phi, m, y)["rate"])
        out = {}
        for tt in (0.0, 1.0, T, Tinf):
            y = y0 if tt == 0.0 else solve_ivp(rhs, (0, tt), y0, **rtol).y[:, -1]
            st = fn(model, l1, l2, phi, m, list(y))
            out[f"t={tt:g}"] = dict(y=list(map(float, y)), W=st["W"], gamma=st["gamma"],
                                    s1=st["s1"], dW_dphi=st["wphi"])
        sols[name] = out
    res["states"] = sols
    # differences
    diffs = {}
    for tt in ("t=0", "t=1", f"t={T:g}", f"t={Tinf:g}"):
        a, b, nrm = sols["a"][tt], sols["b"][tt], sols["normal"][tt]
        own = sols["normal"]["t=0"]["W"] - sols["b"]["t=0"]["W"]
        diffs[tt] = dict(W_a_minus_W_b=a["W"] - b["W"],
                         rel_to_fibre_effect=(a["W"] - b["W"]) / fib,
                         rel_to_own_fibre_effect_t0=(a["W"] - b["W"]) / own,
                         W_normal_minus_W_b=nrm["W"] - b["W"],
                         gamma_a=a["gamma"], gamma_b=b["gamma"],
                         s1_a_minus_b=a["s1"] - b["s1"], s1_normal_minus_b=nrm["s1"] - b["s1"],
                         dWdphi_a_minus_b=a["dW_dphi"] - b["dW_dphi"],
                         dWdphi_normal_minus_b=nrm["dW_dphi"] - b["dW_dphi"])
    res["differences"] = diffs
    # the 3D material point (full Cv, and its diagonal projection) against (b) and (a)
    for label, diag, memb in [("b", False, "b"), ("a", True, "a")]:
        def rhs3(t, y):
            Cv = y.reshape(3, 3)
            return threed_rate(model, l1, l2, phi, m, Cv, diag)[0].ravel()
        y = solve_ivp(rhs3, (0, T), np.eye(3).ravel(), rtol=1e-9, atol=1e-11,
                      method="RK45").y[:, -1].reshape(3, 3)
        _, p, E3 = threed_rate(model, l1, l2, phi, m, y, diag)
        ym = sols[memb][f"t={T:g}"]
        x1, x2 = math.sqrt(y[0, 0]), math.sqrt(y[1, 1])
        s = y[0, 2] / x1
        d = dict(xi1=x1 - ym["y"][0], xi2=x2 - ym["y"][1], gamma=p[0] - ym["gamma"],
                 eta=p[1], W=E3 - ym["W"], detCv_minus_1=np.linalg.det(y) - 1)
        if memb == "b":
            d["s"] = s - ym["y"][2]
        res[f"3D_vs_membrane_{label}_at_t={T:g}"] = d
    return res


def b_law_pointwise(n=20):
    """Instantaneous membrane (b) law vs the 3D Cv law at random states; dissipation."""
    e_rate, e_dis, min_dis, e_grad = 0.0, 0.0, np.inf, 0.0
    for _ in range(n):
        l1, l2, phi, m = rand_state()
        y = [rng.uniform(0.7, 1.8), rng.uniform(0.7, 1.8), rng.uniform(-0.3, 0.3)]
        for model in ("zhao2019", "yan2023"):
            st = state_b(model, l1, l2, phi, m, y)
            x1, x2, s = y
            x3 = 1 / (x1 * x2)
            U = np.array([[x1, 0, s], [0, x2, 0], [0, 0, x3]])
            Cv = U.T @ U
            Cvd, p, _ = threed_rate(model, l1, l2, phi, m, Cv, False)
            x1d = Cvd[0, 0] / (2 * x1)
            x2d = Cvd[1, 1] / (2 * x2)
            sd = (Cvd[0, 2] - x1d * s) / x1
            e_rate = max(e_rate, np.abs(np.array([x1d, x2d, sd]) - st["rate"]).max()
                         / max(1e-3, np.abs(st["rate"]).max()))
            # dissipation -dW/dq . q' against gb/(2 tau) (tr Ce^2 - I^2/3)
            l3 = 1 / (l1 * l2)
            t1, et, nn = frame(phi)
            F = Fmat(l1, l2, phi, l3 * nn + st["gamma"] * t1)
            Ui = np.linalg.inv(U)
            Ce = Ui.T @ F.T @ F @ Ui
            Dref = GB / (2 * TAU) * (np.trace(Ce @ Ce) - np.trace(Ce)**2 / 3)
            D = -np.dot(st["dWdq"], st["rate"])
            e_dis = max(e_dis, abs(D - Dref) / max(Dref, 1e-3))
            min_dis = min(min_dis, D)
            # dW/dq by finite differences of the reduced energy
            for k in range(3):
                h = 1e-6
                yp, ym_ = list(y), list(y)
                yp[k] += h
                ym_[k] -= h
                fd = (state_b(model, l1, l2, phi, m, yp)["W"]
                      - state_b(model, l1, l2, phi, m, ym_)["W"]) / (2 * h)
                e_grad = max(e_grad, abs(fd - st["dWdq"][k]) / max(1.0, abs(fd)))
    return dict(max_rel_err_rate_vs_3D=e_rate, max_rel_err_dissipation=e_dis,
                min_dissipation=min_dis, max_err_dWdq_fd=e_grad)


def a_law_pointwise(n=20):
    e_grad, min_dis = 0.0, np.inf
    for _ in range(n):
        l1, l2, phi, m = rand_state()
        y = [rng.uniform(0.7, 1.8), rng.uniform(0.7, 1.8)]
        for model in ("zhao2019", "yan2023"):
            st = state_a(model, l1, l2, phi, m, y)
            for k in range(2):
                h = 1e-6
                yp, ym_ = list(y), list(y)
                yp[k] += h
                ym_[k] -= h
                fd = (state_a(model, l1, l2, phi, m, yp)["W"]
                      - state_a(model, l1, l2, phi, m, ym_)["W"]) / (2 * h)
                e_grad = max(e_grad, abs(fd - st["dWdxi"][k]) / max(1.0, abs(fd)))
            min_dis = min(min_dis, -np.dot(st["dWdxi"], st["rate"]))
    return dict(max_err_dWdxi_fd=e_grad, min_dissipation=min_dis)


# ================================================================ 3. yan2023
def yan_checks():
    res = {}
    # (i) symbolic: polar rotation of A = [[l1, g], [0, l3]] is the rotation by
    # theta = -atan(g/(l1+l3)) (R^T A symmetric positive definite)
    l1, l3, g = sp.symbols("l1 l3 gamma", real=True)
    S = l1 + l3
    c, s = S / sp.sqrt(S**2 + g**2), -g / sp.sqrt(S**2 + g**2)
    R = sp.Matrix([[c, -s], [s, c]])
    A = sp.Matrix([[l1, g], [0, l3]])
    U = R.T * A
    res["RtA_asymmetry"] = str(sp.simplify(U[0, 1] - U[1, 0]))
    res["RtA_trace"] = str(sp.simplify(U.trace()))
    # (ii) numerically against scipy's polar decomposition, full 3x3 F
    e = 0.0
    for _ in range(200):
        L1, L2, phi, m = rand_state()
        gg = rng.normal(scale=1.0)
        L3 = 1 / (L1 * L2)
        t1, et, nn = frame(phi)
        F = Fmat(L1, L2, phi, L3 * nn + gg * t1)
        Rp, _ = polar(F)
        SS = L1 + L3
        closed = (SS * math.cos(phi) + gg * math.sin(phi)) / math.hypot(SS, gg)
        e = max(e, abs(Rp[2, 2] - closed))
    res["max_abs_err_RN3_ez_vs_scipy_polar"] = e
    # (iii) general 2x2 formula theta = atan2(F21 - F12, F11 + F22), random det > 0
    e = 0.0
    for _ in range(200):
        F = rng.normal(size=(2, 2))
        if np.linalg.det(F) < 0:
            F[:, 0] *= -1
        Rp, _ = polar(F)
        th = math.atan2(F[1, 0] - F[0, 1], F[0, 0] + F[1, 1])
        e = max(e, np.abs(Rp - [[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]]).max())
    res["max_abs_err_2x2_atan2_formula"] = e
    # (iv) leading order: gain = -m^2 sin^2 phi /(2 mu S^2) + m^3 cos phi sin^2 phi/(2 mu^2 S^4)
    rows = []
    pts = [rand_state()[:3] + (rng.choice([1.0, 0.7]),) for _ in range(50)]
    for m in (0.5, 0.1, 0.02, -0.02, -0.1, -0.5):
        e2, e3 = 0.0, 0.0
        for L1, L2, phi, mu in pts:
            SS = L1 + 1 / (L1 * L2)
            gain = yan_fibre(L1, L2, phi, m, mu)["w"] + m * math.cos(phi)
            o2 = -m * m * math.sin(phi)**2 / (2 * mu * SS**2)
            o3 = o2 + m**3 * math.cos(phi) * math.sin(phi)**2 / (2 * mu**2 * SS**4)
            ref = m * m / (2 * mu * SS**2)        # scale of the gain
            e2 = max(e2, abs(gain - o2) / ref)
            e3 = max(e3, abs(gain - o3) / ref)
        rows.append(dict(m=m, max_err_order2_over_m2scale=e2, max_err_order3_over_m2scale=e3))
    res["leading_order"] = rows
    # (v) convexity in gamma: global bound W_gg >= mu - |m|/S^2, scan; Newton iterations
    L = np.linspace(0.5, 4.0, 36)
    P = np.linspace(-math.pi, math.pi, 73)
    GG = np.linspace(-3, 3, 121)
    # bracket c(psi, phi) = cos^3 psi (cos(phi-psi) cos psi + 2 sin psi sin(phi-psi)), W_gg =
    # mu + (m/S^2) c; max |c| over psi, phi
    ps = np.linspace(-math.pi / 2, math.pi / 2, 2001)[:, None]
    ph = np.linspace(-math.pi, math.pi, 721)[None, :]
    cc = np.cos(ps)**3 * (np.cos(ph - ps) * np.cos(ps) + 2 * np.sin(ps) * np.sin(ph - ps))
    worst_bracket = float(np.abs(cc).max())
    res["max_abs_bracket_c"] = worst_bracket
    # check the W_gg formula c/S^2 against yan_parts
    e = 0.0
    for _ in range(100):
        L1, L2, phi, m = rand_state()
        gg = rng.normal()
        SS = L1 + 1 / (L1 * L2)
        psi = math.atan2(gg, SS)
        c_ = math.cos(psi)**3 * (math.cos(phi - psi) * math.cos(psi)
                                 + 2 * math.sin(psi) * math.sin(phi - psi))
        Wgg = yan_parts(L1, L2, phi, gg, m, 1.0)[2]
        e = max(e, abs(Wgg - (1 + m * c_ / SS**2)))
    res["max_abs_err_Wgg_bracket_formula"] = e
    # Newton from gamma0 over stretches [0.5, 4], |m| <= 0.5, mu in {1, 0.5}; phi in
    # [-2, 2] (the range of a dome) and in [-pi, pi]
    for label, Pr in (("phi_in_[-2,2]", np.linspace(-2.0, 2.0, 41)), ("phi_in_[-pi,pi]", P[::3])):
        its, minWgg, fails, minbound = [], np.inf, [], np.inf
        for L1 in L:
            for L2 in L[::5]:
                SS = L1 + 1 / (L1 * L2)
                for phi in Pr:
                    for m in (-0.5, 0.5):
                        for mu in (1.0, 0.5):
                            minbound = min(minbound, (mu - abs(m) / SS**2) / mu)
                            info = []
                            try:
                                f = yan_fibre(L1, L2, phi, m, mu, info=info)
                            except ArithmeticError:
                                fails.append([float(L1), float(L2), float(phi), m, mu])
                                continue
                            its.append(info[0])
                            minWgg = min(minWgg, f["wgg"] / mu)
        res[label] = dict(newton_iterations_max=int(max(its)),
                          newton_iterations_mean=float(np.mean(its)),
                          min_Wgg_over_mu_at_minimiser=float(minWgg),
                          min_global_bound_1_minus_abs_m_over_mu_S2=float(minbound),
                          failures=len(fails), failure_examples=fails[:4])
    return res


# ================================================================ 4. qu2024
def qu_checks(n=30):
    """3D forms kappa/2 |F N3|^2 (solid.py) and kappa/2 (d.n)^2: min over tangential d."""
    res = {}
    mg = 0.0
    for _ in range(n):
        l1, l2, phi, _ = rand_state()
        kappa = rng.uniform(-0.45, 0.5)
        l3 = 1 / (l1 * l2)
        t1, et, nn = frame(phi)
        for form in ("abs", "normal"):
            def E(p):
                d = l3 * nn + p[0] * t1 + p[1] * et
                wm = 0.5 * kappa * (d @ d if form == "abs" else (d @ nn)**2)
                return 0.5 * (d @ d) + wm
            r = minimize(E, rng.normal(size=2), method="BFGS", options={"gtol": 1e-12})
            mg = max(mg, np.abs(r.x).max())
    res["max_abs_tangential_d_at_minimum"] = mg
    return res


def qu_b_stability():
    """qu2024 (3D form kappa/2 |F N3|^2) with one branch under (b): the fibre shear stays 0
    from s = 0; a perturbation s0 grows iff ga + kappa < 0 (long-time shear stiffness)."""
    l1 = l2 = 1.3
    res = {}
    for kappa in (-0.4, -0.5, -0.6):
        def rhs(t, y):
            x1, x2, s = y
            l3 = 1 / (l1 * l2)
            mu = GA + GB * x1**2 * x2**2 + kappa
            g = l1 * GB * x1 * x2**2 * s / mu
            e1, e2, e3 = (l1 / x1)**2, (l2 / x2)**2, (l3 * x1 * x2)**2
            fe13 = x2 * (x1 * g - l1 * s)
            I = e1 + e2 + e3 + fe13**2
            return [x1 / (2 * TAU) * (e1 - I / 3), x2 / (2 * TAU) * (e2 - I / 3),
                    (l1 * g / x1 - s * (e1 / 2 + I / 6)) / TAU]
        s0 = 1e-8
        sol = solve_ivp(rhs, (0, 40), [1.0, 1.0, s0], rtol=1e-10, atol=1e-20, method="DOP853",
                        t_eval=[10, 20, 40])
        res[f"kappa={kappa}"] = dict(s_over_s0=[float(v) for v in sol.y[2] / s0],
                                     predicted_rate=-(GA + kappa) / (TAU * (
                                         GA + GB * l1**2 * l2**2 + kappa)))
    return res


def newton_start_compare():
    """Iterations from gamma0 = (B + m sin phi/S)/mu and from the O(m^2) start
    gamma1 = (B + m sin phi/S)/(mu + m cos phi/S^2)."""
    import fibre as fb
    L = np.linspace(0.5, 4.0, 15)
    its0, its1 = [], []
    for L1 in L:
        for L2 in L:
            S = L1 + 1 / (L1 * L2)
            for phi in np.linspace(-2, 2, 21):
                for m in (-0.5, -0.1, 0.1, 0.5):
                    for mu in (1.0, 0.6):
                        if mu * S * S <= abs(m) * 1.01:
                            continue
                        for start in (0, 1):
                            g = m * math.sin(phi) / S / mu
                            if start:
                                g = m * math.sin(phi) / S / (mu + m * math.cos(phi) / S**2)
                            for it in range(1, 40):
                                _, Wg, Wgg, *_ = fb.yan_parts(L1, L2, phi, g, m, mu)
                                dg = Wg / Wgg
                                g -= dg
                                if abs(dg) <= 1e-15 * max(abs(g), 1e-3):
                                    break
                            (its1 if start else its0).append(it)
    return dict(gamma0_max=int(max(its0)), gamma0_mean=float(np.mean(its0)),
                gamma1_max=int(max(its1)), gamma1_mean=float(np.mean(its1)))


# ================================================================ 5. derivative checks
def fd_check(fn, n=40, bmode=False):
    """Central FD of w (-> grad), of grad (-> hess), of gamma (-> dgamma)."""
    eg, eh, egam, eh_sym = 0.0, 0.0, 0.0, 0.0
    h = 1e-6
    for _ in range(n):
        l1, l2, phi, m = rand_state()
        mu = rng.choice([1.0, 0.7, 0.55])
        bb, cc = (rng.uniform(-0.3, 0.3), rng.uniform(0, 0.2)) if bmode else (0.0, 0.0)
        x = [l1, l2, phi]
        f0 = fn(*x, m, mu, bb, cc)

        def at(i, dh):
            y = list(x)
            y[i] += dh
            return fn(*y, m, mu, bb, cc)
        for i in range(3):
            fp, fm = at(i, h), at(i, -h)
            eg = max(eg, abs((fp["w"] - fm["w"]) / (2 * h) - f0["grad"][i]) /
                     max(1.0, abs(f0["grad"][i])))
            egam = max(egam, abs((fp["gamma"] - fm["gamma"]) / (2 * h) - f0["dgamma"][i]))
            for j in range(3):
                eh = max(eh, abs((fp["grad"][j] - fm["grad"][j]) / (2 * h) - f0["hess"][j][i])
                         / max(1.0, abs(f0["hess"][j][i])))
                eh_sym = max(eh_sym, abs(f0["hess"][i][j] - f0["hess"][j][i]))
    return dict(max_err_grad=eg, max_err_hess=eh, max_err_dgamma=egam, max_hess_asym=eh_sym)


def sympy_yan_check(n=20):
    """The chain-rule partials of yan_parts against sympy differentiation."""
    l1, l2, phi, g, m, mu, bb, cc = sp.symbols("l1 l2 phi gamma m mu bb cc", real=True)
    l3 = 1 / (l1 * l2)
    S = l1 + l3
    W = mu * g**2 / 2 - l1 * bb * g + l1**2 * cc - m * (S * sp.cos(phi) + g * sp.sin(phi)) / \
        sp.sqrt(S**2 + g**2)
    X = [l1, l2, phi]
    Wx = [sp.diff(W, v) for v in X]
    Wxx = [[sp.diff(W, a, b) for b in X] for a in X]
    Wxg = [sp.diff(W, a, g) for a in X]
    Wg, Wgg = sp.diff(W, g), sp.diff(W, g, 2)
    syms = (l1, l2, phi, g, m, mu, bb, cc)
    fW = sp.lambdify(syms, [W, Wg, Wgg, Wx, Wxx, Wxg])
    e = 0.0
    for _ in range(n):
        L1, L2, P, M = rand_state()
        args = (L1, L2, P, rng.normal(scale=0.5), M, 0.8, rng.normal(scale=0.2),
                rng.uniform(0, 0.2))
        a = np.array(np.concatenate([np.ravel(np.array(v, dtype=float))
                                     for v in fW(*args)]))
        b = np.array(np.concatenate([np.ravel(np.array(v, dtype=float))
                                     for v in yan_parts(*args[:4], args[4], args[5], args[6],
                                                        args[7])]))
        e = max(e, np.abs(a - b).max())
    return dict(max_abs_err_vs_sympy=e)


# ================================================================ reference (mpmath)
mp.mp.dps = 60


def W3_mp(model, l1, l2, phi, g, m, mu):
    """The fibre term before minimisation, from the 3D definition (mpmath): 1/2 mu gamma^2 +
    Zeeman energy of F = [l1 t1, l2 e_theta, l3 n + gamma t1]; yan2023 by mp.sqrtm."""
    l3 = 1 / (l1 * l2)
    c, s = mp.cos(phi), mp.sin(phi)
    F = mp.matrix([[l1 * c, 0, g * c - l3 * s], [0, l2, 0], [l1 * s, 0, g * s + l3 * c]])
    if model == "zhao2019":
        wm = -m * F[2, 2]
    else:
        U = mp.sqrtm(F.T * F)
        R = F * mp.inverse(U)
        wm = -m * R[2, 2]
    return mu * g * g / 2 + wm


def Wred_mp(model, x, m, mu):
    l1, l2, phi = x
    S = l1 + 1 / (l1 * l2)
    g0 = m * mp.sin(phi) / (mu * (S if model == "yan2023" else 1))
    f = lambda gg: W3_mp(model, l1, l2, phi, gg, m, mu)  # noqa: E731
    gam = mp.findroot(lambda gg: mp.diff(f, gg), g0, tol=mp.mpf(10)**(-55))
    return f(gam), gam, mp.diff(f, gam, 2)


def reference(nstates=12):
    states = []
    mlist = [0.1, -0.1, 0.3, -0.3, 0.5, -0.5]
    r2 = np.random.default_rng(7)
    for i in range(nstates):
        states.append(dict(l1=float(r2.uniform(0.8, 3.0)), l2=float(r2.uniform(0.8, 3.0)),
                           phi=float(r2.uniform(-2.0, 2.0)), m=mlist[i % 6],
                           mu_s=1.0 if i < 6 else 0.7))
    h = mp.mpf(10)**-13
    out = []
    emax = {"zhao2019": 0.0, "yan2023": 0.0}
    for st in states:
        x0 = [mp.mpf(st["l1"]), mp.mpf(st["l2"]), mp.mpf(st["phi"])]
        m, mu = mp.mpf(st["m"]), mp.mpf(st["mu_s"])
        entry = dict(st)
        for model in ("zhao2019", "yan2023"):
            cache = {}

            def F(di):
                key = tuple(di)
                if key not in cache:
                    x = [x0[k] + di[k] * h for k in range(3)]
                    cache[key] = Wred_mp(model, x, m, mu)
                return cache[key]
            e = [[0] * 3 for _ in range(3)]
            for i in range(3):
                e[i][i] = 1
            z = (0, 0, 0)
            w0, g0, wgg = F(z)
            grad, dgam = [], []
            hess = [[None] * 3 for _ in range(3)]
            for i in range(3):
                p, q = F(tuple(e[i])), F(tuple(-v for v in e[i]))
                grad.append((p[0] - q[0]) / (2 * h))
                dgam.append((p[1] - q[1]) / (2 * h))
                hess[i][i] = (p[0] - 2 * w0 + q[0]) / h**2
            for i in range(3):
                for j in range(i + 1, 3):
                    pp = F(tuple(e[i][k] + e[j][k] for k in range(3)))
                    pm = F(tuple(e[i][k] - e[j][k] for k in range(3)))
                    mp_ = F(tuple(-e[i][k] + e[j][k] for k in range(3)))
                    mm = F(tuple(-e[i][k] - e[j][k] for k in range(3)))
                    hess[i][j] = hess[j][i] = (pp[0] - pm[0] - mp_[0] + mm[0]) / (4 * h * h)
            ref = dict(w=float(w0), gamma=float(g0), w_gamma_gamma=float(wgg),
                       grad=[float(v) for v in grad], hess=[[float(v) for v in r] for r in hess],
                       dgamma=[float(v) for v in dgam])
            entry[model] = ref
            # closed form / Newton implementation against it
            cf = FIBRE[model](st["l1"], st["l2"], st["phi"], st["m"], st["mu_s"])
            errs = [relerr(cf["w"], ref["w"])] + \
                [relerr(cf["grad"][i], ref["grad"][i]) for i in range(3)] + \
                [relerr(cf["hess"][i][j], ref["hess"][i][j]) for i in range(3) for j in range(3)] + \
                [relerr(cf["gamma"], ref["gamma"], 1e-3)] + \
                [relerr(cf["dgamma"][i], ref["dgamma"][i]) for i in range(3)]
            emax[model] = max(emax[model], max(errs))
        out.append(entry)
    # FD-step check on the first state: h = 1e-13 against h = 1e-11
    return out, emax


def reference_step_check(out):
    st = out[0]
    diffs = {}
    for model in ("zhao2019", "yan2023"):
        x0 = [mp.mpf(st["l1"]), mp.mpf(st["l2"]), mp.mpf(st["phi"])]
        m, mu = mp.mpf(st["m"]), mp.mpf(st["mu_s"])
        h = mp.mpf(10)**-11
        d = 0.0
        for i in range(3):
            xp = list(x0); xm = list(x0)
            xp[i] += h; xm[i] -= h
            wp, wm = Wred_mp(model, xp, m, mu)[0], Wred_mp(model, xm, m, mu)[0]
            w0 = Wred_mp(model, x0, m, mu)[0]
            d = max(d, abs(float((wp - wm) / (2 * h)) - st[model]["grad"][i]),
                    abs(float((wp - 2 * w0 + wm) / h**2) - st[model]["hess"][i][i]))
        # residual dW/dgamma at the minimiser at 80 digits
        l1, l2, phi = x0
        w, gam, _ = Wred_mp(model, x0, m, mu)
        with mp.workdps(80):
            res = mp.diff(lambda gg: W3_mp(model, l1, l2, phi, gg, m, mu), gam)
        diffs[model] = {"max_diff_h1e-13_vs_h1e-11": d, "dWdgamma_residual": float(abs(res))}
    return diffs


def main():
    quick = "--quick" in sys.argv
    t0 = time.time()
    log("1. full-d minimisation")
    OUT["1_full_d"] = {m: check_full_d(m, n=10 if quick else 40) for m in ("zhao2019", "yan2023")}
    log(json.dumps(OUT["1_full_d"], indent=1))
    log("2. flow rule")
    OUT["2_flow_rule"] = flow_rule_checks()
    log(json.dumps(OUT["2_flow_rule"], indent=1))
    OUT["2_b_pointwise"] = b_law_pointwise(10 if quick else 20)
    OUT["2_a_pointwise"] = a_law_pointwise(10 if quick else 20)
    log(json.dumps(OUT["2_b_pointwise"], indent=1), json.dumps(OUT["2_a_pointwise"], indent=1))
    for model in ("zhao2019", "yan2023"):
        log("2. point experiment", model)
        OUT[f"2_point_{model}"] = point_experiment(model)
        log(json.dumps(OUT[f"2_point_{model}"]["differences"], indent=1))
        log(json.dumps({k: v for k, v in OUT[f"2_point_{model}"].items()
                        if k.startswith("3D")}, indent=1))
    log("3. yan2023")
    OUT["3_yan"] = yan_checks()
    log(json.dumps(OUT["3_yan"], indent=1))
    log("4. qu2024")
    OUT["4_qu"] = qu_checks()
    OUT["4_qu_b_stability"] = qu_b_stability()
    log(json.dumps(OUT["4_qu"], indent=1), json.dumps(OUT["4_qu_b_stability"], indent=1))
    OUT["3_yan_newton_start"] = newton_start_compare()
    log(OUT["3_yan_newton_start"])
    log("5. derivatives")
    OUT["5_fd"] = {
        "zhao2019_free": fd_check(zhao_fibre),
        "yan2023_free": fd_check(yan_fibre),
        "zhao2019_b": fd_check(zhao_fibre, bmode=True),
        "yan2023_b": fd_check(yan_fibre, bmode=True),
        "yan2023_sympy": sympy_yan_check(),
    }
    log(json.dumps(OUT["5_fd"], indent=1))
    log("reference (mpmath, dps 60)")
    ref, emax = reference(4 if quick else 12)
    OUT["reference_closed_form_max_rel_err"] = emax
    OUT["reference_fd_step_check"] = reference_step_check(ref)
    log(OUT["reference_fd_step_check"])
    log(emax)
    with open(os.path.join(HERE, "reference.json"), "w") as f:
        json.dump(dict(
            description=(
                "Free-fibre magnet terms Wf(l1,l2,phi; m, mu_s) = min_gamma [mu_s gamma^2/2 + "
                "Wmag(F)], F = [l1 t1, l2 e_theta, l3 n + gamma t1], l3 = 1/(l1 l2); "
                "zhao2019: Wmag = -m (F N3).e_z; yan2023: Wmag = -m (R N3).e_z with F = R U "
                "(mpmath sqrtm). Computed by brute force: mpmath (60 digits) root of dW/dgamma, "
                "derivatives by central differences of the minimised energy (h = 1e-13). "
                "The total hyperelastic energy is 1/2(l1^2+l2^2+l3^2-3) + Wf (mu_s = 1); with "
                "branches under assumption (a) mu_s = ga + sum g_b xi1^2 xi2^2. grad/hess are "
                "w.r.t. (l1, l2, phi); dgamma = d gamma*/d(l1, l2, phi); w_gamma_gamma = "
                "d2W/dgamma2 at the minimiser."),
            states=ref), f, indent=1)
    with open(os.path.join(HERE, "results.json"), "w") as f:
        json.dump(OUT, f, indent=1, default=float)
    log(f"done in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
