"""CLI: the registry's families reach ./scripts/lab patterns (--list, --randomize) and a render checks n with the
method's parameters."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from addon.core.samplers.registry import generate

# ---------------------------------------------------------------- the registry's new families reach the CLI

def test_patterns_list_shows_the_new_families():
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "patterns.py"), "--list"], capture_output=True,
                          text=True)
    listed = {m["name"]: m for m in json.loads(done.stdout)}
    assert {"fibonacci", "korobov", "lattice", "kronecker", "cmj", "oa_bose", "oa_bush", "faure"} <= set(listed)
    randomize = next(p for p in listed["sobol"]["params"] if p["name"] == "randomize")
    assert (randomize["type"], randomize["default"], randomize["choices"]) == (
        "str", "lms", ["none", "shift", "digital_shift", "lms", "owen"])


def test_patterns_cli_takes_a_randomize_choice(tmp_path):
    out = tmp_path / "f.npy"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "patterns.py"), "faure", "--n", "27", "--dim",
                           "3", "--param", "randomize=owen", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert np.array_equal(np.load(out), generate("faure", 27, dim=3, randomize="owen"))
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "patterns.py"), "faure", "--n", "27", "--param",
                          "randomize=scrambled", "--out", str(out)], capture_output=True, text=True)
    assert bad.returncode == 2 and "randomize: faure allows one of none, shift, digital_shift, lms, owen" in bad.stderr


def test_a_render_checks_n_with_the_methods_parameters(tmp_path):
    """oa_bush's allowed spp depend on its strength: 27 spp is q^3 (strength 3), not q^2."""
    from addon.core.render.render_job import RenderSpec

    size = {"width": 8, "height": 6}
    RenderSpec(scene="edge", method="oa_bush", spp=27, params={"strength": 3}, **size).validate()
    with pytest.raises(ValueError, match=r"spp: oa_bush in 2-D needs spp = q\^2"):  # a render's count is its spp
        RenderSpec(scene="edge", method="oa_bush", spp=27, **size).validate()
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), "--scene", "edge", "--method",
                           "oa_bush", "--spp", "27", "--param", "strength=3", "--filter", "mitchell:0,0.5",
                           "--evaluator", "twin", "--resolution", "8x6", "--out", str(tmp_path / "r"), "--quiet"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    run = json.loads((tmp_path / "r" / "run.json").read_text())
    assert "mitchell:0,0.5" in json.dumps(run) and (tmp_path / "r" / "image.exr").is_file()
