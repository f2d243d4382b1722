#!/usr/bin/env python3
"""Print the FEniCSx fixtures as Markdown tables: python table.py [FIXTURE_DIR]."""
import json
import pathlib
import sys

d = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                 pathlib.Path(__file__).resolve().parents[2] / "fixtures" / "fenicsx")
print("| case | quantity | value | refinement change | coarse -> fine |")
print("|---|---|---|---|---|")
for f in sorted(d.glob("*.json")):
    if f.name == "thin_solid.json":
        continue
    doc = json.loads(f.read_text())
    for q, e in doc["quantities"].items():
        c = e["coarse"]
        lev = f"P{e['degree']} {c['mesh']}->{e['mesh']}"
        if e.get("dt"):
            lev += f", dt {c['dt']}->{e['dt']}"
        if e.get("ds"):
            lev += f", ds {c['ds']}->{e['ds']}"
        print(f"| {doc['scene']} | {q} | {e['value']:.12g} | {e['refinement_change']:.1e} | {lev} |")
ts = d / "thin_solid.json"
if ts.exists():
    doc = json.loads(ts.read_text())
    print()
    print("| scene | t | membrane z(0) | H | solid mid-surface z(0) | difference | diff/H | "
          "refinement change | diff to normal-fibre membrane |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, e in doc["cases"].items():
        blocks = [("0", e)] + ([(f"{e['creep']['time']:g}", e["creep"])] if "creep" in e else [])
        for t, b in blocks:
            for s in b["solid"]:
                if "failed" in s:
                    print(f"| {name} | {t} | {b['membrane_pole_height']:.10f} | "
                          f"{s['thickness']} | failed | | | | |")
                    continue
                x = s.get("difference_to_normal")
                xs = f"{x:.4e}" if x is not None else ""
                print(f"| {name} | {t} | {b['membrane_pole_height']:.10f} | {s['thickness']} | "
                      f"{s['mid_pole_height']:.10f} | {s['difference']:.4e} | "
                      f"{s['difference_over_H']:.4f} | {s['refinement_change']:.1e} | {xs} |")
    print()
    print("| scene | ratios t = 0 | ratios t = 0, normal fibre | ratios creep | "
          "ratios creep, normal fibre |")
    print("|---|---|---|---|---|")
    f4 = lambda v: ", ".join("-" if x is None else f"{x:.4f}" for x in v)  # noqa: E731
    for name, e in doc["summary"].items():
        c = e.get("creep", {})
        print(f"| {name} | {f4(e['ratios'])} | {f4(e.get('ratios_normal', []))} | "
              f"{f4(c.get('ratios', []))} | {f4(c.get('ratios_normal', []))} |")
