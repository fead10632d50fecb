"""Finite fields GF(q), q = p^k, for the orthogonal arrays of prime-power order (Bose 1938 and Bush 1952 need a
field of q elements; Samplin' Safari and Owen's OA code build them the same way).

An element is an integer 0..q-1 whose base-p digits d_0 + d_1 p + ... are the coefficients of the polynomial
d_0 + d_1 x + ... over GF(p). Addition adds the digits mod p; multiplication multiplies the polynomials and reduces
them modulo a monic irreducible polynomial of degree k, the first in the order of its integer encoding (any
irreducible one gives the same field up to isomorphism, so the arrays' strength does not depend on the choice).
For k = 1 this is arithmetic mod p (which the arrays use directly for primes of any size). Tables of q x q
entries, made once per q (lru_cache), for q <= MAX_ORDER.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

MAX_ORDER = 256  # prime powers p^k (k >= 2) up to this order; primes of any size use arithmetic mod p


def factor_prime_power(q: int) -> tuple[int, int] | None:
    """(p, k) with q = p^k for a prime p and k >= 1, or None."""
    if q < 2:
        return None
    p = next(d for d in range(2, q + 1) if q % d == 0)  # the smallest divisor is prime
    k = 0
    while q % p == 0:
        q //= p
        k += 1
    return (p, k) if q == 1 else None


def _poly_mod(a: list[int], f: list[int], p: int) -> list[int]:
    """a mod f over GF(p), coefficients lowest first, f monic."""
    a = list(a)
    k = len(f) - 1
    for m in range(len(a) - 1, k - 1, -1):
        c = a[m] % p
        if c:
            for i in range(k + 1):
                a[m - k + i] = (a[m - k + i] - c * f[i]) % p
    return [v % p for v in a[:k]] + [0] * max(0, k - len(a))


def _digits(v: int, p: int, k: int) -> list[int]:
    return [(v // p**i) % p for i in range(k)]


def irreducible(p: int, k: int) -> list[int]:
    """The first monic irreducible polynomial of degree k over GF(p) (lowest coefficient first): no monic factor of
    degree 1..k/2 divides it."""
    for low in range(p**k):
        f = _digits(low, p, k) + [1]
        if f[0] == 0 and k > 1:
            continue  # x divides it
        if all(any(_poly_mod(f, _digits(g, p, d) + [1], p)) for d in range(1, k // 2 + 1) for g in range(p**d)):
            return f
    raise ValueError(f"q: no irreducible polynomial of degree {k} over GF({p})")  # never: one exists for every k


@lru_cache(maxsize=16)
def tables(q: int) -> tuple[np.ndarray, np.ndarray]:
    """(add, mul): q x q tables of GF(q), int64."""
    factors = factor_prime_power(q)
    if factors is None:
        raise ValueError(f"q: {q} is not a prime power")
    p, k = factors
    if q > MAX_ORDER:
        raise ValueError(f"q: field tables up to order {MAX_ORDER}, got {q} (primes: arithmetic mod p)")
    e = np.arange(q)
    digits = np.stack([(e // p**i) % p for i in range(k)], axis=1)  # (q, k)
    weights = p ** np.arange(k)
    add = ((digits[:, None, :] + digits[None, :, :]) % p) @ weights
    if k == 1:
        return add, np.outer(e, e) % p
    f = irreducible(p, k)
    prod = np.zeros((q, q, 2 * k - 1), dtype=np.int64)
    for i in range(k):
        prod[:, :, i:i + k] += digits[:, None, i, None] * digits[None, :, :]
    prod %= p
    for m in range(2 * k - 2, k - 1, -1):  # reduce modulo f, top coefficient first
        c = prod[:, :, m].copy()
        for i in range(k + 1):
            prod[:, :, m - k + i] = (prod[:, :, m - k + i] - c * f[i]) % p
    return add, prod[:, :, :k] @ weights


class Field:
    """GF(q) arithmetic on integer arrays of elements."""

    def __init__(self, q: int):
        self.q = q
        self.add_table, self.mul_table = tables(q)

    def add(self, a, b):
        return self.add_table[a, b]

    def mul(self, a, b):
        return self.mul_table[a, b]

    def power(self, a: int, e: int) -> int:
        out = 1
        for _ in range(e):
            out = int(self.mul_table[out, a])
        return out
