"""Python bindings of hmem, the hard-magnetic elastomer membrane simulator.

The scene format is docs/scene.md; scenes are parsed and validated exactly as by the
``hmem`` command, and :func:`run` returns the same summary as ``hmem run --summary``.

>>> import hmem
>>> r = hmem.run({"pressure": 0.6})
>>> r.pole_stretch, r.fields["z"].shape          # doctest: +SKIP

Every solve releases the GIL and stops on Ctrl-C (``KeyboardInterrupt``) within a fraction
of a second. :func:`sweep` runs many scenes on threads, or through any
``concurrent.futures.Executor`` (a ``ProcessPoolExecutor``, a Dask cluster's
``Client.get_executor()``) in chunks sized so that scheduling costs under a tenth of the
work; scenes, results and failures pickle. :func:`table` turns results into numpy columns.
"""

from __future__ import annotations

import concurrent.futures
import copy
import itertools
import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from . import _hmem
from ._hmem import (
    AboveLimitPressure,
    Curve,
    Failure,
    Result,
    Scene,
    SceneError,
    SolverError,
    curve,
    scalar_columns,
)

__all__ = [
    "AboveLimitPressure",
    "ChunkPlan",
    "Curve",
    "Failure",
    "Result",
    "Scene",
    "SceneError",
    "SolverError",
    "curve",
    "grid",
    "plan_chunks",
    "run",
    "scalar_columns",
    "sweep",
    "table",
]

#: The share of an executor's work that scheduling may cost; chunks are sized for it.
OVERHEAD_BUDGET = 0.1

#: The guided schedule's divisor: each chunk takes 1/(GUIDE x workers) of the points still
#: to send (OpenMP's "guided" schedule), so chunks shrink from a large first one towards the
#: least the budget allows: few tasks, and the last ones short enough to even out the end.
GUIDE = 2


class _Progress:
    """A progress display: tqdm when it is installed, else one stderr line rewritten."""

    def __init__(self, total: float, unit: str, label: str) -> None:
        self.total, self.unit, self.label, self.shown = total, unit, label, 0.0
        try:
            from tqdm.auto import tqdm  # type: ignore[import-not-found]
        except ImportError:
            self.bar = None
        else:
            self.bar = tqdm(total=total, unit=unit, desc=label)

    def update(self, done: float, total: float) -> None:
        if self.bar is not None:
            self.bar.update(done - self.shown)
        else:
            sys.stderr.write(f"\r{self.label}: {done:g} of {total:g} {self.unit}")
            sys.stderr.flush()
        self.shown = done

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        else:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _callbacks(
    progress: bool, callback: Callable[[Any, Any], Any] | None, total: float, unit: str, label: str
) -> tuple[Callable[[Any, Any], Any] | None, _Progress | None]:
    bar = _Progress(total, unit, label) if progress else None
    if bar is None:
        return callback, None

    def both(done: Any, total: Any) -> None:
        bar.update(done, total)
        if callback is not None:
            callback(done, total)

    return both, bar


def run(
    scene: Any, *, progress: bool = False, callback: Callable[[float, float], Any] | None = None
) -> Result:
    """Solves a scene (a :class:`Scene` or anything ``Scene(...)`` accepts) as ``hmem run``.

    For a history, ``callback(t, end)`` is called as it goes (at most every 0.1 s, from the
    solving thread) and ``progress=True`` shows a bar. Ctrl-C raises ``KeyboardInterrupt``.
    Raises :class:`SceneError`, :class:`AboveLimitPressure` or :class:`SolverError`.
    """
    if not progress:
        return _hmem._run(scene, callback)
    s = scene if isinstance(scene, Scene) else Scene(scene)
    end = float(s.to_dict()["time"]["end"]) if s.is_history else 0.0
    cb, bar = _callbacks(True, callback, end, "t*", "hmem.run")
    try:
        return _hmem._run(s, cb)
    finally:
        if bar is not None:
            bar.close()


@dataclass(frozen=True)
class ChunkPlan:
    """How :func:`sweep` splits points for an executor.

    ``overhead_s`` is the round trip of a task (what a task costs beyond its points),
    ``point_s`` the time of one point; ``least`` is the smallest chunk for which
    ``overhead_s <= OVERHEAD_BUDGET * (overhead_s + least * point_s)``, and ``sizes`` the
    chunks of the guided schedule, none below ``least`` unless a worker would be left
    without a chunk (``capped``: then one chunk per worker).
    """

    sizes: tuple[int, ...]
    least: int
    overhead_s: float
    point_s: float
    workers: int
    capped: bool

    @property
    def chunksize(self) -> int:
        """The largest chunk."""
        return max(self.sizes, default=0)

    @property
    def overhead_share(self) -> float:
        """The planned share of scheduling in the work of the smallest chunk (the worst)."""
        smallest = min(self.sizes, default=self.least)
        return self.overhead_s / (self.overhead_s + smallest * self.point_s)


def _workers(executor: concurrent.futures.Executor) -> int:
    """The executor's number of workers, as far as it says."""
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and n > 0:
        return n
    client = getattr(executor, "_client", None)  # dask.distributed's ClientExecutor
    if client is not None:
        try:
            return max(1, sum(client.nthreads().values()))
        except Exception:  # noqa: BLE001 - any failure means "unknown"
            pass
    return os.cpu_count() or 1


def _sweep_chunk(scenes: list[Any], columns: list[str] | None) -> list[Any]:
    """One chunk in a worker: on one thread (a worker's other chunks use the other cores)."""
    return _hmem._sweep(scenes, 1, columns, None)


def plan_chunks(overhead_s: float, point_s: float, n: int, workers: int) -> ChunkPlan:
    """Splits ``n`` points of ``point_s`` seconds each among ``workers`` whose tasks cost
    ``overhead_s`` each: the guided schedule (:data:`GUIDE`) down to the least chunk that
    keeps the overhead under :data:`OVERHEAD_BUDGET` of its work. A remainder below that
    least joins the chunk before it."""
    workers = max(1, workers)
    least = max(1, math.ceil(overhead_s * (1 - OVERHEAD_BUDGET) / (OVERHEAD_BUDGET * max(point_s, 1e-12))))
    share = max(1, math.ceil(n / workers))
    if least >= share:
        sizes = [share] * (n // share) + ([n % share] if n % share else [])
        return ChunkPlan(tuple(sizes), least, overhead_s, point_s, workers, capped=least > share)
    return ChunkPlan(_guided(n, workers, least), least, overhead_s, point_s, workers, capped=False)


def _guided(n: int, workers: int, least: int) -> tuple[int, ...]:
    """The guided schedule of ``n`` points on ``workers``: each chunk 1/(GUIDE x workers) of
    what is left, none below ``least`` (a remainder below it joins the chunk before)."""
    sizes = []
    left = n
    while left > 0:
        size = max(least, math.ceil(left / (GUIDE * workers)))
        if left - size < least:
            size = left
        sizes.append(size)
        left -= size
    return tuple(sizes)


def _sendable(scene: Any) -> Any:
    """A scene in the form sent to workers: a ``Scene``, a dict or a JSON text as it is (the
    worker validates it; a ``Scene`` pickles as its JSON text), a path read here into a
    ``Scene`` (a worker may not see the file). An unreadable or bad file is its error."""
    if isinstance(scene, (Scene, Mapping)) or (isinstance(scene, str) and scene.lstrip().startswith("{")):
        return scene
    try:
        return Scene(scene)
    except (SceneError, OSError, TypeError) as e:
        return e


#: Chunks per worker of the guided schedule sent first, before anything is timed: the
#: first of them back times a point and a task's round trip, from which the rest of the
#: points are planned while the others still run (the first chunks are the largest, and
#: their sizes do not depend on those times).
FIRST_WAVE = 2


def _timed_chunk(scenes: list[Any], columns: list[str] | None) -> tuple[float, list[Any]]:
    """A chunk in a worker, with the seconds it took there."""
    t0 = time.perf_counter()
    out = _sweep_chunk(scenes, columns)
    return time.perf_counter() - t0, out


def sweep(
    scenes: Iterable[Any],
    threads: int | None = None,
    *,
    executor: concurrent.futures.Executor | None = None,
    columns: Sequence[str] | None = None,
    progress: bool = False,
    callback: Callable[[int, int], Any] | None = None,
    chunksize: int | None = None,
) -> list[Result | Failure]:
    """Solves many scenes; a list in input order, a :class:`Failure` in place of a point
    that failed (a bad scene or a solver error does not stop the sweep).

    Without ``executor``, points run on ``threads`` threads (default: the cores) of this
    process with the GIL released. With an ``executor`` (``concurrent.futures``-like:
    ``ProcessPoolExecutor``, ``dask.distributed.Client(...).get_executor()``), points are
    sent in chunks of ``chunksize`` (default: :func:`plan_chunks`, scheduling under 10 % of
    the work), each solved on one thread of a worker.

    ``columns`` (names from :func:`scalar_columns`, e.g. ``["volume"]``) keeps only those
    summary values in each result and computes only what they need (no limit point or error
    estimate unless asked): the fast way to map a design space. ``progress=True`` shows a
    bar (tqdm if installed, else a stderr line); ``callback(done, total)`` is called as
    points finish. Ctrl-C raises ``KeyboardInterrupt`` (pending chunks are cancelled).
    """
    if threads == 0:
        raise ValueError("threads must be at least 1")
    cols = None if columns is None else [str(c) for c in columns]
    if executor is None:
        items = list(scenes)
        cb, bar = _callbacks(progress, callback, len(items), "points", "hmem.sweep")
        try:
            return _hmem._sweep(items, threads, cols, cb)
        finally:
            if bar is not None:
                bar.close()
    return _sweep_executor(list(scenes), executor, cols, progress, callback, chunksize)


def _sweep_executor(
    items: list[Any],
    executor: concurrent.futures.Executor,
    columns: list[str] | None,
    progress: bool,
    callback: Callable[[int, int], Any] | None,
    chunksize: int | None,
) -> list[Result | Failure]:
    if columns is not None:
        known = set(scalar_columns())
        bad = [c for c in columns if c not in known]
        if bad:
            raise ValueError(f"no column {bad[0]!r} (there are {', '.join(scalar_columns())})")
    n = len(items)
    out: list[Result | Failure | None] = [None] * n
    scenes = [_sendable(s) for s in items]
    todo = []
    for i, s in enumerate(scenes):
        if isinstance(s, BaseException):
            out[i] = Failure(s, i)
        else:
            todo.append(i)
    cb, bar = _callbacks(progress, callback, n, "points", "hmem.sweep")
    done = n - len(todo)
    # Per task: its points, whether the worker times it, and when it was sent.
    futures: dict[concurrent.futures.Future[Any], tuple[list[int], bool, float]] = {}

    def send(chunk: list[int], timed: bool) -> None:
        task = _timed_chunk if timed else _sweep_chunk
        sent = time.perf_counter()
        futures[executor.submit(task, [scenes[i] for i in chunk], columns)] = (chunk, timed, sent)

    try:
        if cb is not None:
            cb(done, n)
        if todo and chunksize is None:
            # The first wave, timed in the workers; when its first chunk is back, its time
            # per point and the client's wait less the worker's time (the round trip of a
            # task) size the rest, which is sent while the first wave still runs.
            workers = _workers(executor)
            wave = _guided(len(todo), workers, 1)[: FIRST_WAVE * workers]
            at = 0
            for size in wave:
                send(todo[at : at + size], timed=True)
                at += size
            todo = todo[at:]
            sizes = []
            if todo:
                done_first, _ = concurrent.futures.wait(futures, return_when=concurrent.futures.FIRST_COMPLETED)
                back = time.perf_counter()
                future = next(iter(done_first))
                worker_s, _ = future.result()
                chunk, _, sent = futures[future]
                waited = back - sent
                sizes = list(plan_chunks(max(waited - worker_s, 0.0), worker_s / len(chunk), len(todo), workers).sizes)
        else:
            size = max(1, chunksize or 1)
            sizes = [min(size, len(todo) - k) for k in range(0, len(todo), size)]
        at = 0
        for size in sizes:
            send(todo[at : at + size], timed=False)
            at += size
        for future in concurrent.futures.as_completed(list(futures)):
            chunk, timed, _ = futures[future]
            got = future.result()
            for i, r in zip(chunk, got[1] if timed else got):
                out[i] = _placed(r, i)
            done += len(chunk)
            if cb is not None:
                cb(done, n)
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()
    return out  # type: ignore[return-value]


def _placed(r: Result | Failure, index: int) -> Result | Failure:
    """A chunk's result at its index in the whole sweep."""
    if isinstance(r, Failure) and r.index != index:
        return Failure(r.error, index)
    return r


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, f"{key}_"))
        elif isinstance(v, list):
            # Zones (wrinkled, slack): their number.
            out[f"{key}_intervals"] = float(len(v))
        elif k != "error_method":
            out[key] = v
    return out


def table(results: Iterable[Result | Failure]) -> dict[str, np.ndarray]:
    """The summaries of ``results`` as a dict of numpy columns (``pandas.DataFrame(...)``).

    Numeric keys (nested ones flattened: ``final_time``, ``stats_accepted``, ...; a list of
    zones such as ``wrinkled`` as its count, ``wrinkled_intervals``) become
    float64 arrays, NaN where a result has no value and for every failure; text keys
    become str arrays. ``status`` is ``ok`` (or a history's ``completed``/``instability``)
    and, for a failure, its error's class name (``AboveLimitPressure``...); ``error`` is the
    failure's message ("" for a result).
    """
    rows = []
    for r in results:
        if r.ok:
            rows.append((_flatten(r.to_dict()), None))
        else:
            rows.append(({}, r.error))
    keys: list[str] = []
    for d, _ in rows:
        for k in d:
            if k not in keys and k != "status":
                keys.append(k)
    out: dict[str, np.ndarray] = {}
    for k in keys:
        values = [d.get(k) for d, _ in rows]
        present = [v for v in values if v is not None]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
            out[k] = np.array([np.nan if v is None else float(v) for v in values], dtype=np.float64)
        else:
            out[k] = np.array(["" if v is None else str(v) for v in values], dtype=str)
    out["status"] = np.array(
        [type(e).__name__ if e is not None else str(d.get("status") or "ok") for d, e in rows],
        dtype=str,
    )
    out["error"] = np.array(["" if e is None else str(e) for _, e in rows], dtype=str)
    return out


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
