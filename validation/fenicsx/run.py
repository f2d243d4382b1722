#!/usr/bin/env python3
"""Runner of the FEniCSx validation models of hmem.

    python run.py --scenes DIR --cases cases.json --out DIR [--only NAME ...] [--no-solid]
    python run.py --cases cases.json --list

For every case of cases.json: read DIR/<name>.json (an hmem scene), compute the listed
quantities at two refinement levels and write OUT/<name>.json.  The thin-solid comparison
(solid.py) goes to OUT/thin_solid.json (select it with --only thin_solid).
Exit status 2 with a message on any SNES / outer-iteration failure, 1 on bad input.
Works from any cwd; needs only the venv's python.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.dont_write_bytecode = True   # keep __pycache__ out of the source tree
sys.path.insert(0, str(HERE))

T_START = time.perf_counter()
from common import SolveError  # noqa: E402  (imports mpi4py first)
import membrane as M  # noqa: E402  (imports dolfinx)

IMPORT_SECONDS = time.perf_counter() - T_START

SCENE_KEYS = {"title", "prestretch", "pressure", "material", "magnet", "time", "tolerance",
              "wrinkling", "output_points"}


class InputError(ValueError):
    pass


def _check_keys(obj, allowed, where):
    if not isinstance(obj, dict):
        raise InputError(f"{where}: expected an object")
    extra = set(obj) - set(allowed)
    if extra:
        raise InputError(f"{where}: unknown keys {sorted(extra)}")


def load_scene(path: pathlib.Path) -> dict:
    with open(path) as f:
        s = json.load(f)
    _check_keys(s, SCENE_KEYS, str(path))
    for key in ("prestretch", "pressure"):
        if key not in s:
            raise InputError(f"{path}: missing {key}")
    branches = []
    if "material" in s:
        _check_keys(s["material"], {"maxwell"}, f"{path}: material")
        for b in s["material"].get("maxwell", []):
            _check_keys(b, {"fraction", "relaxation_time"}, f"{path}: maxwell branch")
            branches.append((float(b["fraction"]), float(b["relaxation_time"])))
    magnet, coupling, fibre = None, 0.0, "free"
    if "magnet" in s:
        _check_keys(s["magnet"], {"model", "coupling", "fibre"}, f"{path}: magnet")
        magnet, coupling = s["magnet"]["model"], float(s["magnet"]["coupling"])
        if magnet not in M.MAGNET_MODELS:
            raise InputError(f"{path}: unknown magnet model {magnet!r}")
        fibre = s["magnet"].get("fibre", "free")
        if fibre not in ("free", "normal"):
            raise InputError(f"{path}: unknown magnet.fibre {fibre!r} (free | normal)")
    tm = None
    if "time" in s:
        _check_keys(s["time"], {"end", "outputs"}, f"{path}: time")
        tm = {"end": float(s["time"]["end"]),
              "outputs": [float(t) for t in s["time"].get("outputs", [s["time"]["end"]])]}
    wrinkling = s.get("wrinkling", "flagged")
    if wrinkling not in ("flagged", "relaxed"):
        raise InputError(f"{path}: unknown wrinkling {wrinkling!r} (flagged | relaxed)")
    return {"k": float(s["prestretch"]), "P": float(s["pressure"]), "branches": branches,
            "magnet": magnet, "coupling": coupling, "fibre": fibre, "time": tm,
            "wrinkling": wrinkling}


def _tname(t):
    return f"{t:g}"


def _wrinkle_start(zones):
    """The inner end of the first wrinkled interval (None: no zone)."""
    return zones[0][0] if zones else None


def compute_level(kind, sc, quantities, level, disc, case=None):
    """Returns ({quantity: value}, compile_seconds) for one refinement level."""
    ne, deg = level["mesh"], disc["degree"]
    relaxed = sc["wrinkling"] == "relaxed"

    def mk(branches, nodes=None):
        return M.Membrane(ne if nodes is None else len(nodes) - 1, degree=deg, k=sc["k"],
                          magnet=sc["magnet"], coupling=sc["coupling"], branches=branches,
                          fibre=sc["fibre"], gamma_degree=disc.get("gamma_degree"),
                          wrinkling=sc["wrinkling"], nodes=nodes)
    out, comp = {}, 0.0
    diag = {}
    static_q = [q for q in quantities if not q.startswith("limit_")]
    limit_q = [q for q in quantities if q.startswith("limit_")]
    band = disc.get("zone_band", {"factor": 16, "halfwidth_cells": 2})
    if kind == "static" and (relaxed or "wrinkle_start" in quantities):
        # a zone boundary: pass 1 on the uniform mesh locates it, pass 2 on a mesh refined
        # `factor` x on +- halfwidth_cells base cells around it (relaxed: with a node moved
        # onto every boundary, fit_nodes) solves again
        m = mk(sc["branches"])
        comp += m.compile_seconds
        m.equilibrium(sc["P"])
        w = band["halfwidth_cells"] / ne
        bands = [(b - w, b + w, band["factor"]) for zz in m.wrinkled_zones() for b in zz
                 if 0.0 < b < 1.0]
        if bands:
            m = mk(sc["branches"], M.graded_nodes(ne, bands))
            comp += m.compile_seconds
            m.equilibrium(sc["P"], fit=relaxed)
            if relaxed:
                diag["fit_iterations"] = len(m.fit_history)
        diag["cells"] = m.ne
        diag["min_hoop_stress"] = m.min_hoop_stress()
        if relaxed:
            diag["min_hoop_stress_relaxed"] = m.min_hoop_stress_relaxed()
        diag["wrinkled"] = m.wrinkled_zones()
        ws = _wrinkle_start(diag["wrinkled"])
        for q in static_q:
            if q == "pole_height":
                out[q] = m.pole_height()
            elif q == "pole_stretch":
                out[q] = m.pole_stretch()
            elif q == "volume":
                out[q] = m.volume()
            elif q == "wrinkle_start":
                if ws is None:
                    raise SolveError("wrinkle_start asked for, but no wrinkled zone")
                out[q] = ws
            else:
                raise InputError(f"unknown static quantity {q}")
        if limit_q:
            raise InputError("limit quantities are not computed with a zone boundary")
    elif kind == "static":
        m = mk(sc["branches"])   # xi = 1: the instantaneous (t = 0) response
        comp += m.compile_seconds
        m.equilibrium(sc["P"])
        diag["min_hoop_stress"] = m.min_hoop_stress()
        for q in static_q:
            if q == "pole_height":
                out[q] = m.pole_height()
            elif q == "pole_stretch":
                out[q] = m.pole_stretch()
            elif q == "volume":
                out[q] = m.volume()
            elif q == "rim_angle_deg":
                ang, rp = m.rim_angle_deg()
                out[q] = ang
                out["rim_dr_dR"] = rp
            else:
                raise InputError(f"unknown static quantity {q}")
        if limit_q:
            m = mk(sc["branches"])
            comp += m.compile_seconds
            Pl, hl, sl = m.limit_point()
            vals = {"limit_pressure": Pl, "limit_pole_height": hl, "limit_pole_stretch": sl}
            ang, rp = m.rim_angle_deg()
            vals["limit_rim_angle_deg"] = ang
            for q in limit_q:
                out[q] = vals[q]
            out["limit_rim_angle_deg"] = ang
    elif kind == "creep":
        if sc["time"] is None:
            raise InputError("creep case needs a scene with time")
        # a band of the case: the mesh refined `factor` x on [a, b], where the zone
        # boundary moves during the history (fixed mesh: the dashpot variables stay at
        # their quadrature points)
        nodes = None
        if case is not None and "band" in case:
            a, b = case["band"]
            nodes = M.graded_nodes(ne, [(a, b, band["factor"])])
        m = mk(sc["branches"], nodes)
        comp += m.compile_seconds
        res = m.creep(sc["P"], sc["time"]["outputs"], level["dt"])
        diag[f"min_hoop_stress@t={_tname(max(res))}"] = m.min_hoop_stress()
        if nodes is not None:
            diag["cells"] = m.ne
        if relaxed:
            m.check_relaxed()
            diag[f"min_hoop_stress_relaxed@t={_tname(max(res))}"] = \
                m.min_hoop_stress_relaxed()
            ends = [b for _, zz in m.zone_track for z in zz for b in z if 0.0 < b < 1.0]
            diag["boundary_range"] = [min(ends), max(ends)] if ends else None
            if nodes is not None and ends and not (a <= min(ends) and max(ends) <= b):
                raise SolveError(f"zone boundaries {diag['boundary_range']} leave the "
                                 f"refined band {case['band']}")
        if relaxed or "wrinkle_start" in quantities:
            diag["wrinkled"] = {_tname(t): v[3] for t, v in res.items()}
        idx = {"pole_height": 0, "pole_stretch": 1, "volume": 2}
        for q in quantities:
            for t, v in res.items():
                if q == "wrinkle_start":
                    ws = _wrinkle_start(v[3])
                    if ws is not None:
                        out[f"{q}@t={_tname(t)}"] = ws
                else:
                    out[f"{q}@t={_tname(t)}"] = v[idx[q]]
    elif kind == "instability":
        m = mk(sc["branches"])
        comp += m.compile_seconds
        tc, hc, steps, sc_ = m.instability_time(sc["P"], level["ds"],
                                                alpha=disc.get("instability_alpha", 10.0))
        vals = {"instability_time": tc, "instability_pole_height": hc,
                "instability_pole_stretch": sc_}
        m0 = mk(sc["branches"])
        comp += m0.compile_seconds
        vals["pole_height@t=0"] = m0.equilibrium(sc["P"])
        for q in quantities:
            out[q] = vals[q]
        diag["rk4_steps_in_s"] = steps
        if sc["time"] is not None and tc > sc["time"]["end"]:
            print(f"warning: t_c = {tc} beyond the scene's time.end", file=sys.stderr)
    else:
        raise InputError(f"unknown case kind {kind}")
    out["_diagnostics"] = diag
    return out, comp


def run_case(case, scenes_dir, disc, out_dir):
    name = case["name"]
    scene_path = scenes_dir / f"{name}.json"
    sc = load_scene(scene_path)
    kind = case["kind"]
    levels = disc["levels"][kind]
    t0 = time.perf_counter()
    results, comp = [], 0.0
    for lev in levels:
        vals, c = compute_level(kind, sc, case["quantities"], lev, disc, case)
        results.append(vals)
        comp += c
    elapsed = time.perf_counter() - t0
    coarse, fine = results[0], results[-1]
    lc, lf = levels[0], levels[-1]
    quantities = {}
    for q, v in fine.items():
        if q.startswith("_"):
            continue
        if q not in coarse:
            raise SolveError(f"{name}: {q} only at the fine level (a zone at one level only)")
        entry = {"value": v, "refinement_change": v - coarse[q], "mesh": lf["mesh"],
                 "degree": disc["degree"], "dt": lf.get("dt")}
        if kind == "instability":
            entry["ds"] = lf["ds"]
            if q == "instability_time":
                # RK4 in s: (16 fine - coarse) / 15
                entry["richardson"] = v + (v - coarse[q]) / 15.0
        entry["coarse"] = {"value": coarse[q], "mesh": lc["mesh"], "dt": lc.get("dt"),
                           **({"ds": lc["ds"]} if "ds" in lc else {})}
        quantities[q] = entry
    diagnostics = {"_doc": "not compared: min over the quadrature points of the total hoop "
                   "Cauchy stress sigma2/G (< 0 means a wrinkling region, outside plain "
                   "membrane theory); fine level", **fine.get("_diagnostics", {})}
    if "wrinkled" in diagnostics:
        diagnostics["_doc_zones"] = (
            "wrinkled: the zones (relaxed: in the wrinkled state; flagged: sigma2 < 0), per "
            "output time for creep; cells: cells of the refined mesh; fit_iterations: node "
            "moves onto the zone boundary; min_hoop_stress_relaxed: min hoop stress of the "
            "relaxed energy (>= 0); boundary_range: the zone ends over every time step")
        if "wrinkle_start" in case["quantities"]:
            diagnostics["_doc_zones"] += ("; wrinkle_start: the inner end of the first "
                                          "wrinkled zone")
    doc = {"scene": name, "kind": kind, "quantities": quantities, "diagnostics": diagnostics,
           "solve_seconds": round(elapsed - comp, 3), "compile_seconds": round(comp, 3)}
    with open(out_dir / f"{name}.json", "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    return doc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--scenes", type=pathlib.Path)
    ap.add_argument("--cases", type=pathlib.Path, default=HERE / "cases.json")
    ap.add_argument("--out", type=pathlib.Path)
    ap.add_argument("--only", nargs="+", metavar="NAME")
    ap.add_argument("--list", action="store_true", help="print the cases and exit")
    ap.add_argument("--no-solid", action="store_true", help="skip the thin-solid comparison")
    a = ap.parse_args(argv)
    with open(a.cases) as f:
        cfg = json.load(f)
    names = [c["name"] for c in cfg["cases"]] + ["thin_solid"]
    if a.list:
        for c in cfg["cases"]:
            print(f"{c['name']:32s} {c['kind']:12s} {', '.join(c['quantities'])}")
        print(f"{'thin_solid':32s} {'solid':12s} thicknesses {cfg['thin_solid']['thicknesses']}")
        return 0
    if a.scenes is None or a.out is None:
        ap.error("--scenes and --out are required (unless --list)")
    if a.only:
        unknown = set(a.only) - set(names)
        if unknown:
            ap.error(f"unknown case(s): {sorted(unknown)}")
    a.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        for c in cfg["cases"]:
            if a.only and c["name"] not in a.only:
                continue
            d = run_case(c, a.scenes, cfg["discretization"], a.out)
            summ = ", ".join(f"{q}={e['value']:.12g} (chg {e['refinement_change']:.1e})"
                             for q, e in d["quantities"].items())
            print(f"{c['name']}: {summ}  [{d['solve_seconds']:.2f} s]", flush=True)
        if (a.only is None and not a.no_solid) or (a.only and "thin_solid" in a.only):
            import solid
            d = solid.run_thin_solid(cfg["thin_solid"], a.scenes, cfg["discretization"], a.out)
            print(f"thin_solid: {json.dumps(d['summary'])}", flush=True)
    except SolveError as e:
        print(f"FEniCSx validation: solver failure: {e}", file=sys.stderr)
        return 2
    except (InputError, OSError, KeyError, json.JSONDecodeError) as e:
        print(f"FEniCSx validation: bad input: {e!r}", file=sys.stderr)
        return 1
    print(f"import {IMPORT_SECONDS:.2f} s, cases {time.perf_counter() - t0:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
