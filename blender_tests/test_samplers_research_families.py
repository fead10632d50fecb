"""Samplers: audits of the families researchers compare against, each from its published definition (slow references
written here in exact integer / Fraction arithmetic, not the fast code), with hypothesis over n, dim and seed:

- rank-1 lattices (Fibonacci, Korobov, the Cools-Kuo-Nuyens lattice sequence): every point is {i z / n} exactly
  (the smallest float64 at or above it); Korobov's searched a has the least P_2;
- Kronecker R_d: {i alpha} to the last ulp for the float64 alpha = phi_d^-j;
- correlated multi-jittered: the paper's permute() / randfloat() / cmj() as pure-Python 32-bit code, bit for bit,
  and for N = m n both jittered (one point per cell of the m x n grid) and N-rooks;
- orthogonal arrays (Bose, Bush): every t-dimensional projection stratified on the p^t grid, 1-D N-rooks;
- Faure: the Pascal-matrix definition in Fractions, and a (0, m, s)-net in base b for every randomization;
- randomize on Sobol' / Halton / Faure / lattices: nets and strata kept where the randomization keeps them,
  Cranley-Patterson a constant shift mod 1, prefixes independent of n, defaults unchanged;
- same seed, same bits on every Blender line (golden digests)."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from audit_settings import AUDIT, seeds
from hypothesis import given, settings
from hypothesis import strategies as st

from addon.core.common.unit_interval import ONE_MINUS_EPSILON
from addon.core.samplers.registry import METHODS, generate, generate_many, nearest_n

PRIMES = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31]


def ceil_float(q: Fraction) -> float:
    """The smallest float64 >= q (q in [0, 1))."""
    x = float(q)
    return x if Fraction(x) >= q else float(np.nextafter(x, 1.0))


def fibonacci_list(limit):
    out, a, b = [], 1, 1
    while b <= limit:
        out.append(b)
        a, b = b, a + b
    return out  # 1, 2, 3, 5, ... (F_2, F_3, ...)


# ---------------------------------------------------------------- rank-1 lattices

def assert_lattice(points: np.ndarray, n: int, z) -> None:
    want = [[ceil_float(Fraction(i * zj % n, n)) for zj in z] for i in range(n)]
    assert points.tolist() == want


@AUDIT
@given(k=st.integers(0, 14))
def test_fibonacci_lattice_is_i_times_1_fk1_over_fk(k):
    fib = fibonacci_list(10**4)
    n, previous = fib[k], ([1] + fib)[k]
    assert_lattice(generate("fibonacci", n), n, (1, previous))


@AUDIT
@given(n=st.integers(2, 300), dim=st.integers(1, 10), data=st.data())
def test_korobov_lattice_given_a(n, dim, data):
    a = data.draw(st.integers(1, n - 1))
    assert_lattice(generate("korobov", n, dim=dim, a=a), n, [pow(a, j, n) for j in range(dim)])


def p2_exact(n: int, z) -> float:
    """P_2 = -1 + 1/n sum_i prod_j (1 + 2 pi^2 B_2({i z_j / n})), B_2(x) = x^2 - x + 1/6, term by term."""
    total = 0.0
    for i in range(n):
        term = 1.0
        for zj in z:
            x = (i * zj % n) / n
            term *= 1 + 2 * math.pi**2 * (x * x - x + 1 / 6)
        total += term
    return total / n - 1


@settings(AUDIT, max_examples=6)
@given(n=st.integers(3, 80), dim=st.integers(2, 4))
def test_korobov_searched_a_has_the_least_p2(n, dim):
    from addon.core.samplers.lattice import best_korobov

    a = best_korobov(n, dim)
    scores = {b: p2_exact(n, [pow(b, j, n) for j in range(dim)]) for b in range(1, n) if math.gcd(b, n) == 1}
    assert scores[a] <= min(scores.values()) * (1 + 1e-9)
    assert_lattice(generate("korobov", n, dim=dim), n, [pow(a, j, n) for j in range(dim)])


CKN_PUBLISHED = (1, 182667, 469891, 498753, 110745, 446247, 250185, 118627, 245333, 283199)  # CKN 2006, exod2 m20


@AUDIT
@given(m=st.integers(0, 11), dim=st.integers(1, 10))
def test_lattice_sequence_prefixes_are_lattices_in_radical_inverse_order(m, dim):
    n = 2**m
    pts = generate("lattice", n, dim=dim)
    for i in range(n):
        phi = Fraction(int(f"{i:020b}"[::-1], 2), 2**20)  # van der Corput, 20 bits
        assert pts[i].tolist() == [float(phi * z % 1) for z in CKN_PUBLISHED[:dim]]
    rows = sorted(map(tuple, pts.tolist()))
    assert rows == sorted(tuple(float(Fraction(j * z % n, n)) for z in CKN_PUBLISHED[:dim]) for j in range(n))


def test_lattice_sequence_matches_qmcpys_documented_points():
    """qmcpy's Lattice docstring, generating_vector mps.exod2_base2_m20_CKN, randomize=False, 8 points in 3-D."""
    want = [[0, 0, 0], [.5, .5, .5], [.25, .75, .75], [.75, .25, .25], [.125, .375, .375], [.625, .875, .875],
            [.375, .125, .125], [.875, .625, .625]]
    assert generate("lattice", 8, dim=3).tolist() == want


# ---------------------------------------------------------------- Kronecker

def rd_phi(dim: int) -> Fraction:
    """The root of x^(d+1) = x + 1 in (1, 2), by bisection in Fractions to 2^-80."""
    lo, hi = Fraction(1), Fraction(2)
    while hi - lo > Fraction(1, 2**80):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if mid ** (dim + 1) - mid - 1 < 0 else (lo, mid)
    return (lo + hi) / 2


@AUDIT
@given(n=st.integers(1, 3000), dim=st.integers(1, 10))
def test_kronecker_is_i_alpha_mod_1_to_the_last_ulp(n, dim):
    phi = rd_phi(dim)
    alphas = [Fraction(float(1 / phi**j)) for j in range(1, dim + 1)]  # the float64 alpha, exactly
    pts = generate("kronecker", n, dim=dim)
    for i in list(range(min(n, 40))) + list(range(max(0, n - 40), n)):
        assert pts[i].tolist() == [min(float(i * a % 1), ONE_MINUS_EPSILON) for a in alphas]  # generate's clamp


def test_kronecker_large_indices_exact():
    from addon.core.samplers.lattice import fractional_multiples, rd_alpha

    for dim, start in ((2, 2**26), (3, 2**40 + 7), (10, 2**63 - 9)):
        alpha = rd_alpha(dim)[-1]
        got = fractional_multiples(8, alpha, start)
        assert got.tolist() == [float(i * Fraction(alpha) % 1) for i in range(start, start + 8)]


# ---------------------------------------------------------------- correlated multi-jittered (Kensler 2013)

M32 = 0xFFFFFFFF


def k_permute(i: int, l: int, p: int) -> int:
    w = l - 1
    for s in (1, 2, 4, 8, 16):
        w |= w >> s
    while True:
        i ^= p
        i = i * 0xE170893D & M32
        i ^= p >> 16
        i ^= (i & w) >> 4
        i ^= p >> 8
        i = i * 0x0929EB3F & M32
        i ^= p >> 23
        i ^= (i & w) >> 1
        i = i * (1 | p >> 27) & M32
        i = i * 0x6935FA69 & M32
        i ^= (i & w) >> 11
        i = i * 0x74DCB303 & M32
        i ^= (i & w) >> 2
        i = i * 0x9E501CC3 & M32
        i ^= (i & w) >> 2
        i = i * 0xC860A3DF & M32
        i &= w
        i ^= i >> 5
        if i < l:
            return (i + p) % l


def k_randfloat(i: int, p: int) -> float:
    i ^= p
    i ^= i >> 17
    i ^= i >> 10
    i = i * 0xB36534E5 & M32
    i ^= i >> 12
    i ^= i >> 21
    i = i * 0x93FC4795 & M32
    i ^= 0xDF6E307F
    i ^= i >> 17
    i = i * (1 | p >> 18) & M32
    return float(np.float32(i) * (np.float32(1.0) / np.float32(4294967808.0)))


def k_cmj(s: int, big_n: int, p: int) -> tuple[float, float]:
    m = math.isqrt(big_n)
    n = (big_n + m - 1) // m
    s = k_permute(s, big_n, p * 0x51633E2D & M32)
    sx = k_permute(s % m, m, p * 0x68BC21EB & M32)
    sy = k_permute(s // m, n, p * 0x02E5BE93 & M32)
    jx = k_randfloat(s, p * 0x967A889B & M32)
    jy = k_randfloat(s, p * 0x368CC8B7 & M32)
    return (sx + (sy + jx) / n) / m, (s + jy) / big_n


@AUDIT
@given(n=st.integers(1, 200), seed=seeds)
def test_cmj_is_the_papers_code_bit_for_bit(n, seed):
    from addon.core.samplers.owen import seeds_from

    p = int(seeds_from(np.random.default_rng(seed), 1)[0])
    got = generate("cmj", n, seed=seed)
    assert got.tolist() == [list(k_cmj(s, n, p)) for s in range(n)]


@AUDIT
@given(m=st.integers(1, 24), extra=st.integers(0, 2), seed=seeds)
def test_cmj_is_jittered_and_n_rooks(m, extra, seed):
    n = m + extra  # N = m n with m = isqrt(N): the paper's grid
    big_n = m * n
    pts = generate("cmj", big_n, seed=seed)
    assert {(math.floor(Fraction(x) * m), math.floor(Fraction(y) * n)) for x, y in pts} == set(
        itertools.product(range(m), range(n)))
    for axis in range(2):
        assert sorted(math.floor(Fraction(v) * big_n) for v in pts[:, axis]) == list(range(big_n))


# ---------------------------------------------------------------- orthogonal arrays

def assert_strength(pts: np.ndarray, p: int, t: int) -> None:
    """Every t columns hold each cell of the p^t grid N / p^t times, and every column is N-rooks."""
    n, dim = pts.shape
    cells = np.array([[math.floor(Fraction(v) * p) for v in row] for row in pts])
    strength = min(t, dim)
    for cols in itertools.combinations(range(dim), strength):
        counts = {}
        for row in map(tuple, cells[:, cols]):
            counts[row] = counts.get(row, 0) + 1
        assert len(counts) == p**strength and set(counts.values()) == {n // p**strength}, cols
    for j in range(dim):
        assert sorted(math.floor(Fraction(v) * n) for v in pts[:, j]) == list(range(n))


@AUDIT
@given(p=st.sampled_from(PRIMES[:6]), data=st.data(), jitter=st.booleans(), seed=seeds)
def test_bose_stratifies_every_2d_projection(p, data, jitter, seed):
    dim = data.draw(st.integers(1, min(10, p + 1)))
    assert_strength(generate("oa_bose", p * p, dim=dim, seed=seed, jitter=jitter), p, 2)


@AUDIT
@given(p=st.sampled_from(PRIMES[:5]), t=st.integers(2, 4), data=st.data(), jitter=st.booleans(), seed=seeds)
def test_bush_stratifies_every_t_dimensional_projection(p, t, data, jitter, seed):
    if p**t > 3000:
        t = 2
    dim = data.draw(st.integers(1, min(10, p)))
    assert_strength(generate("oa_bush", p**t, dim=dim, seed=seed, strength=t, jitter=jitter), p, t)


def test_orthogonal_arrays_name_the_allowed_n():
    with pytest.raises(ValueError, match=r"n: oa_bose in 4-D needs n = q\^2 for a prime q or a prime power q <= 256, "
                                         r"q >= dim - 1 \(nearest: 25, 49\), got 36"):
        generate("oa_bose", 36, dim=4)  # 16 = 4^2 is allowed since GF(4) (test_samplers_optimized.py)
    with pytest.raises(ValueError, match=r"n: oa_bush in 3-D needs n = q\^3 for a prime q or a prime power"):
        generate("oa_bush", 216, dim=3, strength=3)
    with pytest.raises(ValueError, match=r"n: fibonacci in 2-D needs n a Fibonacci number \(nearest: 55, 89\)"):
        generate("fibonacci", 64)
    assert nearest_n("oa_bush", 100, dim=3, strength=3) == 125 and nearest_n("fibonacci", 100) == 89


# ---------------------------------------------------------------- Faure

def faure_reference(i: int, dim: int, base: int) -> list[Fraction]:
    """Faure 1982: y_k = sum_{l >= k} binom(l, k) j^(l - k) d_l mod b, x_j = sum_k y_k b^(-k-1)."""
    digits = []
    while i:
        i, d = divmod(i, base)
        digits.append(d)
    out = []
    for j in range(dim):
        y = [sum(math.comb(l, k) * j ** (l - k) * digits[l] for l in range(k, len(digits))) % base
             for k in range(len(digits))]
        out.append(sum((Fraction(v, base ** (k + 1)) for k, v in enumerate(y)), Fraction(0)))
    return out


def faure_base(dim):
    return next(p for p in PRIMES if p >= max(dim, 2))


def is_net(pts: np.ndarray, base: int, m: int) -> bool:
    """(0, m, s)-net in base b: every elementary interval prod_j [a_j b^-k_j, (a_j + 1) b^-k_j) with
    sum k_j = m holds exactly one of the b^m points (cells counted on the exact values of the floats)."""
    dim = pts.shape[1]
    exact = [[Fraction(v) for v in row] for row in pts]
    for ks in itertools.product(range(m + 1), repeat=dim):
        if sum(ks) != m:
            continue
        cells = {tuple(math.floor(x * base**k) for x, k in zip(row, ks)) for row in exact}
        if len(cells) != base**m:
            return False
    return True


@AUDIT
@given(n=st.integers(1, 400), dim=st.integers(1, 10))
def test_faure_is_the_pascal_matrix_definition(n, dim):
    base = faure_base(dim)
    pts = generate("faure", n, dim=dim)
    for i in range(0, n, max(1, n // 30)):
        assert pts[i].tolist() == [ceil_float(q) for q in faure_reference(i, dim, base)]


@AUDIT
@given(dim=st.integers(1, 5), randomize=st.sampled_from(["none", "digital_shift", "lms", "owen"]), seed=seeds,
       data=st.data())
def test_faure_is_a_0ms_net_for_each_randomization(dim, randomize, seed, data):
    base = faure_base(dim)
    m = data.draw(st.integers(0, {2: 6, 3: 4}.get(base, 2)))
    pts = generate("faure", 2 * base**m, dim=dim, seed=seed, randomize=randomize)
    assert is_net(pts[:base**m], base, m), (randomize, m)
    assert is_net(pts[base**m:], base, m), (randomize, m, "second block")


# ---------------------------------------------------------------- randomize on Sobol', Halton and the lattices

def is_base2_net(pts: np.ndarray, m: int) -> bool:
    return is_net(pts, 2, m)


@AUDIT
@given(m=st.integers(0, 8), randomize=st.sampled_from(["none", "digital_shift", "lms", "owen"]), seed=seeds)
def test_sobol_stays_a_0m2_net_for_each_randomization(m, randomize, seed):
    pts = generate("sobol", 2**(m + 1), seed=seed, randomize=randomize)
    for j in range(m + 1):
        assert is_base2_net(pts[:2**j], j), (randomize, j)


@AUDIT
@given(dim=st.integers(1, 6), randomize=st.sampled_from(["digital_shift", "lms", "owen"]), seed=seeds)
def test_halton_dimensions_stay_stratified_in_their_base(dim, randomize, seed):
    """The first b^m Halton points have one value in every [k b^-m, (k + 1) b^-m) of dimension j (base b_j).
    (Unrandomized Halton keeps its correctly rounded radical inverse: 1/3 rounds below 1/3, so its float strata
    are checked against Fractions in test_audit instead.)"""
    for j, base in enumerate(PRIMES[:dim]):
        m = max(1, int(math.log(300, base)))
        col = generate("halton", base**m, dim=dim, seed=seed, randomize=randomize)[:, j]
        assert sorted(math.floor(Fraction(v) * base**m) for v in col) == list(range(base**m)), (randomize, base)


@pytest.mark.parametrize("name, randomize", [("sobol", "digital_shift"), ("sobol", "lms"), ("sobol", "owen"),
                                             ("halton", "digital_shift"), ("halton", "lms"), ("halton", "owen"),
                                             ("faure", "lms"), ("faure", "owen"), ("lattice", "shift"),
                                             ("kronecker", "shift"), ("sobol", "shift")])
def test_randomized_points_are_uniform_and_prefixes_do_not_depend_on_n(name, randomize):
    from scipy.stats import kstest

    dim = 3
    many = np.stack([generate(name, 64, dim=dim, seed=s, randomize=randomize) for s in range(60)])
    for j in range(dim):
        assert kstest(many[:, 5, j], "uniform").pvalue > 1e-3  # one point, over seeds: uniform
    assert not np.array_equal(many[0], many[1])
    assert METHODS[name].progressive  # the randomization is drawn independently of n:
    assert np.array_equal(generate(name, 100, dim=dim, seed=4, randomize=randomize)[:64],
                          generate(name, 64, dim=dim, seed=4, randomize=randomize))


@pytest.mark.parametrize("name", ["sobol", "halton", "faure", "lattice", "kronecker", "fibonacci", "korobov"])
def test_shift_is_one_cranley_patterson_rotation(name):
    n = nearest_n(name, 64)
    raw = generate(name, n, seed=3, randomize="none")
    shifted = generate(name, n, seed=3, randomize="shift")
    delta = np.mod(shifted - raw, 1.0)
    assert np.allclose(delta, delta[0], atol=1e-12)
    assert not np.allclose(delta[0], 0.0)


def test_defaults_are_unchanged():
    from scipy.stats import qmc

    from addon.core.samplers.patterns import halton

    assert np.array_equal(generate("sobol", 64, dim=3, seed=9),
                          qmc.Sobol(d=3, scramble=True, rng=np.random.default_rng(9)).random(64))
    assert np.array_equal(generate("halton", 50, dim=4), halton(50, 4, None))
    assert METHODS["sobol"].params[0].default == "lms" and METHODS["halton"].params[-1].default == "none"
    scrambled = generate("halton", 50, dim=4, seed=2, scramble=True)
    assert np.array_equal(scrambled, halton(50, 4, np.random.default_rng(2), scramble=True))


def test_randomize_is_a_checked_choice():
    with pytest.raises(ValueError, match=r"randomize: sobol allows one of none, shift, digital_shift, lms, owen, "
                                         r"got 'scramble'"):
        generate("sobol", 16, randomize="scramble")
    with pytest.raises(ValueError, match=r"randomize: lattice allows one of none, shift, got 'owen'"):
        generate("lattice", 16, randomize="owen")
    with pytest.raises(ValueError, match=r"randomize: halton with scramble=true allows none or shift"):
        generate("halton", 16, scramble=True, randomize="owen")


def test_generate_many_shifts_each_pattern():
    many = generate_many("kronecker", 32, 5, seed=1, randomize="shift")
    raw = generate("kronecker", 32)
    delta = np.mod(many - raw, 1.0)
    assert np.allclose(delta, delta[:, :1], atol=1e-12) and len({tuple(d[0]) for d in delta}) == 5
    assert np.array_equal(generate_many("lattice", 16, 3), np.stack([generate("lattice", 16)] * 3))
    cm = generate_many("cmj", 16, 4, seed=2)
    assert all(len({(math.floor(x * 4), math.floor(y * 4)) for x, y in p}) == 16 for p in cm)


def test_ceil_ratio_is_the_smallest_float_at_or_above():
    from addon.core.samplers.randomize import ceil_ratio

    rng = np.random.default_rng(0)
    den = np.concatenate([rng.integers(1, 2**53, 300), [3**33, 5**22, 7**18, 11**15, 3, 10]])
    num = (rng.random(len(den)) * den).astype(np.int64)
    got = ceil_ratio(num, den)
    for x, a, b in zip(got, num, den):
        assert x == ceil_float(Fraction(int(a), int(b)))


def test_same_bits_on_every_line():
    """Pinned digests of every new family and randomization (generate and generate_many): the same on numpy 1.26
    (Blender 4.5) and 2.x. scipy's LMS Sobol' (the default) is left out: its bits are scipy's."""
    import hashlib

    rows = [("fibonacci", {}), ("fibonacci", {"randomize": "shift"}), ("korobov", {"randomize": "shift"}),
            ("lattice", {"randomize": "shift"}), ("kronecker", {"randomize": "shift"}), ("cmj", {}), ("oa_bose", {}),
            ("oa_bush", {"strength": 3})]
    rows += [(m, {"randomize": r}) for m in ("sobol", "halton", "faure")
             for r in ("none", "shift", "digital_shift", "lms", "owen") if (m, r) != ("sobol", "lms")]
    h = hashlib.sha256()
    for name, p in rows:
        dim = 2 if name in ("fibonacci", "cmj") else 3
        n = 121 if name == "oa_bose" else nearest_n(name, 100, dim, **p)  # 11^2 as pinned (9^2 is nearer since GF(q))
        h.update(generate(name, n, dim=dim, seed=5, **p).tobytes())
        h.update(generate_many(name, n, 3, dim=dim, seed=5, **p).tobytes())
    assert h.hexdigest()[:16] == "d8d77f6d62417d0e"
