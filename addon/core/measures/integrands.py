"""The integrand suite: how fast a method's integration error falls with n (UTK's integrands; Pilleboue et al.
2015, "Variance Analysis for Monte Carlo Integration", give the expected rates).

Three 2-D families with exact integrals over [0, 1)^2, each drawn at random (seeded):
- disc: the indicator of a disc of radius r ~ U[0.1, 0.45] inside the square (centre ~ U[r, 1 - r]^2): pi r^2;
- heaviside: the indicator of the half-plane through a point p ~ U[0, 1]^2 with normal angle ~ U[0, 2 pi):
  the area of the square clipped by it (a convex polygon, shoelace formula);
- gaussian: exp(-|x - mu|^2 / (2 s^2)), mu ~ U[0.25, 0.75]^2, s ~ U[0.1, 0.3]: separable, with erf.

Four families over the disc D of radius R = 1/2 centred at C = (1/2, 1/2) (domain "disc"; samplers/domain.py), each
integral over D written from its geometry (the estimate is area(D) = pi R^2 times the mean of f at n points in D):
- disc: the indicator of a disc of radius r ~ U[0.05, 0.3] inside D (centre uniform where it fits): pi r^2;
- heaviside: the indicator of {(x - C) . n > h}, n at an angle ~ U[0, 2 pi), h ~ U[-R, R]: the circular segment
  R^2 acos(h / R) - h sqrt(R^2 - h^2);
- gaussian: exp(-|x - C|^2 / (2 s^2)), s ~ U[0.1, 0.3], centred: in polar coordinates 2 pi s^2 (1 - e^(-R^2 / 2s^2));
- wave: cos(k . (x - C) + phi), |k| ~ U[2, 24] at an angle ~ U[0, 2 pi), phi ~ U[0, 2 pi): D is symmetric, so
  the integral of e^(i k.u) over it is real, 2 pi R J_1(|k| R) / |k|, and the wave's is cos(phi) times that.

convergence() estimates each instance with n points of a method for several seeds and fits the slope of the mean
squared error (the variance for unbiased estimators) against n on a log-log scale.

DEFAULT_ROWS is the suite's default method list (DISC_DEFAULT_ROWS in the disc: Poisson disk and best candidate run
natively there, every other row through Shirley & Chiu's map). A default row in DEFAULT_MAX_N is run only up to that
n: its generation grows faster than n (measured on the 2-core VM, one seed: lloyd 1.9 s at n = 256, 56 s at 4096,
455 s at 16 384; fpo 2.7 s at 256, 24 s at 1024; best candidate in the disc 1.0 s at 256, 17 s at 1024, 215 s at
4096), so the suite's 16 seeds over n = 2^4..2^14 would take hours. A row named by the caller runs every n asked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..samplers import domain as _domain
from ..samplers.registry import generate, nearest_n

DEFAULT_ROWS = ("random", "jitter", "nrooks", "cmj", "oa_bose", "sobol", "sobol:randomize=owen", "sobol_owen",
                "halton:randomize=owen", "faure:randomize=owen", "pmj02", "lattice:randomize=shift",
                "kronecker:randomize=shift", "fibonacci:randomize=shift", "korobov:randomize=shift", "lloyd", "fpo")
DISC_DEFAULT_ROWS = DEFAULT_ROWS + ("poisson", "best_candidate")
DEFAULT_MAX_N = {"lloyd": 256, "fpo": 256, "best_candidate": 256}  # module docstring: their measured times
DOMAINS = _domain.DOMAINS


@dataclass(frozen=True)
class Family:
    name: str
    draw: Callable  # (rng, count) -> dict of parameter arrays
    value: Callable  # (points (n, 2), params) -> (count, n)
    exact: Callable  # params -> (count,)
    smooth: bool


def _disc_draw(rng, count):
    r = rng.uniform(0.1, 0.45, count)
    return {"r": r, "c": r[:, None] + (1 - 2 * r[:, None]) * rng.random((count, 2))}


def _disc_value(x, q):
    d = x[None, :, :] - q["c"][:, None, :]
    return ((d * d).sum(axis=2) < (q["r"] ** 2)[:, None]).astype(np.float64)


def _heaviside_draw(rng, count):
    angle = rng.uniform(0.0, 2 * math.pi, count)
    return {"p": rng.random((count, 2)), "normal": np.stack([np.cos(angle), np.sin(angle)], axis=1)}


def _heaviside_value(x, q):
    return (((x[None, :, :] - q["p"][:, None, :]) * q["normal"][:, None, :]).sum(axis=2) > 0).astype(np.float64)


def clipped_square_area(p, normal) -> float:
    """Area of {x in [0, 1]^2 : (x - p) . normal > 0}: Sutherland-Hodgman on the square, then the shoelace."""
    poly = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    side = [float(np.dot(np.subtract(v, p), normal)) for v in poly]
    out = []
    for k in range(4):
        a, b, sa, sb = poly[k], poly[(k + 1) % 4], side[k], side[(k + 1) % 4]
        if sa > 0:
            out.append(a)
        if (sa > 0) != (sb > 0):
            t = sa / (sa - sb)
            out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
    return 0.5 * abs(sum(u[0] * v[1] - v[0] * u[1] for u, v in zip(out, out[1:] + out[:1]))) if out else 0.0


def _gaussian_draw(rng, count):
    return {"mu": 0.25 + 0.5 * rng.random((count, 2)), "s": rng.uniform(0.1, 0.3, count)}


def _gaussian_value(x, q):
    d = x[None, :, :] - q["mu"][:, None, :]
    return np.exp(-(d * d).sum(axis=2) / (2 * q["s"][:, None] ** 2))


def _gaussian_exact(q):
    from scipy.special import erf

    s = q["s"][:, None] * math.sqrt(2)
    return np.prod(q["s"][:, None] * math.sqrt(math.pi / 2) * (erf((1 - q["mu"]) / s) + erf(q["mu"] / s)), axis=1)


FAMILIES = {f.name: f for f in [
    Family("disc", _disc_draw, _disc_value, lambda q: math.pi * q["r"] ** 2, smooth=False),
    Family("heaviside", _heaviside_draw, _heaviside_value,
           lambda q: np.array([clipped_square_area(p, v) for p, v in zip(q["p"], q["normal"])]), smooth=False),
    Family("gaussian", _gaussian_draw, _gaussian_value, _gaussian_exact, smooth=True),
]}

# -- the disc of radius R centred at C ------------------------------------------------------------------------------
_C, _R = _domain.CENTRE, _domain.RADIUS


def _inner_disc_draw(rng, count):
    r = rng.uniform(0.05, 0.3, count)
    rho = (_R - r) * np.sqrt(rng.random(count))
    alpha = rng.uniform(0.0, 2 * math.pi, count)
    return {"r": r, "c": _C + rho[:, None] * np.stack([np.cos(alpha), np.sin(alpha)], axis=1)}


def _segment_draw(rng, count):
    angle = rng.uniform(0.0, 2 * math.pi, count)
    return {"h": rng.uniform(-_R, _R, count), "normal": np.stack([np.cos(angle), np.sin(angle)], axis=1)}


def _segment_value(x, q):
    return (((x[None, :, :] - _C) * q["normal"][:, None, :]).sum(axis=2) > q["h"][:, None]).astype(np.float64)


def segment_area(h):
    """Area of the part of the disc of radius R beyond the chord at signed distance h from its centre."""
    h = np.clip(np.asarray(h, dtype=np.float64), -_R, _R)
    return _R * _R * np.arccos(h / _R) - h * np.sqrt(_R * _R - h * h)


def _radial_gaussian_draw(rng, count):
    return {"s": rng.uniform(0.1, 0.3, count)}


def _radial_gaussian_value(x, q):
    d = x - _C
    return np.exp(-(d * d).sum(axis=1)[None, :] / (2 * q["s"][:, None] ** 2))


def _radial_gaussian_exact(q):
    s2 = q["s"] ** 2
    return 2 * math.pi * s2 * (1 - np.exp(-_R * _R / (2 * s2)))


def _wave_draw(rng, count):
    k = rng.uniform(2.0, 24.0, count)
    angle = rng.uniform(0.0, 2 * math.pi, count)
    return {"k": k[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1),
            "phi": rng.uniform(0.0, 2 * math.pi, count)}


def _wave_value(x, q):
    return np.cos(((x[None, :, :] - _C) * q["k"][:, None, :]).sum(axis=2) + q["phi"][:, None])


def _wave_exact(q):
    from scipy.special import j1

    k = np.hypot(q["k"][:, 0], q["k"][:, 1])
    return np.cos(q["phi"]) * 2 * math.pi * _R * j1(k * _R) / k


DISC_FAMILIES = {f.name: f for f in [
    Family("disc", _inner_disc_draw, _disc_value, lambda q: math.pi * q["r"] ** 2, smooth=False),
    Family("heaviside", _segment_draw, _segment_value, lambda q: segment_area(q["h"]), smooth=False),
    Family("gaussian", _radial_gaussian_draw, _radial_gaussian_value, _radial_gaussian_exact, smooth=True),
    Family("wave", _wave_draw, _wave_value, _wave_exact, smooth=True),
]}


def families(domain: str = "square") -> dict:
    """The integrand families over the domain: FAMILIES (the unit square) or DISC_FAMILIES."""
    return DISC_FAMILIES if _domain.check_domain(domain) == "disc" else FAMILIES


def estimate(name: str, x: np.ndarray, q: dict, domain: str = "square") -> np.ndarray:
    """Each instance's integral over the domain estimated from the points x (n, 2) in it: the domain's area times
    the mean of f."""
    area = _domain.DISC_AREA if domain == "disc" else 1.0
    return area * families(domain)[name].value(x, q).mean(axis=1)


# Pilleboue et al. 2015, Table 1: variance rates for discontinuous (worst case: discs, half-planes) and smooth (best
# case: Gaussians) integrands, where the paper gives them.
PUBLISHED = {"random": (-1.0, -1.0), "jitter": (-1.5, -2.0), "poisson": (-1.0, -1.0)}


def instances(seed: int, count: int, domain: str = "square") -> dict:
    """count random instances of every family of the domain, with their exact integrals: name -> (params, exact)."""
    rng = np.random.default_rng([seed, 23] if domain == "square" else [seed, 23, 1])
    out = {}
    for name, f in families(domain).items():
        q = f.draw(rng, count)
        out[name] = (q, np.asarray(f.exact(q), dtype=np.float64))
    return out


def fit_slope(ns, mse) -> tuple[float, float]:
    """Least-squares slope of log mse against log n, and its standard error."""
    from scipy.stats import linregress

    fit = linregress(np.log(np.asarray(ns, dtype=np.float64)), np.log(np.asarray(mse, dtype=np.float64)))
    return float(fit.slope), float(fit.stderr)


def allowed_ns(method: str, ns, **params) -> list[int]:
    """The sample counts a method takes nearest to the asked ones (jitter: squares; oa_bose: q^2), ascending."""
    return sorted({nearest_n(method, int(n), 2, **params) for n in ns})


def convergence(method: str, ns, seeds: int, problems: dict, *, domain: str = "square", max_n: int | None = None,
                **params) -> dict:
    """Mean squared error per family and n (over the instances and seeds) and the fitted slopes. domain "disc": the
    points are generate(..., domain="disc") and problems are instances(..., domain="disc"). max_n: only the n up to
    it (at least the smallest)."""
    ns = allowed_ns(method, ns, **params)
    if max_n is not None:
        ns = [n for n in ns if n <= max_n] or ns[:1]
    errors = {name: np.zeros(len(ns)) for name in problems}
    for k, n in enumerate(ns):
        for seed in range(seeds):
            x = generate(method, n, dim=2, seed=seed, domain=domain, **params)
            for name, (q, exact) in problems.items():
                e = estimate(name, x, q, domain) - exact
                errors[name][k] += float(np.mean(e * e)) / seeds
    out: dict = {"n": ns}
    for name, mse in errors.items():
        slope, stderr = fit_slope(ns, np.maximum(mse, 1e-300)) if len(ns) > 1 else (None, None)
        out[name] = {"mse": mse.tolist(), "slope": slope, "slope_stderr": stderr}
    return out
