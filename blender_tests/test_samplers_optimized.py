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


@pytest.mark.slow  # several seconds: CI runs it, the fast tier does not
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


# ---------------------------------------------------------------- the disc

def test_concentric_map_is_shirley_chiu_and_its_inverse():
    from addon.core.samplers import domain

    # Shirley & Chiu's map by hand at a few points: the square's centre, mid-edges and a diagonal.
    cases = {(0.5, 0.5): (0.5, 0.5), (1.0, 0.5): (1.0, 0.5), (0.5, 1.0): (0.5, 1.0), (0.0, 0.5): (0.0, 0.5),
             (0.75, 0.75): (0.5 + 0.25 * math.cos(math.pi / 4), 0.5 + 0.25 * math.sin(math.pi / 4))}
    for (u, v), want in cases.items():
        assert np.allclose(domain.concentric(np.array([[u, v]]))[0], want, atol=1e-15), (u, v)
    x = np.random.default_rng(3).random((20000, 3))
    y = domain.concentric(x)
    assert domain.inside_disc(y).all() and np.array_equal(y[:, 2], x[:, 2])  # only dims 0 and 1 are mapped
    assert np.abs(domain.inverse_concentric(y) - x).max() < 1e-12


@given(seed=seeds)
@settings(max_examples=5, deadline=None)
def test_the_concentric_map_keeps_areas(seed):
    """Uniform points in the square land uniformly in the disc: chi^2 over 8 equal-area annuli x 12 sectors."""
    from scipy.stats import chisquare

    from addon.core.samplers import domain

    pts = domain.concentric(np.random.default_rng(seed).random((48000, 2)))
    r = np.hypot(pts[:, 0] - 0.5, pts[:, 1] - 0.5) / 0.5
    ring = np.minimum((r * r * 8).astype(int), 7)  # equal areas: r^2 uniform
    sector = np.minimum(((np.arctan2(pts[:, 1] - 0.5, pts[:, 0] - 0.5) + math.pi) / (2 * math.pi) * 12).astype(int),
                        11)
    counts = np.bincount(ring * 12 + sector, minlength=96)
    assert chisquare(counts).pvalue > 1e-4


def test_jitter_strata_map_to_equal_area_cells_of_the_disc():
    """Each stratum of a K x K jitter maps to a disc cell of area pi / (4 K^2) (its boundary mapped, shoelace) and
    each jittered point lands in its own stratum's cell."""
    from addon.core.samplers import domain

    k = 6
    t = np.linspace(0, 1, 200, endpoint=False)
    zero, one = 0 * t, 1 + 0 * t
    edge = np.concatenate([np.stack(side, 1) for side in ((t, zero), (one, t), (1 - t, one), (zero, 1 - t))])
    for i in range(k):
        for j in range(k):
            cell = domain.concentric((edge + (i, j)) / k)
            x, y = cell[:, 0], cell[:, 1]
            area = abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2
            assert area == pytest.approx(math.pi / (4 * k * k), rel=2e-3), (i, j)
    pts = generate("jitter", k * k, seed=4, domain="disc")
    back = domain.inverse_concentric(pts)
    assert len({(int(a * k), int(b * k)) for a, b in back}) == k * k


@settings(AUDIT, max_examples=5)
@given(n=st.sampled_from([50, 200, 400]), seed=seeds)
def test_native_poisson_keeps_its_radius_in_the_disc(n, seed):
    from scipy.spatial.distance import pdist

    from addon.core.samplers import domain

    pts = generate("poisson", n, seed=seed, domain="disc")
    radius = 0.7 * domain.disc_hexagonal_distance(n)
    assert len(pts) == n and domain.inside_disc(pts).all()
    assert pdist(pts).min() >= radius * (1 - 1e-12)
    full = generate("poisson", None, seed=seed, domain="disc", radius=0.05)  # a maximal fill of the disc
    assert domain.inside_disc(full).all() and pdist(full).min() >= 0.05 * (1 - 1e-12)
    probe = domain.uniform_in_disc(np.random.default_rng(seed), 4000)
    gaps = np.sqrt(((probe[:, None, :] - full[None, :, :]) ** 2).sum(-1)).min(1)
    assert gaps.max() < 0.05  # every spot of the disc is within r of a point


def test_native_best_candidate_in_the_disc_is_mitchells_search():
    from addon.core.samplers import domain

    n, q = 150, 10
    rng = np.random.default_rng(9)
    want = np.empty((n, 2))
    want[0] = domain.uniform_in_disc(rng, 1)[0]
    for k in range(1, n):
        cand = domain.uniform_in_disc(rng, k * q)
        d2 = ((cand[:, None, :] - want[None, :k, :]) ** 2).sum(-1).min(1)
        want[k] = cand[np.argmax(d2)]
    got = generate("best_candidate", n, seed=9, domain="disc")
    assert np.array_equal(got, want)


def test_domain_disc_for_every_method_and_its_refusals():
    from addon.core.samplers import domain
    from addon.core.samplers.registry import METHODS, generate_many, nearest_n

    for name, m in METHODS.items():
        if m.max_dim < 2 or name in ("fpo", "lloyd", "best_candidate", "poisson"):
            continue
        n = nearest_n(name, 16)
        pts = generate(name, n, seed=3, domain="disc")
        assert domain.inside_disc(pts).all() and np.array_equal(pts, generate(name, n, seed=3, domain="disc")), name
    many = generate_many("jitter", 16, 4, seed=2, domain="disc")
    assert many.shape == (4, 16, 2) and domain.inside_disc(many.reshape(-1, 2)).all()
    with pytest.raises(ValueError, match=r"domain: one of square, disc, got 'ball'"):
        generate("random", 8, domain="ball")
    with pytest.raises(ValueError, match=r"domain: disc needs dim >= 2"):
        generate("random", 8, dim=1, domain="disc")
    with pytest.raises(ValueError, match=r"toroidal: the disc has no wrap-around"):
        generate("poisson", 8, domain="disc", toroidal=True)
    with pytest.raises(ValueError, match=r"domain: best_candidate runs natively in the disc in 2-D only"):
        generate("best_candidate", 8, dim=3, domain="disc")


@pytest.mark.slow  # seconds of subprocesses or quadrature: CI runs it, the fast tier does not
def test_patterns_and_analyze_scripts_take_domain_disc(tmp_path):
    import json
    import subprocess
    import sys

    from conftest import ROOT

    out = tmp_path / "s.npy"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "patterns.py"), "sobol", "--n", "256", "--domain",
                           "disc", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    pts = np.load(out)
    assert np.array_equal(pts, generate("sobol", 256, domain="disc"))
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "analyze.py"), str(out), "--domain", "disc"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["domain"] == "disc" and "square preimage" in result["measured_on"]
    assert result["t_value"] == 0  # the preimage is the (0, 8, 2)-net
    assert "pair_correlation" in result["omitted"] and "coverage_radius" not in result
    np.save(tmp_path / "sq.npy", generate("random", 64, seed=1))
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "analyze.py"), str(tmp_path / "sq.npy"), "--domain",
                          "disc"], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "domain disc needs dimensions 0, 1 in the disc" in \
        bad.stderr
