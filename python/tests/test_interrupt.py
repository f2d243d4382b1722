"""Ctrl-C: SIGINT to a child process stops hmem.run, hmem.sweep and hmem.curve with
KeyboardInterrupt within half a second while the solve runs with the GIL released.

The child's progress callback, called from the solving thread, tells the parent that the
solve is under way and then blocks, so the solve is still running when the signal comes
however fast the solver is."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time

import pytest

CHILD = r"""
import os, sys, time
import hmem

what = sys.argv[1]
creep = {
    "pressure": 0.9,
    "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1.0}]},
    "time": {"end": 40.0},
    "tolerance": 1e-8,
}

def callback(a, b):
    print("started", flush=True)
    time.sleep(3600)

try:
    if what == "run":
        hmem.run(creep, callback=callback)
    elif what == "sweep":
        hmem.sweep([creep] * 4, threads=1, callback=lambda d, t: d > 0 and callback(d, t))
    elif what == "curve":
        hmem.curve({"pressure": 0.5}, points=1000, callback=callback)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
# The solving thread may still be blocked in the callback: leave without waiting for it.
os._exit(0)
"""


def readline(p, timeout):
    ready, _, _ = select.select([p.stdout], [], [], timeout)
    assert ready, "no line from the child in time"
    return p.stdout.readline().strip()


@pytest.mark.parametrize("what", ["run", "sweep", "curve"])
def test_sigint_raises_keyboard_interrupt_within_half_a_second(what):
    p = subprocess.Popen(
        [sys.executable, "-c", CHILD, what], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert readline(p, 120) == "started"
        sent = time.perf_counter()
        os.kill(p.pid, signal.SIGINT)
        line = readline(p, 10)
        latency = time.perf_counter() - sent
        assert line == "interrupted", p.stderr.read()
        assert p.wait(timeout=10) == 0
    finally:
        p.kill()
        p.wait()
    print(f"{what}: KeyboardInterrupt {latency * 1000:.0f} ms after SIGINT")
    assert latency < 0.5
