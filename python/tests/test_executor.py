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


def measured_overhead(executor, scenes, columns=None):
    """The share of an executor sweep's time that is not solving: (t_executor x workers -
    t_serial) / (t_executor x workers), with the serial time on one thread here."""
    t0 = time.perf_counter()
    hmem.sweep(scenes, threads=1, columns=columns)
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    hmem.sweep(scenes, executor=executor, columns=columns)
    parallel = time.perf_counter() - t0
    return serial, parallel


@pytest.mark.parametrize(
    "kind, scenes, columns",
    [("equilibria (about 40 us)", equilibria(2000), ["volume"]), ("histories (about 17 ms)", creep_scenes(60), None)],
)
def test_chunks_keep_the_planned_overhead_under_a_tenth(pool, kind, scenes, columns):
    t0 = time.perf_counter()
    hmem.sweep(scenes[:20], threads=1, columns=columns)
    point_s = (time.perf_counter() - t0) / 20
    plan = hmem.plan_chunks(pool, point_s, len(scenes), workers=2)
    # The planned share is what the sizing promises, exactly (not a timing).
    share = -(-len(scenes) // 2)
    balanced = -(-len(scenes) // (2 * hmem.TASKS_PER_WORKER))
    if not plan.capped:
        assert plan.overhead_share <= hmem.OVERHEAD_BUDGET + 1e-12
    # The least chunk that keeps both the budget and the balance, within a worker's share.
    assert plan.chunksize <= share
    assert plan.chunksize == share or plan.chunksize >= balanced
    smaller = plan.chunksize - 1
    assert smaller == 0 or smaller < balanced or smaller * point_s * hmem.OVERHEAD_BUDGET < plan.overhead_s * (1 - hmem.OVERHEAD_BUDGET)
    serial, parallel = measured_overhead(pool, scenes, columns)
    with_chunks = 1 - serial / (2 * parallel)
    # The least scheduling there is: one chunk per worker, sized by hand. Against it the
    # sweep's own scheduling shows apart from the machine's parallel efficiency.
    half = len(scenes) // 2
    t0 = time.perf_counter()
    list(pool.map(hmem._sweep_chunk, [scenes[:half], scenes[half:]], [columns] * 2))
    least = time.perf_counter() - t0
    print(
        f"\n{kind}: round trip {plan.overhead_s * 1e3:.2f} ms, point {point_s * 1e3:.3f} ms, "
        f"chunks of {plan.chunksize} -> planned overhead {plan.overhead_share:.1%}; "
        f"serial {serial:.3f} s, 2-process pool {parallel:.3f} s "
        f"(non-solving share {with_chunks:.1%}; one chunk per worker {least:.3f} s, "
        f"the sweep's scheduling {parallel / least - 1:.1%} more)"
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
