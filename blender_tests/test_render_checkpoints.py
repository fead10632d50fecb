"""Render: nothing silently wrong (issue 14): a run knows its inputs (scene edits, evaluator, identity in run.json and
the EXR header), checkpoints fall due on time, are checked and never trusted blindly, a killed or Ctrl-C'd run
resumes bit-identical."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from run_helpers import COMPARE, RENDER, edit_colour, env_with, one_error_line, scene_copy, wait_for


def exr_pixels(path: Path) -> np.ndarray:
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        return f.channels()["RGB"].pixels.copy()


# --- 14.1 a run knows its inputs -------------------------------------------------------------

@pytest.mark.slow  # several seconds: CI runs it, the fast tier does not
def test_resume_after_scene_edit_refuses(tmp_path):
    """The issue's reproduction (twin for speed): kill -9 after the first checkpoint, edit color_a, --resume."""
    scene = scene_copy(tmp_path)
    out = tmp_path / "out"
    args = [sys.executable, RENDER, "--scene", str(scene), "--method", "halton", "--spp", "128", "--resolution",
            "128x128", "--filter", "gaussian", "--evaluator", "twin", "--quiet", "--out", str(out)]
    env = env_with(tmp_path, SAMPLING_LAB_CHECKPOINT_SECONDS="0.2")
    proc = subprocess.Popen(args, env=env)
    wait_for(out / "checkpoint.npz", proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    edit_colour(scene)
    done = subprocess.run([*args, "--resume"], capture_output=True, text=True, env=env)
    one_error_line(done, str(out / "checkpoint.npz"), "scene file's content changed", "rerun without --resume")
    assert not (out / "run.json").exists() and not (out / "image.exr").exists()
    # Starting over (no --resume) renders the edited scene.
    subprocess.run(args, check=True, env=env)
    record = json.loads((out / "run.json").read_text())
    from addon.core.scenes.scene_spec import content_hash

    assert record["identity"]["scene_hash"] == content_hash(str(scene))


def test_cycles_checkpoint_does_not_resume_under_the_twin(tmp_path):
    from addon.core.render.accumulator import Accumulator
    from addon.core.render.render_job import RenderSpec, run_identity, save_checkpoint
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    out = tmp_path / "out"
    out.mkdir()
    spec = RenderSpec(scene="edge", method="halton", spp=16, width=32, height=24).validate()
    identity = run_identity(spec, TwinEvaluator(load_scene("edge")))
    identity.update(evaluator="cycles", blender="5.3.0")  # what a Cycles run would have stored
    save_checkpoint(out / "checkpoint.npz", identity, Accumulator(24, 32), 4, {})
    done = subprocess.run([sys.executable, RENDER, "--scene", "edge", "--method", "halton", "--spp", "16",
                           "--resolution", "32x24", "--evaluator", "twin", "--out", str(out), "--resume", "--quiet"],
                          capture_output=True, text=True, env=env_with(tmp_path))
    one_error_line(done, "evaluator 'cycles' then, 'twin' now", "rerun without --resume")


def test_compare_refuses_a_stale_checkpoint_without_mentioning_resume(tmp_path):
    from addon.core.render.accumulator import Accumulator
    from addon.core.render.render_job import RenderSpec, run_identity, save_checkpoint
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    out = tmp_path / "cmp"
    folder = out / "halton_4"
    folder.mkdir(parents=True)
    stale = RenderSpec(scene="edge", method="halton", spp=4, width=32, height=24, seed=5).validate()
    save_checkpoint(folder / "checkpoint.npz", run_identity(stale, TwinEvaluator(load_scene("edge"))),
                    Accumulator(24, 32), 2, {})
    done = subprocess.run([sys.executable, COMPARE, "--scene", "edge", "--methods", "halton", "--spp", "4",
                           "--resolution", "32x24", "--evaluator", "twin", "--no-board", "--quiet", "--out", str(out)],
                          capture_output=True, text=True, env=env_with(tmp_path))
    line = one_error_line(done, "seed 5 then, 0 now", f"delete {folder / 'checkpoint.npz'}")
    assert "--resume" not in line


@pytest.mark.slow
def test_run_json_and_exr_header_carry_the_identity(tmp_path):
    from addon.core.render.exr_io import read_exr

    out = tmp_path / "r"
    subprocess.run([sys.executable, RENDER, "--scene", "edge", "--method", "sobol", "--spp", "4", "--resolution",
                    "16x12", "--filter", "mitchell", "--radius", "2", "--evaluator", "twin", "--quiet",
                    "--out", str(out)], check=True, env=env_with(tmp_path))
    record = json.loads((out / "run.json").read_text())
    identity = record["identity"]
    assert identity["spec"]["method"] == "sobol" and identity["spec"]["filter"] == "mitchell"
    assert identity["spec"]["radius"] == 2 and identity["evaluator"] == "twin" and len(identity["scene_hash"]) == 64
    _, header = read_exr(out / "image.exr")
    assert json.loads(header["sampling_lab_identity"]) == identity
    assert not (out / "checkpoint.npz").exists()


# --- 14.2 checkpoints on time, checked, bit-identical ---------------------------------------

class SlowTwin:
    """A twin whose passes take 20 ms each and that would batch 10 000 passes at once."""

    def __init__(self, spec):
        from addon.core.scenes.twins import TwinEvaluator

        self.inner = TwinEvaluator(spec)
        self.width, self.height, self.kind = spec.width, spec.height, "twin"
        self.timing = {}

    def passes_per_batch(self):
        return 10_000

    def render_passes(self, offsets, frame=None, subframe=0.0):
        time.sleep(0.02 * len(offsets))
        return self.inner.render_passes(offsets, frame, subframe)

    def render_shared(self, offset, frame=None, subframe=0.0):
        return self.inner.render_shared(offset, frame, subframe)


def test_checkpoints_fall_due_every_interval_whatever_the_batch_size(tmp_path, monkeypatch):
    import addon.core.render.render_job as rj
    from addon.core.scenes.scene_spec import load_scene

    spec = load_scene("edge")
    spec.resolution = (16, 12)
    monkeypatch.setenv("SAMPLING_LAB_CHECKPOINT_SECONDS", "0.3")
    saves = []
    real = rj.save_checkpoint

    def spy(path, identity, acc, next_pass, timing):
        saves.append((time.perf_counter(), next_pass))
        real(path, identity, acc, next_pass, timing)

    monkeypatch.setattr(rj, "save_checkpoint", spy)
    run = rj.RenderSpec(scene="edge", method="random", spp=100, width=16, height=12)
    t0 = time.perf_counter()
    rj.finish(rj.run_render(run, SlowTwin(spec), checkpoint=tmp_path / "c.npz"))
    times = [t0] + [t for t, _ in saves]
    gaps = np.diff(times)
    assert len(saves) >= 5 and saves[0][1] < 30  # on time, not once per 10 000-pass batch
    assert gaps[:-1].max() < 0.3 + 0.1, gaps  # at most the interval plus about one pass (and scheduling)
    assert [k for _, k in saves] == sorted(k for _, k in saves) and saves[-1][1] == 100


@pytest.mark.parametrize("damage", ["empty", "truncated", "bitflip", "garbage", "next_pass", "nan", "no_checksum"])
def test_corrupt_checkpoint_is_reported_by_path_and_never_trusted(tmp_path, damage):
    import zipfile

    from addon.core.render.render_job import CheckpointError, RenderSpec, finish, run_render
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene("edge")
    spec.resolution = (16, 12)
    ev = TwinEvaluator(spec)
    run = RenderSpec(scene="edge", method="random", spp=8, width=16, height=12)
    path = tmp_path / "checkpoint.npz"
    job = run_render(run, ev, checkpoint=path)
    next(job)
    job.close()  # a cancelled run keeps its passes (the UI's Esc)
    assert path.is_file()
    data = path.read_bytes()
    if damage == "empty":
        path.write_bytes(b"")
    elif damage == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "bitflip":
        blob = bytearray(data)
        with zipfile.ZipFile(path) as z:  # flip one bit inside the stored sums
            info = z.getinfo("sum.npy")
        blob[info.header_offset + 30 + len(info.filename) + 200] ^= 0x10
        path.write_bytes(bytes(blob))
    elif damage == "garbage":
        path.write_bytes(os.urandom(len(data)))
    else:
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        if damage == "next_pass":
            arrays["next_pass"] = np.int64(6)
        elif damage == "nan":
            arrays["sum"][0, 0, 0] = np.nan
        else:
            del arrays["checksum"]
        with open(path, "wb") as f:
            np.savez(f, **arrays)
    with pytest.raises(CheckpointError) as err:
        run_render(run, ev, checkpoint=path, resume=True)
    assert str(path) in str(err.value) and "\n" not in str(err.value)
    # Without resume the damaged file is simply replaced.
    finish(run_render(run, ev, checkpoint=path))


@pytest.mark.slow
def test_kill_at_any_moment_resumes_bit_identical(tmp_path):
    """SIGKILL at several moments after the first interval (twin, many small batches, mitchell 2 px):
    each resume loses at most the last interval and ends bit-identical to the uninterrupted run."""
    common = ["--scene", "edge", "--method", "sobol", "--spp", "256", "--resolution", "96x64", "--filter",
              "mitchell", "--radius", "2", "--evaluator", "twin", "--quiet"]
    env = env_with(tmp_path, SAMPLING_LAB_CHECKPOINT_SECONDS="0.25")
    full = tmp_path / "full"
    subprocess.run([sys.executable, RENDER, *common, "--out", str(full)], check=True, env=env)
    reference = exr_pixels(full / "image.exr")
    cut = tmp_path / "cut"
    for delay in (0.0, 0.3, 0.7):
        proc = subprocess.Popen([sys.executable, RENDER, *common, "--out", str(cut), "--resume"], env=env)
        wait_for(cut / "checkpoint.npz", proc)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if (cut / "run.json").exists():
            break
        with np.load(cut / "checkpoint.npz") as state:
            assert 0 < int(state["next_pass"]) <= 256
    subprocess.run([sys.executable, RENDER, *common, "--out", str(cut), "--resume"], check=True, env=env)
    assert np.array_equal(reference, exr_pixels(cut / "image.exr"))


@pytest.mark.blender
def test_cycles_kill_resume_bit_identical_through_pattern_and_texture_paths(tmp_path):
    """Through Cycles, mitchell 256 spp (the issue's case, at 64x64): the first checkpoint comes early,
    not at the end; resume is bit-identical in shift mode (pattern camera) and in independent jitter
    (texture path, fixed aligned batches of 16 passes at 128x128)."""
    env = env_with(tmp_path, SAMPLING_LAB_CHECKPOINT_SECONDS="0.5")
    for mode, spp, res in (("shift", "256", "64x64"), ("independent", "64", "128x128")):
        common = ["--scene", "checkerboard", "--method", "jitter", "--spp", spp, "--mode", mode,
                  "--resolution", res, "--filter", "mitchell", "--quiet"]
        full, cut = tmp_path / f"full_{mode}", tmp_path / f"cut_{mode}"
        subprocess.run([sys.executable, RENDER, *common, "--out", str(full)], check=True, env=env)
        proc = subprocess.Popen([sys.executable, RENDER, *common, "--out", str(cut)], env=env)
        wait_for(cut / "checkpoint.npz", proc, timeout=120)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert not (cut / "run.json").exists(), "the run finished before its first checkpoint"
        with np.load(cut / "checkpoint.npz") as state:
            assert 0 < int(state["next_pass"]) < int(spp)
        subprocess.run([sys.executable, RENDER, *common, "--out", str(cut), "--resume"], check=True, env=env)
        assert np.array_equal(exr_pixels(full / "image.exr"), exr_pixels(cut / "image.exr")), mode


@pytest.mark.slow
def test_ctrl_c_keeps_what_the_message_says(tmp_path):
    common = ["--scene", "edge", "--method", "sobol", "--spp", "512", "--resolution", "96x64", "--filter",
              "gaussian", "--evaluator", "twin", "--quiet"]
    env = env_with(tmp_path, SAMPLING_LAB_CHECKPOINT_SECONDS="0.2")
    out = tmp_path / "int"
    proc = subprocess.Popen([sys.executable, RENDER, *common, "--out", str(out)], env=env, stderr=subprocess.PIPE,
                            text=True)
    wait_for(out / "checkpoint.npz", proc)
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    import re

    m = re.search(r"passes 1-(\d+) of 512 are kept in (\S+); rerun with --resume to continue", lines[0])
    assert m, lines[0]
    with np.load(m.group(2)) as state:
        assert int(state["next_pass"]) == int(m.group(1))
    subprocess.run([sys.executable, RENDER, *common, "--out", str(out), "--resume"], check=True, env=env)
    full = tmp_path / "full"
    subprocess.run([sys.executable, RENDER, *common, "--out", str(full)], check=True, env=env)
    assert np.array_equal(exr_pixels(full / "image.exr"), exr_pixels(out / "image.exr"))
