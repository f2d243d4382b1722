"""`hmem run --vtk` and `hmem curve --vtk` read back by a real reader (meshio): the surface
of revolution has the rim at radius k in the ring plane and the pole at the pole height,
and carries every column of fields.csv (and `wrinkled`) with the same numbers."""

from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

from conftest import SCENES


def fields_csv(path: Path) -> dict[str, np.ndarray]:
    with path.open() as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def read(path: Path) -> meshio.Mesh:
    mesh = meshio.read(path)
    # One-component arrays as flat arrays.
    mesh.point_data = {k: np.ravel(v) for k, v in mesh.point_data.items()}
    return mesh


def check_membrane(mesh: meshio.Mesh, fields: dict[str, np.ndarray], k: float, pole_height: float):
    x, y, z = mesh.points.T
    rho = np.hypot(x, y)
    # The rim ring is at radius r(1) = k (which the shot meets to the scene's tolerance,
    # 1e-8 or tighter here) in the ring plane z = 0.
    rim = mesh.point_data["R"] == 1.0
    assert rim.sum() == 64 and np.all(z[rim] == 0.0)
    assert np.allclose(rho[rim], fields["r"][-1], rtol=1e-15, atol=0)
    assert abs(fields["r"][-1] - k) < 1e-8
    pole = mesh.point_data["R"] == 0.0
    assert pole.sum() == 1 and z[pole][0] == pole_height
    assert [c.type for c in mesh.cells] in (["triangle", "quad"], ["quad", "triangle"])
    names = list(mesh.point_data)
    assert names == list(fields) + ["wrinkled", "slack"]
    # Each point carries its radius's values: the point data at the points of reference
    # radius R are that row of fields.csv.
    for i, radius in enumerate(fields["R"]):
        at = mesh.point_data["R"] == radius
        assert at.any()
        for name, column in fields.items():
            assert np.all(mesh.point_data[name][at] == column[i]), name
        # Wrinkles flagged (the default): where the hoop stress is negative.
        assert np.all(mesh.point_data["wrinkled"][at] == float(fields["sigma2"][i] < 0))
        # And the point is where the meridian says.
        assert np.allclose(rho[at], fields["r"][i], rtol=1e-14, atol=0)
        assert np.all(z[at] == fields["z"][i])


def pvd_entries(path: Path) -> list[tuple[float, str]]:
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


@pytest.mark.parametrize("name", ["hyper_p06.json", "prestretch_k11_p06.json", "wrinkled_qu2024_p02.json"])
def test_run_vtk_is_the_deformed_membrane(cli, tmp_path, name):
    p = cli("run", str(SCENES / name), "--vtk", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    result = json.loads((tmp_path / "result.json").read_text())
    mesh = read(tmp_path / "membrane.vtu")
    check_membrane(mesh, fields_csv(tmp_path / "fields.csv"), result["prestretch"], result["pole_height"])
    if name.startswith("wrinkled"):
        assert mesh.point_data["wrinkled"].max() == 1.0


def test_history_vtk_has_a_file_per_output_time_and_a_collection(cli, tmp_path):
    scene = json.loads((SCENES / "creep_p10.json").read_text())
    scene["time"]["outputs"] = [0.0, 5.0, 10.0]
    (tmp_path / "s.json").write_text(json.dumps(scene))
    out = tmp_path / "out"
    p = cli("run", str(tmp_path / "s.json"), "--vtk", "--out", str(out))
    assert p.returncode == 0, p.stderr
    entries = pvd_entries(out / "membrane.pvd")
    assert [t for t, _ in entries[:3]] == [0.0, 5.0, 10.0]
    assert entries[3][1] == "membrane_instability.vtu"
    result = json.loads((out / "result.json").read_text())
    assert entries[3][0] == result["instability_time"]
    for (t, file), csv_name in zip(entries, ["fields_t0.csv", "fields_t5.csv", "fields_t10.csv", "fields_instability.csv"]):
        mesh = read(out / file)
        fields = fields_csv(out / csv_name)
        check_membrane(mesh, fields, 1.0, fields["z"][0])
        # The dashpot stretches are point data as well.
        assert {"xi1_0", "xi2_0"} <= set(mesh.point_data)


def test_curve_vtk_follows_the_curve(cli, tmp_path):
    p = cli("curve", str(SCENES / "hyper_p06.json"), "--vtk", "--points", "6", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    with (tmp_path / "curve.csv").open() as f:
        rows = list(csv.DictReader(f))
    entries = pvd_entries(tmp_path / "membrane.pvd")
    assert [t for t, _ in entries] == [float(r["pole_stretch"]) for r in rows]
    for (stretch, file), row in zip(entries, rows):
        mesh = read(tmp_path / file)
        pole = mesh.point_data["R"] == 0.0
        assert np.isclose(mesh.point_data["lambda1"][pole][0], stretch, rtol=1e-9)
        assert np.isclose(mesh.points[pole][0, 2], float(row["pole_height"]), rtol=1e-7, atol=1e-12)
