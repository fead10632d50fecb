"""Analysis agrees with scipy and with brute force."""

import itertools

import numpy as np
import pytest

from addon.core.measures import analysis
from addon.core.samplers.registry import generate


def l2_star_long_double(x):
    n, d = x.shape
    xl = x.astype(np.longdouble)
    sq = (np.longdouble(3) ** -d - np.longdouble(2) ** (1 - d) / n * np.prod(1 - xl * xl, axis=1).sum()
          + np.prod(1 - np.maximum(xl[:, None, :], xl[None, :, :]), axis=2).sum() / n / n)
    return float(np.sqrt(sq))


@pytest.mark.parametrize("name, dim", [("random", 2), ("jitter", 2), ("sobol", 5), ("halton", 3)])
def test_l2_star_matches_scipy_and_extended_precision(name, dim):
    """Against scipy to 1e-12 relative; scipy's own rounding is 1.6e-12 off on Halton 256 x 3-D,
    so there the standard is an 80-bit long-double evaluation (ours is within 1e-13 of it)."""
    from scipy.stats import qmc

    pts = generate(name, 256 if name != "jitter" else 225, dim=dim, seed=1)
    ours = analysis.l2_star_discrepancy(pts)
    exact = l2_star_long_double(pts)
    assert abs(ours - exact) <= 1e-13 * exact
    if name != "halton":
        ref = qmc.discrepancy(pts, method="L2-star")
        assert abs(ours - ref) <= 1e-12 * ref


def test_l2_star_chunking_changes_nothing(monkeypatch):
    pts = generate("random", 300, dim=4, seed=2)
    whole = analysis.l2_star_discrepancy(pts)
    monkeypatch.setattr(analysis, "L2_CHUNK_ELEMENTS", 4 * 300 * 7)  # 7 rows per chunk
    assert abs(analysis.l2_star_discrepancy(pts) - whole) <= 1e-14


def brute_star(points):
    """Every anchored box whose corner is at point coordinates or 1, open and closed counts."""
    n = len(points)
    xs = sorted(set(points[:, 0]) | {1.0})
    ys = sorted(set(points[:, 1]) | {1.0})
    worst = 0.0
    for a, b in itertools.product(xs, ys):
        closed = np.count_nonzero((points[:, 0] <= a) & (points[:, 1] <= b))
        opened = np.count_nonzero((points[:, 0] < a) & (points[:, 1] < b))
        worst = max(worst, closed / n - a * b, a * b - opened / n)
    return worst


@pytest.mark.parametrize("name", ["random", "halton", "regular", "hammersley"])
def test_exact_star_discrepancy_equals_brute_force(name):
    pts = generate(name, 36, seed=3)
    assert analysis.star_discrepancy_2d(pts) == pytest.approx(brute_star(pts), abs=1e-15)


def test_min_distance_rho_and_coverage_radius():
    grid = generate("regular", 100)  # cell centres, spacing 0.1
    assert analysis.min_distance(grid) == pytest.approx(0.1)
    assert analysis.normalized_radius(grid) == pytest.approx(0.1 / analysis.hexagonal_distance(100))
    # Regular grid: the largest empty circle sits between four centres (torus) or at a corner.
    assert analysis.coverage_radius(grid, toroidal=True) == pytest.approx(0.05 * np.sqrt(2))
    assert analysis.coverage_radius(grid) == pytest.approx(0.05 * np.sqrt(2))
    pts = generate("random", 200, seed=5)
    from scipy.spatial import cKDTree

    probes = np.random.default_rng(0).random((200_000, 2))
    for toroidal in (False, True):
        cover = analysis.coverage_radius(pts, toroidal)
        d, _ = cKDTree(pts, boxsize=1.0 if toroidal else None).query(probes)
        assert d.max() <= cover + 1e-12 and d.max() > 0.9 * cover
    # Non-toroidal corner case: a single point in the middle leaves the corners farthest away.
    assert analysis.coverage_radius(np.array([[0.5, 0.5]])) == pytest.approx(np.sqrt(0.5))


def test_periodogram_dc_image_and_bad_input():
    pts = generate("jitter", 256, seed=6)
    spec = analysis.periodogram(pts, 8)
    assert spec["image"].shape == (17, 17) and spec["image"][8, 8] == 0.0
    full = np.abs(np.exp(-2j * np.pi * (pts @ np.array([3.0, -2.0]))).sum()) ** 2 / 256
    assert spec["image"][8 - 2, 8 + 3] == pytest.approx(full)  # row ky = -2, column kx = 3
    # Jitter suppresses low frequencies compared with random.
    rnd = analysis.periodogram(generate("random", 256, seed=6), 8)
    assert spec["radial_mean"][0] < rnd["radial_mean"][0]
    with pytest.raises(ValueError, match="k_max"):
        analysis.periodogram(pts, 0)
    with pytest.raises(ValueError, match="points"):
        analysis.star_discrepancy_2d(generate("random", 5000))
