"""Study: lloyd and fpo are rows a study takes (not default ones: their generation grows faster than n), on the edge
scene and on the defocus scene (whose runs draw a lens position a pass)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import ROOT


def _study(out, *args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), "--evaluator", "twin", "--seeds", "2",
                           "--resolution", "16x12", "--out", str(out), *args], capture_output=True, text=True)


@pytest.mark.slow
def test_study_takes_lloyd_and_fpo_rows_and_the_defocus_scene(tmp_path):
    from addon.core.samplers.registry import METHODS
    from addon.core.study.sweep import default_methods

    assert "lloyd" not in default_methods() and "fpo" not in default_methods()
    assert METHODS["lloyd"].max_dim == METHODS["fpo"].max_dim == 2
    done = _study(tmp_path / "s", "--scenes", "edge,defocus", "--methods", "lloyd,fpo,jitter", "--spp", "4,16")
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (tmp_path / "s" / "points.jsonl").read_text().splitlines()]
    cells = {(r["scene"], r["method"], r["spp"]) for r in records}
    assert {(s, m, n) for s in ("edge", "defocus") for m in ("lloyd", "fpo", "jitter") for n in (4, 16)} <= cells
    assert all(r["rmse"] > 0 for r in records)
    defocus = {r["method"]: r["rmse"] for r in records if r["scene"] == "defocus" and r["spp"] == 16 and r["seed"] == 0}
    assert set(defocus) == {"lloyd", "fpo", "jitter"}
