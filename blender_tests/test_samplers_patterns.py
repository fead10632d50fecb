"""The pattern core: each method's defining property, exactness, bounds, seeds, bad input."""

import hashlib
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from addon.core.common.unit_interval import ONE_MINUS_EPSILON, PRIMES
from addon.core.samplers import best_candidate as bc
from addon.core.samplers import radical_inverse as ri
from addon.core.samplers.radical_inverse import radical_inverse, radical_inverse_range
from addon.core.samplers.registry import METHODS, generate, generate_many, nearest_n


def radical_fraction(n: int, base: int, digit_op=lambda digits: digits) -> Fraction:
    digits = []
    while n:
        n, d = divmod(n, base)
        digits.append(d)
    return sum((Fraction(d, base ** (k + 1)) for k, d in enumerate(digit_op(digits))), Fraction(0))


def lp_digits(bits):
    return [sum(bits[k:]) % 2 for k in range(len(bits))]  # XOR of the digits j >= k


@pytest.mark.parametrize("name", list(METHODS))
def test_every_method_in_unit_interval_float64_and_float32(name):
    m = METHODS[name]
    for dim in sorted(d for d in {1, 2, min(3, m.max_dim), m.max_dim} if d >= m.min_dim):
        n = 3**dim if m.n_rule == "power" and dim > 2 else (16 if m.n_rule == "power" else 40)
        if name == "best_candidate" and dim > 2:
            n = 30
        n = nearest_n(name, n, dim)  # e.g. a Fibonacci number, p^2
        pts = generate(name, n, dim=dim, seed=3)
        assert pts.shape == (n, dim) and pts.dtype == np.float64
        assert (pts >= 0).all() and (pts < 1).all() and (pts.astype(np.float32) < 1).all()


def test_float32_clamp_next_to_one():
    assert np.float32(ONE_MINUS_EPSILON) < 1.0
    assert np.float32(np.nextafter(1.0, 0.0)) == 1.0  # why the clamp exists
    pts = generate("jitter", 4, seed=0)
    assert pts.max() <= ONE_MINUS_EPSILON


def test_jitter_and_semijitter_one_per_stratum_inside_subbox():
    k = 8
    for name, amp in (("jitter", None), ("semijitter", 0.3), ("semijitter", 1.0), ("semijitter", 0.0)):
        params = {} if amp is None else {"amplitude": amp}
        pts = generate(name, k * k, seed=1, **params)
        cells = np.floor(pts * k).astype(int)
        assert len({tuple(c) for c in cells}) == k * k
        if amp is not None:
            local = pts * k - cells
            assert (np.abs(local - 0.5) <= amp / 2 + 1e-12).all()
    assert np.allclose(generate("semijitter", 16, amplitude=0.0), generate("regular", 16))
    pts3 = generate("jitter", 27, dim=3, seed=2)
    assert len({tuple(c) for c in np.floor(pts3 * 3).astype(int)}) == 27


def test_nrooks_one_per_row_and_column_in_every_dimension():
    n = 50
    pts = generate("nrooks", n, dim=4, seed=5)
    for d in range(4):
        assert sorted(np.floor(pts[:, d] * n).astype(int)) == list(range(n))


@pytest.mark.parametrize("base", PRIMES[:10])
def test_radical_inverse_correctly_rounded_to_2_53(base):
    rng = np.random.default_rng(base)
    idx = np.concatenate([rng.integers(0, 2**53, 300, dtype=np.int64), [2**53 - 1, 2**32 - 1, 2**32, 2**32 + 1,
                                                                         base**10, base**10 - 1]])
    got = radical_inverse(base, idx)
    want = np.array([float(radical_fraction(int(i), base)) for i in idx])
    assert np.array_equal(got, want) and (got < 1).all()
    assert np.array_equal(radical_inverse_range(base, 2**40, 500), radical_inverse(base, np.arange(2**40, 2**40 + 500)))


def test_halton_hammersley_lp_match_fraction_on_first_1000():
    n = 1000
    h = generate("halton", n, dim=10)
    for d, base in enumerate(PRIMES[:10]):
        assert np.array_equal(h[:, d], [float(radical_fraction(i, base)) for i in range(n)])
    ham = generate("hammersley", n, dim=3)
    assert np.array_equal(ham[:, 0], [float(Fraction(i, n)) for i in range(n)])
    assert np.array_equal(ham[:, 1], [float(radical_fraction(i, 2)) for i in range(n)])
    lp = generate("lp", n)
    assert np.array_equal(lp[:, 1], [float(radical_fraction(i, 2, lp_digits)) for i in range(n)])


def scrambled_digits(perms, total):
    """Digit k becomes perms[k][d_k], for the first `total` digits (zeros beyond n's own digits too)."""
    return lambda digits: [int(perms[k][d]) for k, d in enumerate(digits + [0] * (total - len(digits)))]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(start=st.one_of(st.integers(0, 5000), st.integers(0, 2**44)), count=st.integers(0, 120),
       dim=st.integers(1, 10), scramble=st.booleans(), seed=st.integers(0, 2**32 - 1),
       block=st.sampled_from([1, 7, 64, 1 << 16]), table=st.sampled_from([2, 30, 1 << 15]))
def test_radical_inverse_columns_equal_per_digit_definition(start, count, dim, scramble, seed, block, table):
    """Every row of the blocked, table-split columns (any block and table size, so every run and block
    boundary is crossed) equals the exact per-digit radical inverse, correctly rounded; scrambled
    columns apply digit k's permutation to digit k of the first safe_digits(base) digits."""
    bases = PRIMES[:dim]
    perms = [ri.random_digit_permutations(b, np.random.default_rng(seed)) for b in bases] if scramble else None
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(ri, "_BLOCK_VALUES", block)
        mp.setattr(ri, "_RANGE_TABLE_LIMIT", table)
        got = ri.radical_inverse_columns(bases, start, count, perms)
    assert got.shape == (count, dim)
    for j, base in enumerate(bases):
        op = scrambled_digits(perms[j], ri.safe_digits(base)) if scramble else (lambda digits: digits)
        assert got[:, j].tolist() == [float(radical_fraction(start + i, base, op)) for i in range(count)], base


def test_halton_and_hammersley_scrambled_use_one_permutation_set_per_column():
    n, dim, seed = 3000, 10, 8
    rng = np.random.default_rng(seed)
    perms = [ri.random_digit_permutations(b, rng) for b in PRIMES[:dim]]
    assert np.array_equal(generate("halton", n, dim=dim, seed=seed, scramble=True),
                          ri.radical_inverse_columns(PRIMES[:dim], 0, n, perms))
    ham = generate("hammersley", n, dim=dim, seed=seed, scramble=True)
    assert np.array_equal(ham[:, 1:], ri.radical_inverse_columns(PRIMES[:dim - 1], 0, n, perms[:dim - 1]))
    assert np.array_equal(ham[:, 0], np.arange(n) / n)


def test_halton_within_4_ulp_of_scipy():
    from scipy.stats import qmc

    ours = generate("halton", 5000, dim=3)
    ref = qmc.Halton(3, scramble=False).random(5000)
    ulp = np.abs(ours - ref) / np.spacing(np.maximum(ours, ref).clip(1e-300))
    assert ulp.max() <= 4


def test_poisson_min_distance_maximal_and_errors():
    from scipy.spatial import cKDTree

    for toroidal in (True, False):
        pts = generate("poisson", None, radius=0.03, toroidal=toroidal, seed=4)
        tree = cKDTree(pts, boxsize=1.0 if toroidal else None)
        d, _ = tree.query(pts, k=2)
        assert d[:, 1].min() >= 0.03
        probe, _ = tree.query(np.random.default_rng(0).random((200_000, 2)))
        assert probe.max() < 0.03  # maximal: no uncovered spot
    assert len(generate("poisson", 100, seed=1)) == 100
    with pytest.raises(ValueError, match="radius: 0.5 lets at most"):
        generate("poisson", 50, radius=0.5)
    with pytest.raises(ValueError, match="radius: .* GiB"):
        generate("poisson", None, radius=1e-5)
    with pytest.raises(ValueError, match="radius: .* GiB"):
        generate("poisson", None, dim=10, radius=0.01)
    pts10 = generate("poisson", 30, dim=10, radius=0.5, seed=2)
    d10, _ = cKDTree(pts10, boxsize=1.0).query(pts10, k=2)
    assert d10[:, 1].min() >= 0.5


def test_best_candidate_exact_argmax_and_prefix():
    """Steps with fewer than STAGE1_FROM candidates draw them all, as the naive search does: the
    same bits (later steps: test_audit checks each against all its candidates)."""
    plain = bc.STAGE1_FROM // 10
    for toroidal in (True, False):
        fast = bc.best_candidate(plain, 2, np.random.default_rng(9), 10, toroidal)
        naive = bc.best_candidate_naive(plain, 2, np.random.default_rng(9), 10, toroidal)
        assert np.array_equal(fast, naive)
    long = generate("best_candidate", 300, seed=4)
    assert np.array_equal(generate("best_candidate", 120, seed=4), long[:120])
    assert len(generate("best_candidate", 1, seed=0)) == 1  # first sample with an empty grid


# sha256 of stream-2 runs with other q than the shipped tables' (made by the first stream-2 code,
# the same on numpy 1.26 and 2.x): the lazy stage starts at k = 683 (q = 3) and k = 82 (q = 25).
STREAM2_SHA256 = {
    (1200, 1, 3, True): "35c9267c88a2272214c6c732d2ed62b13bcdb5354ec16720d17fb2746b6535a6",
    (1200, 1, 3, False): "a2d3713f63dbe03b88d6710eedf5652a5bf0579ab2adf4dca7526db3608b0a56",
    (800, 2, 25, True): "2bbbbd7d86ab550354ca51436d0dbd71c3d074a2081525a9764e6dc98fb27959",
    (800, 2, 25, False): "d25fd692c8c955d4365f276ff939d1fdcfe45acbfc3e7d66f26169f03c2c0cea",
}


@pytest.mark.parametrize("n, seed, quality, toroidal", list(STREAM2_SHA256))
def test_best_candidate_stream_2_keeps_its_bits(n, seed, quality, toroidal):
    """A faster search must pick the same winners and draw the same candidates (bc.STREAM names
    the stream: a change of bits bumps it and these digests)."""
    assert bc.STREAM == 2
    got = bc.best_candidate(n, 2, np.random.default_rng(seed), quality, toroidal)
    assert hashlib.sha256(got.tobytes()).hexdigest() == STREAM2_SHA256[n, seed, quality, toroidal]


@settings(max_examples=60, deadline=None)
@given(calls=st.lists(st.tuples(st.sampled_from([1, 2, 3, 255, 1000, 65536, 2**31 + 1, 3 * 2**30]),
                                st.integers(0, 40), st.booleans()), min_size=1, max_size=12),
       seed=st.integers(0, 2**32 - 1), odd_start=st.booleans())
def test_best_candidate_draws_are_numpys(calls, seed, odd_start):
    """The search's one-call draw gives numpy's integers(0, m, size) then random_raw(size) bit for bit,
    whatever half word numpy keeps between calls (odd sizes), with Lemire's redraws (m near 2^31:
    about half the words are redrawn) and binomial draws between; and leaves the generator as numpy does."""
    ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
    if odd_start:  # a generator that already keeps a half word
        ours.integers(0, 7, size=1), theirs.integers(0, 7, size=1)
    draws = bc._Draws(ours)
    for m, size, between in calls:
        pick, raw = draws.cells_and_words(m, size)
        assert np.array_equal(pick, theirs.integers(0, m, size=size)) and pick.dtype == np.int64
        assert np.array_equal(raw, theirs.bit_generator.random_raw(size))
        if between:
            assert ours.binomial(1000, 0.25) == theirs.binomial(1000, 0.25)
    draws.close()
    a, b = ours.bit_generator.state, theirs.bit_generator.state  # numpy leaves a used half in "uinteger"
    assert (a["state"], a["has_uint32"]) == (b["state"], b["has_uint32"])
    assert not a["has_uint32"] or a["uinteger"] == b["uinteger"]
    assert np.array_equal(ours.integers(0, 1000, size=3), theirs.integers(0, 1000, size=3))


def test_best_candidate_table_cached_and_reused(tmp_path, monkeypatch):
    """A table is written once and then read: a marked file proves that the file, not a new run, serves
    shorter requests, through cached_table and through generate (n >= CACHE_FROM)."""
    monkeypatch.setenv("SAMPLING_LAB_CACHE", str(tmp_path))
    t1 = bc.cached_table(200, 2, seed=11)
    (path,) = bc.cache_dir().glob("*-200.npy")
    assert np.array_equal(np.load(path), t1)
    marked = t1.copy()
    marked[:, 0] = 0.125  # no best-candidate run makes this: only the cache can return it
    np.save(path, marked)
    assert np.array_equal(bc.cached_table(150, 2, seed=11), marked[:150])
    n = bc.CACHE_FROM + 44
    fresh = generate("best_candidate", n, seed=12)
    (path,) = bc.cache_dir().glob(f"*-{n}.npy")
    marked = fresh.copy()
    marked[:, 1] = 0.375
    np.save(path, marked)
    assert np.array_equal(generate("best_candidate", bc.CACHE_FROM, seed=12), marked[:bc.CACHE_FROM])


def test_same_seed_same_bits_other_seed_differs():
    for name, m in METHODS.items():
        n = nearest_n(name, 16)
        a, b = generate(name, n, seed=7), generate(name, n, seed=7)
        assert np.array_equal(a, b)
        if not m.deterministic and name != "regular":
            assert not np.array_equal(a, generate(name, n, seed=8)), name


@pytest.mark.parametrize("call, message", [
    (lambda: generate("jitter", 15), r"n: jitter in 2-D needs n = K\^2 \(e.g. 9, 16, 25\)"),
    (lambda: generate("random", 0), r"n: must be an integer in \[1"),
    (lambda: generate("random", 2.5), r"n: must be an integer"),
    (lambda: generate("nope", 4), r"method: unknown 'nope'"),
    (lambda: generate("lp", 4, dim=3), r"dim: lp allows an integer in \[2, 2\]"),
    (lambda: generate("halton", 4, dim=11), r"dim: halton allows an integer in \[1, 10\]"),
    (lambda: generate("best_candidate", 4, quality=0), r"quality: best_candidate allows \[1, 1000\]"),
    (lambda: generate("semijitter", 16, amplitude=-0.1), r"amplitude: semijitter allows \[0, 1\]"),
    (lambda: generate("semijitter", 16, amplitude=1.5), r"amplitude: semijitter allows \[0, 1\]"),
    (lambda: generate("halton", 4, speed=2), r"speed: not a parameter of halton"),
])
def test_bad_input_names_parameter_and_range(call, message):
    with pytest.raises(ValueError, match=message):
        call()


@pytest.mark.parametrize("name", ["random", "jitter", "semijitter", "nrooks", "halton", "poisson"])
def test_generate_many_keeps_each_method_property(name):
    params = {"scramble": True} if name == "halton" else {}
    many = generate_many(name, 16, 50, seed=3, **params)
    assert many.shape == (50, 16, 2) and (many >= 0).all() and (many < 1).all()
    assert np.array_equal(many, generate_many(name, 16, 50, seed=3, **params))
    assert not np.array_equal(many[0], many[1])  # independent patterns
    if name in ("jitter", "semijitter"):
        for pts in many:
            assert len({tuple(c) for c in np.floor(pts * 4).astype(int)}) == 16
    if name == "nrooks":
        for pts in many:
            for d in range(2):
                assert sorted(np.floor(pts[:, d] * 16).astype(int)) == list(range(16))


def test_best_candidate_density_map_makes_a_non_uniform_metric():
    density = np.ones((1, 2))
    density[0, 1] = 4.0  # the right half four times as dense
    pts = generate("best_candidate", 300, seed=2, density=density)
    right = np.count_nonzero(pts[:, 0] >= 0.5)
    assert right > 0.65 * len(pts)  # 4x density: about 80 % of the points on the right
    with pytest.raises(ValueError, match="density: best_candidate expects a 2-D array of positive"):
        generate("best_candidate", 10, density=np.zeros((2, 2)))


def test_independent_random_is_hashed_uniform_and_seeded():
    from addon.core.samplers.decorrelation import PixelPattern

    a = PixelPattern("random", 256, 16, 16, mode="independent", seed=4)
    assert a.hashed and a.table is None
    pts = a.all()
    assert pts.shape == (16, 16, 256, 2) and (pts >= 0).all() and (pts < 1).all()
    assert abs(pts.mean() - 0.5) < 0.01 and abs(pts.std() - 12 ** -0.5) < 0.01
    assert abs(np.corrcoef(pts[..., 0].ravel(), pts[..., 1].ravel())[0, 1]) < 0.02
    from scipy.stats import kstest

    assert kstest(pts[..., 0].ravel(), "uniform").pvalue > 1e-3
    assert np.array_equal(pts, PixelPattern("random", 256, 16, 16, mode="independent", seed=4).all())
    assert not np.array_equal(pts, PixelPattern("random", 256, 16, 16, mode="independent", seed=5).all())
    assert np.array_equal(a.passes(10, 20), np.moveaxis(pts[:, :, 10:20], 2, 0))  # any slice, same numbers


def test_generate_reuses_the_best_candidate_cache_with_the_same_bits(tmp_path, monkeypatch):
    monkeypatch.setenv("SAMPLING_LAB_CACHE", str(tmp_path))
    direct = bc.best_candidate(600, 2, np.random.default_rng(21))
    first = generate("best_candidate", 600, seed=21)
    assert np.array_equal(first, direct) and list((tmp_path / "best_candidate").glob("*.npy"))

    def must_not_run(*args, **kwargs):
        raise AssertionError("the cached table should have been used")

    monkeypatch.setattr(bc, "best_candidate", must_not_run)
    again = generate("best_candidate", 400, seed=21)  # a prefix of the cached 600-point table
    assert np.array_equal(again, direct[:400])


def test_shipped_best_candidate_tables_are_the_computed_ones_and_small():
    total = 0
    for seed, torus, size in bc.SHIPPED:
        path = bc.SHIPPED_DIR / bc.shipped_name(seed, torus, size)
        assert path.exists(), path
        table = np.load(path)
        total += path.stat().st_size
        assert table.shape == (size, 2) and (table >= 0).all() and (table < 1).all()
        # A table is one run of the stream: its prefix is the computed shorter run, bit for bit.
        assert np.array_equal(table[:300], bc.best_candidate(300, 2, np.random.default_rng(seed), 10, torus))
    # One whole table made again on this line (numpy 1.26 or 2.x): the same bits as the shipped one.
    seed, torus, size = bc.SHIPPED[0]
    assert np.array_equal(np.load(bc.SHIPPED_DIR / bc.shipped_name(seed, torus, size)),
                          bc.best_candidate(size, 2, np.random.default_rng(seed), 10, torus))
    assert total < 3 * 2**20
    seed, torus, _ = bc.SHIPPED[0]
    assert np.array_equal(generate("best_candidate", 1000, seed=seed, toroidal=torus),
                          bc.best_candidate(1000, 2, np.random.default_rng(seed), 10, torus))


def test_poisson_n_points_are_the_first_darts_kept_and_have_no_lattice():
    """n points: the first n darts kept at the derived radius, in a random cell order. Over seeds,
    the first 9 of 16 points are not stuck in the (3i, 3j) cells of a phase-ordered fill."""
    from addon.core.samplers.poisson import default_radius, hexagonal_distance

    assert default_radius(16, 2) == 0.7 * hexagonal_distance(16)
    g = 9  # the phase-grouped torus grid at this radius: floor(sqrt(2) / r) + 1 = 8, rounded up to 3k
    in_phase = [np.mean([(int(x * g) % 3, int(y * g) % 3) == (0, 0) for x, y in generate("poisson", 16, seed=s)[:9]])
                for s in range(100)]
    assert np.mean(in_phase) < 0.3  # a phase-ordered fill gives 1.0; uniform cells 9 / 81
