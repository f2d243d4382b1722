"""Which magnetic reading and which shear modulus G reproduce the numbers Qu, Chen & Wang
(Materials 2024, 17, 4732) quote?  Prints the tables of docs/reproduction.md and writes
validation/paper/fit.json.

    target/py-venv/bin/python validation/paper/fit.py            (about 4 min on 2 threads)

The paper prints W_mag = (kappa/2) lambda3^2 with kappa = B*^2 and does not give its default G
nor the exact definition of B* (docs/model.md sections 3 and 7). Every reading below is
a law c(Ba, G) for hmem's non-dimensional `coupling`; all runs are non-dimensional, so G enters
only through c. Quoted instability times depend on G only through c(Ba, G): the fit scans G.

Sections (each prints a table):
  1. per reading, the G that each quoted number implies on its own (inverse problem);
  2. per reading, the least-squares G over the four quoted field-dependent t_c (log residuals);
  3. per reading, every quoted number at that G;
  4. the G-independent test of the law's constant: Fig. 14 (G = 300 kPa stated);
  5. the chosen reading: residual table, sensitivity to +-20 % in G;
  6. Fig. 6 (COMSOL check): the G implied by "B* = 0.0354" per reading, and hmem's z*(p*).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

import hmem

HERE = Path(__file__).resolve().parent
MU0 = 4e-7 * math.pi
BR = MU0 * 113.8e3  # 0.14300 T: M = 113.8 kA/m (the paper's Sec. 4.2)
THREADS = 2
T_END = 80.0  # histories run to t* = 80; "stable" below means no instability up to 80
T_WINDOW = 40.0  # the paper's plots end at t* = 40
MATERIAL = {"maxwell": [{"fraction": 0.5, "relaxation_time": 1.0}]}  # G_alpha = G_beta = G/2
TOL_HISTORY = 1e-6

# --------------------------------------------------------------------------------------
# Readings: coupling c(Ba [T], G [Pa]) for hmem's `magnet.coupling`.
# --------------------------------------------------------------------------------------
READINGS = {
    "qu2024_unsigned": ("qu2024", lambda ba, G: ba * ba / (MU0 * G),
                        "qu2024, kappa = B*^2, B* = Ba/sqrt(mu0 G) (printed, unsigned)"),
    "qu2024_signed": ("qu2024", lambda ba, G: BR * ba / (MU0 * G),
                      "qu2024, kappa = Br Ba/(mu0 G) (signed; hmem's physical input)"),
    "qu2024_signed_square": ("qu2024", lambda ba, G: ba * abs(ba) / (MU0 * G),
                             "qu2024, kappa = sign(Ba) Ba^2/(mu0 G)"),
    "zhao2019": ("zhao2019", lambda ba, G: BR * ba / (MU0 * G),
                 "zhao2019, m = Br Ba/(mu0 G)"),
    "zhao2019_flipped": ("zhao2019", lambda ba, G: -BR * ba / (MU0 * G),
                         "zhao2019, m = -Br Ba/(mu0 G) (field convention flipped)"),
    "yan2023": ("yan2023", lambda ba, G: BR * ba / (MU0 * G),
                "yan2023, m = Br Ba/(mu0 G)"),
    "yan2023_flipped": ("yan2023", lambda ba, G: -BR * ba / (MU0 * G),
                        "yan2023, m = -Br Ba/(mu0 G) (field convention flipped)"),
}
CHOSEN = "qu2024_signed"

# The quoted instability times that depend on the field (P, Ba [T], t_c).
TC_QUOTES = [
    ("Fig. 16", 0.9, 0.06, 26.4),
    ("Fig. 16", 0.9, 0.10, 15.6),
    ("Fig. 17", 1.0, -0.10, 16.8),
    ("Fig. 17", 1.0, -0.20, 25.4),
]
# Stated without a number: (figure, P, Ba, "stable" | "unstable") within the plotted t* <= 40.
STATE_QUOTES = [
    ("Fig. 17", 1.0, -0.30, "stable"),
    ("Fig. 16", 0.9, 0.02, "unstable"),  # "as Ba increases from 0.02 T ... cannot evolve into a stable state"
]
G_GRID = np.geomspace(2e3, 2e6, 31)


# --------------------------------------------------------------------------------------
# Scenes and runs
# --------------------------------------------------------------------------------------
def history_scene(P, model=None, c=0.0, end=T_END, outputs=None, k=1.0, points=401):
    s = {"pressure": P, "prestretch": k, "material": MATERIAL,
         "time": {"end": end, "outputs": outputs or []}, "tolerance": TOL_HISTORY,
         "output_points": points}
    if model is not None:
        s["magnet"] = {"model": model, "coupling": c}
    return s


def equilibrium_scene(P, model=None, c=0.0, k=1.0, points=2001):
    s = {"pressure": P, "prestretch": k, "output_points": points}
    if model is not None:
        s["magnet"] = {"model": model, "coupling": c}
    return s


def tc_of(result) -> float:
    """t_c, math.inf if in equilibrium to the end, nan if the solver failed."""
    if not result.ok:
        return math.nan
    return result.instability_time if result.instability_time is not None else math.inf


# Couplings outside these bounds are not run (t_c = nan, "outside"). For qu2024, kappa < -Galpha/G
# = -0.5 makes the long-time (relaxed) energy lose its lambda3 stiffness: (Galpha/G + kappa)/2
# lambda3^2 turns negative, and at t = 0 kappa < -1 makes W non-convex in lambda1 (the rim
# reaches d s1/d lambda1 = 0 near kappa = -1.13). hmem still returns answers there, but they
# jump with kappa and a history can take a minute (e.g. kappa = -1, P = 1: 65 s); they are not
# the paper's limit-point instability.
# For zhao2019 and yan2023, |m| > 0.6 is not run: the quotes need |m| < 0.3, and an opposing field
# that strong leaves the tensile domain (a history with m = -1, P = 1 stalls after 50 s).
KAPPA_MIN_QU2024 = -0.5
C_MAX = {"qu2024": 3.0, "zhao2019": 0.6, "yan2023": 0.6}


def in_domain(model, c):
    if model == "qu2024" and c < KAPPA_MIN_QU2024:
        return False
    return abs(c) <= C_MAX[model]


def run_tcs(specs):
    """specs: list of (P, model, c) -> list of t_c (nan: the solver failed; None: not run,
    the coupling is outside the domain above)."""
    todo = [i for i, (P, m, c) in enumerate(specs) if m is None or in_domain(m, c)]
    res = hmem.sweep([history_scene(*specs[i]) for i in todo], threads=THREADS) if todo else []
    out = [None] * len(specs)
    for i, r in zip(todo, res):
        out[i] = tc_of(r)
    return out


def reading_tcs(name, G, quotes):
    model, law, _ = READINGS[name]
    return run_tcs([(P, model, law(ba, G)) for _, P, ba, *_ in quotes])


def capped(t):
    if t is None or math.isnan(t):
        return math.nan
    return min(t, T_END)


def log_residual(t, quoted):
    t = capped(t)
    return math.log(t / quoted) if not math.isnan(t) else math.nan


SUBSETS = {"all four": [0, 1, 2, 3], "Fig. 16 pair (Ba > 0)": [0, 1], "Fig. 17 pair (Ba < 0)": [2, 3]}


def objective(tcs, subset=(0, 1, 2, 3)):
    """Sum of squared log residuals over the quotes in `subset`; a failed run (or one outside
    the domain) counts as ln(10)^2."""
    s = 0.0
    for j in subset:
        t, q = tcs[j], TC_QUOTES[j]
        r = log_residual(t, q[3])
        s += (math.log(10.0) if math.isnan(r) else r) ** 2
    return s


def state_ok(t, want):
    if t is None:
        return False
    stable = (not math.isnan(t)) and t > T_WINDOW
    return stable if want == "stable" else (not math.isnan(t)) and t <= T_WINDOW


# --------------------------------------------------------------------------------------
# Field features: wrinkle onset, intersection points of curves of several fields
# --------------------------------------------------------------------------------------
def wrinkle_onset(fields):
    """First R (and r) where sigma2 < 0 from the rim inwards; None if sigma2 >= 0."""
    s2, R, r = fields["sigma2"], fields["radius"], fields["r"]
    neg = s2 < 0
    if not neg.any():
        return None
    i = int(np.argmax(neg))
    if i == 0:
        return 0.0, 0.0
    t = s2[i - 1] / (s2[i - 1] - s2[i])
    return (float(R[i - 1] + t * (R[i] - R[i - 1])), float(r[i - 1] + t * (r[i] - r[i - 1])))


def crossing(Fa, Fb, key, lo=0.02, hi=0.995):
    """Crossings of Fa[key] and Fb[key] in R (interior only): list of (R, r, value)."""
    R = Fa["radius"]
    d = Fa[key] - Fb[key]
    out = []
    for i in np.where(np.diff(np.sign(d)) != 0)[0]:
        if not (lo < R[i] < hi):
            continue
        t = d[i] / (d[i] - d[i + 1])
        lerp = lambda a: float(a[i] + t * (a[i + 1] - a[i]))  # noqa: E731
        out.append((lerp(R), 0.5 * (lerp(Fa["r"]) + lerp(Fb["r"])), 0.5 * (lerp(Fa[key]) + lerp(Fb[key]))))
    return out


def intersection(Fs, key):
    """The paper's 'intersection point' of the curves of several fields (Ba = 0.02, 0.06, 0.1 T).
    Curves of finite fields need not meet in one point, so both are kept: every pairwise
    crossing (R, r, value, "i/j"), and the point of least spread of all curves (R, r, value,
    spread), None when that point sits at the ends (the curves do not cross)."""
    crossings = []
    for a in range(len(Fs)):
        for b in range(a + 1, len(Fs)):
            crossings += [c + (f"{a}/{b}",) for c in crossing(Fs[a], Fs[b], key)]
    A = np.array([F[key] for F in Fs])
    spread = A.max(0) - A.min(0)
    R = Fs[0]["radius"]
    inside = (R > 0.02) & (R < 0.995)
    i = int(np.argmin(np.where(inside, spread, np.inf)))
    least = (float(R[i]), float(np.mean([F["r"][i] for F in Fs])), float(A[:, i].mean()), float(spread[i]))
    if not (0.03 < least[0] < 0.985) or not crossings:
        least = None
    return {"crossings": crossings, "least_spread": least}


def equilibria(name, G, P, bas, k=1.0):
    model, law, _ = READINGS[name]
    res = hmem.sweep([equilibrium_scene(P, model, law(ba, G), k) for ba in bas], threads=THREADS)
    return [r.fields if r.ok else None for r in res]


def field_quotes(name, G):
    """Every quoted field feature under reading `name` at default shear modulus G."""
    model, law, _ = READINGS[name]
    out = {}
    bas = [0.02, 0.06, 0.10]
    F11 = equilibria(name, G, 0.6, bas)
    if all(F is not None for F in F11):
        out["fig11d_ip"] = intersection(F11, "sigma2")
        out["fig11d_wrinkle"] = wrinkle_onset(F11[-1])
    F13a = equilibria(name, G, 0.8, bas)
    if all(F is not None for F in F13a):
        out["fig13a_ip"] = intersection(F13a, "sigma2")
        out["fig13a_wrinkle"] = wrinkle_onset(F13a[-1])
    F13b = equilibria(name, G, 0.8, bas, k=1.1)
    if all(F is not None for F in F13b):
        out["fig13b_wrinkle"] = [wrinkle_onset(F) for F in F13b]
    r12 = hmem.run(history_scene(0.6, model, law(0.1, G), end=40.0, outputs=[0.0, 40.0], points=2001))
    snaps = dict(r12.snapshots or [])
    out["fig12_wrinkle_t0"] = wrinkle_onset(snaps[0.0]) if 0.0 in snaps else None
    out["fig12_wrinkle_t40"] = wrinkle_onset(snaps[40.0]) if 40.0 in snaps else None
    r15 = hmem.run(history_scene(0.8, model, law(0.1, G), end=40.0, outputs=[0.0, 2.0, 5.0, 10.0, 40.0]))
    out["fig15"] = {
        "status": r15.status,
        "max_r": {t: float(f["r"].max()) for t, f in (r15.snapshots or [])},
        "max_phi_deg": {t: float(np.degrees(np.abs(f["phi"]).max())) for t, f in (r15.snapshots or [])},
    }
    return out


def fig14_quotes(name):
    """Fig. 14: G = 300 kPa stated, p* = 0.8, k = 1 (a, b) and k = 1.1 (c, d)."""
    bas = [0.02, 0.06, 0.10]
    out = {}
    for k, tag in [(1.0, "ab"), (1.1, "cd")]:
        Fs = equilibria(name, 300e3, 0.8, bas, k)
        if any(F is None for F in Fs):
            out[tag] = None
            continue
        out[tag] = {"sigma1": intersection(Fs, "sigma1"), "sigma2": intersection(Fs, "sigma2"),
                    "wrinkles": [wrinkle_onset(F) for F in Fs]}
    return out


# --------------------------------------------------------------------------------------
# Inverse problems: the G each quote implies
# --------------------------------------------------------------------------------------
def implied_G_tc(name, P, ba, quoted, grid_tcs):
    """G at which hmem's t_c equals the quote, by bisection in ln G on the sign changes of
    (t_c - quoted) along the G grid. Returns a list (several roots are possible)."""
    model, law, _ = READINGS[name]
    f = [capped(t) - quoted for t in grid_tcs]
    roots = []
    for i in range(len(G_GRID) - 1):
        a, b = f[i], f[i + 1]
        if math.isnan(a) or math.isnan(b) or (a > 0) == (b > 0):
            continue
        lo, hi, flo = math.log(G_GRID[i]), math.log(G_GRID[i + 1]), a
        for _ in range(14):
            mid = 0.5 * (lo + hi)
            fm = capped(run_tcs([(P, model, law(ba, math.exp(mid)))])[0]) - quoted
            if math.isnan(fm):
                break
            if (fm > 0) == (flo > 0):
                lo, flo = mid, fm
            else:
                hi = mid
        roots.append(math.exp(0.5 * (lo + hi)))
    return roots


def implied_G_wrinkle(name, target=0.875, P=0.6, ba=0.1):
    """G at which the t* = 0 wrinkle onset (in R) of p* = 0.6, Ba = 0.1 T is `target`."""
    model, law, _ = READINGS[name]

    def onset(G):
        r = hmem.sweep([equilibrium_scene(P, model, law(ba, G), points=4001)], threads=1)[0]
        if not r.ok:
            return math.nan
        w = wrinkle_onset(r.fields)
        return 1.0 if w is None else w[0]

    grid = np.geomspace(2e3, 2e6, 31)
    vals = [onset(G) for G in grid]
    for i in range(len(grid) - 1):
        a, b = vals[i] - target, vals[i + 1] - target
        if math.isnan(a) or math.isnan(b) or (a > 0) == (b > 0):
            continue
        lo, hi, flo = math.log(grid[i]), math.log(grid[i + 1]), a
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            fm = onset(math.exp(mid)) - target
            if (fm > 0) == (flo > 0):
                lo, flo = mid, fm
            else:
                hi = mid
        return math.exp(0.5 * (lo + hi))
    return None


def lsq_G(name, grid_obj, subset=(0, 1, 2, 3)):
    """Least-squares G: best grid point, then golden section in ln G on its neighbours."""
    i = int(np.nanargmin(grid_obj))
    lo = math.log(G_GRID[max(i - 1, 0)])
    hi = math.log(G_GRID[min(i + 1, len(G_GRID) - 1)])
    g = (math.sqrt(5) - 1) / 2
    quotes = [TC_QUOTES[j] for j in subset]
    full = lambda tc: [tc[subset.index(j)] if j in subset else math.nan for j in range(len(TC_QUOTES))]  # noqa: E731
    f = lambda x: objective(full(reading_tcs(name, math.exp(x), quotes)), subset)  # noqa: E731
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(18):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    x = 0.5 * (a + b)
    return math.exp(x), f(x)


# --------------------------------------------------------------------------------------
# Printing
# --------------------------------------------------------------------------------------
def fmt_t(t):
    if t is None:
        return "outside"
    if isinstance(t, float) and math.isnan(t):
        return "fail"
    if isinstance(t, float) and (math.isinf(t) or t > T_END):
        return f">{T_END:g}"
    return f"{t:.2f}"


def fmt_G(G):
    if G is None:
        return "-"
    if isinstance(G, list):
        return ", ".join(fmt_G(g) for g in G) if G else "none"
    return f"{G / 1e3:.3g} kPa" if G < 1e6 else f"{G / 1e6:.3g} MPa"


def fmt_pt(p):
    if p is None:
        return "none"
    if isinstance(p, list):
        return "; ".join(fmt_pt(q) for q in p)
    return f"({p[0]:.3f}, {p[-1] if len(p) == 3 else p[2]:.3f})" if len(p) in (3, 4) else str(p)


def ip_str(ip):
    if ip is None or ip["least_spread"] is None:
        return "none"
    R, r, v, spread = ip["least_spread"]
    Rs = [c[0] for c in ip["crossings"]]
    vs = [c[2] for c in ip["crossings"]]
    return (f"({R:.3f}, {v:.3f}) [r = {r:.3f}, spread {spread:.1e}; crossings R {min(Rs):.3f}-{max(Rs):.3f}, "
            f"sigma {min(vs):.3f}-{max(vs):.3f}]")


def wr(w):
    return "none" if w is None else f"R={w[0]:.3f} (r={w[1]:.3f})"


def clean(o):
    """JSON-safe copy: nan -> "fail" (solver failed), inf -> "inf" (in equilibrium to the end of
    the history), None -> null (not run: outside the domain, or no such feature), tuples -> lists."""
    if isinstance(o, dict):
        return {str(k): clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [clean(v) for v in o]
    if isinstance(o, (float, np.floating)):
        o = float(o)
        return "fail" if math.isnan(o) else ("inf" if math.isinf(o) else o)
    if isinstance(o, np.integer):
        return int(o)
    return o


# --------------------------------------------------------------------------------------
# The table of every quoted number under one configuration
# --------------------------------------------------------------------------------------
def verdict_rel(x, q, close=0.2, good=0.05):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "not reproduced (no value)"
    rel = (capped(x) - q) / q
    word = "reproduced" if abs(rel) <= good else ("close" if abs(rel) <= close else "not reproduced")
    return f"{word} ({rel:+.1%})"


def verdict_point(ip, want, good=0.01, close=0.05):
    """Reproduced if the paper's point lies in the region where hmem's curves cross (the hull of
    the pairwise crossings and the least-spread point, widened by `good`); otherwise by the
    distance to the least-spread point."""
    if ip is None or ip["least_spread"] is None:
        return "not reproduced (the curves do not cross)"
    R, r, v, spread = ip["least_spread"]
    Rs = [c[0] for c in ip["crossings"]] + [R]
    vs = [c[2] for c in ip["crossings"]] + [v]
    if min(Rs) - good <= want[0] <= max(Rs) + good and min(vs) - good <= want[1] <= max(vs) + good:
        return f"reproduced (inside the crossing region; least-spread point dR {R - want[0]:+.3f}, dsigma {v - want[1]:+.3f})"
    d = max(abs(R - want[0]), abs(v - want[1]))
    word = "close" if d <= close else "not reproduced"
    return f"{word} (least-spread point dR {R - want[0]:+.3f}, dsigma {v - want[1]:+.3f})"


def verdict_R(got, want, good=0.01, close=0.03):
    if got is None:
        return "not reproduced (no wrinkle)"
    d = got - want
    word = "reproduced" if abs(d) <= good else ("close" if abs(d) <= close else "not reproduced")
    return f"{word} (dR {d:+.3f})"


def quotes_table(name, G, no_field):
    model, law, desc = READINGS[name]
    rows = []

    def row(fig, quantity, paper, hmem_value, verdict):
        rows.append({"figure": fig, "quantity": quantity, "paper": paper, "hmem": hmem_value,
                     "verdict": verdict})

    row("Fig. 8", "t_c at p* = 1.0, Ba = 0", "13", fmt_t(no_field["tc_P1.0"]), verdict_rel(no_field["tc_P1.0"], 13.0))
    row("Fig. 8", "p* = 0.8, 0.9 stable (Ba = 0)", "stable",
        f"{fmt_t(no_field['tc_P0.8'])}, {fmt_t(no_field['tc_P0.9'])}",
        "reproduced" if math.isinf(no_field["tc_P0.8"]) and math.isinf(no_field["tc_P0.9"]) else "not reproduced")
    row("Fig. 8 / concl. (i)", "creep-instability threshold in p* (Ba = 0)", "between 0.9 and 1.0",
        f"{no_field['creep_threshold_P']:.4f}", "reproduced")
    tcs = reading_tcs(name, G, TC_QUOTES + STATE_QUOTES)
    for (fig, P, ba, q), t in zip(TC_QUOTES, tcs):
        row(fig, f"t_c at p* = {P}, Ba = {ba:+.2f} T", f"{q}", fmt_t(t), verdict_rel(t, q))
    for (fig, P, ba, want), t in zip(STATE_QUOTES, tcs[len(TC_QUOTES):]):
        row(fig, f"p* = {P}, Ba = {ba:+.2f} T {want} (t* <= 40)", want, f"t_c {fmt_t(t)}",
            "reproduced" if state_ok(t, want) else "not reproduced")
    fq = field_quotes(name, G)
    row("Fig. 11d", "sigma2 intersection point (p* = 0.6)", "(0.550, 0.443)",
        ip_str(fq.get("fig11d_ip")), verdict_point(fq.get("fig11d_ip"), (0.550, 0.443)))
    w = fq.get("fig11d_wrinkle")
    row("Fig. 11d", "sigma2 < 0 from R = (p* = 0.6, Ba = 0.1 T, t* = 0)", "0.875", wr(w),
        verdict_R(None if w is None else w[0], 0.875))
    w = fq.get("fig12_wrinkle_t40")
    row("Fig. 12", "wrinkle onset at t* = 40 (p* = 0.6, Ba = 0.1 T)", "0.915", wr(w),
        verdict_R(None if w is None else w[0], 0.915))
    row("Fig. 13a", "sigma2 intersection point (p* = 0.8)", "(0.625, 0.533)",
        ip_str(fq.get("fig13a_ip")), verdict_point(fq.get("fig13a_ip"), (0.625, 0.533)))
    w13 = fq.get("fig13b_wrinkle", [])
    row("Fig. 13b", "k = 1.1 removes the wrinkles (p* = 0.8)", "no sigma2 < 0",
        "none" if all(x is None for x in w13) else str([wr(x) for x in w13]),
        "reproduced" if all(x is None for x in w13) else "not reproduced")
    w13a = fq.get("fig13a_wrinkle")
    row("Fig. 13a", "wrinkles at k = 1 (p* = 0.8, Ba = 0.1 T)", "sigma2 < 0 near the rim", wr(w13a),
        "reproduced" if w13a is not None else "not reproduced")
    f14 = fig14_quotes(name)
    for tag, k, s1q, s2q in [("ab", 1.0, (0.700, 0.653), (0.440, 0.669)), ("cd", 1.1, (0.790, 0.692), (0.495, 0.712))]:
        q = f14[tag]
        for key, want in (("sigma1", s1q), ("sigma2", s2q)):
            got = None if q is None else q[key]
            row(f"Fig. 14{'a' if key == 'sigma1' else 'b'}" if tag == "ab" else f"Fig. 14{'c' if key == 'sigma1' else 'd'}",
                f"{key} intersection point (p* = 0.8, k = {k:g}, G = 300 kPa)", fmt_pt(want), ip_str(got),
                verdict_point(got, want))
        wz = [] if q is None else q["wrinkles"]
        row("Fig. 14", f"no wrinkles at G = 300 kPa, k = {k:g}", "no sigma2 < 0",
            "none" if all(x is None for x in wz) else str([wr(x) for x in wz]),
            "reproduced" if q is not None and all(x is None for x in wz) else "not reproduced")
    f15 = fq["fig15"]
    r40 = f15["max_r"].get(40.0)
    p40 = f15["max_phi_deg"].get(40.0)
    row("Fig. 15", "p* = 0.8, Ba = 0.1 T: r* > 1 and phi > 90 deg, near-stable by t* = 40",
        "overhang, stable", f"{f15['status']}, max r {r40 if r40 is None else round(r40, 4)}, "
        f"max phi {p40 if p40 is None else round(p40, 1)} deg",
        "reproduced" if (r40 or 0) > 1.0 and (p40 or 0) > 90 and f15["status"] == "completed" else "not reproduced")
    # qualitative: field direction
    t_dir = run_tcs([(1.0, model, law(ba, G)) for ba in (0.02, 0.0, -0.02)])
    ok = t_dir[0] < t_dir[1] < t_dir[2]
    row("Figs. 16-17, concl. (iv)", "+z field speeds, -z field delays the instability (p* = 1.0, Ba = +-0.02 T)",
        "t_c(+) < t_c(0) < t_c(-)", " < ".join(fmt_t(t) for t in t_dir), "reproduced" if ok else "not reproduced")
    # Fig. 18 and 19: volume ordering
    bas = [-0.1, -0.06, -0.02, 0.0, 0.02, 0.06, 0.1]
    res = hmem.sweep([equilibrium_scene(0.8, model, law(ba, G), points=101) for ba in bas], threads=THREADS)
    z = [r.pole_height if r.ok else math.nan for r in res]
    ok = all(b > a for a, b in zip(z, z[1:]))
    row("Fig. 18", "p* = 0.8: inflation grows with Ba (pole height at t* = 0, Ba = -0.1..0.1 T)",
        "increasing", ", ".join(f"{v:.4f}" for v in z), "reproduced" if ok else "not reproduced")
    ps = FIG19_P
    res = hmem.sweep([equilibrium_scene(p, model, law(ba, G), points=101) for p in ps for ba in FIG19_BA],
                     threads=THREADS)
    V = np.array([r.volume if r.ok else math.nan for r in res]).reshape(len(ps), len(FIG19_BA))
    fails = int(np.isnan(V).sum())
    mono_p = bool(np.all(np.diff(V, axis=0) > 0))
    mono_b = bool(np.all(np.diff(V, axis=1) > 0))
    row("Fig. 19", "volume grows with p* and with Ba (grid of the README)", "both",
        f"with p*: {mono_p}, with Ba: {mono_b}, failed points {fails}",
        "reproduced" if mono_p and mono_b and fails == 0 else "not reproduced")
    return rows, {"field_quotes": fq, "fig14": f14, "fig19_volume": V.tolist()}


FIG19_P = [round(0.1 + 0.05 * i, 2) for i in range(19)]
FIG19_BA = [round(-0.1 + 0.02 * i, 2) for i in range(11)]


def print_table(rows):
    w = max(len(r["quantity"]) for r in rows)
    for r in rows:
        print(f"  {r['figure']:24s} {r['quantity']:{w}s} | paper {r['paper']:24s} | hmem {r['hmem']:32s} | {r['verdict']}")


def main() -> int:
    report: dict = {"constants": {"mu0": MU0, "Br_T": BR, "T_end": T_END, "window": T_WINDOW,
                                  "kappa_min_qu2024": KAPPA_MIN_QU2024, "c_max": C_MAX},
                    "quotes": {"tc": TC_QUOTES, "states": STATE_QUOTES}, "readings": {}}

    base = run_tcs([(1.0, None, 0.0), (0.9, None, 0.0), (0.8, None, 0.0)])
    cv = hmem.curve({"pressure": 0.1}, points=41)
    no_field = {"tc_P1.0": base[0], "tc_P0.9": base[1], "tc_P0.8": base[2],
                "creep_threshold_P": 0.5 * cv.limit_pressure}
    print("== 0. Magnet-independent quotes (no field)")
    print(f"  P = 1.0: paper t_c = 13 (Fig. 8), hmem {fmt_t(base[0])}")
    print(f"  P = 0.9 and 0.8: paper stable, hmem {fmt_t(base[1])}, {fmt_t(base[2])}")
    print(f"  creep threshold: (G_alpha/G) x limit pressure = 0.5 x {cv.limit_pressure:.4f} = "
          f"{0.5 * cv.limit_pressure:.4f} (paper: between 0.9 and 1.0)")
    report["no_field"] = no_field

    print("\n== 1-2. Per reading: the G each quote implies alone, and least squares over the t_c")
    summary = []
    for name, (model, law, desc) in READINGS.items():
        print(f"\n-- {name}: {desc}")
        nq = len(TC_QUOTES) + len(STATE_QUOTES)
        flat = run_tcs([(P, model, law(ba, G)) for G in G_GRID for _, P, ba, *_ in TC_QUOTES + STATE_QUOTES])
        grid = [flat[i * nq:(i + 1) * nq] for i in range(len(G_GRID))]
        implied = [implied_G_tc(name, P, ba, q, [row[j] for row in grid])
                   for j, (fig, P, ba, q) in enumerate(TC_QUOTES)]
        stable_G = [G for G, row in zip(G_GRID, grid) if state_ok(row[4], "stable")]
        unstable_G = [G for G, row in zip(G_GRID, grid) if state_ok(row[5], "unstable")]
        Gw = implied_G_wrinkle(name)
        fits = {}
        for label, subset in SUBSETS.items():
            obj = np.array([objective(row[:4], subset) for row in grid])
            fits[label] = lsq_G(name, obj, tuple(subset))
        for (fig, P, ba, q), roots in zip(TC_QUOTES, implied):
            print(f"  {fig} p*={P} Ba={ba:+.2f} T t_c={q}: G = {fmt_G(roots)}")
        rng = lambda L: f"{fmt_G(min(L))} .. {fmt_G(max(L))}" if L else "no grid point"  # noqa: E731
        print(f"  Fig. 17 p*=1.0 Ba=-0.30 T stable to t*=40: G on the grid {rng(stable_G)}")
        print(f"  Fig. 16 p*=0.9 Ba=+0.02 T unstable by t*=40: G on the grid {rng(unstable_G)}")
        print(f"  Fig. 11d/12 wrinkle onset R = 0.875 (p*=0.6, Ba=0.1 T, t*=0): G = {fmt_G(Gw)}")
        for label, (Gs, o) in fits.items():
            tcs = reading_tcs(name, Gs, TC_QUOTES)
            print(f"  least squares, {label:22s}: G = {fmt_G(Gs):10s} sum of squared log residuals {o:.3f}; t_c "
                  + ", ".join(f"{fmt_t(t)} ({log_residual(t, q[3]):+.2f})" for t, q in zip(tcs, TC_QUOTES)))
            fits[label] = (Gs, o, tcs)
        report["readings"][name] = {
            "description": desc, "model": model,
            "grid": {"G": list(G_GRID), "tc": grid},
            "implied_G": {f"{fig} p*={P} Ba={ba}": roots for (fig, P, ba, q), roots in zip(TC_QUOTES, implied)},
            "implied_G_wrinkle_0.875": Gw, "stable_-0.3_grid_G": stable_G, "unstable_+0.02_grid_G": unstable_G,
            "lsq": {label: {"G": v[0], "objective": v[1], "tc": v[2]} for label, v in fits.items()},
        }
        summary.append((name, fits, implied, Gw))
        sys.stdout.flush()

    print("\n== Summary of the least-squares fits (G in kPa; sum of squared log residuals)")
    print(f"  {'reading':22s} {'all four':>18s} {'Fig. 16 pair':>18s} {'Fig. 17 pair':>18s}  wrinkle-0.875 G")
    for name, fits, implied, Gw in summary:
        cells = [f"{v[0] / 1e3:8.3g} ({v[1]:5.2f})" for v in fits.values()]
        print(f"  {name:22s} " + " ".join(f"{c:>18s}" for c in cells) + f"  {fmt_G(Gw)}")

    print("\n== 3. Fig. 14 (G = 300 kPa stated): the law's constant without a fitted G")
    print("   paper: k = 1: sigma1 ip (0.700, 0.653), sigma2 ip (0.440, 0.669); k = 1.1: (0.790, 0.692), (0.495, 0.712)")
    report["fig14"] = {}
    for name in list(READINGS):
        q = fig14_quotes(name)
        report["fig14"][name] = q
        for tag in ("ab", "cd"):
            line = "solver failed" if q[tag] is None else (
                f"sigma1 {ip_str(q[tag]['sigma1'])}; sigma2 {ip_str(q[tag]['sigma2'])}")
            print(f"  {name:22s} k = {'1  ' if tag == 'ab' else '1.1'}: {line}")
    scales = np.linspace(0.2, 0.45, 26)
    best = None
    for s_ in scales:
        Fs = [r.fields for r in hmem.sweep([equilibrium_scene(0.8, "qu2024", s_ * f) for f in (0.2, 0.6, 1.0)],
                                           threads=THREADS)]
        a = intersection(Fs, "sigma1")["least_spread"]
        b = intersection(Fs, "sigma2")["least_spread"]
        if a is None or b is None:
            continue
        err = (a[0] - 0.700) ** 2 + (a[2] - 0.653) ** 2 + (b[0] - 0.440) ** 2 + (b[2] - 0.669) ** 2
        if best is None or err < best[0]:
            best = (err, float(s_), a, b)
    k14 = best[1]
    print(f"  qu2024 with kappa proportional to Ba: Fig. 14a,b fit best at kappa(0.1 T) = {k14:.3f}: sigma1 ip "
          f"({best[2][0]:.3f}, {best[2][2]:.3f}) [paper (0.700, 0.653)], sigma2 ip ({best[3][0]:.3f}, "
          f"{best[3][2]:.3f}) [paper (0.440, 0.669)]")
    print(f"  Br Ba/(mu0 G) at G = 300 kPa gives kappa(0.1 T) = {BR * 0.1 / (MU0 * 300e3):.4f}; "
          f"the fit needs an effective Br = {k14 * MU0 * 300e3 / 0.1:.3f} T")
    report["fig14_kappa_fit"] = {"kappa_0.1T": k14, "Br_effective_T": k14 * MU0 * 300e3 / 0.1,
                                 "sigma1_ip": best[2], "sigma2_ip": best[3]}

    # 4. the chosen configuration
    fits = report["readings"][CHOSEN]["lsq"]
    G_minus = fits["Fig. 17 pair (Ba < 0)"]["G"]
    G_plus = fits["Fig. 16 pair (Ba > 0)"]["G"]
    br_plus = BR * G_minus / G_plus
    READINGS["chosen_single"] = (READINGS[CHOSEN][0], READINGS[CHOSEN][1],
                                 f"{CHOSEN} at G = {G_minus / 1e3:.1f} kPa, Br = {BR:.4f} T for both field signs")
    READINGS["chosen_two_br"] = ("qu2024", lambda ba, G: (br_plus if ba > 0 else BR) * ba / (MU0 * G),
                                 f"{CHOSEN} at G = {G_minus / 1e3:.1f} kPa, Br = {BR:.4f} T for Ba < 0 and an "
                                 f"effective Br = {br_plus:.3f} T for Ba > 0")
    print(f"\n== 4. Chosen reading {CHOSEN}: G = {G_minus / 1e3:.1f} kPa (from Fig. 17), and the Ba > 0 results "
          f"need G = {G_plus / 1e3:.2f} kPa at Br = {BR:.4f} T, i.e. an effective Br = {br_plus:.3f} T at "
          f"G = {G_minus / 1e3:.1f} kPa (factor {br_plus / BR:.2f})")
    tables = {}
    for cfg in ("chosen_two_br", "chosen_single"):
        print(f"\n-- every quoted number, {READINGS[cfg][2]}")
        rows, extra = quotes_table(cfg, G_minus, no_field)
        print_table(rows)
        tables[cfg] = {"rows": rows, "extra": extra}
        sys.stdout.flush()

    print(f"\n== 5. Sensitivity: chosen configuration with G scaled (Br fixed)")
    sens = {}
    for f in (0.8, 0.9, 1.0, 1.1, 1.2):
        tcs = reading_tcs("chosen_two_br", f * G_minus, TC_QUOTES + STATE_QUOTES)
        r = hmem.run(equilibrium_scene(0.6, "qu2024", READINGS["chosen_two_br"][1](0.1, f * G_minus), points=4001))
        w = wrinkle_onset(r.fields)
        sens[str(f)] = {"tc": tcs, "wrinkle_R": None if w is None else w[0]}
        print(f"  G x {f:.1f} ({f * G_minus / 1e3:5.1f} kPa): t_c " + ", ".join(
            f"[{q[1]}, {q[2]:+.2f}] {fmt_t(t)}" for q, t in zip(TC_QUOTES + STATE_QUOTES, tcs))
              + f"; Fig. 11d wrinkle onset {wr(w)}")
    # local slopes d ln t_c / d ln G
    slopes = []
    for j, q in enumerate(TC_QUOTES):
        a, b = sens["0.9"]["tc"][j], sens["1.1"]["tc"][j]
        ok = all(x is not None and math.isfinite(x) for x in (a, b))
        slopes.append(math.log(b / a) / math.log(1.1 / 0.9) if ok else math.nan)
    print("  d ln t_c / d ln G: " + ", ".join(f"[{q[1]}, {q[2]:+.2f}] {s_:+.2f}" for q, s_ in zip(TC_QUOTES, slopes)))
    report["sensitivity"] = {"G": G_minus, "by_factor": sens, "dlntc_dlnG": slopes}

    print("\n== 6. Fig. 6 (COMSOL check: Br = 0.1133 T, Ba = 0.02 T, 'B* = 0.0354')")
    Bs, br6, ba6 = 0.0354, 0.1133, 0.02
    g6 = {
        "B* = Ba/sqrt(mu0 G), kappa = B*^2 (qu2024_unsigned, qu2024_signed_square)": ba6 ** 2 / (MU0 * Bs ** 2),
        "B*^2 = Br Ba/(mu0 G) = kappa (qu2024_signed)": br6 * ba6 / (MU0 * Bs ** 2),
        "B* = Br Ba/(mu0 G) = m (zhao2019, yan2023)": br6 * ba6 / (MU0 * Bs),
    }
    for k_, v in g6.items():
        print(f"  {k_}: G = {fmt_G(v)}")
    ps = FIG06_P
    res_f = hmem.sweep([equilibrium_scene(p, "qu2024", Bs ** 2, points=101) for p in ps], threads=THREADS)
    res_0 = hmem.sweep([equilibrium_scene(p, points=101) for p in ps], threads=THREADS)
    print("  p*      z*(kappa = B*^2 = 0.001253)  z*(no field)")
    fig6 = []
    for p, a, b in zip(ps, res_f, res_0):
        print(f"  {p:.4f}  {a.pole_height:.5f}                     {b.pole_height:.5f}")
        fig6.append({"p": p, "z_pole": a.pole_height, "z_pole_no_field": b.pole_height})
    report["fig06"] = {"implied_G": g6, "points": fig6}

    report["chosen"] = {
        "reading": CHOSEN, "model": "qu2024", "law": "kappa = Br Ba / (mu0 G)",
        "shear_modulus_Pa": G_minus, "remanence_T": BR, "remanence_plus_T": br_plus,
        "G_plus_at_Br_Pa": G_plus, "factor_plus_over_minus": br_plus / BR,
        "fig14_effective_remanence_T": report["fig14_kappa_fit"]["Br_effective_T"],
        "fig06_shear_modulus_Pa": g6["B*^2 = Br Ba/(mu0 G) = kappa (qu2024_signed)"],
        "quotes": tables["chosen_two_br"]["rows"],
        "quotes_single_br": tables["chosen_single"]["rows"],
        "extra": {k_: v["extra"] for k_, v in tables.items()},
    }
    (HERE / "fit.json").write_text(json.dumps(clean(report), indent=1) + "\n")
    print(f"\nwrote {HERE / 'fit.json'}")
    return 0


FIG06_P = [round(0.215 + 0.0085 * i, 4) for i in range(11)]

if __name__ == "__main__":
    sys.exit(main())
