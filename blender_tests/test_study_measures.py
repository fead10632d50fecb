"""Study: study records carry the pattern's wraparound L2 discrepancy, equal to the measure computed directly."""

from __future__ import annotations

from addon.core.samplers.registry import generate


def test_study_points_carry_the_patterns_wraparound_discrepancy():
    from addon.core.measures.analysis import l2_discrepancy
    from addon.core.study.sweep import pattern_fields

    got = pattern_fields("oa_bose@independent", 49, 3)["pattern_wraparound_l2_discrepancy"]
    assert got == l2_discrepancy(generate("oa_bose", 49, seed=3), "wraparound")
    assert pattern_fields("cycles_native", 16, 0) == {"pattern_wraparound_l2_discrepancy": None,
                                                      "pattern_effective_nyquist": None, "pattern_oscillation": None}


def test_study_points_carry_psas_spectrum_measures_of_their_pattern():
    from addon.core.measures.frontier import spectrum_measures
    from addon.core.study.sweep import pattern_fields

    got = pattern_fields("jitter", 64, 2)
    want = spectrum_measures(generate("jitter", 64, seed=2))
    assert got["pattern_effective_nyquist"] == want["effective_nyquist"]
    assert got["pattern_oscillation"] == want["oscillation"]
    assert pattern_fields("jitter", 4096, 2)["pattern_effective_nyquist"] is None  # above 1024 points: not measured
