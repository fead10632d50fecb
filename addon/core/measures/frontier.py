"""What a sampling researcher measures beside discrepancy (PSA and UTK): the aliasing measures of a spectrum
(effective Nyquist frequency, oscillation), the t-value of a base-2 net and Zinterhof's diaphony.

frontier_measures(points) returns them all as JSON-ready numbers (the Pattern panel, study points and board labels
read that one function); each is also a function of its own here.

The spectrum. P(k) = |sum_j exp(-2 pi i k.x_j)|^2 / N at the integer frequencies k of the unit torus (cycles per
unit length; random points give E P = 1), averaged over rings r - 1/2 <= |k| < r + 1/2 (the radial power P(r)).
PSA (Heck, Schloemer & Deussen 2013, the psa tool's src/statistics.cc) derives the same curve from the radial
distribution function by a windowed Hankel transform, a smoothed estimate of it; here it is the exact periodogram
(a stack of sets (S, N, 2) is averaged, as psa averages its sets). PSA's two numbers from it, as its source computes
them:

- effective_nyquist: C(f) = the mean of P(k) over 0 < |k| <= f (psa: int_0^f P(v) 2 v dv / f^2). From
  f = sqrt(N) / 2 up, the first f with C(f) > 0.5; from there down, the first f with C(f) < 0.1 (psa's thresh1;
  if there is none, the next f with C > 0.5, as psa's loops do; 0 if none at all); effective_nyquist =
  f / sqrt(N): half that frequency in units of sqrt(N) / 2, the Nyquist frequency of a sqrt(N) x sqrt(N) grid
  (psa prints effnyquist * 2 / sqrt(N)). A regular grid gives 1 (its spectrum is empty up to its first peak at
  sqrt(N)), white noise 0; measured at N = 1024: jitter 0.25, dart throwing 0.49, best candidate 0.77, fpo 0.89,
  lloyd 0.99. Below effective_nyquist x sqrt(N) / 2 cycles per unit the spectrum's mean stays under 0.1: little
  aliasing there.
- oscillation: v0 = the lowest ring where P(r) first reaches 0.98 (psa's nuosci), v1 = min(v0 + 10 sqrt(N) / 2,
  N / 2, the highest ring computed); oscillation = 10 sqrt(int_v0^v1 (P - 1)^2 2 pi v dv / (pi (v1^2 - v0^2))):
  ten times the RMS of P - 1 over that annulus (dimensionless; psa's factor 10). A flat spectrum beyond the rise
  gives ~0 (plus the periodogram's own noise, about 10 sqrt(2 / (2 pi r)) at ring r for one set: average sets to
  lower it), a ringing one (a lattice's peaks: the aliasing a regular structure brings) a large value.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .analysis import _check_points, _pair_sum

MAX_SPECTRUM_POINTS = 4096  # the periodogram to 7 sqrt(N) is ~100 N^2 complex products (1-2 s at 4096)
SPECTRUM_REACH = 7.0  # rings up to SPECTRUM_REACH x sqrt(N) (and N / 2)
NYQUIST_THRESHOLD = 0.1  # psa's thresh1
NYQUIST_RISE = 0.5
OSCILLATION_LEVEL = 0.98  # psa's nuosci: where P first reaches ~1
OSCILLATION_PEAKS = 10.0  # psa's npeaks: the annulus spans 10 x sqrt(N) / 2


def _sets(points) -> np.ndarray:
    x = np.asarray(points, dtype=np.float64)
    stack = x[None] if x.ndim == 2 else x
    if stack.ndim != 3 or stack.shape[0] == 0:
        raise ValueError(f"points: expected an (N, 2) array or an (S, N, 2) stack of sets, got shape {x.shape}")
    for s in stack:
        _check_points(s, 2)
    return stack


def spectrum_reach(n: int) -> int:
    """The highest ring computed for N points: SPECTRUM_REACH sqrt(N), at most N / 2 (psa's range), at least 2."""
    return max(2, min(n // 2, math.ceil(SPECTRUM_REACH * math.sqrt(n))))


def lattice_power(points, k_max: int) -> tuple[np.ndarray, np.ndarray]:
    """(|k|, P(k)) for the integer frequencies of the half plane ky > 0 or (ky = 0, kx > 0) with |kx|, ky <= k_max
    (P(-k) = P(k): each pair once), averaged over a stack of sets."""
    stack = _sets(points)
    n = stack.shape[1]
    k = np.arange(-k_max, k_max + 1)
    ky = np.arange(0, k_max + 1)
    power = np.zeros((k_max + 1, 2 * k_max + 1))
    for x in stack:
        ex = np.exp(-2j * np.pi * np.outer(k, x[:, 0]))
        ey = np.exp(-2j * np.pi * np.outer(ky, x[:, 1]))
        power += np.abs(ey @ ex.T) ** 2 / n
    power /= len(stack)
    kx_grid, ky_grid = np.meshgrid(k, ky)
    half = (ky_grid > 0) | (kx_grid > 0)
    return np.hypot(kx_grid, ky_grid)[half], power[half]


def radial_power(points, k_max: int | None = None) -> dict:
    """The radial power P(r): the mean of P(k) over the ring r - 1/2 <= |k| < r + 1/2, r = 1..k_max (cycles per
    unit length; random points ~1). k_max defaults to spectrum_reach(N)."""
    stack = _sets(points)
    k_max = spectrum_reach(stack.shape[1]) if k_max is None else k_max
    return _rings(*lattice_power(stack, k_max), k_max)


def _rings(radius: np.ndarray, power: np.ndarray, k_max: int) -> dict:
    ring = np.rint(radius).astype(np.int64)
    keep = ring <= k_max
    sums = np.bincount(ring[keep], weights=power[keep], minlength=k_max + 1)
    counts = np.bincount(ring[keep], minlength=k_max + 1)
    return {"frequency": np.arange(1, k_max + 1), "power": sums[1:] / counts[1:]}


def effective_nyquist(points) -> float:
    """psa's effective Nyquist frequency (module docstring): 1 for a regular grid, 0 for white noise; in units
    of sqrt(N) / 2 cycles per unit length."""
    stack = _sets(points)
    n = stack.shape[1]
    radius, power = lattice_power(stack, spectrum_reach(n))
    return _effective_nyquist(radius, power, n)


def _effective_nyquist(radius: np.ndarray, power: np.ndarray, n: int) -> float:
    order = np.argsort(radius, kind="stable")
    r, p = radius[order], power[order]
    # C at each distinct radius: the mean over every k with |k| <= that radius (the whole disc).
    last = np.r_[np.flatnonzero(np.diff(r) > 1e-9), len(r) - 1]
    f = r[last]
    c = np.cumsum(p)[last] / (last + 1)
    # psa's loops: the first f_i >= sqrt(N) / 2 with C > 0.5 that has some f_j <= f_i with C < 0.1; the last such f_j.
    start = int(np.searchsorted(f, math.sqrt(n) / 2 - 1e-9))
    rises = start + np.flatnonzero(c[start:] > NYQUIST_RISE)
    below = np.flatnonzero(c < NYQUIST_THRESHOLD)
    if rises.size == 0 or below.size == 0 or rises[-1] < below[0]:
        return 0.0
    i = rises[rises >= below[0]][0]
    return float(f[below[below <= i][-1]] / math.sqrt(n))


def oscillation(points) -> float:
    """psa's oscillation metric (module docstring): 10 x the RMS of P - 1 over the annulus beyond the spectrum's
    rise; dimensionless."""
    stack = _sets(points)
    return _oscillation(radial_power(stack), stack.shape[1])


def _oscillation(radial: dict, n: int) -> float:
    v, p = radial["frequency"].astype(np.float64), radial["power"]
    reached = np.flatnonzero(p >= OSCILLATION_LEVEL)
    i0 = int(reached[0]) if reached.size else int(np.argmax(p))
    x0 = v[i0]
    x1 = min(x0 + OSCILLATION_PEAKS * math.sqrt(n) / 2, n / 2, v[-1])
    inside = (v >= x0) & (v <= x1)
    if x1 <= x0 or inside.sum() < 2:
        return 0.0
    integrand = (p[inside] - 1.0) ** 2 * v[inside]
    integral = float(np.sum((integrand[1:] + integrand[:-1]) / 2 * np.diff(v[inside])))  # trapezoids (numpy 1.26 too)
    return float(10.0 * math.sqrt(2 * math.pi * integral / (math.pi * (x1 * x1 - x0 * x0))))


def spectrum_measures(points) -> dict:
    """effective_nyquist and oscillation from one periodogram (a set or a stack of sets, N <= MAX_SPECTRUM_POINTS)."""
    stack = _sets(points)
    n = stack.shape[1]
    if n > MAX_SPECTRUM_POINTS:
        raise ValueError(f"points: the spectrum measures allow N <= {MAX_SPECTRUM_POINTS}, got {n}")
    k_max = spectrum_reach(n)
    radius, power = lattice_power(stack, k_max)
    return {"effective_nyquist": _effective_nyquist(radius, power, n),
            "oscillation": _oscillation(_rings(radius, power, k_max), n)}


# ---------------------------------------------------------------- t-value of a base-2 net

def net_exponent(n: int) -> int | None:
    """m with n = 2^m, or None."""
    return n.bit_length() - 1 if n >= 1 and n & (n - 1) == 0 else None


def _digits(x: np.ndarray, m: int) -> np.ndarray:
    """floor(x 2^m) as integers (exact: a power-of-two scaling); x = 1 counts in the last interval."""
    return np.minimum(np.floor(x * float(2**m)).astype(np.int64), 2**m - 1)


def t_value(points) -> int:
    """The t of a 1-D or 2-D base-2 set of n = 2^m points as a (t, m, s)-net: the smallest t such that every
    elementary interval prod_k [a_k 2^-d_k, (a_k + 1) 2^-d_k) of volume 2^(t - m) (sum d_k = m - t) holds
    exactly 2^t points. 0 for a (0, m, 2)-net (Sobol', Hammersley with n = 2^m); m at worst (every net is an
    (m, m, s)-net)."""
    x = _check_points(points)
    if x.shape[1] > 2:
        raise ValueError(f"points: t_value is of a 1-D or 2-D set; this set is {x.shape[1]}-D (t_value_pairs "
                         "gives every 2-D projection)")
    m = net_exponent(len(x))
    if m is None:
        raise ValueError(f"points: t_value needs n = 2^m points, got {len(x)}")
    digits = [_digits(x[:, k], m) for k in range(x.shape[1])]
    for t in range(m + 1):
        if _is_net(digits, m, t):
            return t
    return m


def _is_net(digits: list[np.ndarray], m: int, t: int) -> bool:
    q = m - t
    if len(digits) == 1:
        return bool((np.bincount(digits[0] >> (m - q), minlength=2**q) == 2**t).all())
    for d0 in range(q + 1):
        d1 = q - d0
        cell = ((digits[0] >> (m - d0)) << d1) | (digits[1] >> (m - d1))
        if not (np.bincount(cell, minlength=2**q) == 2**t).all():
            return False
    return True


def t_value_pairs(points) -> dict:
    """{"i,j": t} of every 2-D projection (dims i < j, 0-based) of a base-2 set of n = 2^m points (t_value)."""
    x = _check_points(points)
    if x.shape[1] < 2:
        raise ValueError("points: t_value_pairs needs at least 2-D points")
    return {f"{i},{j}": t_value(x[:, [i, j]]) for i, j in itertools.combinations(range(x.shape[1]), 2)}


# ---------------------------------------------------------------- diaphony

def diaphony(points, normalized: bool = True) -> float:
    """Zinterhof's diaphony (1976): F^2 = sum_(h != 0) r(h)^-2 |1/N sum_j exp(2 pi i h.x_j)|^2 with
    r(h) = prod_k max(1, |h_k|), in closed form F^2 = 1/N^2 sum_i sum_j [prod_k (1 + 2 pi^2 B2({x_ik - x_jk})) - 1],
    B2(u) = u^2 - u + 1/6. normalized (the default) divides F^2 by (1 + pi^2 / 3)^d - 1 before the root, as UTK's
    Diaphony does, so a single point (or all points in one spot) gives 1 in any dimension; normalized=False gives
    Zinterhof's F itself."""
    x = _check_points(points)
    n, d = x.shape

    def kernel(a, b):
        u = a - b
        u -= np.floor(u)
        return 1.0 + 2.0 * math.pi**2 * (u * u - u + 1.0 / 6.0)

    f2 = math.fsum([_pair_sum(x, kernel), -float(n * n)]) / (n * n)
    if normalized:
        f2 /= (1.0 + math.pi**2 / 3.0) ** d - 1.0
    return math.sqrt(max(0.0, f2))


# ---------------------------------------------------------------- all of them

FRONTIER_MEASURES = ("effective_nyquist", "oscillation", "t_value", "t_value_pairs", "diaphony")


def frontier_measures(points, domain: str = "square") -> dict:
    """effective_nyquist, oscillation (2-D, N <= MAX_SPECTRUM_POINTS), t_value (n = 2^m: the 1-D or 2-D set's t,
    for d-D the worst 2-D projection's), t_value_pairs (d >= 2, n = 2^m) and diaphony (normalized as UTK), by
    name; what does not apply is named under "omitted" with the reason. domain "disc": a set in the disc of radius
    1/2 centred at (1/2, 1/2), measured on its preimage under the inverse concentric map (analysis.DISC_MEASURED_ON)."""
    from ..samplers.domain import check_domain, inside_disc, inverse_concentric

    if check_domain(domain) == "disc":
        x = _check_points(points)
        if x.shape[1] < 2 or not inside_disc(x, 1e-12).all():
            raise ValueError("points: domain disc needs dimensions 0, 1 in the disc of radius 0.5 centred at "
                             "(0.5, 0.5)")
        return frontier_measures(inverse_concentric(x))
    x = _check_points(points)
    n, d = x.shape
    out: dict = {}
    omitted: dict = {}
    if d != 2:
        omitted.update({k: f"needs 2-D points; this set is {d}-D" for k in ("effective_nyquist", "oscillation")})
    elif n > MAX_SPECTRUM_POINTS:
        omitted.update({k: f"computed up to {MAX_SPECTRUM_POINTS} points; this set has {n}"
                        for k in ("effective_nyquist", "oscillation")})
    else:
        out.update(spectrum_measures(x))
    if net_exponent(n) is None:
        omitted.update({k: f"needs n = 2^m points; this set has {n}" for k in ("t_value", "t_value_pairs")})
    elif d <= 2:
        out["t_value"] = t_value(x)
        if d == 2:
            out["t_value_pairs"] = {"0,1": out["t_value"]}
        else:
            omitted["t_value_pairs"] = "needs at least 2-D points"
    else:
        pairs = t_value_pairs(x)
        out["t_value"], out["t_value_pairs"] = max(pairs.values()), pairs
    out["diaphony"] = diaphony(x)
    if omitted:
        out["omitted"] = omitted
    return out
