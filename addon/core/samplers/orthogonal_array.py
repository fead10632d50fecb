"""Orthogonal array sampling (Jarosz, Enayet, Kensler, Kilpatrick, Sloan, Kuo 2019, "Orthogonal Array Sampling for
Monte Carlo Rendering"; Mitsuba's `orthogonal`): an OA(N, d, q, t) of index 1 is an N x d array of levels in
GF(q) (N = q^t) in which every t columns hold each t-tuple of levels exactly once, so the points stratify every
t-dimensional projection on the q^t grid. q is a prime p (arithmetic mod p) or a prime power p^k up to
galois_field.MAX_ORDER (arithmetic in GF(p^k), galois_field.py), as Samplin' Safari offers them.

- Bose (1938), strength 2: N = q^2, up to q + 1 columns: row i = (a0, a1) = (i // q, i % q) has levels a0, a1 and
  a0 + e_(j-1) a1 for j = 2..q, e_1..e_(q-1) the non-zero elements (the integers 1..q-1: for a prime, (a0 + (j - 1)
  a1) mod p);
- Bush (1952), strength t: N = q^t, up to q columns: the base-q digits c_0..c_(t-1) of row i are the coefficients of
  a polynomial, evaluated at the element j for column j < q (for a prime: (sum_k c_k j^k) mod p).

The points are the paper's multi-jittered flavour: x_j = (pi_j(A_ij) + (sigma_j(S_ij) + u) / (N / q)) / q, with
random level permutations pi_j (which keep the OA property; Owen 1992), a substratum S_ij that differs between the
N / q rows of one level (Bose: the partner column's level, as Jarosz et al. and Mitsuba; Bush: i // q), permuted
by sigma_j, and u uniform in the substratum (or 1/2 without jitter). Every 1-D projection is then N-rooks too.
Rows come in a random order. For a prime q the points are the same bits as before prime powers were added.
"""

from __future__ import annotations

import numpy as np

from .galois_field import MAX_ORDER, Field, factor_prime_power

MAX_POINTS = 50_000_000


def primes_up_to(limit: int) -> list[int]:
    sieve = np.ones(max(limit + 1, 2), dtype=bool)
    sieve[:2] = False
    for k in range(2, int(limit**0.5) + 1):
        if sieve[k]:
            sieve[k * k::k] = False
    return np.flatnonzero(sieve).tolist()


def orders(top: int) -> list[int]:
    """The orders q <= top an array can have: every prime, and the prime powers p^k (k >= 2) up to MAX_ORDER."""
    primes = primes_up_to(top)
    powers = {p**k for p in primes for k in range(2, 64) if p**k <= min(top, MAX_ORDER)}
    return sorted(set(primes) | powers)


def _powers(t: int, least: int) -> list[int]:
    top = int(round(MAX_POINTS ** (1.0 / t))) + 1
    return [q**t for q in orders(top) if q >= least and q**t <= MAX_POINTS]


def bose_n_values(dim, **params):
    return (f"n = q^2 for a prime q or a prime power q <= {MAX_ORDER}, q >= dim - 1",
            _powers(2, max(2, dim - 1)))


def bush_n_values(dim, strength=2, **params):
    return (f"n = q^{strength} for a prime q or a prime power q <= {MAX_ORDER}, q >= dim",
            _powers(strength, max(2, dim)))


def _root(n: int, t: int) -> int:
    return next(q for q in range(max(2, round(n ** (1.0 / t)) - 1), n + 2) if q**t >= n)


def _field(q: int) -> Field | None:
    """GF(q)'s tables for a prime power q = p^k with k >= 2; None for a prime (arithmetic mod q)."""
    factors = factor_prime_power(q)
    return Field(q) if factors is not None and factors[1] > 1 else None


def bose_array(p: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """(levels, substrata), each (q^2, dim) for q = p: the Bose OA and, per column, its partner column's levels."""
    i = np.arange(p * p)
    a0, a1 = i // p, i % p
    field = _field(p)

    def column(j):
        if j < 2:
            return a0 if j == 0 else a1
        if field is None:
            return (a0 + (j - 1) * a1) % p
        if j - 1 >= p:  # the partner of an even last column q: as (a0 + q a1) mod q = a0 for a prime
            return a0
        return field.add(a0, field.mul(j - 1, a1))

    partner = [1, 0] + [j - 1 if j % 2 else j + 1 for j in range(2, dim)]
    return (np.stack([column(j) for j in range(dim)], axis=1),
            np.stack([column(k) for k in partner[:dim]], axis=1))


def bush_array(p: int, t: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """(levels, substrata): the Bush OA of strength t (dim <= p columns) and i // p in every column."""
    i = np.arange(p**t)
    digits = [(i // p**k) % p for k in range(t)]
    field = _field(p)
    if field is None:
        levels = np.stack([sum(c * pow(j, k, p) for k, c in enumerate(digits)) % p for j in range(dim)], axis=1)
    else:  # sum_k c_k j^k in GF(q)
        columns = []
        for j in range(dim):
            level = np.zeros_like(i)
            for k, c in enumerate(digits):
                level = field.add(level, field.mul(c, field.power(j, k)))
            columns.append(level)
        levels = np.stack(columns, axis=1)
    return levels, np.repeat((i // p)[:, None], dim, axis=1)


def oa_points(levels: np.ndarray, sub: np.ndarray, p: int, rng: np.random.Generator, jitter: bool) -> np.ndarray:
    n, dim = levels.shape
    strata = n // p
    out = np.empty((n, dim))
    for j in range(dim):
        pi, sigma = rng.permutation(p), rng.permutation(strata)
        u = rng.random(n) if jitter else 0.5
        out[:, j] = (pi[levels[:, j]] + (sigma[sub[:, j]] + u) / strata) / p
    return out[rng.permutation(n)]


def bose(n, dim, rng, jitter=True):
    p = _root(n, 2)
    return oa_points(*bose_array(p, dim), p, rng, jitter)


def bush(n, dim, rng, strength=2, jitter=True):
    p = _root(n, strength)
    return oa_points(*bush_array(p, strength, dim), p, rng, jitter)
