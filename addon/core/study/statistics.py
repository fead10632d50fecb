"""What a study may claim: expected errors over pattern draws, their intervals, ties, slopes and checks.

A study point is one draw: one seed gives one pattern (and one per-pixel decorrelation), and in shift
mode that one pattern serves every pixel, so averaging over pixels averages over the shifts but not
over the pattern. What a method buys is its *expected* error over draws: the mean squared error over
seeds (RMSE = its root). Every figure here comes with a 95 % interval from the seed-to-seed spread:

- a cell (scene, row, spp): a Student-t interval on the mean of the seeds' MSEs, propagated to RMSE
  through the square root (mse_interval); a cell whose draws cannot differ (a deterministic pattern in
  shared mode: the same bits for every seed) is exact, and one seed of it is rendered;
- a slope of ln RMSE against ln spp, and a ratio of two rows: a percentile bootstrap over the seeds of
  each cell (BOOTSTRAP resamples, a fixed generator: same records, same interval);
- two rows are *tied* where their intervals overlap; seeds_to_separate says about how many seeds per
  cell would separate them if the means stayed where they are.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Iterable, Sequence

import numpy as np

BOOTSTRAP = 2000  # resamples of a slope's or a ratio's bootstrap
PRECISION = 0.10  # default goal: the RMSE interval's half-width at most this fraction of the RMSE
MIN_SEEDS = 8  # draws of a cell before its interval is judged: with 4, a t-interval of skewed MSEs undercovered
# (a Cycles study ranked jitter above random at 4 spp on 4 seeds of random; jitter never has the larger expected error)
MAX_SEEDS = 32  # default cap of the adaptive study (--max-seeds)
TIMED_SEEDS = 2  # the first seeds of a cell are timed (warm-up + repeats); later seeds measure error only


def _t(dof: int) -> float:
    from scipy import stats

    return float(stats.t.ppf(0.975, dof))


@dataclass(frozen=True)
class Interval:
    """The expected error of a cell: mean MSE over n seeds with its 95 % t-interval, and the RMSE's."""

    n: int
    mse: float
    mse_low: float | None
    mse_high: float | None
    exact: bool = False  # the draws cannot differ: the interval is the value itself

    @property
    def rmse(self) -> float:
        return math.sqrt(max(self.mse, 0.0))

    @property
    def rmse_ci95(self) -> tuple[float, float] | None:
        if self.mse_low is None or self.mse_high is None:
            return None
        return math.sqrt(max(self.mse_low, 0.0)), math.sqrt(max(self.mse_high, 0.0))

    @property
    def half_width(self) -> float | None:
        """Half the RMSE interval's width as a fraction of the RMSE (None: one draw, no interval)."""
        ci = self.rmse_ci95
        if ci is None:
            return None
        return (ci[1] - ci[0]) / 2 / max(self.rmse, 1e-300)

    def overlaps(self, other: Interval) -> bool:
        a, b = self.rmse_ci95, other.rmse_ci95
        if a is None or b is None:
            return True  # one draw separates nothing
        return a[0] <= b[1] and b[0] <= a[1]

    def text(self) -> str:
        ci = self.rmse_ci95
        if self.exact:
            return f"{self.rmse:.5f} (exact)"
        if ci is None:
            return f"{self.rmse:.5f} (one draw)"
        return f"{self.rmse:.5f} [{ci[0]:.5f}, {ci[1]:.5f}]"


def mse_interval(mses: Sequence[float], exact: bool = False) -> Interval:
    """Mean of the seeds' MSEs and its 95 % Student-t interval (clipped at 0); exact: no spread by construction."""
    v = np.asarray(mses, dtype=np.float64)
    if v.size == 0:
        raise ValueError("interval: needs at least one seed")
    mean = float(v.mean())
    if exact:
        return Interval(int(v.size), mean, mean, mean, exact=True)
    if v.size < 2:
        return Interval(1, mean, None, None)
    half = _t(v.size - 1) * float(v.std(ddof=1)) / math.sqrt(v.size)
    return Interval(int(v.size), mean, max(mean - half, 0.0), mean + half)


def seeds_to_separate(a: Sequence[float], b: Sequence[float], exact_a: bool = False,
                      exact_b: bool = False) -> int | None:
    """About how many seeds per cell would make two cells' 95 % intervals disjoint, if their mean MSEs and
    spreads stayed as measured (t ~ 2); an exact cell has no spread. None where the means are equal or a cell that
    is not exact has one seed."""
    va, vb = np.asarray(a, float), np.asarray(b, float)
    if (va.size < 2 and not exact_a) or (vb.size < 2 and not exact_b):
        return None
    gap = abs(va.mean() - vb.mean())
    if gap <= 0:
        return None
    spread = (0.0 if exact_a else va.std(ddof=1)) + (0.0 if exact_b else vb.std(ddof=1))
    need = (2.0 * spread / gap) ** 2
    return int(max(math.ceil(need), max(va.size, vb.size) + 1))


def _rng() -> np.random.Generator:
    return np.random.default_rng(20150801)  # fixed: the same records give the same interval


def _resample(values: np.ndarray, rng: np.random.Generator, count: int) -> np.ndarray:
    """(count,) means of bootstrap resamples of values (a constant where there is one value)."""
    if values.size < 2:
        return np.full(count, float(values.mean()))
    idx = rng.integers(0, values.size, size=(count, values.size))
    return values[idx].mean(axis=1)


def bootstrap_ratio(a: Sequence[float], b: Sequence[float], root: bool = True) -> tuple[float, float, float]:
    """(ratio, low, high): mean(a) / mean(b) (root: of their square roots, i.e. RMSE from MSEs) and its 95 %
    percentile bootstrap interval, resampling each row's seeds independently."""
    va, vb = np.asarray(a, float), np.asarray(b, float)
    rng = _rng()
    ra, rb = _resample(va, rng, BOOTSTRAP), _resample(vb, rng, BOOTSTRAP)
    f = np.sqrt if root else (lambda x: x)
    ratios = f(np.maximum(ra, 0)) / np.maximum(f(np.maximum(rb, 0)), 1e-300)
    point = float(f(max(va.mean(), 0)) / max(f(max(vb.mean(), 0)), 1e-300))
    lo, hi = np.percentile(ratios, [2.5, 97.5])
    return point, float(lo), float(hi)


def bootstrap_slope(cells: Sequence[tuple[int, Sequence[float]]]) -> tuple[float, float, float]:
    """(slope, low, high) of ln RMSE against ln spp, RMSE = root of the mean MSE over each cell's seeds, and
    the 95 % percentile bootstrap interval over the seeds of every cell (natural logarithms)."""
    if len(cells) < 2:
        raise ValueError("slope: needs at least two spp values")
    x = np.log(np.asarray([c[0] for c in cells], dtype=np.float64))
    xc = x - x.mean()
    denom = float((xc ** 2).sum())
    rng = _rng()
    means = np.stack([_resample(np.asarray(v, float), rng, BOOTSTRAP) for _, v in cells], axis=1)  # (B, cells)
    y = 0.5 * np.log(np.maximum(means, 1e-300))
    slopes = (y - y.mean(axis=1, keepdims=True)) @ xc / denom
    y0 = 0.5 * np.log(np.maximum([np.mean(v) for _, v in cells], 1e-300))
    point = float((y0 - y0.mean()) @ xc / denom)
    lo, hi = np.percentile(slopes, [2.5, 97.5])
    return point, float(lo), float(hi)


def verdict(expected: str, low: float, high: float, seeds: int) -> str:
    """A claim about a ratio against its 95 % interval: '< 1' holds where the interval lies below 1; '~ 1'
    holds where it lies inside [0.8, 1.25] (an equivalence margin of 20 %), fails where it lies outside."""
    if expected == "< 1":
        if high < 1:
            return "holds"
        if low > 1:
            return "fails"
    elif expected == "~ 1":
        if 0.8 <= low and high <= 1.25:
            return "holds"
        if high < 0.8 or low > 1.25:
            return "fails"
    else:
        raise ValueError(f"claim: expected must be '< 1' or '~ 1', got {expected!r}")
    return f"not separated with {seeds} seeds"


def more_seeds(interval: Interval, precision: float, cap: int) -> int:
    """How many seeds a cell should have next: its current count where it is exact, capped, or its RMSE
    interval's half-width is within precision; else a count estimated from the spread (half-width ~ 1/sqrt(n)),
    at least one more and at most twice as many, never above cap."""
    n = interval.n
    if interval.exact or n >= cap:
        return n
    hw = interval.half_width
    if hw is not None and hw <= precision:
        return n
    want = n + 1 if hw is None else math.ceil(n * (hw / precision) ** 2)
    return int(min(cap, max(n + 1, min(want, 2 * n))))


@dataclass(frozen=True)
class ErrorRow:
    """A row of errors.json: the expected error of one (scene, row, spp) over its seeds, with the mode and
    route that rendered it and its median time over the timed seeds."""

    scene: str
    method: str
    mode: str
    route: str
    spp: int
    seeds: int
    seed_values: list[int]
    rmse: float
    rmse_ci95: list[float] | None
    mse: float
    mse_ci95: list[float] | None
    half_width: float | None  # of the RMSE interval, as a fraction of the RMSE
    exact: bool  # a deterministic pattern in shared mode: every seed gives the same bits
    capped: bool  # the adaptive study stopped at --max-seeds before reaching its precision
    time_total: float  # median over the timed seeds (seconds)
    time_seeds: int

    def as_json(self) -> dict[str, Any]:
        return asdict(self)


def join_modes(modes: Iterable[str]) -> str:
    return "/".join(sorted(set(modes)))
