"""Poisson disk sampling: points at mutual distance >= r (torus or plane metric), never an endless loop.

1-D, 2-D and 3-D: a maximal fill after Ebeida et al. 2011 ("Efficient maximal Poisson-disk
sampling"). A grid of cells with diagonal < r holds at most one point per cell. Each round
throws one uniform dart into every active cell, and the darts are taken in a uniformly random
order: a dart is kept when no earlier kept point lies closer than r. The order is random, so no
cell class is favoured (no lattice). The rounds are computed in parallel but give exactly the
sequential result: a dart is kept iff no conflicting dart of higher priority is kept, found by
rounds of local priority maxima (greedy independent set). Then the uncovered parts of empty
cells are split into 2^d sub-boxes level by level, boxes wholly inside a disk are dropped, and
each cell gets one dart in a uniformly chosen remaining box per level, in random order, until
nothing is left: maximal by construction (every spot of the domain lies within r of a point).

Order of the points: the order in which the darts were kept (round by round, each round in its
random order). It is the order of sequential dart throwing, so with n given, the n points are
the first n darts kept by dart throwing at radius r (default r = 0.7 d_hex(n)): a genuine
n-point Poisson disk pattern, not a subset of cells. They are not a prefix of the n+1 pattern
(the radius depends on n), so the method is not progressive.

In the disc (disc=True, 2-D): the same fill with distances in the plane (no wrap-around), darts outside the disc
of radius 1/2 centred at (1/2, 1/2) rejected and boxes wholly outside it dropped: maximal in the disc (every spot of
the disc lies within r of a point), default r = 0.7 d_hex of n points in the disc's area pi / 4.

d >= 4: plain dart throwing in batches against a KD-tree (sequential semantics), stopped after
a stated number of consecutive rejected darts: d_min >= r holds, maximality is not guaranteed.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..common.unit_interval import ONE_MINUS_EPSILON
from .domain import CENTRE, RADIUS, disc_hexagonal_distance

MEMORY_LIMIT_BYTES = 2 * 1024**3
MAX_SUBDIVISION_LEVELS = 52  # a box side of cell / 2^52 is below the float64 spacing of a coordinate
DART_ROUNDS = 1
GRID_MAX_DIM = 3  # the maximal grid fill up to 3-D; dart throwing above
RETRIES = 8  # fills tried when a maximal fill holds fewer than the n points asked for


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


def _grid_shape(radius: float, dim: int) -> tuple[int, int]:
    """(g, k): g^dim cells of side 1/g < r/sqrt(dim); neighbours within r lie <= k cells away."""
    g = int(math.floor(math.sqrt(dim) / radius)) + 1
    return g, int(math.ceil(radius * g))


def check_memory(radius: float, dim: int) -> None:
    expected = 1.0 / _ball_volume(dim, radius / 2.0)  # bound on the point count of a maximal fill
    if dim <= GRID_MAX_DIM:
        cells = (math.sqrt(dim) / radius + 1 + 2 * math.ceil(radius * (math.sqrt(dim) / radius + 1))) ** dim
        need = cells * 8 * (dim + 2) + expected * 2 * 8 * 4 * dim
    else:
        need = expected * dim * 8 * 6
    if need > MEMORY_LIMIT_BYTES:
        raise ValueError(
            f"radius: {radius:g} in {dim}-D would need about {need / 1024**3:.1f} GiB "
            f"(up to {expected:.3g} points); the limit is {MEMORY_LIMIT_BYTES / 1024**3:.0f} GiB, "
            f"so use a larger radius"
        )


def poisson_disk(n, dim, rng, radius=None, toroidal=True, disc=False):
    if disc:
        if dim != 2:
            raise ValueError(f"domain: Poisson disk runs natively in the disc in 2-D only, got dim = {dim}")
        toroidal = False
    if radius is None:
        if n is None:
            raise ValueError("radius: required when n is omitted (maximal fill)")
        radius = 0.7 * disc_hexagonal_distance(n) if disc else default_radius(n, dim)
    if radius <= 0:
        raise ValueError(f"radius: must be > 0, got {radius}")
    bound = max_points_bound(radius, dim, toroidal)
    if n is not None and n > bound:
        raise ValueError(f"radius: {radius:g} lets at most {bound} points fit in {dim}-D; "
                         f"ask for n <= {bound} or a smaller radius")
    check_memory(radius, dim)
    best = np.zeros((0, dim))
    for _ in range(RETRIES if n is not None else 1):
        if dim <= GRID_MAX_DIM:
            points = _MaximalFill(radius, dim, toroidal, disc).run(rng, n)
        else:
            points = _dart_throwing(n, dim, radius, rng, toroidal)
        if n is None:
            return points
        if len(points) >= n:
            return points[:n]
        best = points if len(points) > len(best) else best
    kind = "maximal fills" if dim <= GRID_MAX_DIM else "dart throwing runs"
    raise ValueError(f"radius: {radius:g} fit only {len(best)} points in {dim}-D ({RETRIES} {kind}); "
                     f"ask for n <= {len(best)} or a smaller radius")


class _MaximalFill:
    """The grid and the dart rounds of one maximal fill in 1-3 dimensions.

    Points live in padded flat arrays (a border of k cells on every side). On the torus the
    border holds the periodic images (coordinates shifted by whole periods), so one gather of the
    (2k+1)^d neighbour cells sees the nearest image of every point within r, and distances are
    plain differences in both metrics.
    """

    def __init__(self, radius: float, dim: int, toroidal: bool, disc: bool = False):
        self.r, self.r2, self.dim, self.toroidal, self.disc = radius, radius * radius, dim, toroidal, disc
        self.g, self.k = _grid_shape(radius, dim)
        self.cell = 1.0 / self.g
        self.side = self.g + 2 * self.k
        self.strides = np.array([self.side ** (dim - 1 - a) for a in range(dim)], dtype=np.int64)
        size = self.side**dim
        self.none = size  # a sentinel slot past the padded cells, always empty
        self.pos = np.full((dim, size + 1), np.nan)  # coordinates per padded cell, NaN when empty
        self.owner = np.full(size + 1, -1, dtype=np.int64)  # index of the point (image) in each cell
        rng_k = range(-self.k, self.k + 1)
        offs = np.array(list(itertools.product(rng_k, repeat=dim)), dtype=np.int64).reshape(-1, dim)
        gap = np.maximum(np.abs(offs) - 1, 0) * self.cell  # smallest distance between the two cells
        offs = offs[(gap * gap).sum(axis=1) < self.r2 * (1 + 1e-9)]  # cells that can hold a neighbour
        self.offs = offs  # neighbour cell offsets as vectors (a symmetric set)
        self.offsets = offs @ self.strides
        periods = int(math.ceil(self.k / self.g))
        self.shifts = np.array(list(itertools.product(range(-periods, periods + 1), repeat=dim)),
                               dtype=np.int64).reshape(-1, dim) if toroidal else np.zeros((1, dim), np.int64)
        self.points: list[np.ndarray] = []
        self.count = 0
        self.filled = np.zeros(self.g**dim, dtype=bool)  # interior cells that hold a point

    # -- cells ---------------------------------------------------------------------------
    def padded(self, cells: np.ndarray) -> np.ndarray:
        """Flat padded index of interior cells given as (dim, M) integer coordinates."""
        return (cells + self.k).T @ self.strides

    def interior_id(self, cells: np.ndarray) -> np.ndarray:
        flat = np.zeros(cells.shape[1], dtype=np.int64)
        for a in range(self.dim):
            flat = flat * self.g + cells[a]
        return flat

    def _images(self, cells: np.ndarray, x: np.ndarray):
        """(flat padded index, coordinates) of every stored image of points in cells, (dim, M)."""
        for s in self.shifts:
            c = cells + (s * self.g)[:, None]
            ok = ((c >= -self.k) & (c < self.g + self.k)).all(axis=0)
            if ok.all():
                yield self.padded(c), x + s[:, None].astype(np.float64), None
            elif ok.any():
                yield self.padded(c[:, ok]), x[:, ok] + s[:, None].astype(np.float64), ok

    def gather(self, flat: np.ndarray) -> np.ndarray:
        """Neighbour cell indices (M, K) of padded cells flat (M,)."""
        return flat[:, None] + self.offsets[None, :]

    def near_points(self, cells: np.ndarray, x: np.ndarray) -> np.ndarray:
        """For points x (dim, M) in cells: is any stored point closer than r?"""
        nb = self.gather(self.padded(cells))
        d2 = np.zeros(nb.shape)
        for a in range(self.dim):
            diff = self.pos[a].take(nb)
            diff -= x[a][:, None]
            diff *= diff
            d2 += diff
        return (d2 < self.r2).any(axis=1)  # NaN (empty) compares False

    def covered(self, cells: np.ndarray, lo: np.ndarray, size: float) -> np.ndarray:
        """Boxes [lo, lo + size]^d (dim, M) lying wholly inside one disk (farthest corner < r)."""
        nb = self.gather(self.padded(cells))
        half = size / 2.0
        d2 = np.zeros(nb.shape)
        for a in range(self.dim):
            diff = self.pos[a].take(nb)
            diff -= (lo[a] + half)[:, None]
            np.abs(diff, out=diff)
            diff += half
            diff *= diff
            d2 += diff
        return (d2 < self.r2).any(axis=1)

    def insert(self, cells: np.ndarray, x: np.ndarray) -> None:
        ids = np.arange(self.count, self.count + x.shape[1])
        for flat, xs, ok in self._images(cells, x):
            self.pos[:, flat] = xs
            self.owner[flat] = ids if ok is None else ids[ok]
        self.filled[self.interior_id(cells)] = True
        self.points.append(x.T.copy())
        self.count += x.shape[1]

    # -- one round of darts, one per cell, taken in a random order --------------------------
    def throw(self, cells: np.ndarray, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Keep the darts x (dim, M) (distinct cells) that sequential dart throwing in a uniformly
        random order would keep; insert them in that order; return the kept mask."""
        m = x.shape[1]
        priority = rng.permutation(m)  # dart i is thrown as number priority[i]
        alive = ~self.near_points(cells, x) if self.count else np.ones(m, dtype=bool)
        if self.disc:  # darts outside the disc are rejected
            alive &= np.hypot(x[0] - CENTRE, x[1] - CENTRE) < RADIUS
        kept = np.zeros(m, dtype=bool)
        live = np.flatnonzero(alive)
        if live.size:
            i, j = self._dart_conflicts(cells[:, live], x[:, live])
            i, j = live[i], live[j]
            lonely = np.ones(m, dtype=bool)
            lonely[i] = False
            kept |= alive & lonely  # no conflicting dart at all
            alive &= ~lonely
            while i.size:
                # A live dart whose live conflicting darts all come later is kept; their darts die.
                earlier = np.zeros(m, dtype=bool)
                earlier[i[priority[j] < priority[i]]] = True
                win = alive & ~earlier
                kept |= win
                dead = np.zeros(m, dtype=bool)
                dead[i[win[j]]] = True
                alive &= ~win & ~dead
                both = alive[i] & alive[j]
                i, j = i[both], j[both]
                alone = alive.copy()
                alone[i] = False
                kept |= alone
                alive &= ~alone
        take = np.flatnonzero(kept)
        take = take[np.argsort(priority[take], kind="stable")]
        if take.size:
            self.insert(cells[:, take], x[:, take])
        return kept

    def _dart_conflicts(self, cells: np.ndarray, x: np.ndarray):
        """Pairs (i, j), both directions, of darts closer than r (one dart per cell)."""
        m = x.shape[1]
        pos = np.full((self.dim, self.pos.shape[1]), np.nan)
        owner = np.full(self.pos.shape[1], -1, dtype=np.int64)
        ids = np.arange(m)
        for flat, xs, ok in self._images(cells, x):
            pos[:, flat] = xs
            owner[flat] = ids if ok is None else ids[ok]
        nb = self.gather(self.padded(cells))
        d2 = np.zeros(nb.shape)
        for a in range(self.dim):
            diff = pos[a].take(nb)
            diff -= x[a][:, None]
            diff *= diff
            d2 += diff
        other = owner.take(nb)
        hit = (d2 < self.r2) & (other != ids[:, None])  # a dart never conflicts with its own image
        i, col = np.nonzero(hit)
        return i, other[i, col]

    # -- the whole fill ---------------------------------------------------------------------
    def run(self, rng: np.random.Generator, n: int | None) -> np.ndarray:
        dim, c = self.dim, self.cell
        cells = np.indices((self.g,) * dim).reshape(dim, -1).astype(np.int64)
        for _ in range(DART_ROUNDS):
            if cells.shape[1] == 0:
                break
            x = self._clamp((cells + rng.random(cells.shape)) * c)
            kept = self.throw(cells, x, rng)
            if n is not None and self.count >= n:
                return self.result()
            cells = cells[:, ~kept]
        # Boxes (cell, lower corner, common size) with the points whose disks reach into each box.
        lo, size = cells * c, c
        near = self.reaching(cells, lo, size)
        cells, lo, near = self.prune(cells, lo, size, near)
        corners = np.array(list(itertools.product((0.0, 1.0), repeat=dim))).T  # (dim, 2^dim)
        for _ in range(MAX_SUBDIVISION_LEVELS):
            if cells.shape[1] == 0:
                break
            size /= 2.0
            nsub = corners.shape[1]
            cells = np.repeat(cells, nsub, axis=1)
            near = np.repeat(near, nsub, axis=0)
            lo = np.repeat(lo, nsub, axis=1) + np.tile(corners * size, lo.shape[1])
            cells, lo, near = self.prune(cells, lo, size, near)
            if cells.shape[1] == 0:
                break
            # One dart per cell, in a box chosen uniformly among the cell's boxes (equal areas).
            pick = rng.permutation(cells.shape[1])
            _, first = np.unique(self.interior_id(cells[:, pick]), return_index=True)
            chosen = np.sort(pick[first])
            x = self._clamp(lo[:, chosen] + rng.random((dim, chosen.size)) * size)
            before = self.count
            self.throw(cells[:, chosen], x, rng)
            if n is not None and self.count >= n:
                return self.result()
            if self.count > before:
                keep = ~self.filled[self.interior_id(cells)]
                cells, lo, near = cells[:, keep], lo[:, keep], near[keep]
                near = self.add_new(cells, lo, size, near, before)
        else:
            if cells.shape[1]:
                raise RuntimeError("poisson: the maximal fill did not finish subdividing")  # never seen
        return self.result()

    def reaching(self, cells: np.ndarray, lo: np.ndarray, size: float) -> np.ndarray:
        """(M, W) slots (flat padded cell indices; the empty sentinel slot for none) of the stored
        points (images) whose disks reach into the boxes [lo, lo + size]^d, nearest cells first."""
        nb = self.gather(self.padded(cells))
        nb = np.where(self.owner.take(nb) >= 0, nb, self.none)
        return self._compact(nb, self._box_distances(nb, lo, size)[1])

    def _box_distances(self, slots: np.ndarray, lo: np.ndarray, size: float):
        """Squared farthest and nearest distance from each slot's point to its box (NaN if none)."""
        half = size / 2.0
        far = close = None
        for a in range(self.dim):
            diff = self.pos[a].take(slots)
            diff -= (lo[a] + half)[:, None]
            np.abs(diff, out=diff)
            gap = diff - half
            np.maximum(gap, 0.0, out=gap)
            gap *= gap
            diff += half
            diff *= diff
            if far is None:
                far, close = diff, gap
            else:
                far += diff
                close += gap
        return far, close

    def _compact(self, slots: np.ndarray, close: np.ndarray) -> np.ndarray:
        """Keep the slots whose disks reach into the box (nearest distance < r), sentinel last."""
        slots = np.where(close < self.r2, slots, self.none)  # NaN (none) compares False
        slots.sort(axis=1)  # the sentinel is the largest slot index
        width = int((slots != self.none).sum(axis=1).max()) if slots.size else 0
        return slots[:, :width]

    def prune(self, cells, lo, size, near):
        """Drop boxes wholly inside one disk (farthest corner < r) and disks no longer reaching in."""
        half = size / 2.0
        gaps, far = [], None
        for a in range(self.dim):
            diff = self.pos[a].take(near)
            diff -= (lo[a] + half)[:, None]
            np.abs(diff, out=diff)
            gaps.append(diff)
            reach = diff + half
            reach *= reach
            if far is None:
                far = reach
            else:
                far += reach
        covered = (far < self.r2).any(axis=1)
        if self.disc:  # boxes wholly outside the disc: their nearest spot is at least the radius from the centre
            gap = np.maximum(np.abs(lo - CENTRE + half) - half, 0.0)
            covered |= (gap * gap).sum(axis=0) >= RADIUS * RADIUS
        keep = np.flatnonzero(~covered)
        close = None
        for diff in gaps:  # nearest distance, only for the boxes kept
            gap = diff[keep]
            gap -= half
            np.maximum(gap, 0.0, out=gap)
            gap *= gap
            if close is None:
                close = gap
            else:
                close += gap
        near = self._compact(near[keep], close)
        return cells[:, keep], lo[:, keep], near

    def add_new(self, cells, lo, size, near, before: int) -> np.ndarray:
        """Append to each box's list the points added since `before` whose disks reach into it.

        Boxes are sorted by cell (an invariant of the subdivision); each new point looks up the
        boxes of its neighbour cells, and its image slot as seen from that cell."""
        new = self._points_since(before)
        pcells = np.minimum((new.T * self.g).astype(np.int64), self.g - 1)  # (dim, P)
        ids = self.interior_id(cells)
        qc = (pcells[:, :, None] + self.offs.T[:, None, :]).reshape(self.dim, -1)  # box cells, (dim, P*K)
        rel = np.broadcast_to(-self.offs.T[:, None, :], (self.dim, len(new), len(self.offs))).reshape(self.dim, -1)
        if self.toroidal:
            qc %= self.g
        else:
            ok = ((qc >= 0) & (qc < self.g)).all(axis=0)
            qc, rel = qc[:, ok], rel[:, ok]
        qid = self.interior_id(qc)
        start, stop = np.searchsorted(ids, qid, "left"), np.searchsorted(ids, qid, "right")
        count = stop - start
        has = count > 0
        if not has.any():
            return near
        start, count, qc, rel = start[has], count[has], qc[:, has], rel[:, has]
        # Expand to (box, slot) pairs: the point's image in the padded cell qc + rel.
        box = np.repeat(start - np.cumsum(count) + count, count) + np.arange(count.sum())
        slot = np.repeat(self.padded(qc) + rel.T @ self.strides, count)
        half = size / 2.0
        close = np.zeros(box.size)
        for a in range(self.dim):
            gap = np.abs(self.pos[a].take(slot) - (lo[a].take(box) + half)) - half
            np.maximum(gap, 0.0, out=gap)
            close += gap * gap
        reach = close < self.r2
        box, slot = box[reach], slot[reach]
        if box.size == 0:
            return near
        order = np.argsort(box, kind="stable")
        box, slot = box[order], slot[order]
        first = np.searchsorted(box, box, "left")
        rank = np.arange(box.size) - first  # position among the new slots of the same box
        filled = (near != self.none).sum(axis=1)
        column = filled[box] + rank
        width = max(near.shape[1], int(column.max()) + 1)
        if width > near.shape[1]:
            near = np.pad(near, ((0, 0), (0, width - near.shape[1])), constant_values=self.none)
        near[box, column] = slot
        return near

    def _points_since(self, before: int) -> np.ndarray:
        out, seen = [], self.count
        for block in reversed(self.points):
            if seen <= before:
                break
            out.append(block[max(0, before - (seen - len(block))):])
            seen -= len(block)
        return np.concatenate(out[::-1])

    def _clamp(self, x: np.ndarray) -> np.ndarray:
        """Darts at their final value (<= ONE_MINUS_EPSILON), so distances are checked on what is returned."""
        return np.minimum(x, ONE_MINUS_EPSILON, out=x)

    def result(self) -> np.ndarray:
        return np.concatenate(self.points) if self.points else np.zeros((0, self.dim))


def dart_failure_limit(n: int | None) -> int:
    """Consecutive rejected darts after which d-D dart throwing stops (stated, bounded)."""
    return 20_000 + 200 * (n or 0)


def _dart_throwing(n, dim, radius, rng, toroidal):
    from scipy.spatial import cKDTree

    limit = dart_failure_limit(n)
    accepted = np.zeros((0, dim))
    failures = 0
    batch = 256
    r2 = radius * radius
    while (n is None or len(accepted) < n) and failures < limit:
        cand = np.minimum(rng.random((batch, dim)), ONE_MINUS_EPSILON)
        if len(accepted):
            tree = cKDTree(accepted, boxsize=1.0 if toroidal else None)
            dist, _ = tree.query(cand, k=1)
            safe = dist > radius * (1 + 1e-9)
            near = np.flatnonzero(~safe & (dist >= radius * (1 - 1e-9)))  # decided by the exact formula
            for i in near:
                safe[i] = not _any_closer(cand[i], accepted, r2, toroidal)
            cand = cand[safe]
        kept = []
        for i in range(len(cand)):  # sequential within the batch
            if not kept or not _any_closer(cand[i], cand[kept], r2, toroidal):
                kept.append(i)
                if n is not None and len(accepted) + len(kept) >= n:
                    break
        failures = failures + batch if not kept else 0
        if kept:
            accepted = np.concatenate([accepted, cand[kept]])
    return accepted


def _any_closer(p: np.ndarray, others: np.ndarray, r2: float, toroidal: bool) -> bool:
    if len(others) == 0:
        return False
    d = np.abs(others - p)
    if toroidal:
        d = np.minimum(d, 1.0 - d)
    return bool(((d * d).sum(axis=1) < r2).any())
