"""Samplers: the ones production renderers ship: Owen-scrambled Sobol' (Burley 2020), pmj02 (Christensen et al.
2018), the zsobol mode (Ahmed & Wonka 2020, as pbrt-v4), each against its defining property with slow references
written here; same seed, same bits; bad input names the parameter."""

import hashlib
import warnings
from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from addon.core.samplers import owen, pmj
from addon.core.samplers.decorrelation import PixelPattern
from addon.core.samplers.registry import METHODS, generate, generate_many
from addon.core.samplers.zsobol import ZSobolIndexer, morton2

BOUNDED = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# -- slow references --------------------------------------------------------------------------------
def elementary_interval_failures(points, m: int) -> list:
    """Every shape 2^-a x 2^-(m-a) of a (0,m,2)-net in base 2: each interval must hold n / 2^m points.
    Pure Python over exact binary fractions (the points are dyadic or float64, floor is exact)."""
    n = len(points)
    failures = []
    for a in range(m + 1):
        b = m - a
        counts = Counter((int(x * 2**a), int(y * 2**b)) for x, y in points.tolist())
        if len(counts) != 2**m or set(counts.values()) != {n >> m}:
            failures.append((a, b))
    return failures


def stratified_1d(column, m: int) -> bool:
    return sorted(int(v * 2**m) for v in column.tolist()) == list(range(2**m))


def morton_slow(x: int, y: int) -> int:
    code = 0
    for bit in range(16):
        code |= ((x >> bit) & 1) << (2 * bit) | ((y >> bit) & 1) << (2 * bit + 1)
    return code


MASK32 = 2**32 - 1


def laine_karras_slow(x: int, seed: int) -> int:
    """Burley 2020, listing 2, in Python integers."""
    x = (x + seed) & MASK32
    for c in (0x6C50B47C, 0xB82F1E52, 0xC7AFE638, 0x8D22F6E6):
        x ^= (x * c) & MASK32
    return x


def owen_slow(v: int, seed: int) -> int:
    """Owen's nested uniform scramble of the 32-bit fraction v, one digit at a time: digit k (from the
    top) is flipped by the random bit of its tree node, which is named by the k digits above it.
    Burley's node bit: bit k of the Laine-Karras hash of those k digits (digit j as bit j)."""
    out = 0
    for k in range(32):
        prefix = sum(((v >> (31 - j)) & 1) << j for j in range(k))
        flip = (laine_karras_slow(prefix, seed) >> k) & 1
        out |= (((v >> (31 - k)) & 1) ^ flip) << (31 - k)
    return out


def burley_point_slow(i: int, dim: int, seed: int, shuffle: bool) -> list[float]:
    """Burley's shuffled_scrambled_sobol at index i: Owen-scramble the index, take its Sobol' point
    (the XOR of the direction numbers of its set bits), Owen-scramble dimension d with
    hash_combine(seed, murmur3_fmix32(d))."""
    def fmix(x):
        x ^= x >> 16
        x = (x * 0x85EBCA6B) & MASK32
        x ^= x >> 13
        x = (x * 0xC2B2AE35) & MASK32
        return x ^ (x >> 16)

    s = owen_slow(i, seed) if shuffle else i
    point = []
    for d in range(dim):
        v = 0
        for j in range(32):
            if (s >> j) & 1:
                v ^= int(owen.DIRECTIONS[d, j])
        dim_seed = seed ^ ((fmix(d) + ((seed << 6) & MASK32) + (seed >> 2)) & MASK32)
        point.append(owen_slow(v, dim_seed) / 2**32)
    return point


def digest(a) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype=np.float64).tobytes()).hexdigest()[:16]


# -- Owen-scrambled Sobol' ------------------------------------------------------------------------
def test_sobol_matrices_equal_scipy_unscrambled_in_gray_code_order():
    from scipy.stats import qmc

    n = 1 << 12
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = qmc.Sobol(10, scramble=False).random(n)
    i = np.arange(n)
    ours = owen.sobol_bits(i ^ (i >> 1), 10).astype(np.float64) * 2.0**-32
    assert np.array_equal(ours, ref)


def test_nested_uniform_scramble_is_an_owen_scramble():
    """Owen's tree: output bit k (from the top) depends only on input bits 1..k, and each level is a
    bijection, so two inputs sharing their top j bits share exactly their top j output bits."""
    rng = np.random.default_rng(1)
    x = rng.integers(0, 2**32, 4000, dtype=np.uint64).astype(np.uint32)
    y = rng.integers(0, 2**32, 4000, dtype=np.uint64).astype(np.uint32)
    for seed in (0, 1, 0xDEADBEEF, 2**32 - 1):
        sx, sy = owen.nested_uniform_scramble(x, seed), owen.nested_uniform_scramble(y, seed)
        common_in = [32 - int(v).bit_length() for v in (x ^ y).tolist()]
        common_out = [32 - int(v).bit_length() for v in (sx ^ sy).tolist()]
        assert common_in == common_out
        block = owen.nested_uniform_scramble(np.arange(1 << 12, dtype=np.uint32) << np.uint32(20), seed)
        assert len(set((block >> np.uint32(20)).tolist())) == 1 << 12  # a bijection on 12-bit prefixes
    assert owen.reverse_bits(np.uint32(1)) == 2**31 and owen.reverse_bits(np.uint32(0x12345678)) == 0x1E6A2C48


@BOUNDED
@given(data=st.data(), dim=st.integers(1, 10), shuffle=st.booleans(), per_point=st.booleans(),
       block=st.sampled_from([1, 3, 16, 1 << 16]))
def test_vectorized_owen_sobol_equals_burleys_definition(data, dim, shuffle, per_point, block):
    """The uint32-lane blocks (any block size, one seed or one per index) against the per-digit
    definition on random 32-bit indices and seeds."""
    words = st.integers(0, MASK32)
    index = data.draw(st.lists(words, min_size=1, max_size=6))
    seeds = data.draw(st.lists(words, min_size=len(index), max_size=len(index))) if per_point else \
        [data.draw(words)] * len(index)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(owen, "_BLOCK", block)
        got = owen.shuffled_scrambled_sobol(np.array(index, dtype=np.uint32), dim,
                                            np.array(seeds, dtype=np.uint32) if per_point else seeds[0], shuffle)
    assert got.tolist() == [burley_point_slow(i, dim, s, shuffle) for i, s in zip(index, seeds)]


@pytest.mark.parametrize("shuffle", [True, False])
def test_sobol_owen_generate_many_and_at_are_one_construction(shuffle):
    """generate, the per-pixel sobol_owen_many and zsobol's sobol_owen_at give the same points for
    the same 32-bit seed and index."""
    n, dim, count = 300, 3, 7
    many = owen.sobol_owen_many(n, dim, np.random.default_rng(4), count, shuffle)
    seeds = owen.seeds_from(np.random.default_rng(4), count)
    single = owen.sobol_owen(n, dim, np.random.default_rng(4), shuffle)
    assert np.array_equal(single, many[0])
    for row, seed in zip(many, seeds):
        assert np.array_equal(row, owen.shuffled_scrambled_sobol(np.arange(n), dim, seed, shuffle))
    wide = np.arange(2 * n, dtype=np.uint64).reshape(2, n) + np.uint64(5 << 32)  # high bits ignored
    at = owen.sobol_owen_at(wide, dim, int(seeds[1]))
    assert at.shape == (2, n, dim)
    assert np.array_equal(at.reshape(-1, dim), owen.shuffled_scrambled_sobol(np.arange(2 * n), dim, seeds[1], False))
    if not shuffle:
        assert np.array_equal(many[1], at[0])


@pytest.mark.parametrize("start", [0, (1 << 16) - 100, (1 << 32) - 300])
def test_sobol_owen_consecutive_indices_equal_the_general_path(start, monkeypatch):
    """generate's index range (reversed by table runs of 2^16) across a run and block boundaries."""
    monkeypatch.setattr(owen, "_BLOCK", 64)
    idx = np.arange(start, start + 300, dtype=np.uint64).astype(np.uint32)
    for shuffle in (True, False):
        assert np.array_equal(owen._owen_sobol_lanes(None, start, 300, 3, np.uint32(77), shuffle),
                              owen.shuffled_scrambled_sobol(idx, 3, 77, shuffle))


@BOUNDED
@given(seed=st.integers(0, 2**63 - 1), shuffle=st.booleans())
def test_sobol_owen_dims_1_2_are_nets_for_every_seed(seed, shuffle):
    pts = generate("sobol_owen", 1024, dim=10, seed=seed, shuffle=shuffle)
    for m in range(11):
        assert elementary_interval_failures(pts[:2**m, :2], m) == [], m
        for d in range(10):
            assert stratified_1d(pts[:2**m, d], m), (m, d)


def test_sobol_owen_dimensions_uncorrelated_and_seeds_differ():
    pts = generate("sobol_owen", 4096, dim=10, seed=5)
    assert np.abs(np.corrcoef(pts.T) - np.eye(10)).max() < 0.02
    noshuffle = generate("sobol_owen", 2, dim=10, seed=2, shuffle=False)
    assert not np.isin(noshuffle[1], noshuffle[0]).any()  # the bare hash_combine(seed, d) would repeat values
    assert not np.array_equal(generate("sobol_owen", 64, seed=1), generate("sobol_owen", 64, seed=2))


def test_sobol_owen_per_pixel_patterns_are_shuffled_nets():
    many = generate_many("sobol_owen", 64, 50, seed=3)
    assert many.shape == (50, 64, 2)
    assert len({digest(p) for p in many}) == 50
    for p in many[:10]:
        assert elementary_interval_failures(p, 6) == []
    full = PixelPattern("sobol_owen", 16, 4, 5, mode="independent", seed=9).all()
    for r in range(4):
        for c in range(5):
            assert elementary_interval_failures(full[r, c], 4) == []


# -- pmj02, pmj02bn --------------------------------------------------------------------------------
@BOUNDED
@given(seed=st.integers(0, 2**63 - 1), name=st.sampled_from(["pmj02", "pmj02bn"]))
def test_pmj02_prefixes_are_nets_of_every_shape(seed, name):
    pts = generate(name, 1024, seed=seed)
    for k in range(6):
        for n in (4**k, 2 * 4**k):
            m = n.bit_length() - 1
            if n <= 1024:
                assert elementary_interval_failures(pts[:n], m) == [], n
                assert stratified_1d(pts[:n, 0], m) and stratified_1d(pts[:n, 1], m), n


@pytest.mark.parametrize("name", ["pmj02", "pmj02bn"])
def test_pmj02_new_points_in_the_papers_subquadrants(name):
    """Even step: point N+s lies in the subquadrant of point s's cell diagonally opposite to it;
    odd step: points N+s and N+N/2+s fill the two remaining subquadrants of point s's cell, N+s the
    one above or below (Helmer et al. 2021's order)."""
    pts = generate(name, 256, seed=4)
    for k in range(4):
        n = 4**k
        side = 2 ** (k + 1)  # subquadrants of the 2^-k cells
        q = np.floor(pts * side).astype(int)
        for s in range(n):
            assert tuple(q[n + s]) == tuple(q[s] ^ 1)
            assert tuple(q[2 * n + s]) == (q[s][0], q[s][1] ^ 1)
            assert tuple(q[3 * n + s]) == (q[s][0] ^ 1, q[s][1])


def test_pmj02_many_rows_are_pmj02_sequences(monkeypatch):
    """The vectorized per-pixel construction (independent mode): every row obeys the same rules, and
    the rows do not depend on how many are built at once."""
    many = generate_many("pmj02", 128, 40, seed=6)
    assert len({digest(p) for p in many}) == 40
    for p in many:
        for m in range(8):
            assert elementary_interval_failures(p[:2**m], m) == [], m
    for p in many[:5]:
        for k in range(3):
            n, side = 4**k, 2 ** (k + 1)
            q = np.floor(p * side).astype(int)
            for s in range(n):
                assert tuple(q[n + s]) == tuple(q[s] ^ 1)
                assert {tuple(q[2 * n + s]), tuple(q[3 * n + s])} == {(q[s][0] ^ 1, q[s][1]), (q[s][0], q[s][1] ^ 1)}
    together = pmj.pmj02_many(100, 2, np.random.default_rng(1), 7)
    monkeypatch.setattr(pmj, "MANY_CHUNK_BYTES", 1)  # one row at a time
    assert np.array_equal(pmj.pmj02_many(100, 2, np.random.default_rng(1), 7), together)


def test_pmj02_progressive_same_bits():
    long = generate("pmj02", 1000, seed=11)
    assert np.array_equal(generate("pmj02", 37, seed=11), long[:37])
    assert np.array_equal(generate("pmj02", 1000, dim=1, seed=11), long[:, :1])
    assert np.array_equal(generate("pmj02", 5000, seed=11)[:1000], long)


def test_same_seed_same_bits_on_every_line():
    """Golden digests: the same on Python 3.11 / numpy 1.26 and Python 3.13 / numpy 2.x (raw PCG64
    draws and integer arithmetic only). pmj02's digest is its stream 2 (stream 1: the 2018 search)."""
    assert METHODS["pmj02"].stream == 2 and METHODS["pmj02bn"].stream == 1
    assert digest(generate("sobol_owen", 256, dim=10, seed=7)) == "cb04959db7937489"
    assert digest(generate("pmj02", 256, seed=7)) == "55b7757eb8bbcf8d"
    assert digest(generate("pmj02bn", 256, seed=7)) == "a14f151027053366"
    assert digest(generate_many("sobol_owen", 16, 8, seed=7)) == "6ea8d5b5a3e86ab4"
    assert digest(PixelPattern("sobol_owen", 16, 8, 8, mode="zsobol", seed=7).all()) == "83e0d5f0e8a99ca4"
    assert digest(generate_many("pmj02", 64, 20, seed=7)) == "e24a15e836d97ffe"


def test_bad_input_names_the_parameter():
    for name in ("pmj02", "pmj02bn"):
        with pytest.raises(ValueError, match=rf"dim: {name} allows an integer in \[1, 2\]"):
            generate(name, 16, dim=3)
    with pytest.raises(ValueError, match=r"n: pmj02bn allows n in \[1, 1048576\]"):
        generate("pmj02bn", 2**20 + 1)
    with pytest.raises(ValueError, match=r"dim: sobol_owen allows an integer in \[1, 10\]"):
        generate("sobol_owen", 16, dim=11)
    with pytest.raises(ValueError, match="shuffle: sobol_owen expects true or false"):
        generate("sobol_owen", 16, shuffle=1)
    with pytest.raises(ValueError, match=r"mode: zsobol needs a method with one screen-wide sequence \(sobol_owen\)"):
        PixelPattern("jitter", 16, 4, 4, mode="zsobol")
    with pytest.raises(ValueError, match=r"spp: zsobol .* allowed \[1, 32\]"):
        PixelPattern("sobol_owen", 65536, 8192, 8192, mode="zsobol")
    for name in ("sobol_owen", "pmj02", "pmj02bn"):
        assert METHODS[name].progressive and not METHODS[name].deterministic


# -- zsobol ------------------------------------------------------------------------------------------
def test_zsobol_pixel_order_is_a_morton_order():
    assert [int(v) for v in morton2(np.arange(64) % 8, np.arange(64) // 8)] == \
        [morton_slow(x, y) for x, y in zip(range(64), range(64)) for x, y in [(x % 8, x // 8)]]
    for spp in (1, 2, 8, 16):
        z = ZSobolIndexer(16, 16, spp)
        log2_spp = max(0, (spp - 1).bit_length())
        idx = z.indices(0, spp)  # (spp, H, W)
        block = idx >> np.uint64(log2_spp)
        assert (block == block[0]).all()  # a pixel's samples are one aligned block of the sequence
        assert sorted((idx - (block << np.uint64(log2_spp))).ravel().tolist()) == sorted(list(range(spp)) * 256)
        b = block[0].astype(np.int64)
        assert sorted(b.ravel().tolist()) == list(range(256))
        for j in range(5):  # every aligned 2^j square of pixels holds one aligned range of 4^j blocks
            s = 2**j
            for r in range(0, 16, s):
                for c in range(0, 16, s):
                    quad = b[r:r + s, c:c + s].ravel()
                    assert quad.max() - quad.min() == 4**j - 1 and quad.min() % 4**j == 0
        # the scrambled order is the Morton order with each base-4 digit permuted: reading the
        # digits back through the same permutations gives the Morton code of the pixel
        assert not np.array_equal(b, morton2(*np.meshgrid(np.arange(16), np.arange(16))).astype(np.int64))


def test_zsobol_pixel_and_quad_sample_sets_are_nets():
    pts = PixelPattern("sobol_owen", 16, 8, 8, mode="zsobol", seed=3).all()  # (H, W, K, 2)
    for r in range(8):
        for c in range(8):
            assert elementary_interval_failures(pts[r, c], 4) == []
    for r in range(0, 8, 2):
        for c in range(0, 8, 2):
            assert elementary_interval_failures(pts[r:r + 2, c:c + 2].reshape(-1, 2), 6) == []
