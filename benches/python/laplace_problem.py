"""The harmonic-potential problem of the potential-field benchmark.

This is the problem `crates/formation/benches/laplace.rs` solves in Rust; both sides
must define it identically (same nodes, same fixed values, same start).

Grid: n x n nodes on the unit square, node (i, j) at (i*h, j*h) with h = 1/(n - 1);
index i runs along x.

Fixed (Dirichlet) nodes, closed sets (a node on a boundary belongs to it):
  - every border node, u = 1;
  - the rectangle 0.30 <= x <= 0.40, 0.15 <= y <= 0.70, u = 1;
  - the disc of radius 0.10 about (0.65, 0.60), u = 1;
  - the goal: the disc of radius 0.02 about (0.85, 0.20) and, so that it is never
    empty, the node nearest to (0.85, 0.20), u = 0.
Every other node is free and starts at u = 1.

At a free node the discrete equation (the 5-point Laplacian) is
u = mean of the four neighbours. The scaled residual there is
r = mean(neighbours) - u, the change one Gauss-Seidel update would make; a solve has
converged when max |r| over the free nodes is below the tolerance (1e-6).
"""

import numpy as np

TOLERANCE = 1e-6


def make_problem(n):
    """Initial grid ``u`` (n x n) and the boolean mask ``free`` of the unknowns."""
    if n < 5:
        raise ValueError("the grid needs at least 5 x 5 nodes")
    h = 1.0 / (n - 1)
    coord = np.arange(n) * h
    x, y = np.meshgrid(coord, coord, indexing="ij")
    fixed = np.zeros((n, n), dtype=bool)
    fixed[[0, -1], :] = True
    fixed[:, [0, -1]] = True
    fixed |= (x >= 0.30) & (x <= 0.40) & (y >= 0.15) & (y <= 0.70)
    fixed |= (x - 0.65) ** 2 + (y - 0.60) ** 2 <= 0.10**2
    goal = (x - 0.85) ** 2 + (y - 0.20) ** 2 <= 0.02**2
    # Nearest node, halves rounded up (as Rust's f64::round does for positive values).
    goal[int(np.floor(0.85 / h + 0.5)), int(np.floor(0.20 / h + 0.5))] = True
    fixed |= goal
    u = np.ones((n, n))
    u[goal] = 0.0
    return u, ~fixed


def residual(u, free):
    """The scaled residual mean(neighbours) - u at every node (zero on fixed nodes)."""
    r = np.zeros_like(u)
    r[1:-1, 1:-1] = 0.25 * (u[:-2, 1:-1] + u[2:, 1:-1] + u[1:-1, :-2] + u[1:-1, 2:]) - u[1:-1, 1:-1]
    r[~free] = 0.0
    return r


def max_residual(u, free):
    """Largest |mean(neighbours) - u| over the free nodes."""
    return float(np.abs(residual(u, free)).max())


def optimal_omega(n):
    """The SOR factor that is optimal for the Dirichlet square: 2 / (1 + sin(pi h))."""
    return 2.0 / (1.0 + np.sin(np.pi / (n - 1)))


def linear_system(n):
    """The free nodes' equations as a sparse system ``A x = b``.

    Row k is node ``index[k]`` (flat, row-major): 4 on the diagonal, -1 for each free
    neighbour, and the values of the fixed neighbours moved into ``b``. ``A`` is
    symmetric positive definite, and |b - A x| / 4 is the scaled residual.
    Returns (A as CSR, b, index, u, free).
    """
    import scipy.sparse as sparse

    u, free = make_problem(n)
    flat_u, flat_free = u.ravel(), free.ravel()
    index = np.flatnonzero(flat_free)
    unknowns = index.size
    number = np.full(n * n, -1, dtype=np.int64)
    number[index] = np.arange(unknowns)
    rows = [np.arange(unknowns)]
    cols = [np.arange(unknowns)]
    vals = [np.full(unknowns, 4.0)]
    b = np.zeros(unknowns)
    # Free nodes are never on the border, so each of their four neighbours exists.
    for step in (-n, n, -1, 1):
        neighbour = index + step
        is_free = flat_free[neighbour]
        rows.append(np.flatnonzero(is_free))
        cols.append(number[neighbour[is_free]])
        vals.append(np.full(int(is_free.sum()), -1.0))
        b[~is_free] += flat_u[neighbour[~is_free]]
    A = sparse.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(unknowns, unknowns)
    )
    return A, b, index, u, free


def scatter(x, index, u):
    """The grid ``u`` with the free nodes set to ``x``."""
    out = u.copy()
    out.ravel()[index] = x
    return out
