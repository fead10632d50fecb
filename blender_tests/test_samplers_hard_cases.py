"""Samplers: numerical hard cases, each with its stated expected behaviour (listed in the README): radical inverses
near 2^32 and 2^53, the last stratum, Halton's large bases, Poisson and best-candidate edge cases."""

import numpy as np
import pytest

from addon.core.common.unit_interval import ONE_MINUS_EPSILON
from addon.core.samplers import patterns
from addon.core.samplers.radical_inverse import radical_inverse
from addon.core.samplers.registry import generate


def test_radical_inverse_near_2_32_and_2_53_is_below_one():
    for n in (2**32 - 1, 2**32, 2**53 - 1, 2**53, 2**60):
        for base in (2, 3, 29):
            v = radical_inverse(base, np.array([n], dtype=np.uint64))[0]
            assert 0.0 <= v < 1.0


class EdgeRng:
    """A generator whose uniforms are all the largest double below 1."""

    def random(self, shape):
        return np.full(shape, np.nextafter(1.0, 0.0))

    def permutation(self, n):
        return np.arange(n)


def test_last_stratum_with_u_next_to_one_never_reaches_one():
    for name, fn, kwargs in (("jitter", patterns.jitter, {}), ("semijitter", patterns.semijitter,
                                                                {"amplitude": 1.0})):
        raw = fn(9, 2, EdgeRng(), **kwargs)  # (K - 1 + u) / K with u -> 1 rounds to exactly 1.0
        assert raw.max() == 1.0
        from addon.core.common.unit_interval import clamp_unit

        safe = clamp_unit(raw.copy())
        assert safe.max() == ONE_MINUS_EPSILON and (safe.astype(np.float32) < 1).all(), name


def test_halton_large_bases_correlate_and_scrambling_fixes_it():
    """Unscrambled dims 9/10 (bases 23, 29): the first 22 points lie on a line (n/23, n/29),
    correlation 1.0; scrambled with random digit permutations the mean |correlation| over 20
    seeds is 0.14 (measured)."""
    plain = generate("halton", 22, dim=10)
    assert np.corrcoef(plain[:, 8], plain[:, 9])[0, 1] > 0.999
    scrambled = [abs(np.corrcoef(generate("halton", 22, dim=10, scramble=True, seed=s)[:, 8:10].T)[0, 1])
                 for s in range(20)]
    assert np.mean(scrambled) < 0.3


def test_poisson_edge_cases():
    with pytest.raises(ValueError, match=r"radius: 0.9 lets at most 1 points fit"):
        generate("poisson", 2, radius=0.9)
    with pytest.raises(ValueError, match=r"GiB"):
        generate("poisson", None, radius=1e-5)
    with pytest.raises(ValueError, match=r"GiB"):
        generate("poisson", None, dim=10, radius=0.02)
    assert len(generate("poisson", 1, radius=0.9)) == 1


def test_best_candidate_first_samples_with_an_empty_grid():
    from addon.core.samplers.best_candidate import best_candidate, best_candidate_naive

    for n in (1, 2, 3, 5):
        a = best_candidate(n, 2, np.random.default_rng(1))
        b = best_candidate_naive(n, 2, np.random.default_rng(1))
        assert np.array_equal(a, b)


def test_radical_inverse_may_round_to_one_beyond_2_53_and_generate_clamps():
    """The raw value is correctly rounded: 2^54 - 1 in base 2 is exactly 1 - 2^-54, which rounds
    to 1.0. Below 2^53 it never does; patterns are clamped by generate()."""
    assert radical_inverse(2, np.array([2**54 - 1], dtype=np.uint64))[0] == 1.0
    assert radical_inverse(2, np.array([2**53 - 1], dtype=np.uint64))[0] < 1.0
    from addon.core.common.unit_interval import clamp_unit

    assert clamp_unit(radical_inverse(2, np.array([2**54 - 1], dtype=np.uint64))).max() == ONE_MINUS_EPSILON


def test_poisson_torus_minimum_distance_at_large_radii_and_small_n():
    """The issue's cases: r = 0.4 on the torus and n = 3 at the default radius keep d_min >= r."""
    from scipy.spatial import cKDTree

    from addon.core.samplers.poisson import default_radius

    for n, radius, seed in [(None, 0.4, 1), (3, None, 0), (4, None, 3), (None, 0.45, 7), (2, None, 5)]:
        pts = generate("poisson", n, radius=radius, toroidal=True, seed=seed)
        r = radius if radius is not None else default_radius(n, 2)
        d, _ = cKDTree(pts, boxsize=1.0).query(pts, k=2)
        assert d[:, 1].min() >= r, (n, radius, seed)
