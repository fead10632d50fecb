"""Farthest-point optimization on the unit torus (Schloemer, Heck & Deussen 2011, "Farthest-Point Optimized Point
Sets with Maximized Minimum Distance", their local variant).

FPO removes a point x and puts it back at the farthest point of the others near it: the centre of the largest
empty circle among the Voronoi vertices around x's old place, the circumcentres of Delaunay triangles of its
neighbours. x moves only where that circle's radius beats its nearest-neighbour distance, so the global minimum
distance never decreases. Distances are on the torus.

- sweep_sequential(): the paper's sweep, point after point; the candidates are the circumcentres of every triple
  of x's NEAREST nearest neighbours (a superset of the Voronoi vertices around x's spot), each counted with its
  true empty radius against x's LOCAL nearest neighbours, where no point farther away could be nearer.
- sweep() (what the method runs): every point at once, vectorized. Each point's candidates are the circumcentres of
  the triples (its nearest neighbour q, a, b) of its NEAREST neighbours: the Voronoi vertices of q's cell, one of
  which is at least as far from every point as x's old place (the distance to q is convex on q's cell). Empty
  radii come from a KD-tree of all points; a point moves when its radius beats its spacing and no moving point of
  larger gain lands closer than the larger of their radii (those wait for the next sweep). So every moved point
  ends at least its radius from every point, old or moved.

Starting from uniform random points, sweeps repeat until the minimum distance grows by less than CONVERGED over
WINDOW sweeps (or MAX_SWEEPS), or exactly `iterations` sweeps when given. The paper reports rho = d_min / d_hex ~
0.93; here 0.92-0.935 at n = 64-1024 (bench-patterns measures it against the sequential sweep).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

NEAREST = 9  # the candidates: circumcentres of every triple of the 9 nearest neighbours (84 triples)
LOCAL = 24  # the neighbours a candidate's empty radius is measured against
CONVERGED = 1e-3  # relative growth of the minimum distance over WINDOW sweeps at which FPO has converged
WINDOW = 25
MAX_SWEEPS = 1000


def _triples(k: int) -> np.ndarray:
    """Every triple of k neighbours (the sequential reference's candidates)."""
    return np.array(list(itertools.combinations(range(k), 3)), dtype=np.int64).reshape(-1, 3)


def _triples_with_nearest(k: int) -> np.ndarray:
    """The triples (nearest, a, b) of k neighbours: the Voronoi vertices of the nearest neighbour's cell, one of
    which is at least as far from every point as the point's old place (the distance to that neighbour is convex
    on its cell, so its maximum is at a vertex)."""
    return np.array([(0, a, b) for a, b in itertools.combinations(range(1, k), 2)], dtype=np.int64).reshape(-1, 3)


def _wrap(d: np.ndarray) -> np.ndarray:
    d -= np.rint(d)
    return d


def nearest_distances(x: np.ndarray) -> np.ndarray:
    """Each point's distance to its nearest other point on the torus."""
    from scipy.spatial import cKDTree

    d, _ = cKDTree(np.mod(x, 1.0), boxsize=1.0).query(np.mod(x, 1.0), k=2)
    return d[:, 1]


def sweep_sequential(x: np.ndarray) -> int:
    """One FPO sweep point after point (the paper's order: the reference bench-patterns times), x (n, 2) in place;
    the number of points moved."""
    n = len(x)
    local = min(LOCAL, n - 1)
    near_k = min(NEAREST, local)
    triples = _triples(near_k)
    moved = 0
    for i in range(n):
        rel = _wrap(x - x[i])
        d2 = rel[:, 0] * rel[:, 0] + rel[:, 1] * rel[:, 1]
        d2[i] = np.inf
        idx = np.argpartition(d2, local - 1)[:local]
        idx = idx[np.argsort(d2[idx], kind="stable")]
        pts = rel[idx]
        reach2 = d2[idx[-1]] if local < n - 1 else np.inf  # nothing beyond the local set when it holds everyone
        current = d2[idx[0]]
        a, b, c = pts[triples[:, 0]], pts[triples[:, 1]], pts[triples[:, 2]]
        den = 2 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1]) + c[:, 0] * (a[:, 1] - b[:, 1]))
        ok = np.abs(den) > 1e-300
        if not ok.any():
            continue
        a, b, c, den = a[ok], b[ok], c[ok], den[ok]
        a2, b2, c2 = (a * a).sum(1), (b * b).sum(1), (c * c).sum(1)
        cx = (a2 * (b[:, 1] - c[:, 1]) + b2 * (c[:, 1] - a[:, 1]) + c2 * (a[:, 1] - b[:, 1])) / den
        cy = (a2 * (c[:, 0] - b[:, 0]) + b2 * (a[:, 0] - c[:, 0]) + c2 * (b[:, 0] - a[:, 0])) / den
        keep = (np.abs(cx) < 0.5) & (np.abs(cy) < 0.5)  # within half a period: its torus distances are plain
        cx, cy = cx[keep], cy[keep]
        if cx.size == 0:
            continue
        dx = pts[None, :, 0] - cx[:, None]
        dy = pts[None, :, 1] - cy[:, None]
        if local == n - 1:  # every point is local: distances to their nearest periodic image
            dx -= np.rint(dx)
            dy -= np.rint(dy)
        r2 = (dx * dx + dy * dy).min(axis=1)
        if local < n - 1:
            r2 = np.where(np.sqrt(cx * cx + cy * cy) + np.sqrt(r2) <= math.sqrt(reach2), r2, -1.0)
        best = int(np.argmax(r2))
        if r2[best] > current:
            x[i, 0] = (x[i, 0] + cx[best]) % 1.0
            x[i, 1] = (x[i, 1] + cy[best]) % 1.0
            moved += 1
    return moved


def _circumcentres(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    den = 2 * (a[..., 0] * (b[..., 1] - c[..., 1]) + b[..., 0] * (c[..., 1] - a[..., 1])
               + c[..., 0] * (a[..., 1] - b[..., 1]))
    ok = np.abs(den) > 1e-300
    den = np.where(ok, den, 1.0)
    a2, b2, c2 = (a * a).sum(-1), (b * b).sum(-1), (c * c).sum(-1)
    cx = (a2 * (b[..., 1] - c[..., 1]) + b2 * (c[..., 1] - a[..., 1]) + c2 * (a[..., 1] - b[..., 1])) / den
    cy = (a2 * (c[..., 0] - b[..., 0]) + b2 * (a[..., 0] - c[..., 0]) + c2 * (b[..., 0] - a[..., 0])) / den
    return cx, cy, ok & (np.abs(cx) < 0.5) & (np.abs(cy) < 0.5)


def sweep(x: np.ndarray) -> int:
    """One FPO sweep over all points at once, x (n, 2) in place; the number of points moved.

    Every point's best candidate (as sweep_sequential finds it, its empty radius r measured against every other
    point through a KD-tree on the torus) is found at once; a point moves when r beats its nearest-neighbour
    distance and no other moving point with a larger gain lands closer than the larger of their radii (the rest
    wait for the next sweep). So every point that moves ends at least r from every point, old or moved, and the
    global minimum distance never decreases."""
    from scipy.spatial import cKDTree

    n = len(x)
    near_k = min(NEAREST, n - 1)
    triples = _triples_with_nearest(near_k)
    wrapped = np.mod(x, 1.0)
    tree = cKDTree(wrapped, boxsize=1.0)
    dist, idx = tree.query(wrapped, k=near_k + 1)
    current = dist[:, 1]
    rel = _wrap(wrapped[idx[:, 1:]] - wrapped[:, None, :])  # (n, k, 2) neighbours around each point
    cx, cy, ok = _circumcentres(rel[:, triples[:, 0]], rel[:, triples[:, 1]], rel[:, triples[:, 2]])
    owner = np.broadcast_to(np.arange(n)[:, None], ok.shape)[ok]
    cand = np.mod(np.stack([cx[ok], cy[ok]], axis=1) + wrapped[owner], 1.0)
    if cand.size == 0:
        return 0
    d, j = tree.query(cand, k=2)
    radius = np.where(j[:, 0] == owner, d[:, 1], d[:, 0])  # the empty radius without the point itself
    best = np.full(n, -1.0)
    np.maximum.at(best, owner, radius)
    take = np.flatnonzero(radius == best[owner])
    take = take[np.unique(owner[take], return_index=True)[1]]  # one candidate per point (its first best)
    who, where, r = owner[take], cand[take], radius[take]
    gain = r > current[who]
    who, where, r = who[gain], where[gain], r[gain]
    if who.size == 0:
        return 0
    gain = r - current[who]
    if who.size > 1:
        pairs = cKDTree(where, boxsize=1.0).query_pairs(float(r.max()), output_type="ndarray")
        if pairs.size:
            pd = _wrap(where[pairs[:, 0]] - where[pairs[:, 1]])
            close = np.hypot(pd[:, 0], pd[:, 1]) < np.maximum(r[pairs[:, 0]], r[pairs[:, 1]])
            pairs = pairs[close]
            a, b = pairs[:, 0], pairs[:, 1]
            lose = np.where((gain[a] > gain[b]) | ((gain[a] == gain[b]) & (a < b)), b, a)
            keep = np.ones(who.size, dtype=bool)
            keep[lose] = False
            who, where = who[keep], where[keep]
    x[who] = where
    return int(who.size)


def optimize(points: np.ndarray, iterations: int | None = None, step=None) -> tuple[np.ndarray, int]:
    """(points, sweeps done): FPO sweeps on the torus from these points, `iterations` of them or until converged
    (the minimum distance grew by less than CONVERGED over the last WINDOW sweeps, or MAX_SWEEPS). step: the sweep
    (sweep, or sweep_sequential for the paper's order)."""
    step = sweep if step is None else step
    x = np.array(points, dtype=np.float64)
    if len(x) < 4:
        return x, 0
    sweeps = iterations if iterations is not None else MAX_SWEEPS
    history = [float(nearest_distances(x).min())]
    done = 0
    for done in range(1, sweeps + 1):
        if step(x) == 0:
            break
        if iterations is None:
            history.append(float(nearest_distances(x).min()))
            if len(history) > WINDOW and history[-1] < history[-1 - WINDOW] * (1 + CONVERGED):
                break
    return x, done


def fpo(n, dim, rng, iterations=None):
    out = optimize(rng.random((n, dim)), iterations)[0]
    return np.minimum(out, np.nextafter(1.0, 0.0))
