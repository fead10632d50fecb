"""Owen-scrambled Sobol' with Burley's hash-based nested scrambling (Burley 2020, "Practical
Hash-based Owen Scrambling", JCGT 9(4)).

Everything is 32-bit unsigned integer arithmetic, as in the paper's listings, vectorized over points
and dimensions in uint32 lanes (blocks that stay in cache; no Python loop per point or per bit):
- sobol_bits(index, dim): the unscrambled Sobol' point as 32-bit fractions (Joe-Kuo 6.21201
  direction numbers, the ones scipy uses; dimension 0 is van der Corput), a GF(2) matrix product
  by table lookups of 11 index bits at a time;
- laine_karras_permutation / nested_uniform_scramble: the paper's Owen scramble of one
  base-2 fraction (reverse bits, Laine-Karras hash, reverse again);
- shuffled_scrambled_sobol: the index itself is nested-uniform scrambled with the seed
  (Burley's "shuffling"), then every dimension d is scrambled with hash_combine(seed, hash(d))
  (hash: the murmur3 finalizer of the paper). With the bare hash_combine(seed, d) consecutive
  dimensions get seeds that the Laine-Karras "x += seed" step cannot tell apart: point 1 in
  dimension d then equals point 0 in dimension d+1 for most seeds. Hashing d first (as Cycles'
  Sobol-Burley does with its own hash) removes that.

Scrambling the index permutes each aligned block of 2^m indices inside another aligned block,
so every prefix of 2^m points is still an aligned Sobol' block: dims 0-1 stay a (0,m,2)-net
for every seed.
"""

from __future__ import annotations

import functools

import numpy as np

from ..common.hashing import murmur3_fmix32

MAX_DIM = 10
BITS = 32

# Joe & Kuo, new-joe-kuo-6.21201: (s, a, m_1..m_s) for dimensions 2..10 (dimension 1 is van der Corput).
_JOE_KUO = (
    (1, 0, (1,)),
    (2, 1, (1, 3)),
    (3, 1, (1, 3, 1)),
    (3, 2, (1, 1, 1)),
    (4, 1, (1, 1, 3, 3)),
    (4, 4, (1, 3, 5, 13)),
    (5, 2, (1, 1, 5, 5, 17)),
    (5, 4, (1, 1, 5, 5, 5)),
    (5, 7, (1, 1, 7, 11, 19)),
)


def _direction_numbers() -> np.ndarray:
    """(MAX_DIM, 32) uint32: column j of dimension d's generator matrix, most significant bit first."""
    out = np.zeros((MAX_DIM, BITS), dtype=np.uint64)
    out[0] = [1 << (BITS - 1 - j) for j in range(BITS)]
    for d, (s, a, m_init) in enumerate(_JOE_KUO, start=1):
        m = list(m_init)
        for i in range(s, BITS):
            value = m[i - s] ^ (m[i - s] << s)
            for k in range(1, s):
                if (a >> (s - 1 - k)) & 1:
                    value ^= m[i - k] << k
            m.append(value)
        out[d] = [m[j] << (BITS - 1 - j) for j in range(BITS)]
    return out.astype(np.uint32)


DIRECTIONS = _direction_numbers()

LK_MULTIPLIERS = _LK_MULTIPLIERS = tuple(np.uint32(c) for c in (0x6C50B47C, 0xB82F1E52, 0xC7AFE638, 0x8D22F6E6))
_REVERSE_STEPS = tuple((np.uint32(s), np.uint32(m)) for s, m in ((1, 0x55555555), (2, 0x33333333), (4, 0x0F0F0F0F)))
_BLOCK = 1 << 16  # uint32 lanes (points x dimensions) per block: 256 KiB arrays, near the L2 cache (fastest here)
_TABLE_BITS = 11  # the GF(2) matrix product looks up 11 index bits at a time (3 lookups of 2048 rows)


def _u32(x) -> np.ndarray:
    return np.asarray(x, dtype=np.uint32)


def _reverse_in_place(x: np.ndarray, tmp: np.ndarray) -> np.ndarray:
    """Reverse the 32 bits of every lane of x: swap the bytes, then bits within each byte."""
    x.byteswap(inplace=True)
    for shift, mask in _REVERSE_STEPS:
        np.right_shift(x, shift, out=tmp)
        tmp &= mask
        x &= mask
        x <<= shift
        x |= tmp
    return x


def _laine_karras_in_place(x: np.ndarray, seed, tmp: np.ndarray) -> np.ndarray:
    """Burley 2020, listing 2, in place: each output bit depends only on the input bits below it."""
    x += seed
    for c in _LK_MULTIPLIERS:
        np.multiply(x, c, out=tmp)
        x ^= tmp
    return x


def reverse_bits(x) -> np.ndarray:
    x = np.array(x, dtype=np.uint32)
    return _reverse_in_place(x, np.empty_like(x))


_REVERSED_LOW = reverse_bits(np.arange(1 << 16, dtype=np.uint32))  # 16-bit values, reversed into the high half


def laine_karras_permutation(x, seed) -> np.ndarray:
    x = np.array(np.broadcast_arrays(_u32(x), _u32(seed))[0], dtype=np.uint32)  # a writable copy, broadcast
    return _laine_karras_in_place(x, _u32(seed), np.empty_like(x))


def nested_uniform_scramble(x, seed) -> np.ndarray:
    """Owen scrambling of a 32-bit base-2 fraction: reverse, Laine-Karras, reverse."""
    return reverse_bits(laine_karras_permutation(reverse_bits(x), seed))


def hash_combine(seed, v) -> np.ndarray:
    """Burley 2020 (after Boost): seed ^ (v + (seed << 6) + (seed >> 2)), 32-bit."""
    seed = _u32(seed)
    with np.errstate(over="ignore"):
        return seed ^ (_u32(v) + (seed << np.uint32(6)) + (seed >> np.uint32(2)))


def hash32(x) -> np.ndarray:
    """The murmur3 32-bit finalizer (Burley 2020's hash)."""
    return murmur3_fmix32(x)


def dimension_seed(seed, d) -> np.ndarray:
    return hash_combine(seed, hash32(_u32(d)))


@functools.lru_cache(maxsize=None)
def _product_tables(dim: int, reversed_in: bool, reversed_out: bool) -> tuple[tuple[int, int, np.ndarray], ...]:
    """(shift, mask, table) per group of index bits: table[g] (2^w, dim) is the XOR of the matrix
    columns of the bits set in g, so M x = XOR over groups of table[(x >> shift) & mask].

    M is the generator matrix C with its input bits reversed (reversed_in) and/or its output bits
    reversed (reversed_out): with R reversing 32 bits, R C R maps the bit-reversed index to the
    bit-reversed point and R C the index to the bit-reversed point."""
    columns = DIRECTIONS[:dim].T  # (32, dim): column j is the image of index bit j
    columns = columns[::-1] if reversed_in else columns
    columns = reverse_bits(columns) if reversed_out else columns
    groups = []
    for shift in range(0, BITS, _TABLE_BITS):
        width = min(_TABLE_BITS, BITS - shift)
        table = np.zeros((1 << width, dim), dtype=np.uint32)
        for b in range(width):
            table[1 << b:2 << b] = table[:1 << b] ^ columns[shift + b]
        table.flags.writeable = False
        groups.append((shift, (1 << width) - 1, table))
    return tuple(groups)


def _gf2_product(x: np.ndarray, tables, out: np.ndarray, tmp: np.ndarray, key: np.ndarray) -> np.ndarray:
    """out (m, dim) = the GF(2) matrix of tables times each uint32 lane of x (m,)."""
    for k, (shift, mask, table) in enumerate(tables):
        if shift == 0:
            np.bitwise_and(x, mask, out=key)
        else:
            np.right_shift(x, shift, out=key)
            if shift + mask.bit_length() < BITS:
                key &= mask
        table.take(key, axis=0, out=out if k == 0 else tmp, mode="clip")
        if k:
            out ^= tmp
    return out


def sobol_bits(index, dim: int) -> np.ndarray:
    """Unscrambled Sobol' points as 32-bit fractions: index (...) -> (..., dim) uint32 (low 32 bits)."""
    index = np.asarray(index)
    x = (index.astype(np.uint64) & np.uint64(0xFFFFFFFF)).astype(np.uint32).ravel()
    out = np.empty((x.size, dim), dtype=np.uint32)
    _gf2_product(x, _product_tables(dim, False, False), out, np.empty_like(out), np.empty(x.size, dtype=np.intp))
    return out.reshape(index.shape + (dim,))


def _reversed_range(first: int, out: np.ndarray) -> np.ndarray:
    """reverse_bits(first .. first + len(out) - 1): per run of equal high 16 bits, one OR of the
    reversed low halves (a table) with the reversed high half."""
    i = 0
    while i < len(out):
        n = first + i
        low, run = n & 0xFFFF, min(len(out) - i, 0x10000 - (n & 0xFFFF))
        np.bitwise_or(_REVERSED_LOW[low:low + run], reverse_bits(np.uint32(n & 0xFFFF0000)), out=out[i:i + run])
        i += run
    return out


def shuffled_scrambled_sobol(index, dim: int, seed, shuffle: bool = True) -> np.ndarray:
    """Burley's shuffled_scrambled_sobol at uint32 indices (...), seed a scalar or one per index:
    float64 (..., dim) in [0, 1), exact multiples of 2^-32.

    The index is nested-uniform scrambled with the seed when shuffle, then dimension d of its Sobol'
    point with dimension_seed(seed, d). In the bit-reversed domain, where the Laine-Karras hash works,
    reverse(C s) = (R C R) y with y = reverse(s): the shuffled index's hash y is multiplied by R C R
    directly, so a dimension costs one table product, one hash and one reversal, vectorized over
    points and dimensions in uint32 lanes, block by block (no loop per point or per bit)."""
    per_point = np.ndim(seed) > 0
    index, seed = np.broadcast_arrays(_u32(index), _u32(seed)) if per_point else (_u32(index), np.uint32(seed))
    shape, index = index.shape, index.ravel()
    return _owen_sobol_lanes(index, 0, index.size, dim, seed.ravel() if per_point else seed, shuffle).reshape(
        shape + (dim,))


def _owen_sobol_lanes(index: np.ndarray | None, start: int, count: int, dim: int, seed, shuffle: bool) -> np.ndarray:
    """(count, dim) points at the flat uint32 indices, or at start .. start + count - 1 when index is
    None (then the shuffle's bit reversal is a table OR); seed: np.uint32 or one per index."""
    per_point = np.ndim(seed) > 0
    tables = _product_tables(dim, shuffle, True)
    out = np.empty((count, dim))
    step = max(1, _BLOCK // dim)
    # Seeds as whole blocks of lanes: numpy broadcasting a (dim,) row over (step, dim) is ~25x slower.
    dim_hash = np.tile(hash32(np.arange(dim, dtype=np.uint32)), (step, 1))
    dim_seed = None if per_point else hash_combine(seed, dim_hash)
    y, y_tmp, key = np.empty(step, np.uint32), np.empty(step, np.uint32), np.empty(step, np.intp)
    z, z_tmp = np.empty((step, dim), np.uint32), np.empty((step, dim), np.uint32)
    for a in range(0, count, step):
        m = min(step, count - a)
        x = y[:m]
        if shuffle:  # y = LK(reverse(i)): the reversed shuffled index, as the matrix R C R wants it
            if index is None:
                _reversed_range(start + a, x)
            else:
                np.copyto(x, index[a:a + m])
                _reverse_in_place(x, y_tmp[:m])
            _laine_karras_in_place(x, seed[a:a + m] if per_point else seed, y_tmp[:m])
        elif index is None:
            x[:] = np.arange(start + a, start + a + m, dtype=np.uint32)
        else:
            x = index[a:a + m]
        zv, z_tmp_v = z[:m], z_tmp[:m]
        _gf2_product(x, tables, zv, z_tmp_v, key[:m])  # the reversed Sobol' point of the shuffled index
        if per_point:
            point_seed = hash_combine(np.repeat(seed[a:a + m], dim).reshape(m, dim), dim_hash[:m])
        else:
            assert dim_seed is not None
            point_seed = dim_seed[:m]
        _laine_karras_in_place(zv, point_seed, z_tmp_v)
        np.multiply(_reverse_in_place(zv, z_tmp_v), 2.0**-32, out=out[a:a + m])
    return out


def seeds_from(rng: np.random.Generator, count: int) -> np.ndarray:
    """count 32-bit seeds from the generator's raw 64-bit stream (stable across numpy versions)."""
    return (rng.bit_generator.random_raw(count) >> np.uint64(32)).astype(np.uint32)


def sobol_owen(n, dim, rng, shuffle=True):
    """The registry's sobol_owen: n points of one shuffled, Owen-scrambled Sobol' sequence."""
    return _owen_sobol_lanes(None, 0, n, dim, seeds_from(rng, 1)[0], shuffle)


def sobol_owen_many(n, dim, rng, count, shuffle=True):
    """count independent sequences (one seed each: the per-pixel shuffle of the independent mode)."""
    return sobol_owen_at_seeds(np.arange(n, dtype=np.uint32)[None, :], dim, seeds_from(rng, count)[:, None], shuffle)


def sobol_owen_at_seeds(index, dim, seeds, shuffle=True):
    """Points index of the sequences with these seeds (broadcast): sobol_owen_many's rows at any index, as
    the pattern camera computes them from one seed per pixel (addon/blender/pattern_camera.py)."""
    return shuffled_scrambled_sobol(index, dim, seeds, shuffle)


def sobol_owen_at(index, dim: int, seed: int) -> np.ndarray:
    """Owen-scrambled (unshuffled) Sobol' at arbitrary 64-bit indices, for screen-wide sequences
    such as zsobol: only the low 32 bits of the index matter (32-bit generator matrices, as pbrt)."""
    low = (np.asarray(index, dtype=np.uint64) & np.uint64(0xFFFFFFFF)).astype(np.uint32)
    return shuffled_scrambled_sobol(low, dim, seed, shuffle=False)
