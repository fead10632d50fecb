"""The integrand suite: how fast a method's integration error falls with n (UTK's integrands; Pilleboue et al.
2015, "Variance Analysis for Monte Carlo Integration", give the expected rates).

Three 2-D families with exact integrals over [0, 1)^2, each drawn at random (seeded):
- disc: the indicator of a disc of radius r ~ U[0.1, 0.45] inside the square (centre ~ U[r, 1 - r]^2): pi r^2;
- heaviside: the indicator of the half-plane through a point p ~ U[0, 1]^2 with normal angle ~ U[0, 2 pi):
  the area of the square clipped by it (a convex polygon, shoelace formula);
- gaussian: exp(-|x - mu|^2 / (2 s^2)), mu ~ U[0.25, 0.75]^2, s ~ U[0.1, 0.3]: separable, with erf.

convergence() estimates each instance with n points of a method for several seeds and fits the slope of the mean
squared error (the variance for unbiased estimators) against n on a log-log scale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..samplers.registry import generate, nearest_n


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

# Pilleboue et al. 2015, Table 1: variance rates for discontinuous (worst case: discs, half-planes) and smooth (best
# case: Gaussians) integrands, where the paper gives them.
PUBLISHED = {"random": (-1.0, -1.0), "jitter": (-1.5, -2.0), "poisson": (-1.0, -1.0)}


def instances(seed: int, count: int) -> dict:
    """count random instances of every family, with their exact integrals: name -> (params, exact)."""
    rng = np.random.default_rng([seed, 23])
    out = {}
    for name, f in FAMILIES.items():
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


def convergence(method: str, ns, seeds: int, problems: dict, **params) -> dict:
    """Mean squared error per family and n (over the instances and seeds) and the fitted slopes."""
    ns = allowed_ns(method, ns, **params)
    errors = {name: np.zeros(len(ns)) for name in problems}
    for k, n in enumerate(ns):
        for seed in range(seeds):
            x = generate(method, n, dim=2, seed=seed, **params)
            for name, (q, exact) in problems.items():
                e = FAMILIES[name].value(x, q).mean(axis=1) - exact
                errors[name][k] += float(np.mean(e * e)) / seeds
    out: dict = {"n": ns}
    for name, mse in errors.items():
        slope, stderr = fit_slope(ns, np.maximum(mse, 1e-300))
        out[name] = {"mse": mse.tolist(), "slope": slope, "slope_stderr": stderr}
    return out
