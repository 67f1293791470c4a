"""The Python call overhead of `Equations.simulate` on the series RLC: the
wall time of the call from Python beside the time spent inside Rust for it
(`Trajectory.timings["total"]`, measured by the bindings around the Rust
simulation), and their difference, which is what the boundary costs:
argument conversion, releasing and retaking the interpreter lock, wrapping the
result. Reading the result as numpy arrays is timed separately.

    python python/bench/simulate_overhead.py [REPEATS]
"""

import pathlib
import statistics
import sys
import time

import bondkit

MODEL = pathlib.Path(__file__).resolve().parents[2] / "examples" / "models" / "series-rlc.ron"


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    eq = bondkit.load(MODEL).derive()
    for _ in range(20):  # warm up: caches, allocator, the first compilation
        eq.simulate(0.05)
    python, rust, reading = [], [], []
    for _ in range(repeats):
        start = time.perf_counter()
        run = eq.simulate(0.05)
        python.append(time.perf_counter() - start)
        rust.append(run.timings["total"])
        start = time.perf_counter()
        run.t, run.state("q_capacitor"), run.state("p_inductor")
        reading.append(time.perf_counter() - start)
    overhead = [p - r for p, r in zip(python, rust)]
    us = 1e6
    steps = run.stats["steps"]
    print(f"series RLC, t_end 0.05 s: {steps} steps, {len(run)} output times; {repeats} calls")
    print(f"  simulate from Python   median {statistics.median(python) * us:8.1f} us")
    print(f"  inside Rust            median {statistics.median(rust) * us:8.1f} us")
    print(
        f"  overhead (difference)  median {statistics.median(overhead) * us:8.1f} us"
        f"  (min {min(overhead) * us:.1f}, max {max(overhead) * us:.1f})"
    )
    print(f"  reading t and two states as numpy: median {statistics.median(reading) * us:.1f} us")


if __name__ == "__main__":
    main()
