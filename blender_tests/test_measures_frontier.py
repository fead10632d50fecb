"""The frontier measures (addon/core/measures/frontier.py) against slow references written from their definitions:
psa's effective Nyquist frequency and oscillation (from a direct DFT, ring by ring), the t-value of a base-2 net
(counting points in every elementary interval with exact fractions), Zinterhof's diaphony (a double loop in Python
floats, and exact values of grids from the Fourier definition)."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from conftest import ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from addon.core.measures import frontier
from addon.core.samplers.registry import generate

AUDIT = settings(max_examples=10, deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(0, 2**32 - 1)


# ---------------------------------------------------------------- psa's spectrum measures, from a direct DFT

def reference_power(sets: np.ndarray, k_max: int) -> dict:
    """{(kx, ky): P} for every k != 0 with |kx|, |ky| <= k_max, by the direct sum, averaged over the sets."""
    out = {}
    for kx in range(-k_max, k_max + 1):
        ks = np.array([(kx, ky) for ky in range(-k_max, k_max + 1) if (kx, ky) != (0, 0)])
        total = np.zeros(len(ks))
        for x in sets:
            phase = -2 * np.pi * (ks @ x.T)
            total += (np.cos(phase).sum(axis=1) ** 2 + np.sin(phase).sum(axis=1) ** 2) / len(x)
        out.update({tuple(k): p / len(sets) for k, p in zip(ks.tolist(), total)})
    return out


def reference_psa(sets: np.ndarray) -> tuple[float, float]:
    """(effective_nyquist, oscillation) from the module docstring's definitions, step by step."""
    n = sets.shape[1]
    k_max = max(2, min(n // 2, math.ceil(7 * math.sqrt(n))))
    power = reference_power(sets, k_max)
    # effective Nyquist: C(f) = mean of P over 0 < |k| <= f, at every distinct |k|.
    norms = sorted({kx * kx + ky * ky for kx, ky in power})
    by_norm: dict[int, list[float]] = {}
    for (kx, ky), p in power.items():
        by_norm.setdefault(kx * kx + ky * ky, []).append(p)
    c, total, count = [], 0.0, 0
    for q in norms:
        total += sum(by_norm[q])
        count += len(by_norm[q])
        c.append((math.sqrt(q), total / count))
    nyquist = 0.0
    start = next(i for i, (f, _) in enumerate(c) if f >= math.sqrt(n) / 2 - 1e-9)
    for i in range(start, len(c)):  # psa's two loops, as written in its statistics.cc
        if c[i][1] > 0.5:
            below = [j for j in range(i, -1, -1) if c[j][1] < 0.1]
            if below:
                nyquist = c[below[0]][0] / math.sqrt(n)
                break
    # oscillation: rings r - 1/2 <= |k| < r + 1/2 (r <= k_max).
    rings = {r: [] for r in range(1, k_max + 1)}
    for (kx, ky), p in power.items():
        r = round(math.hypot(kx, ky))
        if r <= k_max and (ky > 0 or (ky == 0 and kx > 0)):
            rings[r].append(p)
    v = np.arange(1, k_max + 1, dtype=float)
    rp = np.array([np.mean(rings[r]) for r in range(1, k_max + 1)])
    i0 = next((i for i, p in enumerate(rp) if p >= 0.98), int(np.argmax(rp)))
    x0 = v[i0]
    x1 = min(x0 + 10 * math.sqrt(n) / 2, n / 2, v[-1])
    sel = (v >= x0) & (v <= x1)
    if x1 <= x0 or sel.sum() < 2:
        return nyquist, 0.0
    f = (rp[sel] - 1) ** 2 * v[sel]
    integral = sum((f[i] + f[i + 1]) / 2 * (v[sel][i + 1] - v[sel][i]) for i in range(len(f) - 1))
    return nyquist, 10 * math.sqrt(2 * math.pi * integral / (math.pi * (x1 * x1 - x0 * x0)))


@AUDIT
@given(method=st.sampled_from(["random", "jitter", "regular", "poisson", "sobol", "best_candidate"]),
       k=st.integers(4, 12), seed=seeds, count=st.integers(1, 2))
def test_effective_nyquist_and_oscillation_follow_psa(method, k, seed, count):
    n = k * k
    sets = np.stack([generate(method, n, seed=seed + i) for i in range(count)])
    got = frontier.spectrum_measures(sets if count > 1 else sets[0])
    want = reference_psa(sets)
    assert got["effective_nyquist"] == pytest.approx(want[0], abs=1e-12)
    assert got["oscillation"] == pytest.approx(want[1], rel=1e-9, abs=1e-12)


@given(k=st.integers(3, 40), shift=st.tuples(st.floats(0, 0.9), st.floats(0, 0.9)))
@settings(max_examples=15, deadline=None)
def test_a_regular_grid_is_alias_free_up_to_its_first_peak(k, shift):
    """A k x k grid: P = 0 for k off the dual lattice kZ^2, so C < 0.1 up to the first peak at |k| = k; the
    effective Nyquist is the largest lattice radius below k, over k (just under 1), and the peaks ring."""
    n = k * k
    grid = (np.stack(np.meshgrid(np.arange(k), np.arange(k)), -1).reshape(-1, 2) + 0.5) / k
    grid = np.mod(grid + np.array(shift), 1.0)
    below = max(a * a + b * b for a in range(k) for b in range(k) if a * a + b * b < n)
    assert frontier.effective_nyquist(grid) == pytest.approx(math.sqrt(below) / k, abs=1e-9)
    if k >= 8:
        assert frontier.oscillation(grid) > 10


def test_blue_noise_is_between_white_noise_and_the_grid():
    white = frontier.spectrum_measures(np.stack([generate("random", 1024, seed=s) for s in range(4)]))
    blue = frontier.spectrum_measures(generate("best_candidate", 1024, seed=0))
    assert white["effective_nyquist"] < 0.1 and 0.5 < blue["effective_nyquist"] < 1.0
    assert white["oscillation"] < 1.0 < blue["oscillation"]


# ---------------------------------------------------------------- t-value

def reference_t(points: np.ndarray) -> int:
    """Smallest t: every elementary interval of volume 2^(t-m) holds 2^t points (exact fractions)."""
    n, d = points.shape
    m = n.bit_length() - 1
    exact = [[Fraction(float(v)) for v in row] for row in points]
    for t in range(m + 1):
        ok = True
        for widths in itertools.product(range(m - t + 1), repeat=d):
            if sum(widths) != m - t:
                continue
            counts: dict = {}
            for row in exact:
                cell = tuple(min(math.floor(v * 2**w), 2**w - 1) for v, w in zip(row, widths))
                counts[cell] = counts.get(cell, 0) + 1
            if len(counts) != 2 ** (m - t) or set(counts.values()) != {2**t}:
                ok = False
                break
        if ok:
            return t
    return m


@AUDIT
@given(method=st.sampled_from(["random", "jitter", "sobol", "hammersley", "halton", "sobol_owen", "nrooks"]),
       m=st.integers(0, 8), dim=st.integers(1, 4), seed=seeds)
def test_t_value_counts_every_elementary_interval(method, m, dim, seed):
    if method == "jitter":
        m = dim * (m // dim)  # K^dim points with K a power of two
    n = 2**m
    points = generate(method, n, dim=dim, seed=seed)
    if dim <= 2:
        assert frontier.t_value(points) == reference_t(points)
    if dim >= 2:
        pairs = frontier.t_value_pairs(points)
        assert pairs == {f"{i},{j}": reference_t(points[:, [i, j]]) for i, j in itertools.combinations(range(dim), 2)}
        assert frontier.frontier_measures(points)["t_value"] == max(pairs.values())


@given(m=st.integers(1, 12), seed=seeds)
@settings(max_examples=12, deadline=None)
def test_known_zero_m_two_nets_have_t_zero_and_random_sets_a_large_t(m, seed):
    n = 2**m
    for method in ("sobol", "hammersley", "lp", "sobol_owen", "pmj02"):
        assert frontier.t_value(generate(method, n, seed=seed)) == 0, method
    if m >= 6:
        assert frontier.t_value(generate("random", n, seed=seed)) > m // 2


def test_t_value_refuses_what_is_not_a_base_2_set():
    with pytest.raises(ValueError, match=r"points: t_value needs n = 2\^m points, got 10"):
        frontier.t_value(generate("random", 10))
    with pytest.raises(ValueError, match="t_value_pairs gives every 2-D projection"):
        frontier.t_value(generate("random", 8, dim=3))
    out = frontier.frontier_measures(generate("random", 10, dim=3))
    assert set(out["omitted"]) == {"effective_nyquist", "oscillation", "t_value", "t_value_pairs"}


# ---------------------------------------------------------------- diaphony

def reference_diaphony(points: np.ndarray) -> float:
    """Zinterhof's F^2 = 1/N^2 sum_ij [prod_k (1 + 2 pi^2 B2({x_ik - x_jk})) - 1], plain Python floats."""
    rows = points.tolist()
    total = 0.0
    for a in rows:
        for b in rows:
            prod = 1.0
            for u, v in zip(a, b):
                w = (u - v) % 1.0
                prod *= 1 + 2 * math.pi**2 * (w * w - w + 1 / 6)
            total += prod - 1
    return math.sqrt(max(0.0, total / len(rows) ** 2))


@AUDIT
@given(method=st.sampled_from(["random", "jitter", "sobol", "halton", "poisson"]), n=st.integers(1, 60),
       dim=st.integers(1, 4), seed=seeds)
def test_diaphony_is_the_double_sum(method, n, dim, seed):
    if method == "jitter":
        n = max(1, round(n ** (1 / dim))) ** dim
    points = generate(method, n, dim=dim, seed=seed)
    raw = reference_diaphony(points)
    assert frontier.diaphony(points, normalized=False) == pytest.approx(raw, rel=1e-9, abs=1e-12)
    scale = (1 + math.pi**2 / 3) ** dim - 1  # UTK's normalization: one point gives 1
    assert frontier.diaphony(points) == pytest.approx(raw / math.sqrt(scale), rel=1e-9, abs=1e-12)


@given(k=st.integers(1, 30), dim=st.integers(1, 3), shift=st.floats(0, 0.99))
@settings(max_examples=15, deadline=None)
def test_diaphony_of_a_grid_from_the_fourier_definition(k, dim, shift):
    """The k^d grid {i / k}: (1/N) sum_j exp(2 pi i h.x_j) is 1 if k divides every h_c, else 0, so
    F^2 = sum over h in kZ^d minus 0 of r(h)^-2 = (1 + 2 sum_j 1/(jk)^2)^d - 1 = (1 + pi^2 / (3 k^2))^d - 1,
    whatever the common shift (the torus)."""
    k = min(k, int(round(1500 ** (1 / dim))))  # at most ~1500 points: the double sum stays fast
    axes = np.meshgrid(*[np.arange(k) / k] * dim)
    grid = np.mod(np.stack([a.ravel() for a in axes], 1) + shift, 1.0)
    exact = math.sqrt((1 + math.pi**2 / (3 * k * k)) ** dim - 1)
    assert frontier.diaphony(grid, normalized=False) == pytest.approx(exact, rel=1e-9)
    assert frontier.diaphony(grid[:1]) == pytest.approx(1.0)  # one point: the normalized maximum


# ---------------------------------------------------------------- analyze's JSON

def test_analyze_json_carries_the_frontier_measures(tmp_path):
    points = generate("sobol", 256, seed=2)
    np.save(tmp_path / "s.npy", points)
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "analyze.py"), str(tmp_path / "s.npy")],
                          capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    result = json.loads(done.stdout)
    want = frontier.frontier_measures(points)
    for key in ("effective_nyquist", "oscillation", "t_value", "t_value_pairs", "diaphony"):
        assert result[key] == pytest.approx(want[key]) if key != "t_value_pairs" else result[key] == want[key]
    assert result["t_value"] == 0 and result["t_value_pairs"] == {"0,1": 0}


def test_frontier_measures_of_a_disc_set_are_of_its_square_preimage():
    from addon.core.samplers.domain import inverse_concentric

    disc = generate("sobol", 64, seed=4, domain="disc")
    got = frontier.frontier_measures(disc, domain="disc")
    assert got == frontier.frontier_measures(inverse_concentric(disc)) and got["t_value"] == 0
    with pytest.raises(ValueError, match="domain disc needs dimensions 0, 1 in the disc"):
        frontier.frontier_measures(np.array([[0.01, 0.01]]), domain="disc")
