"""Study: study rows (method@mode, cycles_native[:PATTERN]) parse or refuse in one line; a small study records error
spectra and orders RMSE; Cycles' own patterns as study rows."""

import numpy as np
import pytest


# -- the study: rows with their own mode, Cycles' own patterns, error spectra per point --------------
def test_study_rows_parse_and_refuse_with_one_line():
    from addon.core.study.sweep import NATIVE, parse_row, plan

    assert parse_row("sobol_owen@zsobol") == ("sobol_owen", "zsobol", None)
    assert parse_row("pmj02") == ("pmj02", None, None)
    assert parse_row("cycles_native:TABULATED_SOBOL", "cycles") == (NATIVE, None, "TABULATED_SOBOL")
    with pytest.raises(ValueError, match="needs --evaluator cycles"):
        parse_row("cycles_native:BLUE_NOISE", "twin")
    with pytest.raises(ValueError, match="mode: unknown 'spiral'"):
        parse_row("sobol_owen@spiral")
    with pytest.raises(ValueError, match="method: unknown 'zsobol'"):
        parse_row("zsobol")
    points = plan(["edge"], ["sobol_owen@zsobol", "cycles_native:BLUE_NOISE"], [16], 1, "cycles")
    assert [p.method for p in points] == ["sobol_owen@zsobol", "cycles_native:BLUE_NOISE", "cycles_native",
                                          "cycles_identity"]


@pytest.mark.slow
def test_small_study_records_error_spectra_and_orders_rmse(tmp_path):
    import json
    import subprocess
    import sys

    from conftest import ROOT

    rows = "random,sobol,sobol_owen,pmj02,sobol_owen@zsobol"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), "--scenes", "edge", "--methods", rows,
                           "--spp", "4,16,64", "--seeds", "1", "--out", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    records = json.loads((tmp_path / "points.json").read_text())
    assert {r["method"] for r in records} == set(rows.split(","))
    for r in records:
        assert 0 < r["error_low_fraction"] < 1 and r["error_blueness"] > 0
        assert abs(r["error_low_fraction_white"] - np.pi / 16) < 0.02
    summary = (tmp_path / "summary.md").read_text()
    assert "Order of expected RMSE at 16 spp" in summary
    assert summary.count("| = (one draw) |") >= 4 * 3  # --seeds 1: no row is separated from the one above it
    assert "| Ahmed & Wonka 2020: ... and a blue error spectrum (sobol_owen@zsobol / sobol_owen, error_blueness) " \
           "| edge | 16 |" in summary
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), "--scenes", "edge", "--methods",
                          "cycles_native:BLUE_NOISE", "--out", str(tmp_path / "bad")], capture_output=True, text=True)
    assert bad.returncode == 2 and "needs --evaluator cycles" in bad.stderr and len(bad.stderr.splitlines()) == 1


def test_cycles_native_patterns_as_study_rows(fresh_blender):
    """Every sampling pattern the running Blender offers (debug ones included) renders as its own row;
    the scene's pattern and the preferences are restored."""
    from addon.blender.native_patterns import sampling_patterns
    from addon.blender.study_point import run_point
    from addon.core.study.sweep import StudyPoint

    prefs = fresh_blender.context.preferences
    before = (prefs.experimental.use_cycles_debug, prefs.view.show_developer_ui)
    patterns = sampling_patterns()
    assert {"AUTOMATIC", "TABULATED_SOBOL", "BLUE_NOISE"} <= set(patterns)
    assert set(sampling_patterns(debug=False)) < set(patterns)  # the debug ones are there too
    records = {p: run_point(StudyPoint("edge", f"cycles_native:{p}", 16, 0, "cycles", "shift", (24, 16)))
               for p in patterns}
    for p, r in records.items():
        assert 0 < r.rmse < 0.1 and r.error_blueness > 0, p
    assert len({round(r.rmse, 12) for r in records.values()}) > 1  # really different patterns
    assert (prefs.experimental.use_cycles_debug, prefs.view.show_developer_ui) == before
    with pytest.raises(ValueError, match="cycles_native:SPIRAL is not a sampling pattern"):
        run_point(StudyPoint("edge", "cycles_native:SPIRAL", 16, 0, "cycles", "shift", (24, 16)))
