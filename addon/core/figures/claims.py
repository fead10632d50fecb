"""What a point-set figure's caption claims of its periodogram, and the measure that checks each claim (no bpy).

A point-set figure's caption is its method's teaching text (registry ``look_for``). The claims that text makes of the
periodogram are found by their phrases (``CLAIM_PHRASES``: "dark centre", "spikes", "bright ring", "dark along the
axes", "diagonal streaks", "flat noise", "no spikes"), so the registry stays the one place that says what to look
for; each is checked on the figure's own data, the periodogram P averaged over the figure's draws (P(k) =
|sum_j exp(-2 pi i k.x_j)|^2 / N at the integer frequencies -K .. K, P(0) left out; white noise has E P = 1), by:

- ``low``: the mean of P over 0 < |k| <= K // 8 (at least 1) (dark centre: < DARK; flat noise: within FLAT of 1).
- ``peaks``: how many frequencies (one of each +-k pair) have P >= PEAK x the mean of P on their ring (|k| rounded;
  rings are of the frequencies 0 < |k| <= K),
  and the strongest such ratio (spikes, peaks: >= 1 such frequency; no spikes: none).
- ``ring``: the largest ring mean of P (a bright ring: >= RING; white noise 1).
- ``axes``: the mean of P on the axes (kx = 0 or ky = 0, 0 < |k| <= K) over the mean of P off them at the same
  rings (dark along the axes: <= AXES).
- ``diagonal``: the mean of P within 10 degrees of the diagonals over the mean of P more than 10 degrees from the
  diagonals and the axes, K / 8 < |k| <= K (diagonal streaks: >= STREAKS).

``check(look_for, power)`` gives each claim with its number and whether it holds; ``claims_sentence`` says them
for the caption.
"""

from __future__ import annotations

import re

import numpy as np

DARK = 0.5  # a dark centre: the low-frequency mean under half of white noise's
FLAT = 0.25  # flat noise: the low-frequency mean within 1 +- FLAT
PEAK = 10.0  # a peak: P at least 10 x its ring's mean (an exponential variable, one draw, exceeds it with e^-10)
RING = 1.2  # a bright ring: a ring mean at least 1.2 (white noise 1; averaged draws: +-0.1 at most)
AXES = 0.5  # dark axes: the axes' mean at most half the off-axis mean of the same rings
STREAKS = 1.2  # diagonal streaks: the diagonals' mean at least 1.2 x that away from diagonals and axes

# The phrases of the teaching texts that claim something of the periodogram (lower case, regular expressions).
CLAIM_PHRASES = {
    "dark centre": r"dark(er)? (disc around the |periodogram )?cent(re|er)|dark near the cent(re|er)|wide dark "
                   r"centre|darker centre",
    "flat noise": r"flat noise",
    "no spikes": r"no spikes",
    "spikes": r"(?<!no )spikes|peaks",
    "bright ring": r"bright ring|strong ring",
    "dark axes": r"along (the |the two |both )?axes|centre and axes",
    "diagonal streaks": r"diagonal streaks",
}


def claims_of(look_for: str) -> list[str]:
    """The periodogram claims a teaching text makes, in CLAIM_PHRASES' order."""
    text = look_for.lower()
    return [name for name, pattern in CLAIM_PHRASES.items() if re.search(pattern, text)]


def measures(power: np.ndarray) -> dict:
    """The measures of a (2K+1) x (2K+1) periodogram (centre = frequency 0), from the module's definitions."""
    p = np.asarray(power, dtype=np.float64)
    k = p.shape[0] // 2
    ky, kx = np.mgrid[-k:k + 1, -k:k + 1]
    r = np.hypot(kx, ky)
    ring = np.rint(r).astype(int)
    inside = (r > 0) & (r <= k)
    low = float(p[(r > 0) & (r <= max(1, k // 8))].mean())
    ring_mean = np.zeros(k + 1)
    for i in range(1, k + 1):
        ring_mean[i] = p[inside & (ring == i)].mean()
    half = (ky > 0) | ((ky == 0) & (kx > 0))
    rel = np.where(inside & half, p / np.maximum(ring_mean[np.minimum(ring, k)], 1e-300), 0.0)
    on_axes = inside & ((kx == 0) | (ky == 0))
    off_axes = inside & ~on_axes
    axis_rings = np.unique(ring[on_axes])
    off_same = off_axes & np.isin(ring, axis_rings)
    angle = np.degrees(np.arctan2(np.abs(ky), np.abs(kx)))  # 0 .. 90
    band = inside & (r > k / 8)
    near_diag = band & (np.abs(angle - 45) <= 10)
    elsewhere = band & (np.abs(angle - 45) > 10) & (angle > 10) & (angle < 80)
    return {"low": low, "peaks": int((rel >= PEAK).sum()), "strongest": float(rel.max()),
            "ring": float(ring_mean[1:].max()), "ring_at": int(np.argmax(ring_mean[1:]) + 1),
            "axes": _ratio(p[on_axes].mean(), p[off_same].mean()),
            "diagonal": _ratio(p[near_diag].mean(), p[elsewhere].mean()), "k": k}


def _ratio(a: float, b: float) -> float:
    """a / b, at most 1e6 (a lattice's spectrum is zero off its peaks)."""
    return float(min(1e6, a / b)) if b > 0 else (1.0 if a == 0 else 1e6)


def holds(claim: str, m: dict) -> bool:
    return {"dark centre": m["low"] < DARK, "flat noise": abs(m["low"] - 1) <= FLAT, "no spikes": m["peaks"] == 0,
            "spikes": m["peaks"] >= 1, "bright ring": m["ring"] >= RING, "dark axes": m["axes"] <= AXES,
            "diagonal streaks": m["diagonal"] >= STREAKS}[claim]


def number(claim: str, m: dict) -> str:
    """The claim's measured number, in words."""
    k8 = m["k"] // 8
    return {"dark centre": f"mean power {m['low']:.2f} at 0 < |k| <= {k8} (white noise 1)",
            "flat noise": f"mean power {m['low']:.2f} at 0 < |k| <= {k8} (white noise 1)",
            "no spikes": f"no frequency at {PEAK:g} x its ring's mean (the strongest {m['strongest']:.1f} x)",
            "spikes": f"{m['peaks']} frequencies at {PEAK:g} x their ring's mean or more, the strongest "
                      f"{m['strongest']:.0f} x",
            "bright ring": f"ring mean {m['ring']:.2f} at |k| = {m['ring_at']} (white noise 1)",
            "dark axes": f"power on the axes {m['axes']:.2f} x that off them",
            "diagonal streaks": f"power near the diagonals {m['diagonal']:.2f} x that elsewhere"}[claim]


def check(look_for: str, power: np.ndarray) -> list[dict]:
    """Each periodogram claim of a teaching text, with its measured number and whether it holds."""
    m = measures(power)
    return [{"claim": c, "holds": holds(c, m), "measured": number(c, m)} for c in claims_of(look_for)]


def claims_sentence(results: list[dict]) -> str:
    """The caption's sentence: each claim and its number (a claim that does not hold says so)."""
    if not results:
        return ""
    parts = [f"{r['claim']}: {r['measured']}" + ("" if r["holds"] else " (not shown here)") for r in results]
    return "Checked on this periodogram: " + "; ".join(parts) + "."


def point_set_numbers(draws: np.ndarray, domain: str = "square") -> dict:
    """The numbers a point-set figure cites for its draws (count, n, 2): rho (the minimum distance over the
    hexagonal packing distance of n points, mean over the draws; on the torus in the square, plane distances and
    the disc's area pi / 4 for a disc set) and psa's effective_nyquist and oscillation of the draws' mean spectrum
    (measures.frontier; for a disc set, of the inverse concentric map's preimage in the square: the disc itself
    has no torus spectrum, and the map keeps areas, so evenness there is evenness in the disc)."""
    from ..measures.analysis import min_distance, normalized_radius
    from ..measures.frontier import spectrum_measures
    from ..samplers.domain import disc_hexagonal_distance, inverse_concentric

    draws = np.asarray(draws, dtype=np.float64)
    n = draws.shape[1]
    if domain == "disc":
        rho = float(np.mean([min_distance(d) / disc_hexagonal_distance(n) for d in draws]))
        spectrum = spectrum_measures(np.stack([inverse_concentric(d) for d in draws]))
    else:
        rho = float(np.mean([normalized_radius(d, toroidal=True) for d in draws]))
        spectrum = spectrum_measures(draws)
    return {"rho": rho, **spectrum}


def disc_outline(power: np.ndarray, n: int, radius: float = 0.5) -> dict:
    """A disc set's periodogram at its lowest ring against what the disc's outline alone gives there: n points
    uniform in a disc of this radius have E P(k) = 1 + (n - 1) |phi(k)|^2, phi(k) = 2 J1(2 pi R |k|) / (2 pi R |k|)
    (the disc's characteristic function); an even pattern has less power at low frequencies than that."""
    from scipy.special import j1

    m = measures(power)
    p = np.asarray(power, dtype=np.float64)
    k = p.shape[0] // 2
    ky, kx = np.mgrid[-k:k + 1, -k:k + 1]
    ring1 = np.rint(np.hypot(kx, ky)) == 1
    r = np.hypot(kx, ky)[ring1]
    x = 2 * np.pi * radius * r
    outline = float(np.mean(1 + (n - 1) * (2 * j1(x) / x) ** 2))
    inner = (np.hypot(kx, ky) >= 2) & (np.hypot(kx, ky) <= max(2, k // 4))
    return {"ring1": float(p[ring1].mean()), "outline": outline, "low": m["low"], "inner": float(p[inner].mean()),
            "inner_to": max(2, k // 4)}


def numbers_sentence(numbers: dict, draws: int, domain: str = "square") -> str:
    """The caption's sentence on rho and psa's measures (what each is of, for a disc set)."""
    where = ("plane distances in the disc, over the hexagonal packing distance of its area pi/4" if domain == "disc"
             else "on the torus, over the hexagonal packing distance")
    spectrum = ("of the square preimage (the inverse concentric map, which keeps areas)"
                if domain == "disc" else f"of the {draws} draws' mean spectrum")
    text = (f"rho (the closest pair's distance, {where}; 1 for a hexagonal lattice) {numbers['rho']:.2f}, mean of "
            f"{draws} draws; psa's effective Nyquist {numbers['effective_nyquist']:.2f} (in units of sqrt(N)/2: "
            f"1 for a grid, 0 for white noise) and oscillation {numbers['oscillation']:.1f} {spectrum}.")
    if domain == "disc":
        if numbers["effective_nyquist"] < 0.1:
            text += (" That preimage is not blue noise: the map keeps areas but not distances, so points evenly "
                     "spaced in the disc are stretched apart along some directions of the square and crowded "
                     "along others; their spacing is the rho measured in the disc.")
        if "ring1" in numbers:
            shape = "the disc's outline" if numbers["ring1"] > 2 else "not bright: the outline is faint here"
            text += (f" The periodogram's innermost ring (|k| = 1) has mean power {numbers['ring1']:.1f}, {shape} "
                     f"(independent uniform points in the disc give {numbers['outline']:.1f} there from the outline "
                     "alone; a pattern's own dark low frequencies take some of it away).")
        if "inner" in numbers:
            dark = "dark: the pattern's blue noise, seen in the disc" if numbers["inner"] < DARK else \
                "not dark: no blue noise shows in the disc"
            text += (f" Beyond it, at 2 <= |k| <= {numbers['inner_to']}, mean power {numbers['inner']:.2f} (white "
                     f"noise 1): {dark}.")
    return text
