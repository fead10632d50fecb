"""Study: the reuse rule: a rerun recomputes the points (study jobs) of an edited scene, and never reuses points made
with another stream (output-bits version) of a method."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import ROOT
from run_helpers import edit_colour, env_with, scene_copy


@pytest.mark.slow
def test_study_rerun_recomputes_points_of_an_edited_scene(tmp_path):
    """Study points (jobs: one scene x method x spp x seed, a line of points.jsonl) of a scene file edited since
    they were made are run again on a rerun."""
    scene = scene_copy(tmp_path)
    out = tmp_path / "study"
    args = [sys.executable, str(ROOT / "scripts" / "study.py"), "--scenes", str(scene), "--methods", "random",
            "--spp", "1,4", "--seeds", "1", "--resolution", "16x12", "--out", str(out)]
    env = env_with(tmp_path)
    subprocess.run(args, check=True, capture_output=True, env=env)
    again = subprocess.run(args, check=True, capture_output=True, text=True, env=env)
    assert "2 already done, 0 to run" in again.stderr
    edit_colour(scene)
    edited = subprocess.run(args, check=True, capture_output=True, text=True, env=env)
    assert "0 already done, 2 to run" in edited.stderr


@pytest.mark.slow
def test_points_made_with_another_stream_of_a_method_are_never_reused(tmp_path):
    """Best candidate's stream (the version of its output bits) changed to 2: study points (jobs) and run
    identities carry the stream; study points recorded without it (stream 1) or with another are run again."""
    from addon.core.render.render_job import RenderSpec, run_identity
    from addon.core.samplers.registry import METHODS
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    assert METHODS["best_candidate"].stream == 2 and METHODS["jitter"].stream == 1
    twin = TwinEvaluator(load_scene("checkerboard"))
    for method, stream in (("best_candidate", 2), ("jitter", 1)):
        spec = RenderSpec(scene="checkerboard", method=method, spp=4, seed=0, width=8, height=6)
        assert run_identity(spec, twin)["stream"] == stream
    out = tmp_path / "study"
    args = [sys.executable, str(ROOT / "scripts" / "study.py"), "--scenes", "checkerboard",
            "--methods", "best_candidate,jitter", "--spp", "4", "--seeds", "1", "--resolution", "16x12",
            "--out", str(out)]
    env = env_with(tmp_path)
    subprocess.run(args, check=True, capture_output=True, env=env)
    store = out / "points.jsonl"
    records = [json.loads(line) for line in store.read_text().splitlines()]
    assert {r["method"]: r["stream"] for r in records} == {"best_candidate": 2, "jitter": 1}
    for r in records:
        r.pop("stream")  # as a point of an older version recorded it
    store.write_text("".join(json.dumps(r) + "\n" for r in records))
    again = subprocess.run(args, check=True, capture_output=True, text=True, env=env)
    assert "1 already done, 1 to run" in again.stderr  # jitter's stream is still 1: reused
