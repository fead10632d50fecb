"""Poisson disk sampling: dart throwing with a minimum distance, never an endless loop.

2-D: a maximal fill (Ebeida-style): a grid of cells with diagonal < r (one point per cell),
darts thrown per cell in 9 independent phase groups, then the uncovered parts of empty cells
are split into quarters level by level (squares wholly inside a disk are dropped) until
none is left. scipy's PoissonDisk is not maximal and ~25x slower; no library does this.
d-D (d >= 3): dart throwing in batches against a KD-tree, stopped after a stated number of
consecutive rejected darts.
"""

from __future__ import annotations

import math

import numpy as np

MEMORY_LIMIT_BYTES = 2 * 1024**3
MAX_SUBDIVISION_LEVELS = 40
DART_ROUNDS = 3


def hexagonal_distance(n: int) -> float:
    """d_hex = sqrt(2 / (sqrt(3) N)): the spacing of N points in hexagonal packing of the unit square."""
    return math.sqrt(2.0 / (math.sqrt(3.0) * n))


def default_radius(n: int, dim: int) -> float:
    """A radius at which a maximal set holds comfortably more than n points (rho = 0.7 in 2-D)."""
    if dim == 2:
        return 0.7 * hexagonal_distance(n)
    return 0.6 * packing_radius(n, dim)


def _ball_volume(dim: int, radius: float) -> float:
    return math.pi ** (dim / 2) / math.gamma(dim / 2 + 1) * radius**dim


def packing_radius(n: int, dim: int) -> float:
    """Radius r for which n disjoint balls of radius r/2 fill the unit cube's volume."""
    return 2.0 * (1.0 / (n * _ball_volume(dim, 1.0))) ** (1.0 / dim)


def max_points_bound(radius: float, dim: int, toroidal: bool) -> int:
    """Upper bound on how many points at mutual distance >= radius fit (disjoint r/2 balls)."""
    side = 1.0 if toroidal else 1.0 + radius
    return max(1, int(side**dim / _ball_volume(dim, radius / 2.0)))


def check_memory(radius: float, dim: int) -> None:
    expected = 1.0 / _ball_volume(dim, radius / 2.0)  # bound on the point count of a maximal fill
    if dim == 2:
        cells = (math.sqrt(2.0) / radius + 3) ** 2
        need = cells * 8 * 8 + expected * 2 * 8 * 4
    else:
        need = expected * dim * 8 * 6
    if need > MEMORY_LIMIT_BYTES:
        raise ValueError(
            f"radius: {radius:g} in {dim}-D would need about {need / 1024**3:.1f} GiB "
            f"(up to {expected:.3g} points); the limit is {MEMORY_LIMIT_BYTES / 1024**3:.0f} GiB, "
            f"so use a larger radius"
        )


def poisson_disk(n, dim, rng, radius=None, toroidal=True):
    if radius is None:
        if n is None:
            raise ValueError("radius: required when n is omitted (maximal fill)")
        radius = default_radius(n, dim)
    if radius <= 0:
        raise ValueError(f"radius: must be > 0, got {radius}")
    bound = max_points_bound(radius, dim, toroidal)
    if n is not None and n > bound:
        raise ValueError(f"radius: {radius:g} lets at most {bound} points fit in {dim}-D; "
                         f"ask for n <= {bound} or a smaller radius")
    check_memory(radius, dim)
    if dim == 2:
        points = _maximal_2d(radius, rng, toroidal)
    else:
        points = _dart_throwing(n, dim, radius, rng, toroidal)
    if n is None:
        return points
    if len(points) < n:
        raise ValueError(f"radius: {radius:g} fit only {len(points)} points in {dim}-D "
                         f"(maximal fill); ask for n <= {len(points)} or a smaller radius")
    return points[:n]


def _wrap(d: np.ndarray, toroidal: bool) -> np.ndarray:
    return d - np.round(d) if toroidal else d


_OFFSETS = np.array([(di, dj) for di in range(-2, 3) for dj in range(-2, 3)])


class _Grid:
    """Cells of side 1/G < r/sqrt(2): each holds at most one point (NaN when empty).

    The arrays carry a 2-cell NaN border so that the 5x5 neighbourhood of any cell is one
    gather; on the torus the neighbour indices wrap instead.
    """

    def __init__(self, radius: float, toroidal: bool):
        g = int(math.floor(math.sqrt(2.0) / radius)) + 1
        if toroidal:
            g = max(3, 3 * math.ceil(g / 3))  # phase groups stay 3 cells apart across the seam
        self.g, self.cell, self.r, self.toroidal = g, 1.0 / g, radius, toroidal
        self.px = np.full((g + 4, g + 4), np.nan)
        self.py = np.full((g + 4, g + 4), np.nan)
        self.order: list[np.ndarray] = []

    def empty(self, ci, cj) -> np.ndarray:
        return np.isnan(self.px[ci + 2, cj + 2])

    def neighbours(self, ci: np.ndarray, cj: np.ndarray):
        """(px, py) of the points in the 5x5 neighbour cells, each (M, 25), NaN where none."""
        stride = self.g + 4
        if self.toroidal:
            ni = (ci[:, None] + _OFFSETS[None, :, 0]) % self.g
            nj = (cj[:, None] + _OFFSETS[None, :, 1]) % self.g
            flat = (ni + 2) * stride + (nj + 2)
        else:
            flat = ((ci + 2) * stride + (cj + 2))[:, None] + (_OFFSETS[:, 0] * stride + _OFFSETS[:, 1])[None, :]
        return self.px.ravel().take(flat), self.py.ravel().take(flat)

    def conflicts(self, ci, cj, x, y) -> np.ndarray:
        px, py = self.neighbours(ci, cj)
        dx, dy = _wrap(x[:, None] - px, self.toroidal), _wrap(y[:, None] - py, self.toroidal)
        return (dx * dx + dy * dy < self.r * self.r).any(axis=1)  # NaN compares False

    def covered(self, ci, cj, x0, y0, size) -> np.ndarray:
        """Squares [x0, x0+size) x [y0, y0+size) lying wholly inside one existing disk."""
        half = size / 2.0
        px, py = self.neighbours(ci, cj)
        # Farthest corner from each neighbour point, computed in place (these arrays are the hot path).
        fx = np.subtract((x0 + half)[:, None], px, out=px)
        fy = np.subtract((y0 + half)[:, None], py, out=py)
        if self.toroidal:
            fx -= np.round(fx)
            fy -= np.round(fy)
        np.abs(fx, out=fx)
        np.abs(fy, out=fy)
        fx += half
        fy += half
        np.multiply(fx, fx, out=fx)
        np.multiply(fy, fy, out=fy)
        fx += fy
        return (fx < self.r * self.r).any(axis=1)

    def throw(self, ci, cj, x, y, rng) -> np.ndarray:
        """Accept darts (one per distinct cell) group by group; return the accepted mask."""
        accepted = np.zeros(x.shape, dtype=bool)
        for a in range(3):
            for b in range(3):
                sel = np.flatnonzero((ci % 3 == a) & (cj % 3 == b))
                if sel.size == 0:
                    continue
                ok = ~self.conflicts(ci[sel], cj[sel], x[sel], y[sel])
                take = rng.permutation(sel[ok])
                self.px[ci[take] + 2, cj[take] + 2] = x[take]
                self.py[ci[take] + 2, cj[take] + 2] = y[take]
                self.order.append(np.stack([x[take], y[take]], axis=1))
                accepted[take] = True
        return accepted


def _maximal_2d(radius: float, rng: np.random.Generator, toroidal: bool) -> np.ndarray:
    grid = _Grid(radius, toroidal)
    g, c = grid.g, grid.cell
    ci, cj = [a.ravel() for a in np.indices((g, g))]
    for _ in range(DART_ROUNDS):
        u = rng.random((2, ci.size))
        accepted = grid.throw(ci, cj, (ci + u[0]) * c, (cj + u[1]) * c, rng)
        ci, cj = ci[~accepted], cj[~accepted]
        still_open = ~grid.covered(ci, cj, ci * c, cj * c, c)  # a covered cell can never take a point
        ci, cj = ci[still_open], cj[still_open]
    # Fragments of still-open cells: (cell i, cell j, x0, y0) at a common size per level.
    x0, y0, size = ci * c, cj * c, c
    for _ in range(MAX_SUBDIVISION_LEVELS):
        if ci.size == 0:
            break
        size /= 2.0
        ci, cj = np.repeat(ci, 4), np.repeat(cj, 4)
        x0 = np.repeat(x0, 4) + np.tile([0.0, size, 0.0, size], x0.size)
        y0 = np.repeat(y0, 4) + np.tile([0.0, 0.0, size, size], y0.size)
        if not toroidal:
            inside = (x0 < 1.0) & (y0 < 1.0)
            ci, cj, x0, y0 = ci[inside], cj[inside], x0[inside], y0[inside]
        keep = grid.empty(ci, cj) & ~grid.covered(ci, cj, x0, y0, size)
        ci, cj, x0, y0 = ci[keep], cj[keep], x0[keep], y0[keep]
        if ci.size == 0:
            break
        # One dart per cell, in a fragment chosen uniformly (all fragments have equal area).
        pick = rng.permutation(ci.size)
        cell_id = ci[pick] * g + cj[pick]
        _, first = np.unique(cell_id, return_index=True)
        chosen = pick[first]
        u = rng.random((2, chosen.size))
        xs = np.minimum(x0[chosen] + u[0] * size, 1.0 - 1e-16) if not toroidal else x0[chosen] + u[0] * size
        ys = np.minimum(y0[chosen] + u[1] * size, 1.0 - 1e-16) if not toroidal else y0[chosen] + u[1] * size
        grid.throw(ci[chosen], cj[chosen], xs, ys, rng)
        filled = ~grid.empty(ci, cj)
        ci, cj, x0, y0 = ci[~filled], cj[~filled], x0[~filled], y0[~filled]
    points = np.concatenate(grid.order) if grid.order else np.zeros((0, 2))
    return np.mod(points, 1.0)


def dart_failure_limit(n: int | None) -> int:
    """Consecutive rejected darts after which d-D dart throwing stops (stated, bounded)."""
    return 20_000 + 200 * (n or 0)


def _dart_throwing(n, dim, radius, rng, toroidal):
    from scipy.spatial import cKDTree

    limit = dart_failure_limit(n)
    accepted = np.zeros((0, dim))
    failures = 0
    batch = 256
    while (n is None or len(accepted) < n) and failures < limit:
        cand = rng.random((batch, dim))
        if len(accepted):
            tree = cKDTree(accepted, boxsize=1.0 if toroidal else None)
            dist, _ = tree.query(cand, k=1, distance_upper_bound=radius)
            cand = cand[dist >= radius]
        kept = []
        if len(cand):
            pairs = cKDTree(cand, boxsize=1.0 if toroidal else None).query_pairs(radius, output_type="ndarray")
            blocked = np.zeros(len(cand), dtype=bool)
            partners = [[] for _ in range(len(cand))]
            for i, j in pairs:
                partners[max(i, j)].append(min(i, j))
            for i in range(len(cand)):
                if not any(not blocked[j] for j in partners[i]):
                    kept.append(i)
                else:
                    blocked[i] = True
        failures = failures + batch if not kept else failures + batch - len(kept)
        if kept:
            failures = 0
            accepted = np.concatenate([accepted, cand[kept]])
    return accepted
