"""Bose's orthogonal array at its most columns, dim = p + 1, as an explicit case: the last column
(a0 + (p - 1) a1 mod p) must form a strength-2 pair with every other column. The hypothesis test in
test_samplers_research_families.py draws dim only up to p + 1 and may not reach it; here every small prime does, with
and without jitter, counted in exact arithmetic."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import pytest

from addon.core.samplers.registry import generate


@pytest.mark.parametrize("jitter", [False, True])
@pytest.mark.parametrize("p", [2, 3, 5, 7])
def test_bose_at_p_plus_one_columns_is_strength_2_in_its_last_column(p, jitter):
    dim = p + 1
    pts = generate("oa_bose", p * p, dim=dim, seed=11, jitter=jitter)
    assert pts.shape == (p * p, dim)
    cells = [[math.floor(Fraction(float(v)) * p) for v in row] for row in pts]
    every_pair = set(itertools.product(range(p), repeat=2))
    for j in range(dim - 1):  # the last column with each other one: every pair of levels exactly once
        pairs = [(row[j], row[dim - 1]) for row in cells]
        assert len(pairs) == len(set(pairs)) and set(pairs) == every_pair, (p, j)
    for a, b in itertools.combinations(range(dim), 2):  # and all the others, for completeness
        assert {(row[a], row[b]) for row in cells} == every_pair, (p, a, b)
