"""Write the scenes of the paper's result figures to fixtures/scenes/paper/.

Qu, Chen & Wang, Materials 2024, 17, 4732 ("the paper"). One JSON scene per curve of
every result figure (Figs. 5, 6, 8-19). The magnetic reading (model, sign of the
remanence) and the default shear modulus G come from the fit (validation/paper/fit.py,
docs/reproduction.md) and are set in READING below, in one place.

Run:  target/py-venv/bin/python validation/paper/scenes.py
"""

from __future__ import annotations

import json
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "fixtures" / "scenes" / "paper"

MU0 = 4e-7 * math.pi
# Br = mu0 * M with M = 113.8 kA/m (the paper's Sec. 4.2, after Zhao et al. 2019).
BR = round(MU0 * 113.8e3, 4)  # 0.1430 T

# The fitted reading (docs/reproduction.md; validation/paper/fit.py writes fit.json). One place.
FIT_JSON = ROOT / "validation" / "paper" / "fit.json"


def _reading() -> dict:
    r = {
        "model": "qu2024",            # magnetic energy (docs/scene.md `magnet.model`), kappa = Br Ba/(mu0 G)
        "shear_modulus": 71.7e3,      # default G in Pa: fitted on Fig. 17 (the paper does not give it)
        "remanence": BR,              # Br for Ba <= 0 (M = 113.8 kA/m as stated)
        "remanence_plus": 1.176,      # effective Br for Ba > 0: the Ba > 0 results need an 8.2x coupling
        "fig06_shear_modulus": 1.44e6,  # Fig. 6: B*^2 = Br Ba/(mu0 G) = 0.0354^2 with Br = 0.1133 T
    }
    if FIT_JSON.exists():
        c = json.loads(FIT_JSON.read_text())["chosen"]
        r["model"] = c["model"]
        r["shear_modulus"] = float(f"{c['shear_modulus_Pa']:.3g}")
        r["remanence_plus"] = round(c["remanence_plus_T"], 3)
        r["fig06_shear_modulus"] = float(f"{c['fig06_shear_modulus_Pa']:.3g}")
    return r


READING = _reading()

MATERIAL = [{"fraction": 0.5, "relaxation_time": 1.0}]  # G_alpha = G_beta = G/2, t* = t/tv
DENSE = [float(t) for t in range(0, 41)]                 # t* = 0, 1, ..., 40 (time series)
SHAPES = [0.0, 2.0, 5.0, 10.0, 20.0, 40.0]


def fmt(x: float) -> str:
    return f"{x:g}"


def magnet(ba: float, br: float | None = None) -> dict:
    if br is None:
        br = READING["remanence_plus"] if ba > 0 else READING["remanence"]
    return {"model": READING["model"], "remanence": br, "applied_field": ba}


def field_note(ba) -> str:
    return f" (effective Br = {fmt(READING['remanence_plus'])} T)" if ba is not None and ba > 0 else ""


def equilibrium(title, p, ba=None, k=1.0, G=None, br=None):
    s = {"title": title + field_note(ba if br is None else None), "prestretch": k, "pressure": p}
    s["material"] = {"maxwell": MATERIAL}
    if ba is not None:
        s["material"]["shear_modulus"] = G if G is not None else READING["shear_modulus"]
        s["magnet"] = magnet(ba, br)
    s["output_points"] = 201
    return s


def history(title, p, ba=None, k=1.0, outputs=DENSE, end=40.0, G=None, tol=1e-6):
    s = equilibrium(title, p, ba, k, G)
    s["time"] = {"end": end, "outputs": outputs}
    s["tolerance"] = tol
    return s


def scenes() -> dict[str, dict]:
    S: dict[str, dict] = {}
    # Fig. 5: convergence of the paper's own procedure (Heun in time, fixed radial grid).
    # Assumed load: p* = 0.8 without field (stable to t* = 40, as in Fig. 8).
    for dt, n in [(0.5, 100), (0.2, 100), (0.1, 100), (0.1, 200), (0.05, 200)]:
        s = history(f"Fig. 5 (a–d): p* = 0.8, no field, qu2024 method, dt* = {fmt(dt)}, "
                    f"{n} radial steps (dR* = {fmt(1 / n)})", 0.8)
        s["time"] = {"end": 40.0, "outputs": DENSE, "method": "qu2024",
                     "time_step": dt, "radial_steps": n}
        S[f"fig05_dt{fmt(dt)}_n{n}"] = s
    S["fig05_adaptive"] = history(
        "Fig. 5 (a–d): p* = 0.8, no field, hmem adaptive reference", 0.8, tol=1e-8)
    # Fig. 6: COMSOL check, Br = 0.1133 T, Ba = 0.02 T, p* from 0.215 to 0.300 (the
    # base scene is one point; the README lists the pressure grid).
    S["fig06_base"] = equilibrium(
        "Fig. 6 (b): COMSOL check, Br = 0.1133 T, Ba = 0.02 T (B* = 0.0354), hyperelastic; "
        "p* swept 0.215–0.300", 0.3, 0.02, G=READING["fig06_shear_modulus"], br=0.1133)
    # Fig. 8: creep at the centre without field.
    for p in (0.8, 0.9, 1.0):
        S[f"fig08_p{p:.1f}"] = history(f"Fig. 8 (a–d): p* = {p:.1f}, Ba = 0", p)
    # Fig. 9: shapes without field.
    S["fig09_p0.9"] = history("Fig. 9 (a): shapes, p* = 0.9, Ba = 0", 0.9, outputs=SHAPES)
    S["fig09_p1.0"] = history("Fig. 9 (b): shapes, p* = 1.0, Ba = 0", 1.0,
                            outputs=[0.0, 2.0, 5.0, 10.0, 12.0])
    # Fig. 10: creep at the centre, p* = 0.6.
    for ba in (0.02, 0.06, 0.1):
        S[f"fig10_ba{fmt(ba)}"] = history(f"Fig. 10 (a–d): p* = 0.6, Ba = {fmt(ba)} T", 0.6, ba)
    # Fig. 11: hyperelastic (t* = 0) fields, p* = 0.6.
    for ba in (0.02, 0.06, 0.1):
        S[f"fig11_ba{fmt(ba)}"] = equilibrium(
            f"Fig. 11 (a–d): hyperelastic, p* = 0.6, Ba = {fmt(ba)} T", 0.6, ba)
    # Fig. 12: shapes, p* = 0.6, Ba = 0.1 T.
    S["fig12_ba0.1"] = history("Fig. 12: shapes, p* = 0.6, Ba = 0.1 T", 0.6, 0.1, outputs=SHAPES)
    # Fig. 13: sigma2 at p* = 0.8, k = 1 (a) and k = 1.1 (b).
    for ba in (0.02, 0.06, 0.1):
        S[f"fig13a_ba{fmt(ba)}"] = equilibrium(
            f"Fig. 13 (a): hyperelastic, p* = 0.8, k = 1, Ba = {fmt(ba)} T", 0.8, ba)
        S[f"fig13b_ba{fmt(ba)}"] = equilibrium(
            f"Fig. 13 (b): hyperelastic, p* = 0.8, k = 1.1, Ba = {fmt(ba)} T", 0.8, ba, k=1.1)
    # Fig. 14: G = 300 kPa, p* = 0.8, k = 1 (a, b) and k = 1.1 (c, d).
    for ba in (0.02, 0.06, 0.1):
        S[f"fig14ab_ba{fmt(ba)}"] = equilibrium(
            f"Fig. 14 (a, b): hyperelastic, p* = 0.8, k = 1, G = 300 kPa, Ba = {fmt(ba)} T",
            0.8, ba, G=300e3)
        S[f"fig14cd_ba{fmt(ba)}"] = equilibrium(
            f"Fig. 14 (c, d): hyperelastic, p* = 0.8, k = 1.1, G = 300 kPa, Ba = {fmt(ba)} T",
            0.8, ba, k=1.1, G=300e3)
    # Fig. 15: z* and phi, p* = 0.8, Ba = 0.1 T, t* = 0, 2, 5, 10, 40.
    S["fig15_ba0.1"] = history("Fig. 15: z* and phi, p* = 0.8, Ba = 0.1 T", 0.8, 0.1,
                               outputs=[0.0, 2.0, 5.0, 10.0, 40.0])
    # Fig. 16: p* = 0.9, Ba = 0, 0.02, 0.06, 0.1 T.
    for ba in (0.0, 0.02, 0.06, 0.1):
        S[f"fig16_ba{fmt(ba)}"] = history(f"Fig. 16 (a–d): p* = 0.9, Ba = {fmt(ba)} T", 0.9, ba)
    # Fig. 17: p* = 1.0, Ba = 0, -0.1, -0.2, -0.3 T.
    for ba in (0.0, -0.1, -0.2, -0.3):
        S[f"fig17_ba{fmt(ba)}"] = history(f"Fig. 17 (a–d): p* = 1.0, Ba = {fmt(ba)} T", 1.0, ba)
    # Fig. 18: p* = 0.8, fields of both signs (orange: Ba > 0, blue: Ba < 0).
    for ba in (-0.1, -0.06, -0.02, 0.0, 0.02, 0.06, 0.1):
        S[f"fig18_ba{fmt(ba)}"] = history(
            f"Fig. 18 (a–d): p* = 0.8, Ba = {fmt(ba)} T", 0.8, ba, outputs=DENSE)
    # Fig. 19: volume contours over (p*, Ba); base scene, the README gives the grids.
    S["fig19_base"] = equilibrium(
        "Fig. 19: volume over (p*, Ba), hyperelastic; base point p* = 0.6, Ba = 0 T "
        "(sweep in the README)", 0.6, 0.0)
    # The Ba > 0 half of the map takes its remanence from this one (as every Ba > 0 scene).
    S["fig19_base_plus"] = equilibrium(
        "Fig. 19: volume over (p*, Ba > 0), hyperelastic; base point p* = 0.6, Ba = 0.1 T "
        "(sweep in the README)", 0.6, 0.1)
    return S


# Sweep grids of the base scenes (the renderer reads them from the README).
FIG06_PRESSURES = [round(0.215 + 0.0085 * i, 4) for i in range(11)]  # 0.215 ... 0.300
FIG19_PRESSURES = [round(0.1 + 0.025 * i, 3) for i in range(37)]     # 0.10 ... 1.00
FIG19_FIELDS = [round(-0.1 + 0.005 * i, 3) for i in range(41)]       # -0.10 ... 0.10 T


def split_title(title: str) -> tuple[str, str, str]:
    head, curve = title.split(": ", 1)
    fig = head.split(" (")[0]
    panels = head[len(fig):].strip(" ()") or "-"
    return fig, panels, curve


def readme_table(S: dict[str, dict]) -> str:
    rows = ["| scene file | figure | panels | curve |", "|---|---|---|---|"]
    for name, s in S.items():
        fig, panels, curve = split_title(s["title"])
        rows.append(f"| `{name}.json` | {fig} | {panels} | {curve} |")
    return "\n".join(rows)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    S = scenes()
    for name, s in S.items():
        (OUT / f"{name}.json").write_text(json.dumps(s, indent=2, ensure_ascii=False) + "\n")
    readme = OUT / "README.md"
    text = readme.read_text()
    start, end = "<!-- scene table: begin -->", "<!-- scene table: end -->"
    i, j = text.index(start) + len(start), text.index(end)
    readme.write_text(text[:i] + "\n" + readme_table(S) + "\n" + text[j:])
    print(f"wrote {len(S)} scenes and the README table to {OUT}")


if __name__ == "__main__":
    main()
