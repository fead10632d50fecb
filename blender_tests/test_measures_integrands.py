"""Measures: the integrand suite's exact integrals against a fine grid, its convergence slopes for random (-1) and
jitter (-1.5 on discs), and scripts/integrate.py's table and JSON."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

# ---------------------------------------------------------------- the integrand suite

def test_integrand_exact_integrals_against_a_fine_grid():
    from addon.core.measures.integrands import FAMILIES, instances

    side = 1500
    axis = (np.arange(side) + 0.5) / side
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    for name, (q, exact) in instances(5, 4).items():
        estimate = FAMILIES[name].value(grid, q).mean(axis=1)
        assert np.allclose(estimate, exact, atol=3e-3 if name != "gaussian" else 1e-6), name


def test_integrand_suite_slopes_random_and_jitter_on_discs():
    """The acceptance: random ~ -1 and jitter ~ -1.5 on discs (+/- 0.15), here on a short run (n = 2^4 .. 2^12)."""
    from addon.core.measures.integrands import convergence, instances

    problems = {"disc": instances(0, 12)["disc"]}
    ns = [2**k for k in range(4, 13)]
    assert convergence("random", ns, 16, problems)["disc"]["slope"] == pytest.approx(-1.0, abs=0.15)
    jitter = convergence("jitter", ns, 16, problems)
    assert len(jitter["n"]) == 9 and all(math.isqrt(n) ** 2 == n for n in jitter["n"])
    assert jitter["disc"]["slope"] == pytest.approx(-1.5, abs=0.15)


def test_integrate_script_table_and_json(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "integrate.py"), "--methods",
                           "random,sobol:randomize=owen,oa_bush:strength=2:jitter=false", "--max-log2", "7",
                           "--seeds", "3", "--instances", "2", "--out", str(tmp_path), "--quiet"],
                          capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    result = json.loads(done.stdout)
    assert set(result["methods"]) == {"random", "sobol:randomize=owen", "oa_bush:strength=2:jitter=false"}
    assert result["methods"]["oa_bush:strength=2:jitter=false"]["n"] == [16, 25, 64, 121]  # the nearest q^2
    table = (tmp_path / "integrate.md").read_text()
    assert "| random |" in table and "-1 / -1" in table
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "integrate.py"), "--methods", "lp:randomize=x"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "randomize: not a parameter of lp" in bad.stderr
