"""Timing and reporting for the baseline scripts.

Import this module before numpy or scipy: it asks every numerical library for one
thread (through the usual environment variables, unless they are already set), so
that the CPU time a script reports is the time of one core.

Every figure is the process's CPU time (``time.process_time``: user + system time of
all threads of this process), the median over repeats; wall time is reported beside
it. On a machine shared with other jobs, wall time grows with the load while CPU time
mostly does not, so compare CPU times.

A script prints its measurements as lines ``RESULT {json}``, one per measurement,
so they can be picked out of other output.
"""

import json
import os
import platform
import statistics
import sys
import time
from dataclasses import dataclass
from typing import Any, Callable

THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMBA_NUM_THREADS",
)
for _name in THREAD_VARIABLES:
    os.environ.setdefault(_name, "1")


@dataclass
class Timing:
    """Seconds per call: medians and extremes over the samples, and the last result."""

    cpu: float
    cpu_min: float
    cpu_max: float
    wall: float
    wall_min: float
    wall_max: float
    samples: int
    result: Any


def measure(fn: Callable[[], Any], repeat: int = 5, warmup: int = 1, min_sample: float = 0.0) -> Timing:
    """Times ``fn()``: ``warmup`` untimed calls, then ``repeat`` samples.

    A sample calls ``fn`` once, or, when ``min_sample`` > 0, as many times as it takes
    to fill ``min_sample`` wall seconds, and counts the time per call (so that very short
    calls are not lost in the clock's resolution).
    """
    result = None
    for _ in range(warmup):
        result = fn()
    cpu, wall = [], []
    for _ in range(max(repeat, 1)):
        calls = 0
        c0, w0 = time.process_time(), time.perf_counter()
        while True:
            result = fn()
            calls += 1
            elapsed = time.perf_counter() - w0
            if elapsed >= min_sample:
                break
        cpu.append((time.process_time() - c0) / calls)
        wall.append(elapsed / calls)
    return Timing(
        cpu=statistics.median(cpu),
        cpu_min=min(cpu),
        cpu_max=max(cpu),
        wall=statistics.median(wall),
        wall_min=min(wall),
        wall_max=max(wall),
        samples=len(cpu),
        result=result,
    )


def emit(record: dict) -> None:
    """Prints one ``RESULT {json}`` line, with the interpreter, thread settings and load."""
    record.setdefault("python", platform.python_version())
    record.setdefault("threads", {name: os.environ.get(name) for name in THREAD_VARIABLES[:3]})
    try:
        record.setdefault("loadavg1", os.getloadavg()[0])
    except OSError:
        record.setdefault("loadavg1", None)
    print("RESULT " + json.dumps(record, sort_keys=True), flush=True)


def fail(message: str) -> None:
    """Stops the script with a message on stderr and exit status 2."""
    print(message, file=sys.stderr)
    raise SystemExit(2)
