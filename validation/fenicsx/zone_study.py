#!/usr/bin/env python3
"""Convergence of the relaxed-wrinkling zone boundary under mesh refinement (README, "Relaxed
wrinkling"). Prints Markdown tables; not part of the fixtures.

    python zone_study.py [--quick]

Static: qu2024 coupling 0.5 at P = 0.6 and coupling 1 at P = 0.01, P4 on (a) uniform meshes,
(b) uniform meshes with the node nearest to the boundary moved onto it (fit_nodes), (c) the
fixture procedure (a mesh refined 16x around the boundary, with the node fitted).
Creep: the relaxed_qu2024_cp05_creep and relaxed_yan2023_cm05_creep scenes on their fixed
band meshes, band factor 4/16/64 and the time step halved.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time
import warnings

HERE = pathlib.Path(__file__).resolve().parent
sys.dont_write_bytecode = True
sys.path.insert(0, str(HERE))

import membrane as M  # noqa: E402

warnings.filterwarnings("ignore")


def static(coupling, P, quick):
    print(f"\nqu2024 coupling {coupling}, P = {P} (relaxed, P4)\n")
    print("| mesh | cells | pole height | wrinkle_start |")
    print("|---|---|---|---|")
    for ne in ((16, 32) if quick else (16, 32, 64, 128)):
        for how in ("uniform", "uniform, node fitted", "refined 16x, node fitted"):
            m = M.Membrane(ne, 4, 1.0, magnet="qu2024", coupling=coupling, wrinkling="relaxed")
            m.equilibrium(P, fit=how == "uniform, node fitted")
            if how.startswith("refined"):
                b = m.wrinkled_zones()[0][0]
                w = 2.0 / ne
                nodes = M.graded_nodes(ne, [(b - w, b + w, 16)])
                m = M.Membrane(len(nodes) - 1, 4, 1.0, magnet="qu2024", coupling=coupling,
                               wrinkling="relaxed", nodes=nodes)
                m.equilibrium(P, fit=True)
            print(f"| {ne}, {how} | {m.ne} | {m.pole_height():.13f} | "
                  f"{m.wrinkled_zones()[0][0]:.11f} |", flush=True)


def creep(title, kw, P, outputs, band, quick):
    print(f"\n{title} (relaxed, P4, 64 base cells)\n")
    print("| band factor | dt | cells | " + " | ".join(
        f"pole height t={t:g} | wrinkle_start t={t:g}" for t in outputs) + " | s |")
    print("|---|---|---|" + "---|---|" * len(outputs) + "---|")
    for f, dt in (((16, 0.05),) if quick else ((4, 0.025), (16, 0.025), (64, 0.025),
                                                (16, 0.0125))):
        t0 = time.perf_counter()
        nodes = M.graded_nodes(64, [(band[0], band[1], f)])
        m = M.Membrane(len(nodes) - 1, 4, 1.0, wrinkling="relaxed", branches=[(0.5, 1.0)],
                       nodes=nodes, **kw)
        res = m.creep(P, outputs, dt)
        cells = []
        for t in outputs:
            h, _, _, z = res[t]
            cells.append(f"{h:.12f} | " + (f"{z[0][0]:.9f}" if z else "-"))
        print(f"| {f} | {dt} | {m.ne} | " + " | ".join(cells)
              + f" | {time.perf_counter() - t0:.0f} |", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    static(0.5, 0.6, a.quick)
    static(1.0, 0.01, a.quick)
    creep("qu2024 coupling 0.5, P = 0.6, one branch (0.5, tau 1)",
          {"magnet": "qu2024", "coupling": 0.5}, 0.6, [2.0, 5.0, 10.0], (0.97, 0.995),
          a.quick)
    creep("yan2023 (free fibre) coupling -0.5, P = 0.3, one branch (0.5, tau 1)",
          {"magnet": "yan2023", "coupling": -0.5, "fibre": "free"}, 0.3, [4.0, 5.0],
          (0.98, 1.0), a.quick)


if __name__ == "__main__":
    main()
