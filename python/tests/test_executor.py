"""hmem.sweep through concurrent.futures executors: a process pool and a Dask LocalCluster of
two worker processes. Results come back in input order with failures in place, equal to a
sweep on threads; chunks are sized from the measured task round trip and point time.

The overheads and the Dask speedup are measured and printed (`pytest -s` shows them), not
asserted: a shared machine's timings are no test."""

from __future__ import annotations

import concurrent.futures
import json
import time

import pytest

import hmem

from conftest import SCENES


def creep_scenes(n):
    base = json.loads((SCENES / "creep_p10.json").read_text())
    # Distinct points, about the README's 17 ms history each.
    return [dict(base, pressure=0.95 + 0.1 * i / n) for i in range(n)]


def equilibria(n):
    return [{"pressure": 0.05 + 1.7 * i / n, "tolerance": 1e-6} for i in range(n)]


def dicts(results):
    return [r.to_dict() if r.ok else (type(r.error).__name__, r.index) for r in results]


@pytest.fixture(scope="module")
def pool():
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as ex:
        yield ex


def test_a_process_pool_gives_the_thread_sweep(pool):
    scenes = equilibria(30) + [{"pressure": 5.0}, {"pressure": 0.5, "bogus": 1}] + creep_scenes(3)
    want = hmem.sweep(scenes)
    got = hmem.sweep(scenes, executor=pool)
    assert dicts(got) == dicts(want)
    assert [type(r) for r in got] == [type(r) for r in want]
    assert got[31].error.path == "bogus" and got[30].error.limit_pressure == want[30].error.limit_pressure
    # Every chunk size gives the same list, columns too.
    for chunksize in (1, 7, 100):
        assert dicts(hmem.sweep(scenes, executor=pool, chunksize=chunksize)) == dicts(want)
    fast = hmem.sweep(scenes, executor=pool, columns=["volume"])
    assert dicts(fast) == dicts(hmem.sweep(scenes, columns=["volume"]))


def test_progress_through_an_executor(pool):
    calls = []
    hmem.sweep(equilibria(20), executor=pool, chunksize=5, callback=lambda d, t: calls.append((d, t)))
    assert calls[0] == (0, 20) and calls[-1] == (20, 20)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


def best_of(repeats, run):
    """The least wall time of `repeats` runs (a shared machine's noise only adds)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return min(times)


@pytest.mark.parametrize(
    "overhead_s, point_s, n, workers",
    [(5e-4, 4e-5, 2000, 2), (5e-4, 1.7e-2, 200, 2), (3e-3, 4e-5, 2000, 8), (1e-3, 1e-3, 7, 3), (1e-2, 1e-5, 50, 2), (0.0, 1e-3, 1, 1)],
)
def test_the_guided_plan_keeps_every_chunk_within_the_budget(overhead_s, point_s, n, workers):
    plan = hmem.plan_chunks(overhead_s, point_s, n, workers)
    sizes = plan.sizes
    assert sum(sizes) == n and all(s >= 1 for s in sizes)
    # The least chunk is the smallest that keeps the budget (exactly, not a timing).
    assert overhead_s <= hmem.OVERHEAD_BUDGET * (overhead_s + plan.least * point_s) * (1 + 1e-12)
    assert plan.least == 1 or overhead_s > hmem.OVERHEAD_BUDGET * (overhead_s + (plan.least - 1) * point_s)
    if plan.capped:
        # Too few points for the budget: one chunk per worker.
        assert len(sizes) == min(n, workers) and max(sizes) - min(sizes) <= max(sizes) // 2 + 1
    else:
        assert all(s >= plan.least for s in sizes) and plan.overhead_share <= hmem.OVERHEAD_BUDGET + 1e-12
        # Guided: never more than 1/(GUIDE x workers) of what is left (or the least chunk),
        # so the chunks do not grow and the last ones are short.
        left = n
        for s in sizes[:-1]:
            assert s <= max(plan.least, -(-left // (hmem.GUIDE * workers)))
            left -= s
        assert list(sizes[:-1]) == sorted(sizes[:-1], reverse=True)


@pytest.mark.parametrize(
    "kind, scenes, columns, repeats",
    [
        ("equilibria (about 30 us)", equilibria(2000), ["volume"], 7),
        ("histories (about 17 ms)", creep_scenes(60), None, 1),
    ],
)
def test_the_scheduling_overhead_is_measured(pool, kind, scenes, columns, repeats):
    """Prints the executor sweep against a serial sweep and against the least scheduling
    there is, one chunk per worker sized by hand: the sweep's own scheduling shows apart
    from the machine's parallel efficiency. The best of `repeats` runs each (a 50 ms sweep
    varies by half from run to run on a shared machine)."""
    hmem.sweep(scenes[:4], executor=pool, chunksize=1, columns=columns)  # warm the workers
    half = len(scenes) // 2
    serial = best_of(repeats, lambda: hmem.sweep(scenes, threads=1, columns=columns))
    parallel = best_of(repeats, lambda: hmem.sweep(scenes, executor=pool, columns=columns))
    least = best_of(repeats, lambda: hmem.sweep(scenes, executor=pool, columns=columns, chunksize=half))
    bare = best_of(
        repeats, lambda: list(pool.map(hmem._sweep_chunk, [scenes[:half], scenes[half:]], [columns] * 2))
    )
    print(
        f"\n{kind}: serial {serial:.3f} s, 2-process pool {parallel:.3f} s "
        f"(non-solving share {1 - serial / (2 * parallel):.1%}); one chunk per worker "
        f"{least:.3f} s: the sweep's scheduling {parallel / least - 1:.1%} more; the bare "
        f"chunks without the sweep's bookkeeping {bare:.3f} s (best of {repeats})"
    )


def test_a_dask_local_cluster_of_two_workers():
    distributed = pytest.importorskip("dask.distributed")
    scenes = creep_scenes(200)
    want = dicts(hmem.sweep(scenes, columns=["instability_time", "final_pole_height"]))
    times = {}
    for workers in (1, 2):
        with distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, distributed.Client(cluster) as client:
            executor = client.get_executor()
            # Warm the workers (imports) before timing.
            hmem.sweep(scenes[:4], executor=executor, chunksize=1)
            t0 = time.perf_counter()
            got = hmem.sweep(scenes, executor=executor, columns=["instability_time", "final_pole_height"])
            times[workers] = time.perf_counter() - t0
            assert dicts(got) == want
    print(
        f"\nDask LocalCluster, 200 histories: 1 worker {times[1]:.2f} s, 2 workers "
        f"{times[2]:.2f} s, speedup {times[1] / times[2]:.2f}x"
    )
