"""Mitchell's best-candidate sampling: sample k+1 is the farthest of k*q uniform candidates.

The argmax is exact (the same point a naive O(k*q*k) search picks from the same candidate
stream): a grid keeps, per cell, an upper bound of the distance from any spot in the cell to
its nearest sample; candidates are searched exactly in decreasing bound order only until the
next bound cannot beat the best. Tables are cached on disk (the method is slow) and any
prefix of a table is itself a best-candidate pattern (progressive).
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


def _best_candidate_2d(n, rng, quality, toroidal):
    gp = max(1, int(math.sqrt(n / 2)))  # point grid: ~2 samples per cell at the end
    cap = 12
    cell_x = np.full((gp, gp, cap), np.nan)
    cell_y = np.full((gp, gp, cap), np.nan)
    fill = np.zeros((gp, gp), dtype=np.int64)
    gb = 16 * gp  # bound grid, much finer than the spacing so the bounds are tight
    bcell = 1.0 / gb
    half_diag = bcell * math.sqrt(0.5)
    centres = (np.arange(gb) + 0.5) * bcell
    bound2 = np.full((gb, gb), np.inf)  # squared upper bound of nearest-sample distance per cell
    points = np.empty((n, 2))
    offsets = np.array([(a, b) for a in range(-2, 3) for b in range(-2, 3)])
    reach_box = [1.0]
    overflow = []  # indices of points whose cell was full (searched by brute force)

    def add(k, p):
        points[k] = p
        i, j = min(int(p[0] * gp), gp - 1), min(int(p[1] * gp), gp - 1)
        if fill[i, j] < cap:
            cell_x[i, j, fill[i, j]], cell_y[i, j, fill[i, j]] = p
            fill[i, j] += 1
        else:
            overflow.append(k)
        if k < 512 or k % 32 == 1:  # a stale (larger) reach only widens the update window: still correct
            reach_box[0] = min(1.0, math.sqrt(bound2.max()))  # inf before the first sample: the whole square
        reach = reach_box[0]
        lo = np.floor((p - reach) * gb).astype(int)
        hi = np.floor((p + reach) * gb).astype(int) + 1
        if toroidal:
            ii = np.arange(lo[0], hi[0] + 1) % gb if hi[0] - lo[0] < gb else np.arange(gb)
            jj = np.arange(lo[1], hi[1] + 1) % gb if hi[1] - lo[1] < gb else np.arange(gb)
            ii, jj = np.unique(ii), np.unique(jj)
        else:
            ii = np.arange(max(lo[0], 0), min(hi[0], gb - 1) + 1)
            jj = np.arange(max(lo[1], 0), min(hi[1], gb - 1) + 1)
        dx = centres[ii] - p[0]
        dy = centres[jj] - p[1]
        if toroidal:
            dx -= np.round(dx)
            dy -= np.round(dy)
        ub = np.sqrt(dx[:, None] ** 2 + dy[None, :] ** 2) + half_diag
        ub = ub * (1.0 + 1e-12) + 1e-300  # a true upper bound despite rounding
        sub = bound2[np.ix_(ii, jj)]
        bound2[np.ix_(ii, jj)] = np.minimum(sub, ub * ub)

    def exact_d2(cand: np.ndarray, k: int) -> np.ndarray:
        if k * len(cand) <= 40_000:  # a brute-force pass is cheaper than the grid gather here
            return _nearest_d2(cand, points[:k], toroidal)
        ci = np.minimum((cand[:, 0] * gp).astype(np.int64), gp - 1)
        cj = np.minimum((cand[:, 1] * gp).astype(np.int64), gp - 1)
        ni = ci[:, None] + offsets[None, :, 0]
        nj = cj[:, None] + offsets[None, :, 1]
        if toroidal:
            ni, nj = ni % gp, nj % gp
            valid = np.ones(ni.shape, dtype=bool)
        else:
            valid = (ni >= 0) & (ni < gp) & (nj >= 0) & (nj < gp)
            ni, nj = np.clip(ni, 0, gp - 1), np.clip(nj, 0, gp - 1)
        px = np.where(valid[:, :, None], cell_x[ni, nj], np.nan).reshape(len(cand), -1)
        py = np.where(valid[:, :, None], cell_y[ni, nj], np.nan).reshape(len(cand), -1)
        dx = cand[:, 0:1] - px
        dy = cand[:, 1:2] - py
        if toroidal:
            dx -= np.round(dx)
            dy -= np.round(dy)
        d2 = np.fmin.reduce(dx * dx + dy * dy, axis=1)  # NaN (empty slot) ignored
        d2 = np.where(np.isnan(d2), np.inf, d2)
        # Points beyond the 5x5 block lie >= 2 cells away; search everything where that could matter.
        unsure = d2 > (2.0 / gp) ** 2
        if toroidal and gp < 5:
            unsure[:] = True
        if unsure.any():
            d2[unsure] = _nearest_d2(cand[unsure], points[:k], toroidal)
        if overflow:
            d2 = np.minimum(d2, _nearest_d2(cand, points[overflow], toroidal))
        return d2

    add(0, rng.random(2))
    for k in range(1, n):
        cand = candidate_stream(rng, k, quality, 2)
        bi = np.minimum((cand[:, 0] * gb).astype(np.int64), gb - 1)
        bj = np.minimum((cand[:, 1] * gb).astype(np.int64), gb - 1)
        cb = bound2[bi, bj]
        winner = int(np.argmax(cb))
        best = exact_d2(cand[winner:winner + 1], k)[0]
        pool = np.flatnonzero(cb >= best)  # nobody else can reach best (bounds are upper bounds)
        pool = pool[np.argsort(-cb[pool], kind="stable")]
        while pool.size:
            chunk, pool = pool[:32], pool[32:]
            d2 = exact_d2(cand[chunk], k)
            top = d2.max()
            if top >= best:
                first_top = int(chunk[d2 == top].min())
                winner = first_top if top > best else min(winner, first_top)  # argmax tie rule
                best = top
            pool = pool[cb[pool] >= best]
        add(k, cand[winner])
    return points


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
    """The registry's cache hook: a cached table for uniform metrics and n >= CACHE_FROM."""
    if density is not None or n is None or n < CACHE_FROM:
        return None
    return cached_table(n, dim, seed, quality, toroidal)
