"""Type stubs of the hmem Python bindings (the extension module is hmem._hmem)."""

import os
import concurrent.futures
from typing import Any, Callable, Iterable, Literal, Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
SceneSource = Union["Scene", Mapping[str, Any], str, os.PathLike[str]]

class SceneError(ValueError):
    """The scene is wrong; str() is the `hmem` command's message."""

    path: str
    """JSON path of the field at fault (e.g. ``material.maxwell[0].fraction``; "" = top level)."""
    message: str
    """The message without file name and path."""
    file: str | None
    """The scene file, if the scene was read from one."""

class SolverError(RuntimeError):
    """The solver failed, or the scene has no solution."""

class AboveLimitPressure(SolverError):
    """The pressure is above the limit pressure: no equilibrium under load control."""

    pressure: float
    limit_pressure: float

class Scene:
    """A validated scene: from a dict, a JSON text (str starting with ``{``) or a path."""

    def __init__(self, source: SceneSource) -> None: ...
    @property
    def title(self) -> str | None: ...
    @property
    def file(self) -> str | None: ...
    @property
    def is_history(self) -> bool: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...

class Result:
    """The result of :func:`run`."""

    def to_dict(self) -> dict[str, Any]:
        """The summary, the same object as ``hmem run --summary`` prints."""
    def to_json(self) -> str: ...
    @property
    def ok(self) -> Literal[True]: ...
    @property
    def fields(self) -> dict[str, FloatArray] | None:
        """The columns of ``fields.csv``: R, r, z, phi, lambda1, lambda2, lambda3, s1, s2,
        sigma1, sigma2, then xi1_0, xi2_0, ... (the dashpot stretches of each branch) (for a
        history at t = 0; None without an equilibrium at t = 0)."""
    @property
    def history(self) -> dict[str, Any] | None:
        """The columns of ``history.csv`` as arrays over time (time, pressure, pole_stretch,
        pole_height, volume, limit_pressure, min_dissipation_rate, pole_xi1_0, ...; a column
        the method does not compute is None; wrinkled and slack as lists); None for an equilibrium."""
    @property
    def snapshots(self) -> list[tuple[float, dict[str, FloatArray]]] | None: ...
    @property
    def is_history(self) -> bool: ...
    @property
    def title(self) -> str | None: ...
    @property
    def pressure(self) -> float | None: ...
    @property
    def pole_stretch(self) -> float | None: ...
    @property
    def pole_height(self) -> float | None: ...
    @property
    def volume(self) -> float | None: ...
    @property
    def limit_pressure(self) -> float | None: ...
    @property
    def limit_pole_stretch(self) -> float | None: ...
    @property
    def wrinkled(self) -> list[list[float]] | None: ...
    @property
    def slack(self) -> list[list[float]] | None: ...
    @property
    def error_estimate(self) -> float | None: ...
    @property
    def status(self) -> Literal["completed", "instability"] | None: ...
    @property
    def instability_time(self) -> float | None: ...

class Failure:
    """A failed point of :func:`sweep`."""

    def __init__(self, error: BaseException, index: int) -> None: ...
    @property
    def ok(self) -> Literal[False]: ...
    @property
    def error(self) -> BaseException: ...
    @property
    def index(self) -> int: ...
    def raise_error(self) -> None: ...

class Curve:
    """An equilibrium curve from :func:`curve`."""

    pole_stretch: FloatArray
    pressure: FloatArray
    pole_height: FloatArray
    volume: FloatArray
    limit: dict[str, float]
    limit_pressure: float
    limit_pole_stretch: float
    def __len__(self) -> int: ...

OVERHEAD_BUDGET: float
GUIDE: int
FIRST_WAVE: int

class ChunkPlan:
    """How :func:`sweep` splits points for an executor (see :func:`plan_chunks`)."""

    sizes: tuple[int, ...]
    least: int
    overhead_s: float
    point_s: float
    workers: int
    capped: bool
    @property
    def chunksize(self) -> int: ...
    @property
    def overhead_share(self) -> float: ...

def run(
    scene: SceneSource,
    *,
    progress: bool = False,
    callback: Callable[[float, float], Any] | None = None,
) -> Result: ...
def curve(
    scene: SceneSource,
    points: int = 81,
    overshoot: float = 1.5,
    callback: Callable[[int, int], Any] | None = None,
) -> Curve: ...
def sweep(
    scenes: Iterable[SceneSource],
    threads: int | None = None,
    *,
    executor: concurrent.futures.Executor | None = None,
    columns: Sequence[str] | None = None,
    progress: bool = False,
    callback: Callable[[int, int], Any] | None = None,
    chunksize: int | None = None,
) -> list[Result | Failure]: ...
def plan_chunks(overhead_s: float, point_s: float, n: int, workers: int) -> ChunkPlan: ...
def scalar_columns() -> list[str]: ...
def table(results: Iterable[Result | Failure]) -> dict[str, npt.NDArray[Any]]: ...
def grid(
    base: Mapping[str, Any],
    pressure: Iterable[float] | None = None,
    coupling: Iterable[float] | None = None,
) -> list[dict[str, Any]]: ...

__all__: Sequence[str]
