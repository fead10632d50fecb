"""Mitchell's best-candidate sampling: sample k+1 is the farthest of k*q uniform candidates.

Each step's argmax is exact: the winner is the candidate farthest from its nearest sample, the
same one a naive search over the step's k*q candidates picks (first on ties). What is fast is
which candidates are drawn at all. A fine grid keeps the distance from each cell centre to its
nearest sample, so every spot in a cell has a known upper and lower bound of its nearest
distance. A 256 x 256 grid of coarse cells marks those whose bound can reach T, a threshold just
below the last winner's distance. Of the step's k*q i.i.d. uniform candidates, the number that
falls in the marked cells is Binomial(k*q, marked area); only those are drawn, uniformly in the
marked cells. If one of them reaches T, none of the unmarked ones (all closer than T to a
sample) could have won. If none does, the rest are drawn uniformly in the unmarked cells and
searched too. Either way the step picks the farthest of k*q i.i.d. uniform candidates: Mitchell's
distribution exactly, without drawing the ~98 % that cannot win. Steps with fewer than
STAGE1_FROM candidates draw them all, as Generator.random() pairs, so the first ~200 samples
(q = 10) are bit-identical to the naive search on the same generator.

The search of a step's drawn candidates costs a few dozen numpy calls and one exact distance
(a step's draws are one random_raw call: _Draws). The pool is the candidates whose upper bound
reaches the largest lower bound. Each marked-grid cell
keeps the sample nearest its middle fine cell; a candidate's distance to those of its cell and
the 8 around it is an upper bound u that is almost always its exact distance. The candidate of
largest u is searched exactly in Python floats over a grid of the samples (the formula and
values of the naive search), then any other whose u still reaches the best. The distance grid
is lowered in a window of whole marked-grid cells around each new sample (their maxima with it);
the marks are refreshed every REFRESH_EVERY steps from a kept superset of the cells.

Any prefix of a table is itself a best-candidate pattern (progressive), so one long table
serves every shorter request with the same bits. Tables for the default seeds ship inside the
extension (addon/data/best_candidate, written by write_shipped_tables(), checked against a fresh
computation by the tests); other tables are made once and cached on disk.
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
from pathlib import Path

import numpy as np

from ..common.cache import cache_dir as shared_cache_dir

STREAM = 2  # the version of the candidate stream: tables and cache keys name it


def cache_dir() -> Path:
    return shared_cache_dir("best_candidate")


def _nearest_d2(cand: np.ndarray, pts: np.ndarray, toroidal: bool) -> np.ndarray:
    """Squared distance of each candidate to its nearest point; one formula for both searches."""
    if cand.shape[1] != 2:
        d = cand[:, None, :] - pts[None, :, :]
        if toroidal:
            d -= np.rint(d)
        return (d * d).sum(axis=2).min(axis=1)
    dx = cand[:, None, 0] - pts[None, :, 0]
    dy = cand[:, None, 1] - pts[None, :, 1]
    if toroidal:
        dx -= np.rint(dx)
        dy -= np.rint(dy)
    return (dx * dx + dy * dy).min(axis=1)


def candidate_stream(rng: np.random.Generator, k: int, quality: int, dim: int) -> np.ndarray:
    """All k*q candidates of step k (the first sample: one), as the naive search draws them."""
    return rng.random((max(1, k * quality), dim))


def best_candidate_naive(n, dim, rng, quality=10, toroidal=True, density=None):
    """Reference O(k*q*k) search; also the path for a weighted (non-uniform) metric."""
    points = np.empty((n, dim))
    points[0] = candidate_stream(rng, 0, quality, dim)[0]
    for k in range(1, n):
        cand = candidate_stream(rng, k, quality, dim)
        d2 = _nearest_d2(cand, points[:k], toroidal)
        if density is not None:
            d2 = d2 * _density_at(density, cand)
        points[k] = cand[np.argmax(d2)]
    return points


def _density_at(density: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Nearest-texel density lookup; distances are scaled by density^(2/dim) (denser = closer)."""
    h, w = density.shape
    j = np.minimum((pts[:, 0] * w).astype(int), w - 1)
    i = np.minimum(((1.0 - pts[:, 1]) * h).astype(int), h - 1)
    return density[i, j] ** (2.0 / pts.shape[1])


DISC_REBUILD = 64  # best_candidate_disc: steps between KD-tree rebuilds (newer samples are searched directly)


def best_candidate_disc(n, dim, rng, quality=10, toroidal=True, density=None):
    """Mitchell's best candidate natively in the disc of radius 1/2 centred at (1/2, 1/2) (2-D): sample k+1 is the
    farthest (plane distance) of k*q candidates drawn uniformly in the disc (domain.uniform_in_disc, rejection from
    the square). The nearest-sample distance of each candidate comes from a KD-tree of the samples up to the last
    rebuild (every DISC_REBUILD steps) and a direct search of the newer ones, both with _nearest_d2's formula: the
    argmax of the naive search over all k samples (first on ties). toroidal and density do not apply (refused at
    the registry's door)."""
    from scipy.spatial import cKDTree

    from .domain import uniform_in_disc

    if dim != 2:
        raise ValueError(f"domain: best candidate runs natively in the disc in 2-D only, got dim = {dim}")
    points = np.empty((n, 2))
    points[0] = uniform_in_disc(rng, 1)[0]
    tree, built = None, 0
    for k in range(1, n):
        if k - built >= DISC_REBUILD:
            tree, built = cKDTree(points[:k]), k
        cand = uniform_in_disc(rng, k * quality)
        d2 = _nearest_d2(cand, points[built:k], False) if k > built else np.full(len(cand), np.inf)
        if tree is not None:
            _, j = tree.query(cand)
            dx = cand[:, 0] - points[j, 0]
            dy = cand[:, 1] - points[j, 1]
            d2 = np.minimum(d2, dx * dx + dy * dy)
        points[k] = cand[np.argmax(d2)]
    return points


def best_candidate(n, dim, rng, quality=10, toroidal=True, density=None):
    if density is not None or dim != 2:
        return best_candidate_naive(n, dim, rng, quality, toroidal, density)
    return _best_candidate_2d(n, rng, quality, toroidal)


STAGE1_FROM = 2048  # candidates per step from which only the marked cells' share is drawn
ALPHA = 0.97  # T = ALPHA x the last winner's distance (winners shrink by < 3 % a step, measured)
REFRESH_EVERY = 8  # steps between updates of T (and of the window reach)
WARM = 0.85  # marks come from the cells whose bound reached WARM x T at the last full scan
REL = 1e-6  # relative slack on stored (float32) distances: bounds stay bounds despite rounding
# The grids follow k, never n, so a run's first n points do not depend on how long it goes on
# (the marks decide what is drawn): fine level 8 + (number of these k passed), capped at 12;
# the marked grid two levels coarser, at least 256 x 256.
EPOCHS = (256, 1024, 4096, 16384)
_WORD = 2.0 ** -32


def _fine_level(k: int) -> int:
    return 8 + sum(k >= e for e in EPOCHS)


class _Field:
    """Distances from fine-cell centres to the nearest sample (float32, squared), their maxima
    per marked-grid cell, the sample nearest each marked-grid cell's middle fine cell, and the
    marks: the marked-grid cells whose bound reaches T."""

    def __init__(self, level: int, toroidal: bool):
        self.level, self.toroidal = level, toroidal
        self.gb = 1 << level
        self.mark_bits = max(8, level - 2)
        self.nc = 1 << self.mark_bits
        self.f = self.gb >> self.mark_bits
        self.half = (math.sqrt(0.5) / self.gb) * (1 + 1e-9) + 1e-15  # half a fine diagonal, rounded up
        self.centres = (np.arange(self.gb) + 0.5) / self.gb
        self.dc2 = np.full((self.gb, self.gb), np.inf, dtype=np.float32)
        self.flat = self.dc2.ravel()
        # The sample nearest the middle fine cell (f // 2, f // 2) of each marked-grid cell, with a
        # border of nc + 1 cells either side (any sample): a cell's 8 neighbours never fall off.
        nc = self.nc
        self.near_pad = np.zeros(nc * nc + 2 * (nc + 1), dtype=np.int32)
        self.near = self.near_pad[nc + 1:nc + 1 + nc * nc].reshape(nc, nc)
        self.around = np.array([nc + 1 + a * nc + b for a in (-1, 0, 1) for b in (-1, 0, 1)])[:, None]
        self.middle = slice(self.f // 2, None, self.f)  # the middle fine cells of whole marked-grid cells
        self.coarse2 = np.full((self.nc, self.nc), np.inf, dtype=np.float32)
        # refresh()'s last full scan: its T, and the cells it kept
        self.warm_t, self.warm = math.nan, np.empty(0, dtype=np.intp)
        self.set_marked(np.arange(self.nc * self.nc))

    def axis_d2(self, centres: np.ndarray, coordinate) -> np.ndarray:
        """Squared offsets along one axis from a sample's coordinate (wrapped on the torus), float32.
        A row of increasing centres needs no wrap (rint(d) = 0) unless an end is over half away."""
        d = centres - coordinate
        if self.toroidal and (d.ndim > 1 or d[0] < -0.5 or d[-1] > 0.5):
            d -= np.rint(d)
        d *= d
        return d.astype(np.float32)

    def squared_floor(self, distance: float) -> float:
        """The least stored dc^2 whose bound sqrt(dc^2) (1 + REL) + h can reach `distance`."""
        return (max(0.0, distance - self.half) / (1 + REL)) ** 2 * (1 - REL)

    def reach(self) -> float:
        """No stored distance is larger (bounds only shrink until the next call)."""
        return min(2.0, math.sqrt(float(self.coarse2.max())) * (1 + REL))

    def add(self, x: float, y: float, k: int, reach: float) -> None:
        """Lower dc in a window of whole marked-grid cells around sample k at (x, y): only cells whose
        dc exceeds |centre - p| change, and no dc exceeds reach. Then the window's maxima."""
        f, nc = self.f, self.nc
        reach = min(2.0, reach + 1.0 / self.gb)
        for si in _segments(math.floor((x - reach) * nc), math.floor((x + reach) * nc), nc, self.toroidal):
            fi = slice(si.start * f, si.stop * f)
            dx = self.axis_d2(self.centres[fi], x)
            for sj in _segments(math.floor((y - reach) * nc), math.floor((y + reach) * nc), nc, self.toroidal):
                fj = slice(sj.start * f, sj.stop * f)
                dy = self.axis_d2(self.centres[fj], y)
                view = self.dc2[fi, fj]
                d2 = np.add.outer(dx, dy)
                middle = self.middle
                np.copyto(self.near[si, sj], k, where=d2[middle, middle] < view[middle, middle])
                np.minimum(view, d2, out=view)
                self.coarse2[si, sj] = _block_max(view, f)

    def rebuild(self, points: np.ndarray, reach: float) -> None:
        """dc of every cell from all samples at once (a new, finer level): each sample lowers
        the cells within reach of it, as add() would one by one (the same float32 values).
        Then `near`: a sample that sets the minimum of each middle fine cell."""
        f, gb, r = self.f, self.gb, int(math.ceil(reach * self.gb)) + 1
        off, ids = np.arange(-r, r + 1), np.arange(len(points), dtype=np.int32)
        chunks = [(points[i], i) for i in np.array_split(ids, max(1, len(points) * len(off) ** 2 // 2_000_000))]
        for chunk, _ in chunks:
            ci = np.floor(chunk * gb).astype(np.int64)  # the window: (points, cells) rows and columns
            cells, d2 = self.window(chunk, ci[:, 0:1] + off, ci[:, 1:2] + off)
            np.minimum.at(self.flat, cells.ravel(), d2.ravel())
        middles = np.arange(0, 2 * r + f, f)
        for chunk, i in chunks:  # the same windows' middle cells (and a few beyond: harmless)
            lo = np.floor(chunk * gb).astype(np.int64) - r
            lo += (f // 2 - lo) % f
            cells, d2 = self.window(chunk, lo[:, 0:1] + middles, lo[:, 1:2] + middles)
            setter = d2 == self.flat.take(cells)
            coarse = (cells // gb // f) * self.nc + cells % gb // f
            self.near.ravel()[coarse[setter]] = np.broadcast_to(i[:, None, None], setter.shape)[setter]
        self.coarse2[...] = _block_max(self.dc2, self.f)

    def window(self, chunk: np.ndarray, ix: np.ndarray, iy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fine-cell indices and float32 d^2 (add()'s values) of rows ix x columns iy per point;
        cells off the plane's square at index 0 with a distance no cell keeps."""
        gb = self.gb
        if self.toroidal:
            ix, iy = ix % gb, iy % gb
        dx = self.axis_d2(self.centres[np.clip(ix, 0, gb - 1)], chunk[:, 0:1])
        dy = self.axis_d2(self.centres[np.clip(iy, 0, gb - 1)], chunk[:, 1:2])
        d2 = dx[:, :, None] + dy[:, None, :]
        cells = ix[:, :, None] * gb + iy[:, None, :]
        if not self.toroidal:
            inside = ((ix >= 0) & (ix < gb))[:, :, None] & ((iy >= 0) & (iy < gb))[:, None, :]
            cells = np.where(inside, cells, 0)
            d2 = np.where(inside, d2, np.float32(np.inf))
        return cells, d2

    def refresh(self, threshold: float) -> None:
        """New marks for T. Between refreshes bounds only shrink: an unmarked cell stays below T."""
        floor, bounds = self.squared_floor(threshold), self.coarse2.ravel()
        if not threshold <= self.warm_t / WARM or floor < self.squared_floor(WARM * self.warm_t):
            self.warm_t = threshold  # a full scan, keeping the cells that reach WARM x T (a superset
            self.warm = np.flatnonzero(bounds >= self.squared_floor(WARM * threshold))  # while T stays near)
        self.set_marked(self.warm[bounds.take(self.warm) >= floor])

    def unmarked(self) -> np.ndarray:
        """The cells refresh() did not mark, in order."""
        free = np.ones(self.nc * self.nc, dtype=bool)
        free[self.marked] = False
        return np.flatnonzero(free)

    def set_marked(self, marked: np.ndarray) -> None:
        """The marked cells (keys x * nc + y) and their origin()."""
        self.marked, self.origin = marked, self.origins(marked)

    def origins(self, keys: np.ndarray) -> np.ndarray:
        """Marked-grid cells' lower corners plus half a 2^-32 unit (exact floats)."""
        out = np.empty((len(keys), 2))
        np.multiply(keys >> self.mark_bits, 2.0 ** -self.mark_bits, out=out[:, 0])
        np.multiply(keys & (self.nc - 1), 2.0 ** -self.mark_bits, out=out[:, 1])
        out += _WORD / 2
        return out

    def upper_d2(self, cand: np.ndarray, keys: np.ndarray, axes: np.ndarray) -> np.ndarray:
        """An upper bound of each candidate's nearest d^2 (_nearest_d2's formula): its distance
        to the `near` samples (axes: their x and y rows) of its marked-grid cell (keys) and the 8
        around it (at a row's end the index runs on into the next row: still samples)."""
        d = axes.take(self.near_pad.take(keys + self.around), axis=1)  # (axis, 9, candidates)
        np.subtract(cand.T[:, None, :], d, out=d)
        if self.toroidal:
            d -= np.rint(d)
        d *= d
        return (d[0] + d[1]).min(axis=0)

    def cell_of(self, cand: np.ndarray) -> np.ndarray:
        """Fine-cell indices of points (exact: gb is a power of two and 0 <= cand < 1)."""
        cell = (cand * self.gb).astype(np.int64)
        return (cell[:, 0] << self.level) | cell[:, 1]

    def points_in(self, origin: np.ndarray, words: np.ndarray) -> np.ndarray:
        """Points in marked-grid cells with these origins: per axis the word u (32 bits) without
        the cell's bits on top, the coordinate (cell corner) + (u + 1/2) / 2^32, exactly."""
        out = np.multiply(words >> np.uint32(self.mark_bits), _WORD)
        out += origin
        return out

    def draw_in(self, draws: "_Draws", cells: np.ndarray, count: int) -> np.ndarray:
        """`count` uniform points in the union of these marked-grid cells: a cell uniformly, then
        one raw 64-bit word (points_in())."""
        if count == 0:
            return np.empty((0, 2))
        pick, raw = draws.cells_and_words(len(cells), count)
        return self.points_in(self.origins(cells[pick]), _words(raw))


class _Draws:
    """`gen.integers(0, m, size)` then `gen.bit_generator.random_raw(size)`, the same bits, in one
    random_raw call: integers() costs ~10 us a call before it draws anything, more than the rest of
    a step's draws. Written by hand because numpy has no cheaper call with these bits: for a range
    below 2^32 numpy draws Lemire's bounded integer from 32-bit words, each 64-bit output split low
    half first and its high half kept for the next 32-bit draw (random_bounded_uint64_fill). Exact
    for PCG64 on a little-endian machine; any other generator, or a step with a word Lemire's method
    rejects (about one in 10^6 words), is handed to numpy itself. close() leaves the generator's
    state as numpy's calls would."""

    def __init__(self, gen: np.random.Generator):
        self.gen, self.bits = gen, gen.bit_generator
        self.exact = type(self.bits) is np.random.PCG64 and sys.byteorder == "little"
        self.carry: int | None = self._kept()  # numpy's kept high half word, if any

    def _kept(self) -> int | None:
        state = self.bits.state
        return int(state["uinteger"]) if state.get("has_uint32") else None

    def cells_and_words(self, m: int, size: int) -> tuple[np.ndarray, np.ndarray]:
        carry = self.carry
        c = carry is not None
        if not self.exact or m == 1 or size == 0 or m >= 2**32:  # one value: numpy draws no word
            return self._numpy(m, size, 0)
        halves = (size - c + 1) // 2
        raw = self.bits.random_raw(halves + size)
        u = raw[:halves].view(np.uint32)[:size - c]  # numpy's 32-bit words after the kept one
        threshold = (2**32 - m) % m  # Lemire: a word whose product's low half is below it is redrawn
        if threshold and (carry is not None and (carry * m) % 2**32 < threshold
                          or size > c and int(np.multiply(u, np.uint32(m)).min()) < threshold):
            return self._numpy(m, size, halves + size)
        if m <= 2**21:  # (word * m) >> 32 in floats (faster): word * m < 2^53 is exact
            pick = np.empty(size)
            np.multiply(u, m * 2.0**-32, out=pick[c:])
        else:
            pick = np.empty(size, np.uint64)
            np.right_shift(np.multiply(u, m, dtype=np.uint64), np.uint64(32), out=pick[c:])
        if carry is not None:
            pick[0] = (carry * m) >> 32
        self.carry = int(raw[halves - 1] >> np.uint64(32)) if 2 * halves + c > size else None
        return pick.astype(np.int64), raw[halves:]

    def _numpy(self, m: int, size: int, drawn: int) -> tuple[np.ndarray, np.ndarray]:
        """numpy's own calls, from the state before the last `drawn` outputs (advance wraps mod 2^128)."""
        if drawn:
            self.bits.advance(-drawn)  # type: ignore[attr-defined]  # PCG64 (self.exact)
        self.close()
        pick = self.gen.integers(0, m, size=size)
        raw = self.bits.random_raw(size)
        self.carry = self._kept()
        return pick, raw

    def close(self) -> None:
        """The generator's kept 32-bit half set to ours."""
        state = dict(self.bits.state)
        if "has_uint32" in state and (state["has_uint32"], state["uinteger"]) != (int(self.carry is not None),
                                                                                  self.carry or 0):
            state["has_uint32"], state["uinteger"] = int(self.carry is not None), self.carry or 0
            self.bits.state = state


def _words(raw: np.ndarray) -> np.ndarray:
    """Each raw 64-bit word as its (high, low) 32-bit halves: the x and y words."""
    halves = raw.view(np.uint32).reshape(-1, 2)
    return halves[:, ::-1] if sys.byteorder == "little" else halves


def _best_candidate_2d(n, rng, quality, toroidal, check=None):
    """The fast exact search (module docstring). For the audit, `check` = (generator, fn): each
    step that only counted some candidates draws them from that second generator (the returned
    points do not change), and every step calls fn(k, candidates, winner, points[:k]) with all
    its k*q candidates, so a slow reference can confirm the argmax and the distribution."""
    gp = max(1, int(math.sqrt(n / 2)))  # point grid (exact searches only: n may shape it)
    cells = [[] for _ in range(gp * gp)]  # the samples (x, y) in each point-grid cell
    points = np.empty((n, 2))
    axes = np.empty((2, n))  # the same, x and y rows
    field = _Field(_fine_level(0), toroidal)

    def add(k, x, y, reach):
        points[k, 0] = axes[0, k] = x
        points[k, 1] = axes[1, k] = y
        cells[min(int(x * gp), gp - 1) * gp + min(int(y * gp), gp - 1)].append((x, y))
        field.add(x, y, k, reach)

    def span(lo: float, hi: float):
        """Point-grid rows (or columns) meeting [lo, hi]: wrapped on the torus, clipped on the plane."""
        a, b = math.floor(lo * gp), math.floor(hi * gp)
        if not toroidal:
            return range(max(a, 0), min(b, gp - 1) + 1)
        return range(gp) if b - a + 1 >= gp else [c % gp for c in range(a, b + 1)]

    def exact_d2(x: float, y: float, bound: float) -> float:
        """Exact nearest d^2 of the point (x, y), whose nearest sample lies within `bound`: the
        cells that meet the bound's square, in Python floats (_nearest_d2's formula and values)."""
        bound = bound * (1 + 1e-9) + 1e-12  # margins far above rounding: no cell on the rim is missed
        best = math.inf
        columns = span(y - bound, y + bound)
        for i in span(x - bound, x + bound):
            row = i * gp
            for j in columns:
                for px, py in cells[row + j]:
                    dx, dy = x - px, y - py
                    if toroidal:
                        dx -= round(dx)
                        dy -= round(dy)
                    d = dx * dx + dy * dy
                    if d < best:
                        best = d
        return best

    def search(fine: np.ndarray, coords, k: int) -> tuple[int, float, tuple[float, float]]:
        """(index, d^2, point) of the exact argmax of the nearest distance (the first on ties),
        of the candidates in fine cells `fine`; coords(indices) gives their positions.

        Bounds per candidate: dc -+ h keep those whose upper bound reaches the largest lower
        bound (the pool). A much tighter upper bound u (upper_d2()) leaves about one of them to
        search exactly: the largest u first, then any whose u still reaches the best."""
        d2c = field.flat.take(fine)
        top = int(d2c.argmax())
        dc = math.sqrt(float(d2c[top]))
        lower = dc * (1 - REL) - field.half  # the winner is at least this far from its nearest sample
        pool = (d2c >= field.squared_floor(lower)).nonzero()[0] if lower > field.half else np.arange(len(fine))
        cand, keys = coords(pool)
        u2 = field.upper_d2(cand, keys, axes)
        best, win, xy = -1.0, -1, (math.nan, math.nan)

        def visit(i: int) -> None:
            nonlocal best, win, xy
            if i != win and u2[i] >= best:
                x, y = cand[i].tolist()
                d2 = exact_d2(x, y, math.sqrt(float(u2[i])))
                if d2 > best or (d2 == best and i < win):  # the pool is in candidate order
                    best, win, xy = d2, i, (x, y)

        visit(int(u2.argmax()))
        for i in (u2 >= best).nonzero()[0].tolist():  # all that might still reach the best, in order
            visit(i)
        return int(pool[win]), best, xy

    def search_points(cand: np.ndarray, k: int) -> tuple[int, float, tuple[float, float]]:
        def coords(sel):
            part = cand.take(sel, axis=0)
            cell = (part * field.nc).astype(np.int64)
            return part, cell[:, 0] * field.nc + cell[:, 1]
        return search(field.cell_of(cand), coords, k)

    draws = _Draws(rng)
    checked = _Draws(check[0]) if check is not None else None
    add(0, *candidate_stream(rng, 0, quality, 2)[0].tolist(), 2.0)
    reach = field.reach()
    due, alpha, best_d, threshold = 1, ALPHA, math.inf, -math.inf
    for k in range(1, n):
        if k in EPOCHS:  # a finer grid from here on (k alone decides when)
            field = _Field(_fine_level(k), toroidal)
            field.rebuild(points[:k], reach)
            field.refresh(threshold)
        m = k * quality
        if m < STAGE1_FROM or best_d == math.inf:
            every = candidate_stream(rng, k, quality, 2)
            j, d2, p = search_points(every, k)
        else:
            marked = field.marked
            share = len(marked) / field.nc ** 2
            h = int(rng.binomial(m, share)) if share < 1.0 else m
            limit = (threshold * (1 + REL)) ** 2
            j, d2 = -1, -math.inf
            if h:
                pick, raw = draws.cells_and_words(len(marked), h)
                drawn = field.points_in(field.origin.take(pick, axis=0), _words(raw))

                def coords(sel):
                    return drawn.take(sel, axis=0), marked.take(pick.take(sel))
                j, d2, p = search(field.cell_of(drawn), coords, k)
            if d2 < limit or check is not None:  # the candidates only counted: drawn now, or for the audit
                every = field.draw_in(draws, marked, 0) if not h else drawn
                if d2 < limit:  # an unmarked candidate might win: draw and search the rest too
                    every = np.concatenate([every, field.draw_in(draws, field.unmarked(), m - h)])
                    j, d2, p = search_points(every, k)
                    alpha *= 0.99  # T was too high for this step: lower it from now on
                else:
                    every = np.concatenate([every, field.draw_in(checked, field.unmarked(), m - h)])
        if check is not None:
            check[1](k, every, j, points[:k])
        best_d = math.sqrt(d2)
        add(k, *p, reach)
        if k >= due:
            reach = field.reach()
            threshold = alpha * best_d
            field.refresh(threshold)
            due = k + REFRESH_EVERY
    draws.close()
    if checked is not None:
        checked.close()
    return points


def _block_max(a: np.ndarray, f: int) -> np.ndarray:
    """Maxima over f x f blocks (f a power of two) by pairwise halving: far faster in numpy than
    a reduce over short axes."""
    while f > 1:
        a = np.maximum(a[0::2], a[1::2])
        a = np.maximum(a[:, 0::2], a[:, 1::2])
        f //= 2
    return a


def _segments(lo: int, hi: int, size: int, toroidal: bool) -> list[slice]:
    """Cells lo..hi (inclusive) as slices of 0..size-1: wrapped on the torus, clipped on the plane."""
    if not toroidal:
        return [slice(max(lo, 0), min(hi, size - 1) + 1)]
    if hi - lo + 1 >= size:
        return [slice(0, size)]
    lo_m, hi_m = lo % size, hi % size
    if lo_m <= hi_m:
        return [slice(lo_m, hi_m + 1)]
    return [slice(lo_m, size), slice(0, hi_m + 1)]


SHIPPED_DIR = Path(__file__).resolve().parents[2] / "data" / "best_candidate"  # addon/data
# (seed, toroidal, n) of the shipped q = 10, 2-D tables: the study's seeds 0-3 on both metrics,
# and a longer torus table for the default seed.
SHIPPED = [(seed, torus, 4096) for seed in range(4) for torus in (True, False)] + [(0, True, 16384)]


def shipped_name(seed: int, toroidal: bool, n: int, quality: int = 10) -> str:
    return f"q{quality}-{'torus' if toroidal else 'plane'}-seed{seed}-n{n}-stream{STREAM}.npy"


def shipped_table(n, dim, seed, quality=10, toroidal=True) -> np.ndarray | None:
    """The first n points of a table shipped with the extension, or None (same bits as computing it)."""
    if dim != 2:
        return None
    for s, torus, size in SHIPPED:
        if s == seed and torus == toroidal and size >= n and quality == 10:
            path = SHIPPED_DIR / shipped_name(s, torus, size, quality)
            if path.exists():
                return np.load(path)[:n]
    return None


def write_shipped_tables() -> list[Path]:
    """Compute and write the shipped tables (slow: run once, `python -c` from the repository root)."""
    SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    written = []
    for seed, torus, size in SHIPPED:
        path = SHIPPED_DIR / shipped_name(seed, torus, size)
        np.save(path, best_candidate(size, 2, np.random.default_rng(seed), 10, torus))
        written.append(path)
    return written


def cached_table(n, dim, seed, quality=10, toroidal=True) -> np.ndarray:
    """A best-candidate table of at least n points for (seed, q, dim, torus), read or made and saved.

    Any prefix of a longer table is the shorter run with the same seed, so a cached longer
    table serves every smaller n.
    """
    key = hashlib.sha1(f"{dim}-{seed}-{quality}-{toroidal}-stream{STREAM}".encode()).hexdigest()[:16]
    folder = cache_dir()
    for path in sorted(folder.glob(f"{key}-*.npy")):
        if path.name.endswith(".tmp.npy"):
            continue
        size = int(path.stem.split("-")[1])
        if size >= n:
            return np.load(path)[:n]
    table = best_candidate(n, dim, np.random.default_rng(seed), quality, toroidal)
    tmp = folder / f"{key}-{n}.{os.getpid()}.tmp.npy"  # per process: parallel workers never share one
    np.save(tmp, table)
    os.replace(tmp, folder / f"{key}-{n}.npy")
    return table


CACHE_FROM = 256  # below this a table is cheaper to make than to look up


def cached_or_none(n, dim, seed, quality=10, toroidal=True, density=None):
    """The registry's cache hook (uniform metrics): a shipped table's prefix, else for
    n >= CACHE_FROM a table from the user cache (made and saved on first use)."""
    if density is not None or n is None:
        return None
    shipped = shipped_table(n, dim, seed, quality, toroidal)
    if shipped is not None:
        return shipped
    if n < CACHE_FROM:
        return None
    return cached_table(n, dim, seed, quality, toroidal)
