"""Measures: the integrand suite over the disc of radius 0.5 centred at (0.5, 0.5): each family's integral from geometry
against scipy.integrate, the families' values against a fine grid of the disc, and integrate --domain disc (rows of
disc-mapped patterns and the native disc Poisson / best candidate; the default list's lloyd and fpo, capped)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

C, R = 0.5, 0.5


def _over_disc(f) -> float:
    """scipy's dblquad of f(x, y) over the disc, x outer, y between the circle's arcs."""
    def arc(x):
        return math.sqrt(max(R * R - (x - C) ** 2, 0.0))

    value, _ = integrate.dblquad(lambda y, x: f(x, y), C - R, C + R, lambda x: C - arc(x), lambda x: C + arc(x),
                                 epsabs=1e-11, epsrel=1e-10)
    return value


def _value_at(family: str, q: dict):
    from addon.core.measures.integrands import DISC_FAMILIES

    return lambda x, y: float(DISC_FAMILIES[family].value(np.array([[x, y]]), q)[0, 0])


@pytest.mark.slow  # seconds of subprocesses or quadrature: CI runs it, the fast tier does not
@settings(max_examples=15, deadline=None)
@given(st.floats(0.0, 2 * math.pi), st.floats(2.0, 24.0), st.floats(0.0, 2 * math.pi))
def test_wave_integral_against_scipy_dblquad(angle, k, phi):
    """cos(k.(x - C) + phi) over the disc: 2 pi R J_1(|k| R) / |k| cos(phi), against dblquad of the family's value."""
    from addon.core.measures.integrands import DISC_FAMILIES

    q = {"k": np.array([[k * math.cos(angle), k * math.sin(angle)]]), "phi": np.array([phi])}
    assert DISC_FAMILIES["wave"].exact(q)[0] == pytest.approx(_over_disc(_value_at("wave", q)), abs=1e-8)


@settings(max_examples=10, deadline=None)
@given(st.floats(0.1, 0.3))
def test_centred_gaussian_integral_against_scipy_dblquad(s):
    from addon.core.measures.integrands import DISC_FAMILIES

    q = {"s": np.array([s])}
    assert DISC_FAMILIES["gaussian"].exact(q)[0] == pytest.approx(_over_disc(_value_at("gaussian", q)), abs=1e-9)


@settings(max_examples=20, deadline=None)
@given(st.floats(-0.99 * R, 0.99 * R), st.floats(0.0, 2 * math.pi))
def test_segment_area_against_scipy_over_the_disc(h, angle):
    """The disc beyond a chord: scipy's quad of the family's indicator over the whole disc, in the frame of the
    normal (t along it from -R to R, the step at t = h given to quad as a break point; s across the chord), and
    area(h) + area(-h) = pi R^2."""
    from addon.core.measures.integrands import DISC_FAMILIES, segment_area

    n = np.array([math.cos(angle), math.sin(angle)])
    q = {"h": np.array([h]), "normal": n[None, :]}
    f = _value_at("heaviside", q)

    def across(t):
        half = math.sqrt(max(R * R - t * t, 0.0))
        point = lambda s: C + t * n + s * np.array([-n[1], n[0]])  # noqa: E731
        return integrate.quad(lambda s: f(*point(s)), -half, half)[0]

    want = integrate.quad(across, -R, R, points=[h], epsabs=1e-10, limit=200)[0]
    assert DISC_FAMILIES["heaviside"].exact(q)[0] == pytest.approx(want, abs=1e-7)
    assert segment_area(h) + segment_area(-h) == pytest.approx(math.pi * R * R, abs=1e-12)


def test_inner_discs_fit_and_their_area_against_scipy():
    from addon.core.measures.integrands import instances

    q, exact = instances(3, 16, "disc")["disc"]
    assert (np.hypot(*(q["c"] - C).T) + q["r"] <= R + 1e-12).all()  # each disc inside the domain
    for k in range(3):
        cx, cy = q["c"][k]
        r = q["r"][k]

        def arc(x, cx=cx, r=r):
            return math.sqrt(max(r * r - (x - cx) ** 2, 0.0))

        area, _ = integrate.dblquad(lambda y, x: 1.0, cx - r, cx + r, lambda x: cy - arc(x), lambda x: cy + arc(x))
        assert exact[k] == pytest.approx(area, rel=1e-9)


@pytest.mark.slow  # seconds of subprocesses or quadrature: CI runs it, the fast tier does not
def test_every_disc_family_against_a_fine_grid_of_the_disc():
    """The estimate (area times the mean) of every family on the disc's cells of a fine grid is its exact integral."""
    from addon.core.measures.integrands import DISC_FAMILIES, instances

    side = 2000
    axis = (np.arange(side) + 0.5) / side
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    grid = grid[np.hypot(grid[:, 0] - C, grid[:, 1] - C) < R]
    cell = 1.0 / side**2
    for name, (q, exact) in instances(5, 4, "disc").items():
        estimate = DISC_FAMILIES[name].value(grid, q).sum(axis=1) * cell
        tol = 2e-3 if not DISC_FAMILIES[name].smooth else 2e-3 * max(1.0, float(np.abs(exact).max()))
        assert np.allclose(estimate, exact, atol=tol), (name, estimate, exact)


def test_disc_convergence_of_random_and_jitter():
    """Random ~ -1 on every family; concentric-mapped jitter keeps its strata: clearly below -1.25 on the discs."""
    from addon.core.measures.integrands import convergence, instances

    problems = instances(0, 8, "disc")
    ns = [2**k for k in range(4, 11)]
    rnd = convergence("random", ns, 12, {"wave": problems["wave"]}, domain="disc")
    assert rnd["wave"]["slope"] == pytest.approx(-1.0, abs=0.2)
    jit = convergence("jitter", ns, 12, {"disc": problems["disc"]}, domain="disc")
    assert jit["disc"]["slope"] < -1.25


def _integrate(*args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "integrate.py"), *args, "--quiet"],
                          capture_output=True, text=True)


def test_integrate_domain_disc_reports_mapped_and_native_rows(tmp_path):
    done = _integrate("--domain", "disc", "--methods", "jitter,poisson,best_candidate", "--max-log2", "6",
                      "--seeds", "2", "--instances", "2", "--out", str(tmp_path))
    assert done.returncode == 0 and done.stderr == "", done.stderr
    result = json.loads(done.stdout)
    assert result["config"]["domain"] == "disc" and result["config"]["families"] == ["disc", "heaviside", "gaussian",
                                                                                      "wave"]
    rows = result["methods"]
    assert rows["jitter"]["disc_points"] == "concentric map"
    assert rows["poisson"]["disc_points"] == rows["best_candidate"]["disc_points"] == "native"
    assert all(math.isfinite(rows[r][f]["slope"]) for r in rows for f in result["config"]["families"])
    assert "| poisson |" in (tmp_path / "integrate.md").read_text()


@pytest.mark.slow
def test_integrate_default_list_has_lloyd_and_fpo_capped():
    """The default rows include lloyd and fpo, run up to their cap (n = 256) and say so; a named row runs every n."""
    from addon.core.measures.integrands import DEFAULT_MAX_N, DEFAULT_ROWS, DISC_DEFAULT_ROWS

    assert {"lloyd", "fpo"} <= set(DEFAULT_ROWS) and {"poisson", "best_candidate"} <= set(DISC_DEFAULT_ROWS)
    assert DEFAULT_MAX_N["lloyd"] == DEFAULT_MAX_N["fpo"] == 256
    done = _integrate("--min-log2", "7", "--max-log2", "9", "--seeds", "2", "--instances", "1", "--table")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert "| lloyd | " in done.stdout and "(n ≤ 256)" in done.stdout and "| fpo | " in done.stdout
    named = json.loads(_integrate("--methods", "lloyd", "--min-log2", "4", "--max-log2", "5", "--seeds", "2",
                                  "--instances", "1").stdout)
    assert named["methods"]["lloyd"]["n"] == [16, 32] and named["methods"]["lloyd"]["n_cap"] is None


def test_integrate_domain_disc_refuses_a_point_file_outside_the_disc(tmp_path):
    np.save(tmp_path / "square.npy", np.array([[0.01, 0.01], [0.5, 0.5], [0.6, 0.4]]))
    bad = _integrate("--domain", "disc", "--methods", f"points:{tmp_path / 'square.npy'}")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1
    assert "1 of 3 points outside the disc" in bad.stderr


def test_integrate_refuses_an_empty_methods_list_instead_of_running_the_default():
    bad = _integrate("--methods", "", "--domain", "disc")
    assert bad.returncode == 2 and "--methods" in bad.stderr and bad.stderr.count("\n") == 1
