"""Render: one reference per scene content (issue 13.1): editing a scene changes the reference every entry point
uses, Cycles' reference key follows the scene file, cache problems cost a recomputation, never the run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT
from run_helpers import COMPARE, edit_colour, env_with, scene_copy

REFERENCE = str(ROOT / "scripts" / "reference.py")


# --- 13.1 one reference_for ---------------------------------------------------------------------

@pytest.mark.slow
def test_editing_a_scene_changes_the_reference_every_entry_point_uses(tmp_path, monkeypatch):
    """reference.py, compare.py, the study and bench_adaptive all ask reference_for; after an edit of
    the scene file each gets a new, freshly made reference (twin: a cached jitter render)."""
    from addon.blender.study_point import study_reference
    from addon.core.render.reference import reference_for
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    scene = scene_copy(tmp_path)
    env = env_with(tmp_path)
    monkeypatch.setenv("SAMPLING_LAB_CACHE", env["SAMPLING_LAB_CACHE"])

    def keys():
        ref = json.loads(subprocess.run([sys.executable, REFERENCE, "--scene", str(scene), "--evaluator", "twin",
                                         "--spp", "16", "--resolution", "24x16", "--out", str(tmp_path / "r.exr")],
                                        capture_output=True, text=True, check=True, env=env).stdout)
        cmp_out = tmp_path / f"cmp_{ref['key']}"
        subprocess.run([sys.executable, COMPARE, "--scene", str(scene), "--methods", "halton", "--spp", "4",
                        "--reference-spp", "16", "--resolution", "24x16", "--evaluator", "twin", "--no-board",
                        "--quiet", "--out", str(cmp_out)], check=True, env=env)
        cmp = json.loads((cmp_out / "reference.json").read_text())
        spec = load_scene(str(scene))
        spec.resolution = (24, 16)
        ev = TwinEvaluator(spec)
        image, how = reference_for(spec, ev, spp=16)
        study = study_reference(spec, ev)  # the study's default spp (4096) through the same function
        return ref, cmp, how, image, study

    ref1, cmp1, how1, image1, study1 = keys()
    assert ref1["key"] == cmp1["key"] == how1["key"] and cmp1["cached"] is True
    edit_colour(scene)
    ref2, cmp2, how2, image2, study2 = keys()
    assert ref2["key"] == cmp2["key"] == how2["key"] != ref1["key"]
    assert ref2["cached"] is False and not np.array_equal(image1, image2) and not np.array_equal(study1, study2)


@pytest.mark.blender
def test_cycles_reference_key_follows_the_scene_file(tmp_path):
    scene = scene_copy(tmp_path)
    env = env_with(tmp_path)
    args = [sys.executable, REFERENCE, "--scene", str(scene), "--spp", "4", "--resolution", "16x12",
            "--out", str(tmp_path / "ref.exr")]
    first = json.loads(subprocess.run(args, capture_output=True, text=True, check=True, env=env).stdout)
    again = json.loads(subprocess.run(args, capture_output=True, text=True, check=True, env=env).stdout)
    edit_colour(scene)
    edited = json.loads(subprocess.run(args, capture_output=True, text=True, check=True, env=env).stdout)
    assert again["cached"] is True and again["key"] == first["key"]
    assert edited["cached"] is False and edited["key"] != first["key"]
    assert first["identity"]["blender"] and first["identity"]["evaluator"] == "cycles"


def test_cache_problems_cost_a_recomputation_never_the_run(tmp_path):
    env = env_with(tmp_path)
    args = [sys.executable, REFERENCE, "--scene", "checkerboard", "--evaluator", "twin", "--spp", "4",
            "--resolution", "16x12", "--out", str(tmp_path / "ref.exr")]
    first = json.loads(subprocess.run(args, capture_output=True, text=True, check=True, env=env).stdout)
    entry = Path(env["SAMPLING_LAB_CACHE"]) / "reference" / f"{first['key']}.exr"
    assert entry.is_file()
    entry.write_bytes(b"not an exr at all")  # a corrupt entry: recomputed and replaced
    second = json.loads(subprocess.run(args, capture_output=True, text=True, check=True, env=env).stdout)
    assert second["cached"] is False and second["key"] == first["key"]
    third = json.loads(subprocess.run(args, capture_output=True, text=True, check=True, env=env).stdout)
    assert third["cached"] is True
    blocker = tmp_path / "cache_is_a_file"
    blocker.write_text("")
    for cache in (blocker, Path("/proc/sampling_lab_cache")):  # a file, an unwritable place
        done = subprocess.run(args, capture_output=True, text=True, env=dict(env, SAMPLING_LAB_CACHE=str(cache)))
        assert done.returncode == 0 and done.stderr == "", done.stderr
        assert json.loads(done.stdout)["cached"] is False
