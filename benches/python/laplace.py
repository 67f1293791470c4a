"""Solvers of the harmonic-potential problem (see laplace_problem.py), timed.

usage: python laplace.py N METHOD [--tol 1e-6] [--stop update|residual] [--repeat R]
                          [--max-cpu S] [--check-error]

METHOD
  spsolve       scipy.sparse.linalg.spsolve on the free nodes' system (SuperLU)
  pyamg-rs      pyamg classical (Ruge-Stueben) AMG, plain V-cycles
  pyamg-sa      pyamg smoothed-aggregation AMG, plain V-cycles
  sor-rb-numba  red-black SOR, omega = 2/(1 + sin(pi h)), compiled by numba
  gs-python     lexicographic Gauss-Seidel in plain Python (the paper's method)

Stop rules, all with the tolerance --tol (1e-6):
  sweeps (sor-rb-numba, gs-python), --stop update (the default): stop after the
      first full sweep in which every node's scaled residual at the moment it is
      updated (for SOR, before the factor omega) is below tol. --stop residual: stop
      after the first sweep after which the residual of every free node is below tol
      (the rule of the Rust benchmark; computed row by row inside the sweep). The
      residual of the final grid is printed either way (max_residual_after). One
      timed run; --max-cpu bounds its CPU seconds, and a run stopped by the bound
      estimates the sweeps still needed from the rate at which the stop value was
      shrinking (est_iters, est_cpu_s).
  AMG: stop after the first V-cycle after which max |b - A x| / 4 < tol. An untimed
      pass counts those cycles, k; the timed passes then run exactly k cycles from the
      same start (no per-cycle check inside the timing). The hierarchy's setup is
      timed apart (setup_cpu_s).
  spsolve: one direct solve (no iterations).
Every method starts from u = 1 on the free nodes. Times are process CPU seconds
(median of --repeat, except the sweeps' single run), wall time beside them.
--check-error compares the result with a direct solve (untimed): the largest
|u - u_direct| and the share of free nodes whose descent direction -grad u is more
than 10 degrees off the direct solution's.
Prints one line 'RESULT {json}'.
"""

import argparse
import math
import time

from bench_util import emit, fail, measure

import numpy as np

from laplace_problem import TOLERANCE, linear_system, make_problem, max_residual, optimal_omega, scatter

SWEEP_METHODS = ("sor-rb-numba", "gs-python")
SYSTEM_METHODS = ("spsolve", "pyamg-rs", "pyamg-sa")


# ----------------------------------------------------------------------------- sweeps
# A sweep function returns the number its stop rule compares with the tolerance:
#   rule "update":   the largest change a node's update made (for SOR, before the
#                    factor omega), i.e. the largest residual a node had when it was
#                    updated;
#   rule "residual": the largest residual over the free nodes after the sweep,
#                    computed row by row as soon as a row and its neighbours are
#                    final (no extra pass over the grid), as the Rust solvers do.


def gs_python(u, free, after):
    """One lexicographic Gauss-Seidel sweep per call, on Python lists."""
    n = u.shape[0]
    values = u.ravel().tolist()
    rows = [[i * n + j for j in range(n) if free[i, j]] for i in range(n)]

    def row_residual(row):
        largest = 0.0
        for k in row:
            r = abs(0.25 * (values[k - n] + values[k + n] + values[k - 1] + values[k + 1]) - values[k])
            if r > largest:
                largest = r
        return largest

    def sweep():
        change_max = residual_max = 0.0
        for i in range(1, n - 1):
            for k in rows[i]:
                change = 0.25 * (values[k - n] + values[k + n] + values[k - 1] + values[k + 1]) - values[k]
                values[k] += change
                if abs(change) > change_max:
                    change_max = abs(change)
            if after and i > 1:  # row i - 1 is final now
                residual_max = max(residual_max, row_residual(rows[i - 1]))
        if not after:
            return change_max
        return max(residual_max, row_residual(rows[n - 2]))

    return sweep, lambda: np.array(values).reshape(n, n)


def sor_rb_numba(u, free, omega, after):
    """One red-black SOR sweep per call (red nodes: i + j even), compiled.

    The rows are visited in a pipeline: red row i, then black row i - 1, then the
    residual of row i - 2, which no later update of this sweep changes. The updates
    are exactly those of a red pass followed by a black pass.
    """
    import numba

    @numba.njit(cache=True)
    def relax(u, free, omega, i, first):
        largest = 0.0
        for j in range(first, u.shape[1] - 1, 2):
            if free[i, j]:
                change = 0.25 * (u[i - 1, j] + u[i + 1, j] + u[i, j - 1] + u[i, j + 1]) - u[i, j]
                u[i, j] += omega * change
                largest = max(largest, abs(change))
        return largest

    @numba.njit(cache=True)
    def residual(u, free, i):
        largest = 0.0
        for j in range(1, u.shape[1] - 1):
            if free[i, j]:
                r = 0.25 * (u[i - 1, j] + u[i + 1, j] + u[i, j - 1] + u[i, j + 1]) - u[i, j]
                largest = max(largest, abs(r))
        return largest

    @numba.njit(cache=True)
    def sweep_kernel(u, free, omega, after):
        last = u.shape[0] - 2
        change = res = 0.0
        for i in range(1, last + 1):
            change = max(change, relax(u, free, omega, i, 2 - i % 2))  # red: i + j even
            if i > 1:
                change = max(change, relax(u, free, omega, i - 1, 1 + (i - 1) % 2))  # black: i + j odd
                if after and i > 2:
                    res = max(res, residual(u, free, i - 2))
        change = max(change, relax(u, free, omega, last, 1 + last % 2))
        if after:
            for i in range(max(last - 1, 1), last + 1):
                res = max(res, residual(u, free, i))
            return res
        return change

    sweep_kernel(u.copy(), free, omega, after)  # compile outside the timing
    return (lambda: sweep_kernel(u, free, omega, after)), (lambda: u)


def run_sweeps(args, n):
    u, free = make_problem(n)
    if args.method == "gs-python":
        omega = 1.0
        sweep, result = gs_python(u, free, args.stop == "residual")
    else:
        omega = float(optimal_omega(n))
        sweep, result = sor_rb_numba(u, free, omega, args.stop == "residual")
    values = []
    converged = False
    c0, w0 = time.process_time(), time.perf_counter()
    while True:
        values.append(sweep())
        if values[-1] < args.tol:
            converged = True
            break
        if len(values) % 16 == 0 and time.process_time() - c0 > args.max_cpu:
            break
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    sweeps = len(values)
    record = dict(
        bench="laplace",
        kind="sweeps",
        n=n,
        method=args.method,
        omega=omega,
        tol=args.tol,
        stop=args.stop,
        unknowns=int(free.sum()),
        converged=converged,
        iters=sweeps,
        cpu_s=cpu,
        wall_s=wall,
        cpu_s_per_sweep=cpu / sweeps,
        cpu_ns_per_node_sweep=cpu / sweeps / (n * n) * 1e9,
        last_stop_value=values[-1],
    )
    if not converged:
        # Asymptotically the stop value shrinks by a constant factor per sweep.
        span = min(sweeps // 4, 2000)
        if span >= 10 and 0.0 < values[-1] < values[-1 - span]:
            rate = (values[-1] / values[-1 - span]) ** (1.0 / span)
            remaining = math.log(args.tol / values[-1]) / math.log(rate)
            record.update(rate_est=rate, est_iters=int(sweeps + remaining))
            record["est_cpu_s"] = record["est_iters"] * record["cpu_s_per_sweep"]
    grid = result()
    record["max_residual_after"] = max_residual(grid, free)
    if args.check_error:
        record.update(compare_with_direct(n, grid))
    emit(record)


# ----------------------------------------------------------------------------- systems
class EnoughCycles(Exception):
    """Raised by the cycle counter once the stop rule holds."""


def run_system(args, n):
    c0 = time.process_time()
    A, b, index, u, free = linear_system(n)
    assemble = time.process_time() - c0
    x0 = np.ones(b.size)

    def scaled_residual(x):
        return float(np.abs(b - A @ x).max() / 4.0)

    record = dict(
        bench="laplace",
        kind="system",
        n=n,
        method=args.method,
        tol=args.tol,
        unknowns=int(b.size),
        nnz=int(A.nnz),
        assemble_cpu_s=assemble,
    )
    if args.method == "spsolve":
        from scipy.sparse.linalg import spsolve

        csc = A.tocsc()
        timing = measure(lambda: spsolve(csc, b), repeat=args.repeat, warmup=0)
        record.update(setup_cpu_s=0.0, iters=0)
    else:
        import pyamg

        c0 = time.process_time()
        if args.method == "pyamg-rs":
            hierarchy = pyamg.ruge_stuben_solver(A)
        else:
            hierarchy = pyamg.smoothed_aggregation_solver(A, symmetry="symmetric")
        record["setup_cpu_s"] = time.process_time() - c0
        record.update(
            levels=len(hierarchy.levels),
            operator_complexity=float(hierarchy.operator_complexity()),
            cycle_complexity=float(hierarchy.cycle_complexity()),
        )
        cycles = 0

        def count(x):
            nonlocal cycles
            cycles += 1
            if scaled_residual(x) < args.tol:
                raise EnoughCycles

        try:
            hierarchy.solve(b, x0=x0.copy(), tol=1e-300, maxiter=10_000, callback=count)
            fail(f"{args.method} did not reach {args.tol} in 10 000 cycles")
        except EnoughCycles:
            pass

        def solve():
            return hierarchy.solve(b, x0=x0.copy(), tol=1e-300, maxiter=cycles)

        timing = measure(solve, repeat=args.repeat, warmup=0)
        record["iters"] = cycles
    x = timing.result
    record.update(
        cpu_s=timing.cpu,
        cpu_s_min=timing.cpu_min,
        cpu_s_max=timing.cpu_max,
        wall_s=timing.wall,
        repeat=timing.samples,
        total_cpu_s=record["setup_cpu_s"] + timing.cpu,
        cpu_ns_per_unknown=timing.cpu / b.size * 1e9,
        max_residual_after=scaled_residual(x),
    )
    if args.check_error:
        record.update(compare_with_direct(n, scatter(x, index, u)))
    emit(record)


# ----------------------------------------------------------------------------- accuracy
def compare_with_direct(n, grid):
    """Largest |u - u_direct| and the share of free nodes whose -grad u is > 10 deg off."""
    from scipy.sparse.linalg import spsolve

    A, b, index, u, free = linear_system(n)
    reference = scatter(spsolve(A.tocsc(), b), index, u)
    gx, gy = np.gradient(grid)
    rx, ry = np.gradient(reference)
    angle = np.degrees(np.abs(np.arctan2(gx * ry - gy * rx, gx * rx + gy * ry)))
    return dict(
        max_abs_error_vs_direct=float(np.abs(grid - reference).max()),
        pct_direction_off_10deg=float(100.0 * (angle[free] > 10.0).mean()),
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("n", type=int, help="nodes per side")
    parser.add_argument("method", choices=SYSTEM_METHODS + SWEEP_METHODS)
    parser.add_argument("--tol", type=float, default=TOLERANCE)
    parser.add_argument(
        "--stop", choices=["update", "residual"], default="update", help="stop rule of the sweeps (see above)"
    )
    parser.add_argument("--repeat", type=int, default=3, help="timed repeats (spsolve, pyamg)")
    parser.add_argument("--max-cpu", type=float, default=120.0, help="CPU budget of a sweep run (s)")
    parser.add_argument("--check-error", action="store_true", help="compare with a direct solve (untimed)")
    args = parser.parse_args()
    if args.n < 5:
        fail("N must be at least 5")
    if args.method in SWEEP_METHODS:
        run_sweeps(args, args.n)
    else:
        run_system(args, args.n)


if __name__ == "__main__":
    main()
