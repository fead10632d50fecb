"""The Cycles evaluator: samples land where asked, the paths agree, references and resume hold."""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import ROOT

from addon.core.render.accumulator import Accumulator
from addon.core.render.filters import FILTERS, weight_1d
from addon.core.scenes.scene_spec import CameraSpec, SceneSpec, camera_rays, load_scene

CAMERAS = {
    "persp_wide_shift": (CameraSpec("PERSP", (0.3, -0.2, 5.0), (8.0, -5.0, 20.0), 40.0, 36.0, 2.0, (0.07, -0.04)),
                         (48, 32)),
    "persp_tall": (CameraSpec("PERSP", (0.0, 0.0, 4.0), (0.0, 6.0, -10.0), 35.0, 36.0, 2.0, (0.0, 0.05)), (24, 40)),
    "ortho_shift": (CameraSpec("ORTHO", (0.2, 0.1, 3.0), (5.0, 3.0, 30.0), 50.0, 36.0, 3.0, (0.05, 0.02)), (40, 40)),
}


def position_scene(bpy, cam: CameraSpec, res):
    """A large plane at z = 0 whose emission is its world position (a smooth, exact probe)."""
    from addon.blender.materials import emission_material
    from addon.blender.scene_builder import _camera

    scene = bpy.data.scenes.new("probe")
    scene.render.engine = "CYCLES"
    scene.render.resolution_x, scene.render.resolution_y = res
    scene.render.resolution_percentage = 100
    scene.cycles.max_bounces = 0
    spec = SceneSpec("probe", "probe", "probe", res, cam)
    _camera(scene, spec)
    mesh = bpy.data.meshes.new("plane")
    e = 8.0  # small: float32 hit positions on a big triangle would limit the probe itself
    mesh.from_pydata([(-e, -e, 0), (e, -e, 0), (e, e, 0), (-e, e, 0)], [], [(0, 1, 2, 3)])
    mat, nt, emission = emission_material("position")
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    nt.links.new(geo.outputs["Position"], emission.inputs["Color"])
    mesh.materials.append(mat)
    scene.collection.objects.link(bpy.data.objects.new("plane", mesh))
    return scene, spec


def expected_hits(spec, x, y):
    origin, direction = camera_rays(spec, x, y)
    t = -origin[2] / direction[2]
    return np.stack([origin[0] + t * direction[0], origin[1] + t * direction[1]], axis=-1)


def pixel_size(spec):
    h, w = spec.height, spec.width
    c = expected_hits(spec, np.array([w / 2, w / 2 + 1.0]), np.array([h / 2, h / 2]))
    return float(np.linalg.norm(c[1] - c[0]))


@pytest.mark.parametrize("camera", list(CAMERAS))
def test_film_camera_zero_offsets_equal_builtin_camera(camera, fresh_blender):
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.pattern_camera import pinhole_camera_source

    scene, spec = position_scene(fresh_blender, *CAMERAS[camera])
    big = (2 * spec.width, 2 * spec.height)  # bench_render --decompose: the same frame at twice the pixels
    with CyclesEvaluator(scene) as ev:
        native = ev.render_native(1, "GAUSSIAN", 0.01)[..., :2]
        osl = ev.render_passes(np.full((2, spec.height, spec.width, 2), 0.5))[..., :2]
        shared = ev.render_shared((0.5, 0.5))[..., :2]
        native_big = ev.render_native(1, "GAUSSIAN", 0.01, size=big)[..., :2]
        pinhole = ev.render_camera(pinhole_camera_source(), *big, {"base_width": spec.width,
                                                                   "base_height": spec.height})[..., :2]
    px = pixel_size(spec)
    assert native_big.shape[:2] == pinhole.shape[:2] == big[::-1]
    assert np.abs(pinhole - native_big).max() / px < 2e-4  # the OSL pinhole is the scene camera's rays
    for k in range(2):
        assert np.abs(osl[k] - native).max() / px < 2e-4
    assert np.array_equal(shared, native)
    # And our numpy camera model (the twins') agrees with Blender's.
    rows, cols = np.indices((spec.height, spec.width))
    assert np.abs(expected_hits(spec, cols + 0.5, rows + 0.5) - native).max() / px < 2e-4


def test_requested_offsets_land_within_1e4_px(fresh_blender):
    from addon.blender.evaluator import CyclesEvaluator

    scene, spec = position_scene(fresh_blender, *CAMERAS["persp_wide_shift"])
    off = np.random.default_rng(0).random((3, spec.height, spec.width, 2))
    with CyclesEvaluator(scene) as ev:
        got = ev.render_passes(off)[..., :2]
        shared = [ev.render_shared(off[k, 0, 0])[..., :2] for k in range(3)]
    rows, cols = np.indices((spec.height, spec.width))
    px = pixel_size(spec)
    for k in range(3):
        want = expected_hits(spec, cols + off[k, ..., 0], rows + off[k, ..., 1])
        assert np.abs(got[k] - want).max() / px < 1e-4
        want_shared = expected_hits(spec, cols + off[k, 0, 0, 0], rows + off[k, 0, 0, 1])
        assert np.abs(shared[k] - want_shared).max() / px < 1e-4


@pytest.mark.parametrize("method, mode", [("best_candidate", "shift"), ("best_candidate", "rotate_shift"),
                                          ("best_candidate", "shared"), ("random", "independent")])
def test_pattern_camera_lands_where_numpy_says(method, mode, fresh_blender):
    """The pattern camera recomputes table point, hash shift and symmetry in the shader; the
    accumulator's numpy positions must agree with where the rays really went."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.core.samplers.decorrelation import PixelPattern

    scene, spec = position_scene(fresh_blender, *CAMERAS["persp_wide_shift"])
    pattern = PixelPattern(method, 12, spec.height, spec.width, mode=mode, seed=5)
    with CyclesEvaluator(scene) as ev:
        got = ev.render_pattern(pattern, 2, 9)[..., :2]
    off = pattern.passes(2, 9)
    rows, cols = np.indices((spec.height, spec.width))
    px = pixel_size(spec)
    for k in range(7):
        want = expected_hits(spec, cols + off[k, ..., 0], rows + off[k, ..., 1])
        assert np.abs(got[k] - want).max() / px < 1e-4, k
    if mode != "shared":
        assert np.ptp(off[0, ..., 0]) > 0.9  # really different in every pixel
    if mode == "independent":
        assert not np.array_equal(off[0], off[1])  # and in every pass


def test_jittered_256spp_box_agrees_with_native_box_reference(fresh_blender):
    """Threshold: RMSE < 0.02. A pixel's std at 256 random spp is at most 0.85/2/16 = 0.027
    (jitter is far below), the 1024-spp native reference adds <= 0.013; a systematic
    half-pixel or filter error gives RMSE > 0.05 on this scene."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene
    from addon.core.render.render_job import RenderSpec, finish, run_render

    spec = load_scene("checkerboard")
    spec.resolution = (48, 32)
    scene = build_scene(spec)
    run = RenderSpec(scene="checkerboard", method="jitter", spp=256, mode="shift", width=48, height=32)
    with CyclesEvaluator(scene) as ev:
        ours = finish(run_render(run, ev)).image
        reference = ev.render_native(1024, "BOX")[..., :3]
        one_spp = ev.render_native(1, "GAUSSIAN", 0.01)[..., :3]
    rmse = math.sqrt(np.mean((ours - reference) ** 2))
    assert rmse < 0.02, rmse
    assert math.sqrt(np.mean((one_spp - reference) ** 2)) > 0.05  # the alias is real and measurable


def test_every_filter_integrates_to_one_and_keeps_constants():
    """The normalization (quad inside filters.py) checked by an independent rule: a midpoint sum on a million
    cells whose edges include -r, 0 and r (exact for box and tent, ~1e-11 for the smooth ones)."""
    rng = np.random.default_rng(2)
    cells = 1_000_000
    for name, f in FILTERS.items():
        for r in (f.default_radius, 1.25 * f.default_radius):
            h = 2 * r / cells
            total = float(weight_1d(name, r, -r + h * (np.arange(cells) + 0.5)).sum() * h)
            assert abs(total - 1.0) < 1e-9, (name, r, total)
    assert weight_1d("box", 0.5, np.array(0.0)) == pytest.approx(1.0)  # closed forms: 1 / (2r), 1 / r
    assert weight_1d("tent", 2.0, np.array(0.0)) == pytest.approx(0.5)
    for name, f in FILTERS.items():
        r = f.default_radius
        acc = Accumulator(9, 7, 3, name)
        for _ in range(4):
            acc.add_pass(rng.random((9, 7, 2)), np.full((9, 7, 3), 0.37))
        img, stats = acc.image()
        assert np.allclose(img, 0.37, atol=1e-12) and stats["empty_pixels"] == 0, name


def test_negative_lobe_filters_at_one_spp_stay_finite_and_bounded():
    rng = np.random.default_rng(3)
    for name in ("mitchell", "lanczos"):
        acc = Accumulator(16, 16, 3, name)
        for _ in range(2):
            acc.add_pass(rng.random((16, 16, 2)), rng.random((16, 16, 3)))
        img, stats = acc.image()
        assert np.isfinite(img).all()
        from addon.core.render.accumulator import CANCELLATION

        assert np.abs(img).max() <= 1.0 / CANCELLATION  # the rule's guarantee: |I| <= max|f| / CANCELLATION
        # Force cancellation: a sample exactly at a zero crossing-heavy spot falls back to |h| weights.
        acc2 = Accumulator(1, 3, 1, name)
        offsets = np.zeros((1, 3, 2)) + 0.5
        offsets[0, 1] = (0.999, 0.999)
        acc2.add_pass(offsets, np.ones((1, 3, 1)))
        img2, _ = acc2.image()
        assert np.isfinite(img2).all() and np.allclose(img2, 1.0)


def test_nonfinite_pass_values_are_counted_not_spread():
    acc = Accumulator(8, 8, 3, "gaussian")
    vals = np.full((8, 8, 3), 0.5)
    vals[3, 3] = np.nan
    vals[4, 4] = np.inf
    acc.add_pass(np.full((8, 8, 2), 0.5), vals)
    img, stats = acc.image()
    assert stats["nonfinite_samples"] == 2 and np.isfinite(img).all() and np.allclose(img, 0.5)


def test_4096_pass_accumulation_is_exact_to_1e12():
    rng = np.random.default_rng(4)
    acc = Accumulator(2, 2, 1, "box")
    vals = rng.random((4096, 2, 2, 1))
    for k in range(4096):
        acc.add_pass(np.full((2, 2, 2), 0.5), vals[k])
    img, _ = acc.image()
    from fractions import Fraction

    exact = float(sum(Fraction(float(v)) for v in vals[:, 0, 0, 0]) / 4096)
    assert abs(img[0, 0, 0] - exact) < 1e-12


@pytest.mark.blender
def test_killed_render_resumes_bit_identical(tmp_path):
    import OpenEXR

    script = str(ROOT / "scripts" / "render.py")
    common = ["--scene", "checkerboard", "--method", "random", "--spp", "400", "--mode", "shared",
              "--resolution", "32x24", "--quiet"]
    env = dict(os.environ, SAMPLING_LAB_CHECKPOINT_SECONDS="0")
    full, cut = tmp_path / "full", tmp_path / "cut"
    subprocess.run([sys.executable, script, *common, "--out", str(full)], check=True, env=env)
    proc = subprocess.Popen([sys.executable, script, *common, "--out", str(cut)], env=env)
    deadline = time.time() + 120
    while not (cut / "checkpoint.npz").exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (cut / "run.json").exists(), "the run finished before it could be killed"
    with np.load(cut / "checkpoint.npz") as state:
        assert 0 < int(state["next_pass"]) < 48
    subprocess.run([sys.executable, script, *common, "--out", str(cut), "--resume"], check=True, env=env)
    a = OpenEXR.File(str(full / "image.exr")).channels()["RGB"].pixels
    b = OpenEXR.File(str(cut / "image.exr")).channels()["RGB"].pixels
    assert np.array_equal(a, b)
