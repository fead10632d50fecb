"""CLI: ./scripts/lab analyze reports the discrepancies and draws the pair correlation function."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from addon.core.samplers.registry import generate

# ---------------------------------------------------------------- the measures reach analyze.py and the study

@pytest.mark.slow
def test_analyze_reports_the_discrepancies_and_draws_the_pcf(tmp_path):
    from PIL import Image

    from addon.core.measures.analysis import l2_discrepancies, pair_correlation

    points = generate("cmj", 256, seed=1)
    np.save(tmp_path / "cmj.npy", points)
    plot = tmp_path / "pcf.png"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "analyze.py"), str(tmp_path / "cmj.npy"),
                           "--pcf-plot", str(plot)], capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    result = json.loads(done.stdout)
    for key, value in l2_discrepancies(points).items():
        assert result[key] == pytest.approx(value, rel=1e-12)
    pcf = pair_correlation(points)
    assert np.allclose(result["pair_correlation"]["g"], pcf["g"]) and np.allclose(result["pair_correlation"]["r"],
                                                                                   pcf["r"])
    with Image.open(plot) as im:
        assert im.format == "PNG" and im.size[0] > 300
    np.save(tmp_path / "three.npy", generate("random", 20, dim=3))
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "analyze.py"), str(tmp_path / "three.npy"),
                          "--pcf-plot", str(plot)], capture_output=True, text=True)
    assert bad.returncode == 2 and "--pcf-plot: the pair correlation is 2-D only" in bad.stderr
