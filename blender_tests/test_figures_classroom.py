"""Classroom motion: videos (MP4 through Blender's own FFmpeg output, GIF) and live preset scenes."""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

pytestmark = pytest.mark.blender  # every classroom test renders through Blender (Cycles, its FFmpeg)


def _mp4_frames(path):
    """(frames, (width, height)) of a video as Blender's own FFmpeg reads it back."""
    import bpy

    clip = bpy.data.movieclips.load(str(path))
    try:
        return clip.frame_duration, tuple(clip.size)
    finally:
        bpy.data.movieclips.remove(clip)


def _labels_readable(record):
    """Every label of the figure and of the video frames >= 2 % of the 16:9 frame each fits (the layout
    the preset recorded), and inside the picture."""
    for kind, text in record["text"].items():
        assert text["label_size"] >= 0.02 * max(text["height"], text["width"] * 9 / 16), kind
        assert text["labels"] and all(lab["size"] == text["label_size"] for lab in text["labels"]), kind
        assert all(lab["x"] + lab["width"] <= text["width"] for lab in text["labels"]), kind


def test_bpy_module_has_ffmpeg():
    """Measured, not assumed: the bpy module builds in use (4.5, 5.x) have FFmpeg, so MP4s come from
    Blender's own output; without it write_videos writes the GIF only (next test)."""
    import bpy

    assert bpy.app.build_options.codec_ffmpeg


def test_wagon_wheel_video_mp4_and_gif(tmp_path):
    from PIL import Image

    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "classroom.py"), "wagon_wheel", "--small",
                           "--out", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "wagon_wheel.json").read_text())
    assert record["files"] == ["wagon_wheel.mp4", "wagon_wheel.gif"] and record["figure"] == "wagon_wheel.png"
    assert record["caption"] and record["seconds"] > 0
    assert set(record["text"]) == {"figure", "video"}
    _labels_readable(record)
    # 16 time samples per frame are much closer to the motion-blurred truth than one.
    assert record["errors"]["16 time samples"] < 0.5 * record["errors"]["1 time sample"]
    gif = Image.open(tmp_path / "wagon_wheel.gif")
    assert gif.n_frames == 6 and abs(gif.info["duration"] - 1000 / 24) <= 5  # GIF keeps centiseconds
    frames = []
    for i in range(gif.n_frames):
        gif.seek(i)
        frames.append(np.asarray(gif.convert("RGB"), np.int16))
    assert all(np.abs(a - b).max() > 0 for a, b in zip(frames, frames[1:]))  # it moves
    n, size = _mp4_frames(tmp_path / "wagon_wheel.mp4")  # the MP4 holds the clip 3 times (it loops anywhere)
    assert record["loop_frames"] == 6 and n == 3 * 6 and size == gif.size and size[0] % 2 == 0 and size[1] % 2 == 0


def test_mitchell_incremental_video_holds_at_the_lecture_counts(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "classroom.py"), "mitchell_incremental",
                           "--small", "--out", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from PIL import Image

    gif = Image.open(tmp_path / "mitchell_incremental.gif")
    n, _ = _mp4_frames(tmp_path / "mitchell_incremental.mp4")
    loop = json.loads((tmp_path / "mitchell_incremental.json").read_text())["loop_frames"]
    assert loop >= 3 * 8 and n == 3 * loop  # each of 10, 40, 160 held for 8 frames; the MP4 holds 3 loops
    total = 0
    for i in range(gif.n_frames):  # Pillow folds a held frame into one with the summed duration
        gif.seek(i)
        total += gif.info["duration"]
    assert abs(total - loop * 125) <= 10 * gif.n_frames  # centiseconds per GIF frame
    assert (tmp_path / "mitchell_incremental.blend").is_file()
    record = json.loads((tmp_path / "mitchell_incremental.json").read_text())
    _labels_readable(record)  # the legend of the order colours is there, in the figure and the video
    for kind in ("figure", "video"):
        # (the video's colours run to the last of its 160 samples in every frame: one colour scale)
        assert {"first", "last sample" if kind == "figure" else "last sample (160)"} <= {
            lab["text"] for lab in record["text"][kind]["labels"]}


def test_without_ffmpeg_only_the_gif_is_written(tmp_path, monkeypatch):
    from addon.blender import video

    monkeypatch.setattr(video, "ffmpeg_available", lambda: False)
    frames = [np.full((9, 11, 3), v, np.uint8) for v in (0, 128, 255)]
    files = video.write_videos(frames, tmp_path, "clip", 8)
    assert [f.name for f in files] == ["clip.gif"] and not (tmp_path / "clip.mp4").exists()
    with pytest.raises(RuntimeError, match="no FFmpeg"):
        video.write_mp4(frames, tmp_path / "clip.mp4", 8)


def test_every_preset_opens_as_a_live_scene(installed_addon, fresh_blender):
    bpy = fresh_blender
    import importlib

    presets = importlib.import_module(f"{installed_addon.__name__}.core.figures.classroom").PRESETS
    for name, preset in presets.items():
        assert bpy.ops.sampling.classroom_open(preset=name) == {"FINISHED"}, name
        scene = bpy.data.scenes[f"SamplingLab {name}"]
        assert scene.camera is not None and scene["sampling_lab_preset"] == name
        if preset.live:
            s = scene.sampling_lab
            assert (s.scene_name, s.method, s.spp, s.mode) == (preset.live["scene"], preset.live["method"],
                                                                preset.live["spp"], preset.live["mode"]), name
        else:
            assert any(o.type == "POINTCLOUD" for o in scene.objects), name
    wheel = bpy.data.scenes["SamplingLab wagon_wheel"]
    assert (wheel.frame_start, wheel.frame_end, wheel.render.fps) == (1, 24, 24)  # one loop (WHEEL_LOOP)
    # Scrub: the wheel's rotation follows the timeline.
    spokes = next(o for o in wheel.objects if o.animation_data and o.animation_data.drivers)
    wheel.frame_set(10)
    z10 = spokes.rotation_euler.z
    wheel.frame_set(11)
    assert spokes.rotation_euler.z - z10 == pytest.approx(23 * np.pi / 96, abs=1e-4)  # 23/24 of a spoke spacing
    assert {sc.name for sc in bpy.data.scenes} == {"Scene", *(f"SamplingLab {n}" for n in presets)}
    with pytest.raises(TypeError):  # not an enum item: Blender refuses it at the door
        bpy.ops.sampling.classroom_open(preset="nope")


def test_classroom_operator_writes_the_videos(installed_addon, fresh_blender, tmp_path):
    bpy = fresh_blender
    bpy.context.scene.sampling_lab.output_dir = str(tmp_path)
    assert bpy.ops.sampling.classroom(preset="mitchell_incremental") == {"FINISHED"}
    out = tmp_path / "classroom"
    assert {p.name for p in out.iterdir()} >= {"mitchell_incremental.png", "mitchell_incremental.mp4",
                                                "mitchell_incremental.gif", "mitchell_incremental.json"}


# --- seamless motion (issue 21): measured on rendered frames --------------------------------------------------

def spoke_angle(image: np.ndarray, spec) -> float:
    """The wheel's angle modulo the spoke spacing, from the phase of the image's spokes-th angular harmonic
    over the ring between hub and rim (pixel centres in world units; counter-clockwise positive)."""
    p = spec.params
    h, w = image.shape[:2]
    scale = spec.camera.ortho_scale / max(w, h)
    rows, cols = np.indices((h, w))
    x, y = (cols + 0.5 - w / 2) * scale, (h / 2 - rows - 0.5) * scale
    r = np.hypot(x, y)
    ring = (r > 1.5 * p["hub"]) & (r < 0.9 * p["radius"])
    value = image[..., :3].mean(axis=2)[ring]
    harmonic = np.sum((value - value.mean()) * np.exp(-1j * p["spokes"] * np.arctan2(y, x)[ring]))
    return -np.angle(harmonic) / p["spokes"]


def test_wagon_wheel_loop_has_no_seam():
    """The wagon wheel's frames, as the preset renders them (1 time sample, full size): every step between
    consecutive frames, and the step from the last frame back to the first (the video's loop), is the same
    apparent step, -1/24 of the spoke spacing (it was +0.050 rad a frame and -0.373 rad at the seam)."""
    from addon.blender.classroom import frame_renders
    from addon.core.figures.classroom import PRESETS
    from addon.core.scenes.scene_spec import load_scene

    preset, spec = PRESETS["wagon_wheel"], load_scene("wagon_wheel")
    angles = [spoke_angle(images["1 time sample"], spec)
              for _, images, _ in frame_renders(preset, small=False, labels=["1 time sample"])]
    period = 2 * np.pi / spec.params["spokes"]
    steps = (np.diff(angles + angles[:1]) + period / 2) % period - period / 2  # the last step wraps to frame 1
    assert len(steps) == len(preset.frames) == 24
    assert np.abs(steps - (-period / 24)).max() < 0.003, steps


def test_flicker_one_spp_row_hits_the_small_objects_in_some_frames_only():
    """At 1 spp each small square (0.35 px) is in the image in some of the 48 frames and absent in others."""
    from addon.blender.classroom import frame_renders
    from addon.core.figures.classroom import PRESETS
    from addon.core.scenes.scene_spec import load_scene

    preset, spec = PRESETS["flicker"], load_scene("small_objects")
    background = np.asarray(spec.params["background"])
    frames = [(f, images["1 spp"]) for f, images, _ in frame_renders(preset, small=False, labels=["1 spp"])]
    assert [f for f, _ in frames] == list(range(1, 49))
    scale = max(spec.width, spec.height) / spec.camera.ortho_scale
    for cx, cy, w, h, vx, vy in spec.params["rectangles"]:
        if max(w, h) * scale > 1:
            continue  # the thin lines
        row = int(spec.height / 2 - cy * scale)
        cols = slice(int(spec.width / 2 + cx * scale) - 2, int(spec.width / 2 + (cx + 48 * vx) * scale) + 3)
        lit = [float(np.abs(image[row, cols, :3] - background).max()) > 0.1 for _, image in frames]
        assert 0 < sum(lit) < len(lit), (cx, cy, sum(lit))


def test_flicker_video_plays_forward_and_back(tmp_path):
    """The flicker objects move in straight lines, so the video is made to loop exactly: frames 1..6 (--small),
    then 5..2, then the loop to 1: every step, the loop's too, is one frame's step (no jump back)."""
    from PIL import Image

    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "classroom.py"), "flicker", "--small",
                           "--out", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    gif = Image.open(tmp_path / "flicker.gif")
    frames = []
    for i in range(gif.n_frames):
        gif.seek(i)
        frames.append(np.asarray(gif.convert("RGB"), np.int16))
    assert len(frames) == 10 and _mp4_frames(tmp_path / "flicker.mp4")[0] == 3 * 10  # the MP4: 3 loops
    order = [0, 1, 2, 3, 4, 5, 4, 3, 2, 1]  # which rendered frame each video frame shows
    for i, k in enumerate(order):
        assert np.array_equal(frames[i], frames[k]), (i, k)
    assert all(np.abs(a - b).max() > 0 for a, b in zip(frames, frames[1:] + frames[:1]))  # it moves, loop too


def _on_a_terminal(cmd: list[str]) -> tuple[bytes, int]:
    """Run cmd with stderr on a pseudo-terminal of 24 x 120 (tqdm draws nothing on a 0-column one)."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave, env=env)
    os.close(slave)
    shown = b""
    while True:
        if select.select([master], [], [], 0.5)[0]:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the terminal closed with the process
                break
            if not chunk:
                break
            shown += chunk
        elif proc.poll() is not None:
            break
    os.close(master)
    return shown, proc.wait(timeout=300)


def test_every_preset_reports_its_steps(tmp_path):
    """run_preset calls progress(done, total) after each step up to Preset.steps; the script shows a bar."""
    from addon.blender.classroom import run_preset
    from addon.core.figures.classroom import KINDS, PRESETS
    from addon.core.render.run_folder import LOCK_NAME

    assert {p.kind for p in PRESETS.values()} == set(KINDS)
    assert PRESETS["wagon_wheel"].steps(False) == 24 and PRESETS["jaggies"].steps(True) == 3
    for name in ("jaggies", "points_halton"):
        seen = []
        run_preset(name, tmp_path, small=True, progress=lambda done, total: seen.append((done, total)))
        total = PRESETS[name].steps(True)
        assert seen == [(k, total) for k in range(1, total + 1)], (name, seen)
    shown, code = _on_a_terminal([sys.executable, str(ROOT / "scripts" / "classroom.py"), "jaggies", "--small",
                                  "--out", str(tmp_path / "tty")])
    assert code == 0, shown
    assert b"jaggies" in shown and b"3/3" in shown, shown  # the bar, its steps and ETA
    assert not (tmp_path / "tty" / LOCK_NAME).exists()
