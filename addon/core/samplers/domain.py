"""The domains a pattern can live in: the unit square (every method) and the disc of radius 1/2 centred at
(1/2, 1/2) (a lens, a disc light: the lecture's "a rectangle, a square or a disc").

A square pattern reaches the disc through Shirley & Chiu's concentric map (1997, "A Low Distortion Map Between
Disk and Square"): the square [-1, 1]^2 is cut into four triangles by its diagonals, and each concentric square
ring |a| = r of the square goes to the circle of radius r, angle proportional to the position along the ring.
Its Jacobian is the constant pi / 4, so it keeps areas: uniform points stay uniform, and a stratified pattern's
strata become equal-area cells of the disc (annular sectors), so stratification survives. Only the first two
dimensions of a pattern are mapped; the others are left as they are.
"""

from __future__ import annotations

import math

import numpy as np

DOMAINS = ("square", "disc")
CENTRE = 0.5
RADIUS = 0.5
DISC_AREA = math.pi * RADIUS * RADIUS


def check_domain(domain) -> str:
    if domain not in DOMAINS:
        raise ValueError(f"domain: one of {', '.join(DOMAINS)}, got {domain!r}")
    return str(domain)


def concentric(points: np.ndarray) -> np.ndarray:
    """Shirley & Chiu's map of the first two dimensions from [0, 1)^2 onto the disc of radius 1/2 centred at
    (1/2, 1/2); a copy."""
    out = np.array(points, dtype=np.float64)
    a = 2.0 * out[:, 0] - 1.0
    b = 2.0 * out[:, 1] - 1.0
    wide = np.abs(a) > np.abs(b)
    r = np.where(wide, a, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = np.where(wide, (math.pi / 4) * (b / a), math.pi / 2 - (math.pi / 4) * (a / b))
    phi = np.where(r == 0, 0.0, phi)
    out[:, 0] = CENTRE + RADIUS * r * np.cos(phi)
    out[:, 1] = CENTRE + RADIUS * r * np.sin(phi)
    return out


def inverse_concentric(points: np.ndarray) -> np.ndarray:
    """The inverse map: the first two dimensions from the disc back to [0, 1]^2; a copy."""
    out = np.array(points, dtype=np.float64)
    x = (out[:, 0] - CENTRE) / RADIUS
    y = (out[:, 1] - CENTRE) / RADIUS
    r = np.hypot(x, y)
    wide = np.abs(x) >= np.abs(y)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(wide, np.sign(x) * r, np.sign(y) * r * (4 / math.pi) * np.arctan(x / y))
        b = np.where(wide, np.sign(x) * r * (4 / math.pi) * np.arctan(y / x), np.sign(y) * r)
    a = np.where(r == 0, 0.0, a)
    b = np.where(r == 0, 0.0, b)
    out[:, 0] = np.clip((a + 1.0) / 2.0, 0.0, 1.0)
    out[:, 1] = np.clip((b + 1.0) / 2.0, 0.0, 1.0)
    return out


def inside_disc(points: np.ndarray, slack: float = 0.0) -> np.ndarray:
    """Which points' first two dimensions lie in the disc (within slack of its edge)."""
    p = np.asarray(points, dtype=np.float64)
    return np.hypot(p[:, 0] - CENTRE, p[:, 1] - CENTRE) <= RADIUS + slack


def uniform_in_disc(rng: np.random.Generator, count: int) -> np.ndarray:
    """count uniform points in the disc by rejection from the square: batches of rng.random((m, 2)), kept in
    order (the same bits for the same generator)."""
    out = np.empty((0, 2))
    while len(out) < count:
        need = count - len(out)
        batch = rng.random((int(need / (DISC_AREA * 0.95)) + 16, 2))
        out = np.concatenate([out, batch[np.hypot(batch[:, 0] - CENTRE, batch[:, 1] - CENTRE) < RADIUS]])
    return out[:count]


def disc_hexagonal_distance(n: int) -> float:
    """d_hex of n points in the disc's area: sqrt(2 A / (sqrt(3) n)), A = pi / 4 (rho of a disc set divides by it)."""
    return math.sqrt(2.0 * DISC_AREA / (math.sqrt(3.0) * n))
