"""Renders docs/figures/membrane.png: the deformed membrane coloured by sigma1, from the VTK
file that `hmem run --vtk` writes, off-screen with pyvista (not part of CI; pyvista and vtk
from PyPI).

    hmem run fixtures/scenes/creep_p10.json --vtk --out out/creep_p10
    python docs/figures/membrane.py out/creep_p10/membrane_instability.vtu docs/figures/membrane.png
"""

import sys

import pyvista as pv

mesh = pv.read(sys.argv[1])
plotter = pv.Plotter(off_screen=True, window_size=(1000, 700))
plotter.add_mesh(
    mesh,
    scalars="sigma1",
    cmap="viridis",
    smooth_shading=True,
    scalar_bar_args={"title": "sigma1 / G", "fmt": "%.1f", "vertical": True, "position_x": 0.85, "position_y": 0.2},
)
ring = pv.Circle(radius=1.0, resolution=128)
plotter.add_mesh(ring.extract_feature_edges(), color="black", line_width=3)
plotter.add_text("creep P = 1.0: the fold state at t* = 12.75", font_size=12)
plotter.camera_position = [(3.2, -4.6, 3.0), (0.0, 0.0, 0.75), (0.0, 0.0, 1.0)]
plotter.screenshot(sys.argv[2])
