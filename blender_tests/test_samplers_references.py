"""Samplers: an independent audit of every registered method against slow references written here, from the
published definitions, not from our fast code.

Each test states one defining property and checks it on parameters drawn by hypothesis (radius,
n, dim, seed, toroidal), with a bounded and derandomized number of examples so that the file
runs in well under a minute and every run sees the same cases:

- strata: regular, jitter, semijitter (one point per cell, inside the centred sub-box), N-rooks;
- (0,m,2)-nets in base 2: Hammersley (also scrambled), Larcher-Pillichshammer, scrambled Sobol';
  every 2^j prefix for the progressive nets (pmj02, pmj02bn, Owen-scrambled Sobol');
- pmj02 and pmj02bn: bit for bit the 2018 construction searched naively (every fine square against
  every elementary interval, best candidate by brute force), progressive, multi-jittered at 4^k,
  every point uniform over seeds, pmj02bn's nearest neighbours farther than pmj02's;
- radical inverses: Halton and Hammersley against a `fractions.Fraction` radical inverse;
- Poisson disk: minimum distance >= r in the pattern's own metric, maximality with dense probes,
  and a seed-averaged periodogram without spikes, with plain dart throwing as the reference;
- best candidate: the point Mitchell's naive search picks from the same candidates, at every
  step, also where the fast search only counts the candidates that cannot win (the audit draws
  them); those candidates uniform; a run's prefix independent of its length; the patterns
  distributed as those of a plain Mitchell search;
- random: uniform and independent (seed-averaged periodogram flat);

The filter support convention's audit is in test_render_filter_support.py."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from addon.core.common.unit_interval import ONE_MINUS_EPSILON, PRIMES
from addon.core.samplers.radical_inverse import radical_inverse
from addon.core.samplers.registry import METHODS, generate, generate_many

AUDIT = settings(max_examples=12, deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(0, 2**32 - 1)


# ---------------------------------------------------------------- slow references (definitions)

def fraction_radical_inverse(i: int, base: int) -> Fraction:
    """g_b(i) = sum_k d_k b^(-k-1) for i = sum_k d_k b^k, exactly."""
    value, scale = Fraction(0), Fraction(1, base)
    while i:
        i, d = divmod(i, base)
        value += d * scale
        scale /= base
    return value


def pairwise_min_distance(x: np.ndarray, toroidal: bool) -> float:
    """Minimum distance over all pairs, by brute force, in the torus or plane metric."""
    best = math.inf
    for i in range(len(x) - 1):
        d = np.abs(x[i + 1:] - x[i])
        if toroidal:
            d = np.minimum(d, 1.0 - d)
        best = min(best, float(np.sqrt((d * d).sum(axis=1)).min()))
    return best


def nearest_distance(probes: np.ndarray, x: np.ndarray, toroidal: bool) -> np.ndarray:
    """Distance of every probe to its nearest point, brute force in blocks."""
    out = np.empty(len(probes))
    for s in range(0, len(probes), 4096):
        d = np.abs(probes[s:s + 4096, None, :] - x[None, :, :])
        if toroidal:
            d = np.minimum(d, 1.0 - d)
        out[s:s + 4096] = np.sqrt((d * d).sum(axis=2)).min(axis=1)
    return out


def dense_probes(dim: int, count: int, seed: int) -> np.ndarray:
    """Random probes plus a regular grid (corners and edges of the domain included)."""
    side = max(2, int(round(count ** (1.0 / dim) / 2)))
    axes = np.linspace(0.0, ONE_MINUS_EPSILON, side)
    grid = np.stack(np.meshgrid(*[axes] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    return np.concatenate([np.random.default_rng(seed).random((count, dim)), grid])


def dart_throwing(n: int | None, radius: float, seed: int, toroidal: bool = True, misses: int = 4000) -> np.ndarray:
    """Plain dart throwing (Cook 1986): uniform darts in sequence, each kept if it lies >= r from
    every kept one; stops at n points or after `misses` consecutive rejected darts. Darts are drawn
    in batches only to check them against the kept points at once; the order is sequential."""
    rng = np.random.default_rng(seed)
    pts = np.zeros((0, 2))
    failures = 0
    while (n is None or len(pts) < n) and failures < misses:
        batch = rng.random((256, 2))
        for dart in batch:
            d = np.abs(pts - dart)
            if toroidal:
                d = np.minimum(d, 1.0 - d)
            if len(pts) and ((d * d).sum(axis=1) < radius * radius).any():
                failures += 1
                if failures >= misses:
                    break
                continue
            pts = np.concatenate([pts, dart[None]])
            failures = 0
            if n is not None and len(pts) == n:
                break
    return pts


def periodogram(points: np.ndarray, k_max: int) -> np.ndarray:
    """P(k) = |sum_j exp(-2 pi i k.x_j)|^2 / N on the integer grid |k_x|, |k_y| <= k_max."""
    k = np.arange(-k_max, k_max + 1)
    ex = np.exp(-2j * np.pi * np.outer(k, points[:, 0]))
    ey = np.exp(-2j * np.pi * np.outer(k, points[:, 1]))
    return np.abs(ey @ ex.T) ** 2 / len(points)


def spike_ratio(patterns: list[np.ndarray], k_max: int, k_from: int = 2) -> float:
    """Largest seed-averaged P(k) over the mean of its ring (|k| rounded), rings k_from..k_max."""
    mean = np.mean([periodogram(p, k_max) for p in patterns], axis=0)
    k = np.arange(-k_max, k_max + 1)
    ring = np.rint(np.hypot(*np.meshgrid(k, k))).astype(int)
    worst = 0.0
    for r in range(k_from, k_max + 1):
        values = mean[ring == r]
        worst = max(worst, float(values.max() / values.mean()))
    return worst


def hexagonal_distance(n: int) -> float:
    return math.sqrt(2.0 / (math.sqrt(3.0) * n))


def min_distance_of(points: np.ndarray, toroidal: bool) -> float:
    from scipy.spatial import cKDTree

    d, _ = cKDTree(points, boxsize=1.0 if toroidal else None).query(points, k=2)
    return float(d[:, 1].min())


# ---------------------------------------------------------------- every method is audited

AUDITED = {"regular", "random", "jitter", "semijitter", "nrooks", "hammersley", "halton", "lp", "poisson",
           "best_candidate", "sobol", "sobol_owen", "pmj02", "pmj02bn",
           # audited in test_samplers_research_families.py, each from its definition
           "fibonacci", "korobov", "lattice", "kronecker", "cmj", "oa_bose", "oa_bush", "faure",
           # audited in test_samplers_optimized.py
           "lloyd", "fpo"}


def test_every_registered_method_has_an_audit():
    assert set(METHODS) <= AUDITED, f"no audit for {sorted(set(METHODS) - AUDITED)}"


# ---------------------------------------------------------------- strata

@AUDIT
@given(k=st.integers(1, 9), dim=st.integers(1, 3), seed=seeds)
def test_regular_jitter_one_point_per_stratum(k, dim, seed):
    n = k**dim
    reg = generate("regular", n, dim=dim, seed=seed)
    centres = sorted(tuple(Fraction(2 * c + 1, 2 * k) for c in cell) for cell in np.ndindex(*(k,) * dim))
    assert sorted(tuple(Fraction(v).limit_denominator(10**6) for v in p) for p in reg) == centres
    jit = generate("jitter", n, dim=dim, seed=seed)
    cells = {tuple(math.floor(v * k) for v in p) for p in jit}
    assert cells == set(np.ndindex(*(k,) * dim))


@AUDIT
@given(k=st.integers(1, 9), dim=st.integers(1, 3), amplitude=st.floats(0.0, 1.0), seed=seeds)
def test_semijitter_inside_the_centred_sub_box_of_its_stratum(k, dim, amplitude, seed):
    pts = generate("semijitter", k**dim, dim=dim, seed=seed, amplitude=amplitude)
    seen = set()
    for p in pts:
        cell = tuple(math.floor(v * k) for v in p)
        seen.add(cell)
        for v, c in zip(p, cell):
            local = v * k - c  # position inside the stratum, [0, 1)
            assert abs(local - 0.5) <= amplitude / 2 + 1e-9
    assert len(seen) == k**dim


@AUDIT
@given(n=st.integers(1, 300), dim=st.integers(1, 6), seed=seeds)
def test_nrooks_one_point_in_every_row_of_every_axis(n, dim, seed):
    pts = generate("nrooks", n, dim=dim, seed=seed)
    for axis in range(dim):
        assert sorted(math.floor(v * n) for v in pts[:, axis]) == list(range(n))


# ---------------------------------------------------------------- (0,m,2)-nets and radical inverses

def is_base2_net(points: np.ndarray, m: int) -> bool:
    """(0,m,2)-net in base 2: every elementary interval [a/2^j, (a+1)/2^j) x [b/2^(m-j), ...)
    of area 2^-m holds exactly one of the 2^m points."""
    for j in range(m + 1):
        boxes = {(math.floor(Fraction(x) * 2**j), math.floor(Fraction(y) * 2 ** (m - j))) for x, y in points}
        if len(boxes) != 2**m:
            return False
    return True


@AUDIT
@given(m=st.integers(0, 9), seed=seeds)
def test_hammersley_lp_sobol_are_0m2_nets_in_base_2(m, seed):
    n = 2**m
    assert is_base2_net(generate("hammersley", n), m)
    assert is_base2_net(generate("hammersley", n, scramble=True, seed=seed), m)
    assert is_base2_net(generate("lp", n), m)
    assert is_base2_net(generate("sobol", n, seed=seed), m)


@AUDIT
@given(m=st.integers(0, 8), seed=seeds, shuffle=st.booleans())
def test_progressive_nets_every_power_of_two_prefix(m, seed, shuffle):
    """pmj02, pmj02bn and Owen-scrambled Sobol': every prefix of 2^j points (j <= m) is a (0,j,2)-net;
    for pmj02 and pmj02bn (digit by digit, Helmer et al. 2021) every aligned block of 2^j points too."""
    owen = generate("sobol_owen", 2**m, seed=seed, shuffle=shuffle)
    for j in range(m + 1):
        assert is_base2_net(owen[: 2**j], j), ("sobol_owen", j)
    for name in ("pmj02", "pmj02bn"):
        pmj = generate(name, 2**m, seed=seed)
        for j in range(m + 1):
            for start in range(0, 2**m, 2**j):
                assert is_base2_net(pmj[start:start + 2**j], j), (name, j, start)


# ---------------------------------------------------------------- progressive multi-jittered (0,2)

BITS = 52  # pmj02's fixed point


def pmj02_reference(total: int, seed: int, candidates: int) -> np.ndarray:
    """Christensen et al. 2018's construction, naively, in 52-bit integers. Level by level (N -> 2N =
    2^m), point N+t goes into a subquadrant of point s's cell (side 2^-k): even step (N = 4^k, s = t)
    the diagonally opposite one; odd step the two others, N+t (s = t < N/2) the one above or below,
    N+N/2+t (s = t) the one beside (the order of Helmer et al. 2021; the 2018 text flips a coin).
    Every fine square (side 2^-m) of the subquadrant is tried against every elementary interval of
    the 2N-point net: exactly one must be free. Each candidate is that square plus its own draw's
    lower bits; of a point's candidates the one farthest from every earlier point (torus) is kept
    (first on ties: pmj02bn's best candidate; pmj02 has one). Draws: `candidates` x 2 raw 64-bit
    words per point, in point order."""
    draws = (np.random.default_rng(seed).bit_generator.random_raw((total, candidates, 2))
             >> np.uint64(64 - BITS)).tolist()
    scale = 2.0**-BITS

    def gap(u, v):
        d = abs(u - v) * scale
        return min(d, 1.0 - d)

    pts = [tuple(draws[0][0])]
    n = 1
    while n < total:
        m = n.bit_length()
        k, odd = divmod(m - 1, 2)
        side, free, low = k + 1, m - k - 1, (1 << (BITS - m)) - 1
        occupied = {(a, x >> (BITS - a), y >> (BITS - m + a)) for x, y in pts for a in range(m + 1)}
        for t in range(n):
            s = t - n // 2 if odd and t >= n // 2 else t
            qx, qy = pts[s][0] >> (BITS - side), pts[s][1] >> (BITS - side)
            qx, qy = (qx ^ 1, qy ^ 1) if not odd else (qx, qy ^ 1) if t < n // 2 else (qx ^ 1, qy)
            squares = [(x, y) for x in range(qx << free, (qx + 1) << free) for y in range(qy << free, (qy + 1) << free)
                       if all((a, x >> (m - a), y >> a) not in occupied for a in range(m + 1))]
            assert len(squares) == 1, (n + t, len(squares))
            x, y = squares[0]
            cands = [((x << (BITS - m)) | (cx & low), (y << (BITS - m)) | (cy & low)) for cx, cy in draws[n + t]]
            best = max(cands, key=lambda c: min(gap(c[0], p[0]) ** 2 + gap(c[1], p[1]) ** 2 for p in pts))
            pts.append(best)
            occupied |= {(a, best[0] >> (BITS - a), best[1] >> (BITS - m + a)) for a in range(m + 1)}
        n *= 2
    return np.array(pts, dtype=np.float64) * scale


@settings(AUDIT, max_examples=6)
@given(n=st.integers(1, 256), seed=seeds)
def test_pmj02_and_pmj02bn_are_the_naive_construction(n, seed):
    total = 1 << max(0, (n - 1).bit_length())
    assert np.array_equal(generate("pmj02", n, seed=seed), pmj02_reference(total, seed, 1)[:n])
    assert np.array_equal(generate("pmj02bn", n, seed=seed), pmj02_reference(total, seed, 10)[:n])


def is_multi_jittered(points: np.ndarray) -> bool:
    """Chiu, Shirley & Wang 1994: N = K^2 points, one in each cell of the K x K grid and one in each
    of the N columns and N rows."""
    n = len(points)
    k = math.isqrt(n)
    cells = {(math.floor(Fraction(x) * k), math.floor(Fraction(y) * k)) for x, y in points}
    columns = {math.floor(Fraction(x) * n) for x in points[:, 0]}
    rows = {math.floor(Fraction(y) * n) for y in points[:, 1]}
    return len(cells) == len(columns) == len(rows) == n


@AUDIT
@given(short=st.integers(1, 700), long=st.integers(1, 1100), seed=seeds, name=st.sampled_from(["pmj02", "pmj02bn"]))
def test_pmj_progressive_multi_jittered_and_seeds_differ(short, long, seed, name):
    """A longer run of a seed starts with the shorter one; every 4^k prefix is multi-jittered; another
    seed gives other points."""
    short, long = min(short, long), max(short, long)
    pts = generate(name, long, seed=seed)
    assert np.array_equal(generate(name, short, seed=seed), pts[:short])
    assert np.array_equal(generate(name, short, dim=1, seed=seed), pts[:short, :1])
    for k in range(6):
        if 4**k <= long:
            assert is_multi_jittered(pts[:4**k]), (name, 4**k)
    assert not np.array_equal(generate(name, short, seed=seed + 1), pts[:short])


def test_pmj02_every_point_is_uniform_over_the_square():
    """Owen scrambling's marginal: over 512 sequences, points 0, 1, 2, 5, 37 and 63 each fall evenly
    into 8 x 8 cells (chi-square)."""
    from scipy.stats import chisquare

    many = generate_many("pmj02", 64, 512, seed=3)
    for i in (0, 1, 2, 5, 37, 63):
        cells = np.floor(many[:, i] * 8).astype(int)
        assert chisquare(np.bincount(cells[:, 0] * 8 + cells[:, 1], minlength=64)).pvalue > 1e-4, i


def torus_nearest(points: np.ndarray) -> np.ndarray:
    """Every point's distance to its nearest other point on the unit torus, brute force."""
    d = np.abs(points[:, None, :] - points[None, :, :])
    d = np.minimum(d, 1.0 - d)
    d2 = (d * d).sum(axis=2)
    np.fill_diagonal(d2, np.inf)
    return np.sqrt(d2.min(axis=1))


def test_pmj02bn_is_bluer_than_pmj02():
    """Best candidate spaces the points out: over 48 seeds the mean nearest-neighbour distance is
    clearly above pmj02's at 16 and 64 points and the smallest one more so (measured here: x1.09 /
    x1.07 mean, x1.24 / x1.21 smallest)."""
    for n in (16, 64):
        nearest = {name: [torus_nearest(generate(name, n, seed=s)) for s in range(48)] for name in ("pmj02", "pmj02bn")}
        mean = {name: np.mean([d.mean() for d in v]) for name, v in nearest.items()}
        least = {name: np.mean([d.min() for d in v]) for name, v in nearest.items()}
        assert mean["pmj02bn"] > 1.04 * mean["pmj02"], (n, mean)
        assert least["pmj02bn"] > 1.12 * least["pmj02"], (n, least)


@AUDIT
@given(n=st.integers(1, 400), dim=st.integers(1, 10))
def test_halton_and_hammersley_are_fraction_radical_inverses(n, dim):
    hal = generate("halton", n, dim=dim)
    ham = generate("hammersley", n, dim=dim)
    for i in range(0, n, max(1, n // 40)):
        assert list(hal[i]) == [float(fraction_radical_inverse(i, b)) for b in PRIMES[:dim]]
        want = [float(Fraction(i, n))] + [float(fraction_radical_inverse(i, b)) for b in PRIMES[:dim - 1]]
        assert list(ham[i]) == want


@AUDIT
@given(i=st.integers(0, 2**63 - 1), base=st.sampled_from(PRIMES[:10]))
def test_raw_radical_inverse_is_correctly_rounded_and_may_round_to_one(i, base):
    """The raw function returns the correctly rounded float64 of the exact value, which can be
    1.0 when the exact value lies within half an ulp of 1; generate() clamps below 1."""
    value = radical_inverse(base, np.array([i], dtype=np.uint64))[0]
    assert value == float(fraction_radical_inverse(i, base))
    if i < 2**53:
        assert value < 1.0


def test_raw_radical_inverse_rounds_to_one_and_generate_stays_below():
    i = 2**54 - 1  # exact value 1 - 2^-54: half an ulp below 1, rounds (to even) to 1.0
    assert float(fraction_radical_inverse(i, 2)) == 1.0
    assert radical_inverse(2, np.array([i], dtype=np.uint64))[0] == 1.0
    assert generate("halton", 64, dim=10).max() <= ONE_MINUS_EPSILON


# ---------------------------------------------------------------- random

def test_random_is_uniform_and_flat_in_spectrum():
    from scipy.stats import kstest

    pts = [generate("random", 256, seed=s) for s in range(24)]
    assert kstest(np.concatenate(pts).ravel(), "uniform").pvalue > 1e-3
    assert spike_ratio(pts, 12) < 3.0


# ---------------------------------------------------------------- Poisson disk

@AUDIT
@given(radius=st.floats(0.03, 0.6), toroidal=st.booleans(), seed=seeds)
def test_poisson_fill_2d_min_distance_and_maximal(radius, toroidal, seed):
    pts = generate("poisson", None, radius=radius, toroidal=toroidal, seed=seed)
    assert pairwise_min_distance(pts, toroidal) >= radius if len(pts) > 1 else True
    probes = dense_probes(2, 40_000, seed)
    assert nearest_distance(probes, pts, toroidal).max() < radius  # nothing more fits: maximal


@AUDIT
@given(n=st.integers(1, 64), toroidal=st.booleans(), seed=seeds)
def test_poisson_n_points_at_the_derived_radius(n, toroidal, seed):
    pts = generate("poisson", n, toroidal=toroidal, seed=seed)
    assert pts.shape == (n, 2)
    radius = 0.7 * hexagonal_distance(n)  # the documented default: rho = 0.7
    if n > 1:
        assert pairwise_min_distance(pts, toroidal) >= radius


def test_poisson_issue_examples():
    pts = generate("poisson", None, radius=0.4, toroidal=True, seed=1)
    assert pairwise_min_distance(pts, True) >= 0.4
    pts = generate("poisson", 3, seed=0)
    assert pairwise_min_distance(pts, True) >= 0.7 * hexagonal_distance(3)


@AUDIT
@given(dim=st.sampled_from([1, 3]), radius=st.floats(0.15, 0.5), toroidal=st.booleans(), seed=seeds)
def test_poisson_fill_1d_3d_min_distance_and_maximal(dim, radius, toroidal, seed):
    pts = generate("poisson", None, dim=dim, radius=radius, toroidal=toroidal, seed=seed)
    if len(pts) > 1:
        assert pairwise_min_distance(pts, toroidal) >= radius
    assert nearest_distance(dense_probes(dim, 30_000, seed), pts, toroidal).max() < radius


@AUDIT
@given(dim=st.integers(4, 10), n=st.integers(2, 40), toroidal=st.booleans(), seed=seeds)
def test_poisson_high_dimensions_min_distance(dim, n, toroidal, seed):
    pts = generate("poisson", n, dim=dim, toroidal=toroidal, seed=seed)
    assert pts.shape == (n, dim)
    from addon.core.samplers.poisson import default_radius  # the radius the registry documents for d-D

    assert pairwise_min_distance(pts, toroidal) >= default_radius(n, dim)


@pytest.mark.slow
def test_poisson_fill_has_no_lattice_spike_like_dart_throwing():
    """Seed-averaged periodogram of the maximal fill: no ring holds a value far above its mean;
    plain dart throwing at the same radius is the yardstick."""
    radius, k_max, count = 0.03, 20, 8
    ours = [generate("poisson", None, radius=radius, seed=s) for s in range(count)]
    ref = [dart_throwing(None, radius, 1000 + s) for s in range(count)]
    ours_ratio, ref_ratio = spike_ratio(ours, k_max), spike_ratio(ref, k_max)
    assert ours_ratio < max(3.5, 1.5 * ref_ratio), (ours_ratio, ref_ratio)


def test_poisson_n_point_pixel_patterns_have_no_lattice_spike():
    """16 points, as one pixel gets at 16 spp: averaged over seeds, the spectrum has no spike
    (a prefix of a phase-ordered fill is a semi-jittered 3x3 lattice, with a peak at |k| = 3)."""
    n, k_max, count = 16, 8, 300
    ours = [generate("poisson", n, seed=s) for s in range(count)]
    ref = [dart_throwing(n, 0.7 * hexagonal_distance(n), 5000 + s) for s in range(count)]
    ours_ratio, ref_ratio = spike_ratio(ours, k_max), spike_ratio(ref, k_max)
    assert ours_ratio < max(2.0, 1.3 * ref_ratio), (ours_ratio, ref_ratio)


# ---------------------------------------------------------------- best candidate

def mitchell_naive(n: int, seed: int, quality: int, toroidal: bool) -> np.ndarray:
    """Mitchell 1991: sample k+1 is, of k*q uniform candidates, the one farthest from its nearest
    predecessor (first on ties). Stream: the first sample, then k*q candidates per step."""
    rng = np.random.default_rng(seed)
    pts = [rng.random(2)]
    for k in range(1, n):
        cand = rng.random((k * quality, 2))
        d = np.abs(cand[:, None, :] - np.array(pts)[None, :, :])
        if toroidal:
            d = np.minimum(d, 1.0 - d)
        nearest = (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]).min(axis=1)
        pts.append(cand[int(np.argmax(nearest))])
    return np.array(pts)


@settings(AUDIT, max_examples=8)
@given(n=st.integers(1, 160), quality=st.integers(1, 12), toroidal=st.booleans(), seed=seeds)
def test_best_candidate_is_mitchell_naive_search(n, quality, toroidal, seed):
    got = generate("best_candidate", n, seed=seed, quality=quality, toroidal=toroidal)
    assert np.array_equal(got, mitchell_naive(n, seed, quality, toroidal))


def test_best_candidate_table_starts_as_mitchell_naive_search():
    """The steps with fewer than 2048 candidates (the first 204 at q = 10) draw all of them."""
    got = generate("best_candidate", 300, seed=0)  # served from a table (shipped or cached)
    assert np.array_equal(got[:205], mitchell_naive(205, 0, 10, True))


def naive_winner(candidates: np.ndarray, points: np.ndarray, toroidal: bool) -> int:
    """Mitchell's rule on one step: the candidate farthest from its nearest sample (first on ties)."""
    d = np.abs(candidates[:, None, :] - points[None, :, :])
    if toroidal:
        d = np.minimum(d, 1.0 - d)
    return int(np.argmax((d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]).min(axis=1)))


@pytest.mark.slow
@settings(AUDIT, max_examples=4)
@given(n=st.integers(250, 330), quality=st.sampled_from([10, 20]), toroidal=st.booleans(), seed=seeds)
def test_best_candidate_every_step_is_the_argmax_over_all_its_candidates(n, quality, toroidal, seed):
    """At every step the audit sees all k*q candidates (those the fast search only counted are
    drawn from the audit's generator): the winner is the naive argmax, the count is k*q, and
    over the run the candidates are uniform on the square (chi-square over 32 x 32 cells)."""
    from scipy.stats import chisquare

    from addon.core.samplers.best_candidate import _best_candidate_2d

    bins = 32
    hist = np.zeros((bins, bins), dtype=np.int64)
    lazy_steps = []

    def step(k, candidates, winner, points):
        assert len(candidates) == k * quality
        assert winner == naive_winner(candidates, points, toroidal), k
        if k * quality >= 2048:
            lazy_steps.append(k)
            np.add.at(hist, tuple((candidates * bins).astype(int).T), 1)

    got = _best_candidate_2d(n, np.random.default_rng(seed), quality, toroidal,
                             check=(np.random.default_rng(seed + 1), step))
    assert len(lazy_steps) > 40
    assert chisquare(hist.ravel()).pvalue > 1e-4
    assert np.array_equal(got, generate("best_candidate", n, seed=seed, quality=quality, toroidal=toroidal))


@settings(AUDIT, max_examples=6)
@given(short=st.sampled_from([1, 204, 255, 256, 257, 700, 1023, 1024]), toroidal=st.booleans(), seed=seeds)
def test_best_candidate_prefix_does_not_depend_on_the_run_length(short, toroidal, seed):
    """Progressive: the first n points of a longer run are the n-point run, across the grid epochs."""
    from addon.core.samplers.best_candidate import best_candidate

    long = best_candidate(1100, 2, np.random.default_rng(seed), 10, toroidal)
    assert np.array_equal(best_candidate(short, 2, np.random.default_rng(seed), 10, toroidal), long[:short])


@pytest.mark.slow
def test_best_candidate_patterns_distributed_as_plain_mitchell():
    """Against the plain search from the definition (every candidate drawn, other seeds): the
    nearest-neighbour distances of 140-point, q = 25 patterns (lazy from k = 82) agree (KS)."""
    from scipy.spatial import cKDTree
    from scipy.stats import ks_2samp

    def nn(p):
        return cKDTree(p, boxsize=1.0).query(p, k=2)[0][:, 1]

    ours = np.concatenate([nn(generate("best_candidate", 140, seed=s, quality=25)) for s in range(16)])
    ref = np.concatenate([nn(mitchell_naive(140, 1000 + s, 25, True)) for s in range(16)])
    assert ks_2samp(ours, ref).pvalue > 1e-3
    assert abs(ours.mean() / ref.mean() - 1) < 0.01


def test_best_candidate_spectrum_has_no_spike():
    pts = [generate("best_candidate", 200, seed=s) for s in range(12)]
    assert spike_ratio(pts, 12) < 3.5


# ---------------------------------------------------------------- jitter spectrum (no spike at integer k)

def test_jitter_spectrum_has_no_spike():
    pts = [generate("jitter", 256, seed=s) for s in range(24)]
    assert spike_ratio(pts, 12) < 3.0
