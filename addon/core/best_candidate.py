"""Mitchell's best-candidate sampling: sample k+1 is the farthest of k*q uniform candidates.

The argmax is exact (the same point a naive O(k*q*k) search picks from the same candidate
stream): a grid keeps, per cell, an upper bound of the distance from any spot in the cell to
its nearest sample; candidates are searched exactly in decreasing bound order only until the
next bound cannot beat the best. Any prefix of a table is itself a best-candidate pattern
(progressive), so one long table serves every shorter request with the same bits.

Tables for the default seeds ship inside the extension (addon/data/best_candidate, written by
write_shipped_tables(), checked against a fresh computation by the tests); other tables are
made once and cached on disk.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numpy as np

from .cache import cache_dir as shared_cache_dir


def cache_dir() -> Path:
    return shared_cache_dir("best_candidate")


def _nearest_d2(cand: np.ndarray, pts: np.ndarray, toroidal: bool) -> np.ndarray:
    """Squared distance of each candidate to its nearest point; one formula for both searches."""
    dx = cand[:, None, 0] - pts[None, :, 0]
    dy = cand[:, None, 1 % cand.shape[1]] - pts[None, :, 1 % cand.shape[1]]
    if cand.shape[1] != 2:
        d = cand[:, None, :] - pts[None, :, :]
        if toroidal:
            d -= np.round(d)
        return (d * d).sum(axis=2).min(axis=1)
    if toroidal:
        dx -= np.round(dx)
        dy -= np.round(dy)
    return (dx * dx + dy * dy).min(axis=1)


def candidate_stream(rng: np.random.Generator, k: int, quality: int, dim: int) -> np.ndarray:
    """The k*q candidates for sample k+1 (k >= 1); the naive reference reads the same stream."""
    return rng.random((k * quality, dim))


def best_candidate_naive(n, dim, rng, quality=10, toroidal=True, density=None):
    """Reference O(k*q*k) search; also the path for a weighted (non-uniform) metric."""
    points = np.empty((n, dim))
    points[0] = rng.random(dim)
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


def best_candidate(n, dim, rng, quality=10, toroidal=True, density=None):
    if density is not None or dim != 2:
        return best_candidate_naive(n, dim, rng, quality, toroidal, density)
    return _best_candidate_2d(n, rng, quality, toroidal)


CHUNK = 32  # candidates searched exactly at once, in decreasing bound order
STAGE1_FROM = 4096  # candidates per step from which the coarse pre-filter pays off
ALPHA = 0.85  # the pre-filter keeps cells whose bound reaches ALPHA x the last winner's d^2
_TO_UNIT = 1.0 / 9007199254740992.0  # numpy's random(): (raw >> 11) * 2^-53


def _unit(raw: np.ndarray) -> np.ndarray:
    """The doubles Generator.random() makes of these raw 64-bit outputs (same bits)."""
    return (raw >> np.uint64(11)).astype(np.float64) * _TO_UNIT


def _best_candidate_2d(n, rng, quality, toroidal):
    """Exact argmax per step (bit-identical to best_candidate_naive on the same stream).

    Per step the k*q candidates are drawn as raw 64-bit outputs (the same stream random()
    reads). A bound grid (2^L x 2^L cells) keeps an upper bound of the nearest-sample distance
    in each cell, and per x-column of cells its maximum. Stage 1: a candidate can only win if
    its column's bound reaches T, a threshold below the last winners' distance; the column is
    read from the top 16 bits of the candidate's raw x, one lookup per candidate. Stage 2: the
    few survivors are searched in decreasing cell-bound order, exactly, only while a bound can
    still beat the best. If no survivor reaches T, the step is redone on all candidates, so the
    result never depends on T.
    """
    gp = max(1, int(math.sqrt(n / 2)))  # point grid: ~2 samples per cell at the end
    cap = 8
    pad = 2  # a border of empty cells: plane neighbourhoods need no bounds checks
    stride = gp + 2 * pad
    slot_x = np.full((stride * stride, cap), np.nan)  # sample positions per point-grid cell
    slot_y = np.full((stride * stride, cap), np.nan)
    fill = np.zeros((gp, gp), dtype=np.int64)
    ring_offsets = {r: np.array([(a, b) for a in range(-r, r + 1) for b in range(-r, r + 1)]) for r in (1, 2)}
    level = min(16, max(4, math.ceil(math.log2(12 * gp))))
    gb = 1 << level  # bound grid, much finer than the spacing so the bounds are tight
    bcell = 1.0 / gb
    half_diag = bcell * math.sqrt(0.5)
    centres = (np.arange(gb) + 0.5) * bcell
    bound2 = np.full((gb, gb), np.inf)  # squared upper bound of nearest-sample distance per cell
    flat_bound = bound2.ravel()  # a view
    coarse_level = min(level, 8)
    nc = 1 << coarse_level  # coarse grid: the key is the top coarse_level bits of raw x and y
    f = gb // nc
    coarse = np.full((nc, nc), np.inf)  # max of bound2 over each f x f block
    reach_box = [1.0]  # sqrt of the largest bound at the last refresh (the whole square at first)
    points = np.empty((n, 2))
    overflow = []  # indices of points whose cell was full (searched by brute force)

    def add(k, p):
        points[k] = p
        i, j = min(int(p[0] * gp), gp - 1), min(int(p[1] * gp), gp - 1)
        if fill[i, j] < cap:
            row = (i + pad) * stride + j + pad
            slot_x[row, fill[i, j]], slot_y[row, fill[i, j]] = p
            fill[i, j] += 1
        else:
            overflow.append(k)
        reach = reach_box[0]  # stale between refreshes: only larger, so the window is still wide enough
        lo = np.floor((p - reach) * gb).astype(int)
        hi = np.floor((p + reach) * gb).astype(int) + 1
        for si in _segments(int(lo[0]), int(hi[0]), gb, toroidal):
            dx = centres[si] - p[0]
            if toroidal:
                dx -= np.round(dx)
            dx *= dx
            for sj in _segments(int(lo[1]), int(hi[1]), gb, toroidal):
                dy = centres[sj] - p[1]
                if toroidal:
                    dy -= np.round(dy)
                dy *= dy
                ub = np.sqrt(dx[:, None] + dy[None, :])
                ub += half_diag
                ub *= 1.0 + 1e-12
                ub += 1e-300  # a true upper bound despite rounding
                ub *= ub
                view = bound2[si, sj]
                np.minimum(view, ub, out=view)

    def hot_cells(threshold: float) -> np.ndarray:
        """256 x 256 flags (x major) by the top byte of x and y: can a candidate there reach threshold?"""
        flags = coarse >= threshold
        if nc < 256:
            flags = np.repeat(np.repeat(flags, 256 // nc, axis=0), 256 // nc, axis=1)
        return flags.ravel()

    def refresh_coarse() -> None:
        """Coarse maxima of the bound grid (used for the stage-1 mask and the update reach)."""
        cols = bound2[:, 0::f].copy()  # strided maxima: numpy's reduce over a short axis is slow
        for b in range(1, f):
            np.maximum(cols, bound2[:, b::f], out=cols)
        coarse[...] = cols[0::f]
        for a in range(1, f):
            np.maximum(coarse, cols[a::f], out=coarse)
        reach_box[0] = min(1.0, math.sqrt(coarse.max()))

    def exact_d2(cand: np.ndarray, k: int, bound: float) -> np.ndarray:
        """Exact nearest d^2 of candidates whose nearest sample lies within sqrt(bound)."""
        if k * len(cand) <= 20_000:  # a brute-force pass is cheaper than the grid gather here
            return _nearest_d2(cand, points[:k], toroidal)
        rings = 1 if bound * gp * gp <= 1.0 else 2 if bound * gp * gp <= 4.0 else 0
        if rings == 0 or (toroidal and gp < 2 * rings + 1):
            return _nearest_d2(cand, points[:k], toroidal)
        # The nearest sample is within sqrt(bound) <= rings cells: the (2 rings + 1)^2 block holds it.
        off = ring_offsets[rings]
        ci = (cand[:, 0] * gp).astype(np.int64)
        cj = (cand[:, 1] * gp).astype(np.int64)
        np.minimum(ci, gp - 1, out=ci)
        np.minimum(cj, gp - 1, out=cj)
        if toroidal:
            flat = ((ci[:, None] + off[None, :, 0]) % gp + pad) * stride + (cj[:, None] + off[None, :, 1]) % gp + pad
        else:
            flat = ((ci + pad) * stride + cj + pad)[:, None] + (off[:, 0] * stride + off[:, 1])[None, :]
        dx = slot_x.take(flat, axis=0).reshape(len(cand), -1)
        dy = slot_y.take(flat, axis=0).reshape(len(cand), -1)
        np.subtract(cand[:, 0:1], dx, out=dx)
        np.subtract(cand[:, 1:2], dy, out=dy)
        if toroidal:
            dx -= np.round(dx)
            dy -= np.round(dy)
        dx *= dx
        dy *= dy
        dx += dy
        d2 = np.fmin.reduce(dx, axis=1)  # NaN (empty slot) ignored; a sample exists within the block
        if overflow:  # samples of full cells, not in the slots (NaN from an empty block is ignored)
            d2 = np.fmin(d2, _nearest_d2(cand, points[overflow], toroidal))
        return d2

    def search(pairs: np.ndarray, k: int):
        """(index, d2) of the exact argmax of the nearest distance among the candidates given as
        raw (M, 2) uint64 outputs (first on ties).

        The CHUNK candidates of largest bound are searched exactly first; then only those whose
        bound still reaches the best d^2 found (bounds are upper bounds, so nobody else can win).
        """
        cell = pairs[:, 0] >> drop  # floor(x * gb): the top `level` bits of the raw output
        cell <<= np.uint64(level)
        cell |= pairs[:, 1] >> drop
        cb = flat_bound.take(cell.view(np.int64))
        if len(cb) > CHUNK:
            first = np.argpartition(cb, len(cb) - CHUNK)[len(cb) - CHUNK:]
        else:
            first = np.arange(len(cb))
        d2 = exact_d2(_unit(pairs[first]), k, cb[first].max())
        best = d2.max()
        winner = int(first[d2 == best].min())
        pool = np.flatnonzero(cb >= best)
        if pool.size > len(first):
            done = np.zeros(len(cb), dtype=bool)
            done[first] = True
            pool = pool[~done[pool]]
            pool = pool[np.argsort(-cb[pool], kind="stable")]
            while pool.size:
                chunk, pool = pool[:CHUNK], pool[CHUNK:]
                d2 = exact_d2(_unit(pairs[chunk]), k, cb[chunk[0]])
                top = d2.max()
                if top >= best:
                    first_top = int(chunk[d2 == top].min())
                    winner = first_top if top > best else min(winner, first_top)  # argmax tie rule
                    best = top
                if pool.size:
                    pool = pool[cb[pool] >= best]
        return winner, best

    bitgen = rng.bit_generator
    drop = np.uint64(64 - level)
    add(0, rng.random(2))
    hot, threshold, refresh, alpha = None, np.inf, 0, ALPHA
    key = np.empty(0, dtype=np.uint16)
    for k in range(1, n):
        m = k * quality
        raw = bitgen.random_raw(2 * m)  # the stream of candidate_stream(rng, k, quality, 2)
        pairs = raw.reshape(m, 2)
        if hot is not None and m >= STAGE1_FROM:
            # Coarse cell key: top byte of x (high byte) and of y (low byte), byte copies only.
            if key.size < m:
                key = np.empty(2 * m, dtype=np.uint16)
            bytes_in, bytes_out = raw.view(np.uint8), key[:m].view(np.uint8)
            bytes_out[0::2] = bytes_in[15::16]  # little-endian: byte 7 of each uint64 is its top byte
            bytes_out[1::2] = bytes_in[7::16]
            keep = np.flatnonzero(hot.take(key[:m]))
            if keep.size:
                local, best = search(pairs[keep], k)
                if best >= threshold:  # every candidate left out has a bound < threshold <= best
                    add(k, _unit(pairs[keep[local]]))
                    if k >= refresh:
                        refresh_coarse()
                        threshold = alpha * best
                        hot, refresh = hot_cells(threshold), k + max(4, k // 32)
                    continue
            alpha *= 0.9  # the threshold was too high for this step: lower it from now on
        winner, best = search(pairs, k)
        add(k, _unit(pairs[winner]))
        if k >= refresh:
            refresh_coarse()
            if m * 2 >= STAGE1_FROM:
                threshold = alpha * best
                hot = hot_cells(threshold)
            refresh = k + max(4, k // 32)
    return points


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


SHIPPED_DIR = Path(__file__).resolve().parent.parent / "data" / "best_candidate"
# (seed, toroidal, n) of the shipped q = 10, 2-D tables: the study's seeds 0-3 on both metrics,
# and a longer torus table for the default seed.
SHIPPED = [(seed, torus, 4096) for seed in range(4) for torus in (True, False)] + [(0, True, 16384)]


def shipped_name(seed: int, toroidal: bool, n: int, quality: int = 10) -> str:
    return f"q{quality}-{'torus' if toroidal else 'plane'}-seed{seed}-n{n}.npy"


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
    key = hashlib.sha1(f"{dim}-{seed}-{quality}-{toroidal}".encode()).hexdigest()[:16]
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
