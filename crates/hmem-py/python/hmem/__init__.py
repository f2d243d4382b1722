"""Python bindings of hmem, the hard-magnetic elastomer membrane simulator.

The scene format is docs/scene.md; scenes are parsed and validated exactly as by the
``hmem`` command, and :func:`run` returns the same summary as ``hmem run --summary``.

>>> import hmem
>>> r = hmem.run({"pressure": 0.6})
>>> r.pole_stretch, r.fields["z"].shape          # doctest: +SKIP
"""

from __future__ import annotations

import copy
import itertools
from typing import Any, Iterable, Mapping, Sequence

from ._hmem import (
    AboveLimitPressure,
    Curve,
    Failure,
    Result,
    Scene,
    SceneError,
    SolverError,
    curve,
    run,
    sweep,
)

__all__ = [
    "AboveLimitPressure",
    "Curve",
    "Failure",
    "Result",
    "Scene",
    "SceneError",
    "SolverError",
    "curve",
    "grid",
    "run",
    "sweep",
]


def grid(
    base: Mapping[str, Any],
    pressure: Iterable[float] | None = None,
    coupling: Iterable[float] | None = None,
) -> list[dict[str, Any]]:
    """Scene dicts for every combination of ``pressure`` and ``magnet.coupling`` values.

    ``base`` is a scene dict (not modified). Points are ordered pressure-major (for each
    pressure, every coupling). ``coupling`` needs ``base`` to have a ``magnet`` with a
    ``model``. The result is ready for :func:`sweep`.
    """
    pressures: Sequence[float | None] = list(pressure) if pressure is not None else [None]
    couplings: Sequence[float | None] = list(coupling) if coupling is not None else [None]
    if coupling is not None and not isinstance(base.get("magnet"), Mapping):
        raise ValueError("grid: a coupling sweep needs a `magnet` (with its `model`) in the base scene")
    out: list[dict[str, Any]] = []
    for p, c in itertools.product(pressures, couplings):
        scene = copy.deepcopy(dict(base))
        if p is not None:
            scene["pressure"] = p
            scene.pop("pole_stretch", None)
        if c is not None:
            scene["magnet"] = dict(scene["magnet"])
            scene["magnet"]["coupling"] = c
        out.append(scene)
    return out
