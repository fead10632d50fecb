"""Captions the pictures prove: each periodogram claim a point-set figure's caption makes (its method's teaching text
in the registry) holds on the figure's own data, the periodogram averaged over its 16 draws, by measures computed
here from their definitions (a direct sum over the points, loops over the frequencies); lloyd, fpo and the disc set
have figures with rho and psa's measures in their captions, reachable from the handout."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

K = 32  # the full-size figure's frequencies -K .. K
DRAWS = 16


def _periodogram(points, k=K):
    """P(k) = |sum_j exp(-2 pi i k.x_j)|^2 / N at the integer frequencies -k .. k (rows ky, columns kx), P(0) = 0:
    the definition, summed point by point."""
    x = np.asarray(points, dtype=np.float64)
    freqs = np.arange(-k, k + 1)
    out = np.zeros((2 * k + 1, 2 * k + 1))
    for i, ky in enumerate(freqs):
        phase = np.exp(-2j * np.pi * (np.outer(freqs, x[:, 0]) + ky * x[:, 1]))  # (kx, N)
        out[i] = np.abs(phase.sum(axis=1)) ** 2 / len(x)
    out[k, k] = 0.0
    return out


def _oracle(power):
    """The claims' measures by loops over the frequencies (figures.claims' module docstring)."""
    k = power.shape[0] // 2
    rings: dict[int, list[float]] = {}
    cells = []
    for iy in range(2 * k + 1):
        for ix in range(2 * k + 1):
            kx, ky = ix - k, iy - k
            r = math.hypot(kx, ky)
            if 0 < r <= k:
                rings.setdefault(round(r), []).append(power[iy, ix])
                cells.append((kx, ky, r, power[iy, ix]))
    ring_mean = {r: sum(v) / len(v) for r, v in rings.items()}
    low = [p for kx, ky, r, p in cells if r <= max(1, k // 8)]
    peaks = [p / ring_mean[round(r)] for kx, ky, r, p in cells
             if (ky > 0 or (ky == 0 and kx > 0)) and p >= 10 * ring_mean[round(r)]]
    axis = [p for kx, ky, r, p in cells if kx == 0 or ky == 0]
    axis_rings = {round(r) for kx, ky, r, p in cells if kx == 0 or ky == 0}
    off = [p for kx, ky, r, p in cells if kx != 0 and ky != 0 and round(r) in axis_rings]
    return {"low": sum(low) / len(low), "peaks": len(peaks), "ring": max(ring_mean.values()),
            "axes": (sum(axis) / len(axis)) / (sum(off) / len(off))}


def _holds(claim, m):
    return {"dark centre": m["low"] < 0.5, "flat noise": abs(m["low"] - 1) <= 0.25, "no spikes": m["peaks"] == 0,
            "spikes": m["peaks"] >= 1, "bright ring": m["ring"] >= 1.2, "dark axes": m["axes"] <= 0.5}[claim]


def _methods():
    from addon.core.samplers.registry import METHODS

    slow = {"lloyd", "fpo"}  # 16 draws of 256 points: 30-50 s each
    return [pytest.param(n, marks=pytest.mark.slow) if n in slow else n
            for n, m in METHODS.items() if m.min_dim <= 2 <= m.max_dim]


@pytest.mark.parametrize("name", _methods())
def test_each_caption_claim_holds_on_its_figures_periodogram(name):
    """The figure's data (16 draws, seed 1, n nearest 256, as addon/blender/classroom.py's _point_set makes them),
    its periodogram summed from the definition, each claim of its caption checked by the oracle's measures; the
    module's own check agrees."""
    from addon.core.figures import claims
    from addon.core.figures.classroom import preset
    from addon.core.samplers.registry import METHODS, generate_many, nearest_n

    p = preset(f"points_{name}")
    assert p.caption.startswith(METHODS[name].caption())  # the caption is the registry's teaching text
    draws = generate_many(name, nearest_n(name, 256), DRAWS, seed=1)
    power = np.mean([_periodogram(d) for d in draws], axis=0)
    oracle = _oracle(power)
    checked = claims.check(METHODS[name].look_for, power)
    for c in checked:
        assert c["claim"] != "diagonal streaks" or c["holds"], c
        if c["claim"] != "diagonal streaks":
            assert _holds(c["claim"], oracle), (name, c, oracle)
            assert c["holds"]


def test_no_caption_promises_what_its_figure_does_not_show():
    """The teaching texts' phrases the issue found unproven are gone (Halton's diagonal streaks: 1.05 x), and every
    text's claims are named by figures.claims (nothing it cannot check)."""
    from addon.core.figures import claims
    from addon.core.samplers.registry import METHODS

    assert "diagonal streaks" not in METHODS["halton"].look_for
    found = {n: claims.claims_of(m.look_for) for n, m in METHODS.items() if m.min_dim <= 2 <= m.max_dim}
    assert found["halton"] == ["dark centre", "spikes", "dark axes"]
    assert found["lp"] == ["dark centre", "spikes"] and found["poisson"] == ["dark centre", "bright ring"]
    assert sum(1 for v in found.values() if v) >= len(found) - 1  # oa_bush compares with N-rooks only


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(8, 16), spike=st.booleans())
def test_claim_measures_match_their_definition(seed, k, spike):
    """figures.claims.measures against the loops of the definition on random periodograms (with a spike or not)."""
    from addon.core.figures import claims

    rng = np.random.default_rng(seed)
    power = rng.exponential(1.0, (2 * k + 1, 2 * k + 1))
    power = (power + power[::-1, ::-1]) / 2  # P(-k) = P(k)
    if spike:
        power[k + 2, k + 3] = power[k - 2, k - 3] = 60.0
    power[k, k] = 0.0
    m, o = claims.measures(power), _oracle(power)
    for key in ("low", "ring", "axes"):
        assert m[key] == pytest.approx(o[key], rel=1e-9), key
    assert m["peaks"] == o["peaks"]


def test_disc_outline_is_what_uniform_points_give():
    """1 + (n - 1) |2 J1(pi |k|) / (pi |k|)|^2 at |k| = 1 for independent uniform points in the disc (radius 1/2),
    against the mean over 64 sets of 256 random points in the disc."""
    from addon.core.figures import claims
    from addon.core.samplers.registry import generate_many

    draws = generate_many("random", 256, 64, seed=3, domain="disc")
    power = np.mean([_periodogram(d, 4) for d in draws], axis=0)
    out = claims.disc_outline(power, 256)
    assert out["outline"] == pytest.approx(6.38, abs=0.01)
    assert out["ring1"] == pytest.approx(out["outline"], rel=0.25)


@pytest.fixture(scope="module")
def hall_presets(tmp_path_factory):
    """points_halton and disc_poisson at full size (2 s each), in this process; their records by name."""
    from addon.blender.classroom import run_preset

    out = tmp_path_factory.mktemp("claims")
    names = ["points_halton", "disc_poisson"]
    for name in names:
        run_preset(name, out)
    return out, {n: json.loads((out / f"{n}.json").read_text()) for n in names}


@pytest.mark.blender
def test_point_set_captions_cite_their_claims_rho_and_psa(hall_presets):
    from addon.core.figures import claims

    _, records = hall_presets
    r = records["points_halton"]
    assert [c["claim"] for c in r["claims"]] == ["dark centre", "spikes", "dark axes"]
    assert all(c["holds"] for c in r["claims"]) and "not shown here" not in r["caption"]
    for c in r["claims"]:
        assert c["measured"] in r["caption"]
    assert "rho (the closest pair's distance, on the torus" in r["caption"]
    assert f"{r['rho']:.2f}" in r["caption"] and f"effective Nyquist {r['effective_nyquist']:.2f}" in r["caption"]
    d = records["disc_poisson"]
    assert d["domain"] == "disc" and d["points"] == 256 and d["periodogram_draws"] == 16
    assert "plane distances in the disc" in d["caption"] and "square preimage" in d["caption"]
    # the numbers are the figure's: rho of the disc draws in the disc, psa's of their preimages
    from addon.core.measures.analysis import min_distance
    from addon.core.samplers.domain import disc_hexagonal_distance, inverse_concentric
    from addon.core.samplers.registry import generate_many

    draws = generate_many("poisson", 256, 16, seed=1, domain="disc")
    rho = np.mean([min_distance(x) / disc_hexagonal_distance(256) for x in draws])
    assert d["rho"] == pytest.approx(rho, abs=1e-4)
    assert d["effective_nyquist"] == pytest.approx(
        claims.point_set_numbers(np.stack([inverse_concentric(x) for x in draws]))["effective_nyquist"], abs=1e-4)
    assert f"mean power {d['inner']:.2f}" in d["caption"] and d["inner"] < 0.5  # the blue noise seen in the disc


def test_the_handout_reaches_the_lloyd_fpo_and_disc_figures(tmp_path):
    """The handout's contents and slides list points_lloyd, points_fpo and disc_poisson (classroom --all runs every
    preset; here the handout is written from their records)."""
    from addon.core.figures.classroom import PRESETS
    from addon.core.figures.handout import write_handout

    assert {"points_lloyd", "points_fpo", "disc_poisson"} <= set(PRESETS)
    records = [{"name": n, "title": PRESETS[n].title, "caption": PRESETS[n].caption, "command": PRESETS[n].command(),
                "seconds": 1.0, "errors": {}, "figure": f"{n}.png", "files": [], "video": None, "text": {}}
               for n in ("points_lloyd", "points_fpo", "disc_poisson")]
    for r in records:
        (tmp_path / r["figure"]).write_bytes(b"")
    page = write_handout(tmp_path, records, 3.0, False, "5.3").read_text()
    nav = page[page.index("<nav"):page.index("</nav>")]
    for n in ("points_lloyd", "points_fpo", "disc_poisson"):
        assert f'href="#{n}"' in nav and f'id="{n}"' in page
