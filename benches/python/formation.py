"""The formation network baseline: its right-hand side and a 20 s scipy run.

usage:
  python formation.py rhs N [--impl numpy|numba|python] [--repeat R]
  python formation.py ivp N [RK45|DOP853] [--impl ...] [--t-end 20] [--rtol 1e-6] [--atol 1e-8]
  python formation.py check

The network (``build``): N planar point masses of m = 1.5 kg. For N = 6 it is the
paper-sized triangle of rows 3, 2, 1 (9 links); for any other N a strip of
equilateral triangles, robot i linked to i + 1 and i + 2 (2N - 3 links). Every
link is a spring-damper k = 200 N/m, b = 20 N*s/m of rest length 2 m acting on both
ends; every robot has friction 1 N*s/m. Three discs of radius 0.5 m lie 1.5 m below
the lowest robot (at 20 %, 50 % and 80 % of the formation's width) and push with
max(1/s^3 - 0.125, 0) N, s the distance to the disc's surface (so the push ends at
s = 2 m). Robot 0 is pulled towards a goal 20 m to its right with 10 N (less within
1 m of it). The robots start at rest, every link at its rest length, then moved by a
seeded normal perturbation of standard deviation 0.3 m.

State layout: y = [x (N), y (N), vx (N), vy (N)].

rhs    times one evaluation at the initial state (median of --repeat samples of at
       least 0.2 s each) and prints cpu_s_per_eval and cpu_ns_per_agent.
ivp    integrates 20 s with scipy's solve_ivp (RK45 at rtol 1e-6, atol 1e-8 by
       default; median of 3 runs for N > 100, else of --repeat) and prints the CPU
       time, the solver's counts, the leader's final position and the largest final
       |l - l0| over the links.
check  evaluates the three implementations at a random state for N = 6 and
       N = 1000 and prints their largest difference from the plain-Python one.
"""

import argparse
import math
import statistics
import time

from bench_util import emit, fail, measure

import numpy as np

MASS = 1.5
K_LINK, B_LINK, REST = 200.0, 20.0, 2.0
FRICTION = 1.0
K_OBST, CUTOFF_FORCE = 1.0, 0.125
GOAL_FORCE = 10.0
ROW = math.sqrt(3.0)  # height of an equilateral triangle of side 2


def build(n, seed=0):
    """The network of N robots: (y0, links (L x 2 int), discs (3 x [cx, cy, r]), goal)."""
    if n < 3:
        fail("the network needs at least 3 robots")
    if n == 6:
        pos = np.array([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [1.0, ROW], [3.0, ROW], [2.0, 2 * ROW]])
        links = [(0, 1), (1, 2), (3, 4), (0, 3), (1, 3), (1, 4), (2, 4), (3, 5), (4, 5)]
    else:
        i = np.arange(n, dtype=float)
        pos = np.column_stack([i, ROW * (np.arange(n) % 2)])
        links = [(a, a + 1) for a in range(n - 1)] + [(a, a + 2) for a in range(n - 2)]
    pos = pos + np.random.default_rng(seed).normal(0.0, 0.3, size=pos.shape)
    left, right = pos[:, 0].min(), pos[:, 0].max()
    radius = 0.5
    below = pos[:, 1].min() - 1.5 - radius
    discs = np.array([[left + share * (right - left), below, radius] for share in (0.2, 0.5, 0.8)])
    goal = pos[0] + np.array([20.0, 0.0])
    y0 = np.concatenate([pos[:, 0], pos[:, 1], np.zeros(n), np.zeros(n)])
    return y0, np.array(links, dtype=np.int64), discs, goal


def rhs_numpy(n, links, discs, goal):
    """Vectorised right-hand side: whole-array operations, forces gathered by bincount."""
    a, b = links[:, 0].copy(), links[:, 1].copy()
    obstacles = [tuple(float(v) for v in d) for d in discs]
    gx, gy = float(goal[0]), float(goal[1])

    def rhs(_t, y):
        x, yy, vx, vy = y[:n], y[n : 2 * n], y[2 * n : 3 * n], y[3 * n :]
        dx, dy = x[b] - x[a], yy[b] - yy[a]
        length = np.sqrt(dx * dx + dy * dy)
        ux, uy = dx / length, dy / length
        tension = K_LINK * (length - REST) + B_LINK * ((vx[b] - vx[a]) * ux + (vy[b] - vy[a]) * uy)
        tx, ty = tension * ux, tension * uy
        fx = np.bincount(a, tx, n) - np.bincount(b, tx, n) - FRICTION * vx
        fy = np.bincount(a, ty, n) - np.bincount(b, ty, n) - FRICTION * vy
        for cx, cy, cr in obstacles:  # three discs: a loop of whole-array steps
            rx, ry = x - cx, yy - cy
            dist = np.sqrt(rx * rx + ry * ry)
            gap = dist - cr
            push = np.maximum(K_OBST / (gap * gap * gap) - CUTOFF_FORCE, 0.0) / dist
            fx += push * rx
            fy += push * ry
        ex, ey = gx - x[0], gy - yy[0]
        pull = GOAL_FORCE / max(math.hypot(ex, ey), 1.0)
        fx[0] += pull * ex
        fy[0] += pull * ey
        return np.concatenate([vx, vy, fx / MASS, fy / MASS])

    return rhs


def rhs_python(n, links, discs, goal):
    """Plain-Python loops: the reference the other two are checked against."""
    pairs = [(int(a), int(b)) for a, b in links]
    obstacles = [tuple(float(v) for v in d) for d in discs]
    gx, gy = float(goal[0]), float(goal[1])

    def rhs(_t, y):
        s = list(map(float, y))
        x, yy, vx, vy = s[:n], s[n : 2 * n], s[2 * n : 3 * n], s[3 * n :]
        fx = [-FRICTION * v for v in vx]
        fy = [-FRICTION * v for v in vy]
        for a, b in pairs:
            dx, dy = x[b] - x[a], yy[b] - yy[a]
            length = math.hypot(dx, dy)
            ux, uy = dx / length, dy / length
            tension = K_LINK * (length - REST) + B_LINK * ((vx[b] - vx[a]) * ux + (vy[b] - vy[a]) * uy)
            fx[a] += tension * ux
            fy[a] += tension * uy
            fx[b] -= tension * ux
            fy[b] -= tension * uy
        for i in range(n):
            for cx, cy, cr in obstacles:
                rx, ry = x[i] - cx, yy[i] - cy
                dist = math.hypot(rx, ry)
                push = K_OBST / (dist - cr) ** 3 - CUTOFF_FORCE
                if push > 0.0:
                    fx[i] += push * rx / dist
                    fy[i] += push * ry / dist
        ex, ey = gx - x[0], gy - yy[0]
        pull = GOAL_FORCE / max(math.hypot(ex, ey), 1.0)
        fx[0] += pull * ex
        fy[0] += pull * ey
        return np.array(vx + vy + [f / MASS for f in fx] + [f / MASS for f in fy])

    return rhs


def rhs_numba(n, links, discs, goal):
    """The same loops compiled by numba: the stand-in for a hand-written compiled loop."""
    import numba

    # error_model="numpy": a division by zero gives inf or nan, as in C or Rust, instead
    # of the test and exception Python semantics would add to every division.
    @numba.njit(cache=True, error_model="numpy")
    def kernel(y, a, b, discs, goal):
        n = y.shape[0] // 4
        x, yy, vx, vy = y[:n], y[n : 2 * n], y[2 * n : 3 * n], y[3 * n :]
        out = np.empty(4 * n)
        fx, fy = out[2 * n : 3 * n], out[3 * n :]  # views: forces first, then / m
        for i in range(n):
            out[i] = vx[i]
            out[n + i] = vy[i]
            sx = -FRICTION * vx[i]
            sy = -FRICTION * vy[i]
            for k in range(discs.shape[0]):
                rx = x[i] - discs[k, 0]
                ry = yy[i] - discs[k, 1]
                dist = math.sqrt(rx * rx + ry * ry)
                gap = dist - discs[k, 2]
                push = K_OBST / (gap * gap * gap) - CUTOFF_FORCE
                if push > 0.0:
                    sx += push * rx / dist
                    sy += push * ry / dist
            fx[i] = sx
            fy[i] = sy
        for e in range(a.shape[0]):
            p, q = a[e], b[e]
            dx = x[q] - x[p]
            dy = yy[q] - yy[p]
            length = math.sqrt(dx * dx + dy * dy)
            inv = 1.0 / length  # one division, not two
            ux = dx * inv
            uy = dy * inv
            tension = K_LINK * (length - REST) + B_LINK * ((vx[q] - vx[p]) * ux + (vy[q] - vy[p]) * uy)
            fx[p] += tension * ux
            fy[p] += tension * uy
            fx[q] -= tension * ux
            fy[q] -= tension * uy
        ex = goal[0] - x[0]
        ey = goal[1] - yy[0]
        pull = GOAL_FORCE / max(math.sqrt(ex * ex + ey * ey), 1.0)
        fx[0] += pull * ex
        fy[0] += pull * ey
        inv_mass = 1.0 / MASS
        for i in range(n):
            fx[i] *= inv_mass
            fy[i] *= inv_mass
        return out

    a, b = links[:, 0].copy(), links[:, 1].copy()
    discs = np.ascontiguousarray(discs)
    goal = np.ascontiguousarray(goal, dtype=float)

    def rhs(_t, y):
        return kernel(y, a, b, discs, goal)

    rhs(0.0, np.zeros(4 * n))  # compile now, outside any timing
    return rhs


IMPLEMENTATIONS = {"numpy": rhs_numpy, "numba": rhs_numba, "python": rhs_python}


def largest_stretch(y, n, links):
    x, yy = y[:n], y[n : 2 * n]
    return float(np.abs(np.hypot(x[links[:, 1]] - x[links[:, 0]], yy[links[:, 1]] - yy[links[:, 0]]) - REST).max())


def run_rhs(args):
    n = args.n
    y0, links, discs, goal = build(n)
    rhs = IMPLEMENTATIONS[args.impl](n, links, discs, goal)
    t = measure(lambda: rhs(0.0, y0), repeat=args.repeat, min_sample=0.2)
    emit(
        dict(
            bench="formation_rhs",
            n=n,
            links=len(links),
            impl=args.impl,
            cpu_s_per_eval=t.cpu,
            cpu_s_min=t.cpu_min,
            cpu_s_max=t.cpu_max,
            wall_s_per_eval=t.wall,
            cpu_ns_per_agent=t.cpu / n * 1e9,
            repeat=t.samples,
        )
    )


def run_ivp(args):
    from scipy.integrate import solve_ivp

    n = args.n
    y0, links, discs, goal = build(n)
    rhs = IMPLEMENTATIONS[args.impl](n, links, discs, goal)
    runs = 3 if n > 100 else args.repeat
    cpu, wall = [], []
    for _ in range(runs):
        c0, w0 = time.process_time(), time.perf_counter()
        sol = solve_ivp(rhs, (0.0, args.t_end), y0, method=args.method, rtol=args.rtol, atol=args.atol)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    if sol.status != 0:
        fail(f"solve_ivp failed: {sol.message}")
    per_rhs = measure(lambda: rhs(0.0, y0), repeat=5, min_sample=0.1).cpu
    y_end = sol.y[:, -1]
    cpu_s = statistics.median(cpu)
    emit(
        dict(
            bench="formation_ivp",
            n=n,
            links=len(links),
            method=args.method,
            impl=args.impl,
            t_end=args.t_end,
            rtol=args.rtol,
            atol=args.atol,
            status=int(sol.status),
            cpu_s=cpu_s,
            cpu_s_min=min(cpu),
            cpu_s_max=max(cpu),
            wall_s=statistics.median(wall),
            repeat=runs,
            nfev=int(sol.nfev),
            njev=int(sol.njev),
            nlu=int(sol.nlu),
            steps=int(sol.t.size - 1),
            cpu_s_per_rhs=per_rhs,
            rhs_share_est=sol.nfev * per_rhs / cpu_s,
            final_leader=[float(y_end[0]), float(y_end[n])],
            final_max_stretch=largest_stretch(y_end, n, links),
        )
    )


def run_check(_args):
    for n in (6, 1000):
        y0, links, discs, goal = build(n)
        y = y0 + np.random.default_rng(1).normal(0.0, 0.1, size=y0.shape)
        reference = rhs_python(n, links, discs, goal)(0.0, y)
        scale = float(np.abs(reference).max())
        diff = {
            impl: float(np.abs(IMPLEMENTATIONS[impl](n, links, discs, goal)(0.0, y) - reference).max())
            for impl in ("numpy", "numba")
        }
        emit(dict(bench="formation_check", n=n, links=len(links), largest_value=scale, max_abs_diff_vs_python=diff))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("mode", choices=["rhs", "ivp", "check"])
    parser.add_argument("n", type=int, nargs="?", default=1000, help="number of robots (default 1000)")
    parser.add_argument("method", nargs="?", default="RK45", choices=["RK45", "DOP853"], help="solve_ivp method")
    parser.add_argument("--impl", default="numpy", choices=sorted(IMPLEMENTATIONS))
    parser.add_argument("--repeat", type=int, default=7, help="samples (ivp: runs for N <= 100)")
    parser.add_argument("--t-end", type=float, default=20.0)
    parser.add_argument("--rtol", type=float, default=1e-6)
    parser.add_argument("--atol", type=float, default=1e-8)
    args = parser.parse_args()
    if args.n < 3:
        fail("N must be at least 3")
    {"rhs": run_rhs, "ivp": run_ivp, "check": run_check}[args.mode](args)


if __name__ == "__main__":
    main()
