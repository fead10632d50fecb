"""Lloyd relaxation to a centroidal Voronoi tessellation (CVT) on the unit torus (Lloyd 1982; the CVT sampling of
Du, Faber & Gunzburger 1999, UTK's and scipy.stats.qmc's `lloyd`, here periodic).

Each step moves every point to the centroid of its Voronoi cell on the torus, all at once. The cells come from one
Delaunay triangulation (scipy.spatial, Qhull) of the points and their periodic copies within a margin of the unit
square: every triangle (a, b, c) with circumcentre C gives vertex a the two triangles (a, m_ab, C) and (a, C, m_ca)
of its cell (m: edge midpoints), with signed areas, so obtuse triangles (C outside) sum to the right polygon too.
Cell areas and centroids are these triangles' sums. Starting from uniform random points, the steps repeat until no
point moves more than CONVERGED x d_hex(N) (d_hex: the hexagonal packing distance) or MAX_ITERATIONS steps, or for
exactly `iterations` steps when given. The result is a local minimum of the CVT energy: evenly spaced, often with
patches of hexagonal order (Lloyd's regularity, visible as a ring of peaks in the periodogram).
"""

from __future__ import annotations

import math

import numpy as np

CONVERGED = 1e-3  # largest move, in units of d_hex, at which the relaxation has converged
MAX_ITERATIONS = 2000
MARGIN = 3.0  # periodic copies within MARGIN x the mean spacing of the square's sides


def _hex(n: int) -> float:
    return math.sqrt(2.0 / (math.sqrt(3.0) * n))


def tiled(points: np.ndarray, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """The points and their periodic copies within `margin` outside the unit square, and each one's original
    index (the originals first)."""
    n = len(points)
    copies, index = [points], [np.arange(n)]
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            if sx == 0 and sy == 0:
                continue
            moved = points + (sx, sy)
            near = ((moved > -margin) & (moved < 1 + margin)).all(axis=1)
            copies.append(moved[near])
            index.append(np.flatnonzero(near))
    return np.concatenate(copies), np.concatenate(index)


def centroids(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centroids, areas) of the Voronoi cells of points on the unit torus: centroids unwrapped next to their
    points (a centroid may lie outside [0, 1)); areas sum to 1 (checked: a cell that reached past the periodic
    copies within the margin is computed again from all eight copies)."""
    n = len(points)
    out = _centroids(points, min(1.0, MARGIN * math.sqrt(1.0 / n)))
    if abs(math.fsum(out[1]) - 1.0) > 1e-9:  # a cell reached past the margin's copies: all eight copies
        out = _centroids(points, 1.0)
    return out


def _centroids(points: np.ndarray, margin: float) -> tuple[np.ndarray, np.ndarray]:
    from scipy.spatial import Delaunay

    n = len(points)
    cloud, _ = tiled(points, margin)
    tri = Delaunay(cloud)
    s = tri.simplices
    a, b, c = cloud[s[:, 0]], cloud[s[:, 1]], cloud[s[:, 2]]
    # Orient every triangle counter-clockwise.
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    flip = cross < 0
    s = s.copy()
    s[flip, 1], s[flip, 2] = s[flip, 2], s[flip, 1].copy()
    a, b, c = cloud[s[:, 0]], cloud[s[:, 1]], cloud[s[:, 2]]
    d = 2 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1]) + c[:, 0] * (a[:, 1] - b[:, 1]))
    a2, b2, c2 = (a * a).sum(1), (b * b).sum(1), (c * c).sum(1)
    centre = np.stack([(a2 * (b[:, 1] - c[:, 1]) + b2 * (c[:, 1] - a[:, 1]) + c2 * (a[:, 1] - b[:, 1])) / d,
                       (a2 * (c[:, 0] - b[:, 0]) + b2 * (a[:, 0] - c[:, 0]) + c2 * (b[:, 0] - a[:, 0])) / d], axis=1)
    area = np.zeros(n)
    moment = np.zeros((n, 2))
    for k in range(3):  # vertex k of each triangle, its next (k + 1) and previous (k + 2) in counter-clockwise order
        v, nxt, prv = s[:, k], s[:, (k + 1) % 3], s[:, (k + 2) % 3]
        keep = v < n  # cells of the originals only
        p = cloud[v[keep]]
        m1 = (p + cloud[nxt[keep]]) / 2
        m2 = (p + cloud[prv[keep]]) / 2
        cc = centre[keep]
        for q, r in ((m1, cc), (cc, m2)):
            w = ((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])) / 2
            np.add.at(area, v[keep], w)
            np.add.at(moment, v[keep], w[:, None] * (p + q + r) / 3)
    return moment / area[:, None], area


def relax(points: np.ndarray, iterations: int | None = None) -> tuple[np.ndarray, int, float]:
    """(points, steps taken, the last step's largest move in units of d_hex): Lloyd steps on the torus."""
    x = np.array(points, dtype=np.float64)
    unit = _hex(len(x))
    steps = iterations if iterations is not None else MAX_ITERATIONS
    move = math.inf
    done = 0
    for done in range(1, steps + 1):
        target, _ = centroids(x)
        move = float(np.sqrt(((target - x) ** 2).sum(axis=1)).max()) / unit
        x = np.mod(target, 1.0)
        if iterations is None and move < CONVERGED:
            break
    return x, done, move


def lloyd(n, dim, rng, iterations=None):
    return relax(rng.random((n, dim)), iterations)[0]
