"""Optimized blue noise (addon/core/samplers/lloyd.py, fpo.py) audited from the definitions: Lloyd's result is a
centroidal Voronoi tessellation (each point at its cell's centroid, the cells from scipy.spatial.Voronoi of the
3 x 3 tiled points and the shoelace formula), farthest-point optimization reaches rho >= 0.9 and never lowers the
minimum distance; same seed, same bits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from addon.core.measures.analysis import min_distance, normalized_radius
from addon.core.samplers import fpo as fpo_module
from addon.core.samplers import lloyd as lloyd_module
from addon.core.samplers.poisson import hexagonal_distance
from addon.core.samplers.registry import generate

AUDIT = settings(max_examples=6, deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(0, 2**32 - 1)


def voronoi_centroids(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroids and areas of the torus Voronoi cells: scipy's Voronoi of the 3 x 3 tiled points, each original's
    region as a polygon (vertices ordered by angle: cells are convex), the shoelace formula."""
    from scipy.spatial import Voronoi

    n = len(points)
    tiles = [points + (sx, sy) for sx in (0, -1, 1) for sy in (0, -1, 1)]
    vor = Voronoi(np.concatenate(tiles))
    out, areas = np.zeros((n, 2)), np.zeros(n)
    for i in range(n):
        region = vor.regions[vor.point_region[i]]
        assert -1 not in region and region
        poly = vor.vertices[region]
        poly = poly[np.argsort(np.arctan2(*(poly - poly.mean(0)).T[::-1]))]
        x, y = poly[:, 0], poly[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        cross = x * yn - xn * y
        area = cross.sum() / 2
        out[i] = [((x + xn) * cross).sum() / (6 * area), ((y + yn) * cross).sum() / (6 * area)]
        areas[i] = area
    return out, areas


@AUDIT
@given(n=st.integers(5, 200), seed=seeds)
def test_lloyd_cells_are_the_voronoi_cells(n, seed):
    x = np.random.default_rng(seed).random((n, 2))
    got, area = lloyd_module.centroids(x)
    want, want_area = voronoi_centroids(x)
    assert np.allclose(got, want, atol=1e-9) and np.allclose(area, want_area, atol=1e-12)
    assert math.fsum(area) == pytest.approx(1.0, abs=1e-12)


@AUDIT
@given(n=st.sampled_from([16, 64, 150]), seed=seeds)
def test_lloyd_converges_to_a_centroidal_voronoi_tessellation(n, seed):
    points = generate("lloyd", n, seed=seed)
    cent, area = voronoi_centroids(points)
    off = np.hypot(*(cent - points).T)
    assert off.max() <= 2 * lloyd_module.CONVERGED * hexagonal_distance(n)  # each point (near) its cell's centroid
    assert area.max() / area.min() < 1.6 and normalized_radius(points, toroidal=True) > 0.6
    assert np.array_equal(points, generate("lloyd", n, seed=seed))


def test_lloyd_iterations_are_lloyd_steps_from_uniform_points():
    start = np.random.default_rng(5).random((40, 2))  # what generate draws for seed 5
    x = start.copy()
    for _ in range(3):
        x = np.mod(voronoi_centroids(x)[0], 1.0)
    assert np.allclose(generate("lloyd", 40, seed=5, iterations=3), x, atol=1e-12)
    with pytest.raises(ValueError, match=r"iterations: lloyd allows \[1, 10000\], got 0"):
        generate("lloyd", 40, iterations=0)
    with pytest.raises(ValueError, match=r"dim: lloyd allows an integer in \[2, 2\]"):
        generate("lloyd", 40, dim=3)


@settings(AUDIT, max_examples=4)
@given(n=st.sampled_from([64, 100, 144]), seed=seeds)
def test_fpo_reaches_rho_0_9(n, seed):
    points = generate("fpo", n, seed=seed)
    assert normalized_radius(points, toroidal=True) >= 0.9
    assert np.array_equal(points, generate("fpo", n, seed=seed)) and (points >= 0).all() and (points < 1).all()


@AUDIT
@given(n=st.integers(4, 120), seed=seeds, sequential=st.booleans())
def test_fpo_sweeps_never_lower_the_minimum_distance(n, seed, sequential):
    x = np.random.default_rng(seed).random((n, 2))
    step = fpo_module.sweep_sequential if sequential else fpo_module.sweep
    before = min_distance(x, toroidal=True)
    for _ in range(4):
        step(x)
        x = np.mod(x, 1.0)
        after = min_distance(x, toroidal=True)
        assert after >= before * (1 - 1e-12)
        before = after


def test_fpo_iterations_and_refusals():
    one = generate("fpo", 64, seed=2, iterations=1)
    x = np.random.default_rng(2).random((64, 2))
    fpo_module.sweep(x)
    assert np.allclose(one, np.mod(x, 1.0), rtol=0, atol=1e-15)  # one sweep of generate's uniform start
    assert normalized_radius(generate("fpo", 64, seed=2), True) > normalized_radius(one, True)
    with pytest.raises(ValueError, match=r"iterations: fpo allows \[1, 10000\], got -1"):
        generate("fpo", 64, iterations=-1)


# ---------------------------------------------------------------- orthogonal arrays over GF(p^k)

PRIME_POWERS = [4, 8, 9, 16, 25, 27, 32, 49, 64, 81, 121, 125, 128]


def brute_poly_mul(a: int, b: int, p: int, k: int, f: list[int]) -> int:
    """a * b in GF(p^k): the digits as polynomials over GF(p), multiplied term by term, divided by f (monic)."""
    da = [(a // p**i) % p for i in range(k)]
    db = [(b // p**i) % p for i in range(k)]
    prod = [0] * (2 * k - 1)
    for i, x in enumerate(da):
        for j, y in enumerate(db):
            prod[i + j] = (prod[i + j] + x * y) % p
    for m in range(2 * k - 2, k - 1, -1):
        c = prod[m]
        for i in range(k + 1):
            prod[m - k + i] = (prod[m - k + i] - c * f[i]) % p
    return sum(v * p**i for i, v in enumerate(prod[:k]))


@pytest.mark.parametrize("q", PRIME_POWERS)
def test_galois_field_tables_are_the_field(q):
    from addon.core.samplers import galois_field as gf

    p, k = gf.factor_prime_power(q)
    add, mul = gf.tables(q)
    f = gf.irreducible(p, k)
    rng = np.random.default_rng(q)
    for a, b in rng.integers(0, q, size=(300, 2)).tolist():
        da, db = [(a // p**i) % p for i in range(k)], [(b // p**i) % p for i in range(k)]
        assert add[a, b] == sum(((x + y) % p) * p**i for i, (x, y) in enumerate(zip(da, db)))
        assert mul[a, b] == brute_poly_mul(a, b, p, k, f)
    # A field: every non-zero element has an inverse (each row a permutation), 0 and 1 behave, distributive.
    assert all(sorted(mul[a, 1:]) == list(range(1, q)) for a in range(1, q))
    assert (mul[0] == 0).all() and (mul[1] == np.arange(q)).all() and (add[0] == np.arange(q)).all()
    a, b, c = rng.integers(0, q, size=(3, 500))
    assert (mul[a, add[b, c]] == add[mul[a, b], mul[a, c]]).all() and (mul[a, mul[b, c]] == mul[mul[a, b], c]).all()


def assert_strength_q(pts: np.ndarray, q: int, t: int) -> None:
    """Every t columns hold each cell of the q^t grid N / q^t times (counted with exact fractions), and every
    column is N-rooks."""
    import itertools
    from fractions import Fraction

    n, dim = pts.shape
    cells = np.array([[math.floor(Fraction(float(v)) * q) for v in row] for row in pts])
    strength = min(t, dim)
    for cols in itertools.combinations(range(dim), strength):
        counts: dict = {}
        for key in map(tuple, cells[:, cols]):
            counts[key] = counts.get(key, 0) + 1
        assert len(counts) == q**strength and set(counts.values()) == {n // q**strength}, cols
    for j in range(dim):
        assert sorted(math.floor(Fraction(float(v)) * n) for v in pts[:, j]) == list(range(n))


@AUDIT
@given(q=st.sampled_from([4, 8, 9, 16, 25, 27]), data=st.data(), jitter=st.booleans(), seed=seeds)
def test_bose_over_prime_powers_has_strength_2(q, data, jitter, seed):
    dim = data.draw(st.integers(1, min(10, q + 1)))
    assert_strength_q(generate("oa_bose", q * q, dim=dim, seed=seed, jitter=jitter), q, 2)


@pytest.mark.parametrize("q", [4, 8, 9])
def test_bose_at_q_plus_1_dimensions_keeps_the_last_column(q):
    assert_strength_q(generate("oa_bose", q * q, dim=q + 1, seed=q), q, 2)


@pytest.mark.parametrize("q", [16, 25, 27, 32])
def test_bose_array_has_every_pair_in_all_q_plus_1_columns(q):
    from addon.core.samplers.orthogonal_array import bose_array

    levels, sub = bose_array(q, q + 1)
    for i in range(q + 1):
        for j in range(i + 1, q + 1):
            assert len(set(zip(levels[:, i].tolist(), levels[:, j].tolist()))) == q * q, (i, j)
        # the substratum tells apart the q rows of each level
        assert len(set(zip(levels[:, i].tolist(), sub[:, i].tolist()))) == q * q, i


@AUDIT
@given(q=st.sampled_from([4, 8, 9]), t=st.integers(2, 4), data=st.data(), jitter=st.booleans(), seed=seeds)
def test_bush_over_prime_powers_has_strength_t(q, t, data, jitter, seed):
    if q**t > 5000:
        t = 2
    dim = data.draw(st.integers(1, min(10, q)))
    assert_strength_q(generate("oa_bush", q**t, dim=dim, seed=seed, strength=t, jitter=jitter), q, t)


def test_orthogonal_arrays_refuse_other_orders_naming_the_nearest():
    with pytest.raises(ValueError, match=r"n: oa_bose in 3-D needs n = q\^2 for a prime q or a prime power q <= "
                                         r"256, q >= dim - 1 \(nearest: 25, 49\), got 36"):
        generate("oa_bose", 36, dim=3)
    with pytest.raises(ValueError, match=r"n: oa_bush in 3-D needs n = q\^3 .* \(nearest: 64, 125\), got 100"):
        generate("oa_bush", 100, dim=3, strength=3)
    with pytest.raises(ValueError, match=r"\(nearest: 256, 289\), got 260"):  # 16^2 and 17^2
        generate("oa_bose", 260)
