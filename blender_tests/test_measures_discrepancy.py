"""Measures: the four L2 discrepancies against direct O(n^2 d) sums of Hickernell's (and Zhou et al.'s) kernels, and
the pair correlation function against brute-force pair counts (slow references written here)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from audit_settings import AUDIT, seeds
from hypothesis import given
from hypothesis import strategies as st

from addon.core.samplers.registry import generate

# ---------------------------------------------------------------- discrepancies and the pair correlation

def direct_discrepancies(x: np.ndarray) -> dict:
    """Hickernell 1998 (CD, WD, SD) and Zhou, Fang & Ning 2013 (MD): squared L2 discrepancies as the closed-form
    double sums, written out term by term."""
    n, d = x.shape

    def total(single, pair, constant):
        a = sum(math.prod(single(x[i, k]) for k in range(d)) for i in range(n))
        b = sum(math.prod(pair(x[i, k], x[j, k]) for k in range(d)) for i in range(n) for j in range(n))
        return constant**d - 2 / n * a + b / n**2

    def c(v):
        return abs(v - 0.5)

    return {
        "centered": total(lambda v: 1 + c(v) / 2 - c(v) ** 2 / 2,
                          lambda u, v: 1 + c(u) / 2 + c(v) / 2 - abs(u - v) / 2, 13 / 12),
        "wraparound": sum(math.prod(1.5 - abs(x[i, k] - x[j, k]) * (1 - abs(x[i, k] - x[j, k])) for k in range(d))
                          for i in range(n) for j in range(n)) / n**2 - (4 / 3) ** d,
        "mixture": total(lambda v: 5 / 3 - c(v) / 4 - c(v) ** 2 / 4,
                         lambda u, v: 15 / 8 - c(u) / 4 - c(v) / 4 - 3 * abs(u - v) / 4 + abs(u - v) ** 2 / 2,
                         19 / 12),
        "symmetric": (4 / 3) ** d - 2 / n * sum(math.prod(1 + 2 * x[i, k] - 2 * x[i, k] ** 2 for k in range(d))
                                               for i in range(n))
        + 2**d / n**2 * sum(math.prod(1 - abs(x[i, k] - x[j, k]) for k in range(d)) for i in range(n)
                            for j in range(n)),
    }


@AUDIT
@given(n=st.integers(1, 40), dim=st.integers(1, 5), seed=seeds)
def test_l2_discrepancies_match_the_direct_formulas(n, dim, seed):
    from addon.core.measures.analysis import l2_discrepancies

    x = generate("random", n, dim=dim, seed=seed)
    got = l2_discrepancies(x)
    for name, value in direct_discrepancies(x).items():
        assert got[f"{name}_l2_discrepancy"] == pytest.approx(math.sqrt(max(value, 0.0)), rel=1e-9, abs=1e-12)


def test_pair_correlation_counts_every_pair_and_random_is_one():
    from addon.core.measures.analysis import pair_correlation
    from addon.core.samplers.poisson import hexagonal_distance

    x = generate("poisson", 300, seed=2)
    got = pair_correlation(x, bins=20)
    unit = hexagonal_distance(300)
    edges = np.linspace(0, min(2.5 * unit, 0.5), 21)
    counts = np.zeros(20)
    for i in range(300):
        for j in range(i + 1, 300):
            d = np.abs(x[i] - x[j])
            r = math.hypot(*np.minimum(d, 1 - d))
            k = np.searchsorted(edges, r, side="right") - 1
            if 0 <= k < 20:
                counts[k] += 1
    assert np.allclose(np.array(got["g"]) * 300 * 299 / 2 * math.pi * np.diff(edges**2), counts)
    assert max(got["g"][:int(20 * 0.7 / 2.5)]) == 0.0  # nothing closer than the Poisson radius (0.7 d_hex)
    g = np.mean([pair_correlation(generate("random", 500, seed=s))["g"] for s in range(12)], axis=0)
    assert abs(g[5:].mean() - 1) < 0.03 and np.abs(g[5:] - 1).max() < 0.2
