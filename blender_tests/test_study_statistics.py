"""The study's claims are statistical: expected errors over pattern draws, intervals, ties, verdicts, the
first-to-reach table and slopes, pinned on synthetic records; the adaptive default ranks the way theory does;
the mode and route recorded are the ones rendered."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parent.parent


def _record(scene="edge", method="jitter", spp=16, seed=0, rmse=0.01, total=0.1, mode="shift", timed=True):
    from addon.core.study.sweep import PARTS, StudyPoint, StudyRecord, Timing

    timing = Timing.of_runs([dict(zip(PARTS, (0.0, total, 0.0)))])
    return StudyRecord.of(StudyPoint(scene, method, spp, seed, mode=mode, timed=timed), timing, rmse=rmse,
                          delta_e_mean=1.0, delta_e_p95=2.0, max_error=0.5, error_low_fraction=0.2,
                          error_low_fraction_white=0.19, error_blueness=1.0, setup_seconds=0.01, scene_hash="ab",
                          stream=1, route="twin")


@settings(deadline=None)
@given(st.lists(st.floats(1e-8, 1.0), min_size=2, max_size=40))
def test_the_interval_contains_the_rmse_and_is_the_t_interval_of_the_mses(mses):
    from scipy import stats

    from addon.core.study.statistics import mse_interval

    iv = mse_interval(mses)
    lo, hi = iv.rmse_ci95
    assert lo <= iv.rmse <= hi
    assert iv.rmse == pytest.approx(math.sqrt(np.mean(mses)))
    half = stats.t.ppf(0.975, len(mses) - 1) * np.std(mses, ddof=1) / math.sqrt(len(mses))
    assert hi == pytest.approx(math.sqrt(np.mean(mses) + half))
    assert lo == pytest.approx(math.sqrt(max(np.mean(mses) - half, 0.0)), abs=1e-12)


def test_first_to_reach_picks_the_fastest_row_that_reaches_and_lists_every_scene():
    """Pinned: on edge both rows reach 0.01 and the cheaper one (jitter at 64 spp, 0.5 s against halton's 2 s) wins
    (a mutation picking the slowest fails); zone_plate has no row below the target and still gets its line."""
    from addon.core.study.sweep import first_to_reach

    records = []
    for seed in range(4):
        records += [_record(method="halton", spp=16, seed=seed, rmse=0.005 + 1e-4 * seed, total=2.0),
                    _record(method="jitter", spp=64, seed=seed, rmse=0.008 + 1e-4 * seed, total=0.5),
                    _record(method="jitter", spp=16, seed=seed, rmse=0.02, total=0.1),
                    _record(scene="zone_plate", method="jitter", spp=64, seed=seed, rmse=0.5, total=0.1)]
    winners = {w.scene: w for w in first_to_reach(records, 0.01)}
    assert (winners["edge"].method, winners["edge"].spp, winners["edge"].seconds) == ("jitter", 64, 0.5)
    assert winners["zone_plate"].method is None and winners["zone_plate"].note == "none by 64 spp"


def test_slopes_are_natural_log_fits_of_the_expected_error_with_a_bootstrap_interval():
    """Pinned: RMSE = 0.3 spp^-0.75 in every seed gives -0.75 exactly with a zero-width interval; with a spread the
    interval holds the fit; the published rate is compared (jitter on an edge scene: -0.75)."""
    from addon.core.study.sweep import fit_slopes

    exact = [_record(spp=k, seed=s, rmse=0.3 * k ** -0.75) for k in (4, 16, 64, 256) for s in range(3)]
    (fit,) = fit_slopes(exact, smooth={"edge": False})
    assert fit.slope == pytest.approx(-0.75, abs=1e-9) and fit.ci95 == pytest.approx([-0.75, -0.75], abs=1e-9)
    assert fit.published == -0.75 and fit.contains_published is True
    # the slope of ln RMSE on ln spp: a fit of log2 spp (or of the mean RMSE instead of the root mean MSE) differs
    rng = np.random.default_rng(1)
    noisy = [_record(spp=k, seed=s, rmse=0.3 * k ** -0.5 * math.exp(0.3 * rng.standard_normal()))
             for k in (4, 16, 64, 256) for s in range(8)]
    (fit,) = fit_slopes(noisy, smooth={"edge": False})
    mse = {k: np.mean([r.rmse ** 2 for r in noisy if r.spp == k]) for k in (4, 16, 64, 256)}
    x, y = np.log(list(mse)), 0.5 * np.log(list(mse.values()))
    assert fit.slope == pytest.approx(np.polyfit(x, y, 1)[0], abs=1e-12)
    assert fit.ci95[0] < fit.slope < fit.ci95[1]
    assert fit.contains_published is False  # -0.75 is not where random's fit lies
    (ranged,) = fit_slopes(noisy, fit_spp=(16, 256))
    assert (ranged.fit_low, ranged.fit_high, ranged.points) == (16, 256, 3)


def test_ties_verdicts_and_the_cap_are_said(tmp_path):
    from addon.core.study.sweep import error_rows, write_outputs

    rng = np.random.default_rng(3)
    records = []
    for seed in range(32):
        mse = 0.02 ** 2 * rng.gamma(1.2) / 1.2  # mean 0.02^2, a spread of 90 %: wider than 10 % at 32 seeds
        records.append(_record(method="random", seed=seed, rmse=math.sqrt(mse)))
        records.append(_record(method="jitter", seed=seed, rmse=0.0201 * math.exp(0.05 * rng.standard_normal())))
    rows = {r.method: r for r in error_rows(records, precision=0.1, cap=32)}
    assert rows["random"].capped and not rows["jitter"].capped
    assert rows["random"].rmse_ci95[0] <= rows["random"].rmse <= rows["random"].rmse_ci95[1]
    write_outputs(records, tmp_path, 0.001, max_seeds=32)
    text = (tmp_path / "summary.md").read_text()
    assert "The cap of 32 seeds was hit in 1 cells" in text
    assert "| edge | 2 | random (shift, twin) |" not in text and "| edge | 1 | " in text  # tied: both rank 1
    assert "| = (" in text or "| = |" in text
    assert "not separated with 32 seeds" in text  # Pilleboue's claim on tied rows
    errors = json.loads((tmp_path / "errors.json").read_text())
    assert {"scene", "method", "mode", "spp", "seeds", "rmse", "rmse_ci95", "route"} <= set(errors[0])
    assert "none by 16 spp" in text  # the target table has a row for the scene no row reached


@settings(max_examples=30, deadline=None)
@given(st.floats(0.05, 3.0), st.floats(0.05, 3.0), st.integers(2, 30))
def test_more_seeds_grows_until_the_precision_and_never_past_the_cap(spread, goal, cap):
    from addon.core.study.statistics import more_seeds, mse_interval

    rng = np.random.default_rng(0)
    mses = list(np.exp(spread * rng.standard_normal(4)))
    iv = mse_interval(mses)
    want = more_seeds(iv, goal / 10, max(cap, 4))
    assert 4 <= want <= max(cap, 4)
    assert (want == 4) == (iv.half_width <= goal / 10 or cap <= 4)


@pytest.mark.slow
def test_a_default_study_ranks_jitter_below_random_on_an_edge_with_separated_intervals(tmp_path):
    """The adaptive default (no --seeds): at 16 and 64 spp jitter's interval lies below random's."""
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), "--scenes", "edge", "--methods",
                           "random,jitter", "--spp", "4,16,64", "--resolution", "48x32", "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = {(r["method"], r["spp"]): r for r in json.loads((tmp_path / "errors.json").read_text())}
    for spp in (16, 64):
        jitter, random = rows[("jitter", spp)], rows[("random", spp)]
        assert jitter["rmse_ci95"][1] < random["rmse_ci95"][0], (jitter, random)
        for r in (jitter, random):
            assert r["seeds"] >= 4 and r["rmse_ci95"][0] <= r["rmse"] <= r["rmse_ci95"][1]
            assert r["half_width"] <= 0.1 or r["capped"]
    text = (tmp_path / "summary.md").read_text()
    assert "| edge | 1 | jitter (shift, twin) |" in text and "| edge | 2 | random (shift, twin) |" in text


def test_the_recorded_mode_is_the_rendered_mode_for_every_method_with_a_default_mode():
    """plan decides the mode by the one rule (request.resolve_mode); the record says it, and its error is that of a
    render in that mode, not in the mode of the study's --mode default."""
    from addon.blender.study_point import run_point
    from addon.core.render.render_job import RenderSpec, finish, run_render
    from addon.core.samplers.registry import METHODS
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator
    from addon.core.study.sweep import plan

    spec = load_scene("edge")
    spec.resolution = (12, 8)
    overriding = [name for name, m in METHODS.items() if m.default_mode is not None]
    assert overriding  # regular (shared), sobol_owen (independent)
    for name in overriding:
        (point,) = plan(["edge"], [name], [16], 1, "twin", resolution=(12, 8))
        assert point.mode == METHODS[name].default_mode
        record = run_point(point)
        assert record.mode == METHODS[name].default_mode and record.route == "twin"
        final = finish(run_render(RenderSpec(scene="edge", method=name, spp=16, mode=record.mode, seed=0, width=12,
                                             height=8), TwinEvaluator(spec)))
        reference = TwinEvaluator(spec).box_integral()
        assert record.rmse == pytest.approx(float(np.sqrt(np.mean((final.image - reference) ** 2))), rel=1e-12)
    (asked,) = plan(["edge"], ["sobol_owen"], [16], 1, "twin", mode="shift")
    assert asked.mode == "shift"  # a mode asked is the mode rendered


@pytest.mark.blender
def test_cycles_own_sampler_through_the_identity_camera_is_the_same_image_on_our_route():
    """The identity OSL camera passes Cycles' film position through: the same image as Cycles' own camera (the
    route's floor, so our rows can be compared at equal route cost); the study records its mode and route."""
    from addon.blender.evaluators import open_evaluator
    from addon.blender.study_point import run_point
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.study.sweep import StudyPoint

    spec = load_scene("edge")
    spec.resolution = (24, 16)
    evaluator, scene = open_evaluator("cycles", spec)
    with evaluator as ev:
        native = ev.render_native(16, "BOX", 1.0, seed=3)
        identity = ev.render_native(16, "BOX", 1.0, seed=3, camera="identity")
        other = ev.render_native(16, "BOX", 1.0, seed=4, camera="identity")
        ev.render_native(64, "BOX", 1.0, seed=5)  # with persistent data, blue noise kept a 64-spp table
        again = ev.render_native(16, "BOX", 1.0, seed=3)
    assert np.array_equal(native, identity) and not np.array_equal(identity, other)
    assert np.array_equal(native, again)  # same seed, same bits, whatever was rendered before
    import bpy

    bpy.data.scenes.remove(scene)
    records = {row: run_point(StudyPoint("edge", row, 16, 0, "cycles", "native", (24, 16), timed=False))
               for row in ("cycles_native", "cycles_identity")}
    assert records["cycles_identity"].route == "identity camera" and records["cycles_native"].route == "native"
    assert records["cycles_identity"].rmse == records["cycles_native"].rmse
    assert records["cycles_identity"].time_repeats == 1 and records["cycles_identity"].time_warmup is None
