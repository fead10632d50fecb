"""The alias scenes: Cycles and the analytic twins agree, exact integrals, temporal alias."""

import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from addon.core.render.render_job import RenderSpec, finish, run_render
from addon.core.scenes.kinds import SCENE_KINDS
from addon.core.scenes.scene_spec import load_scene, scene_names
from addon.core.scenes.twins import TwinEvaluator

# Per-scene value tolerance: every scene is flat colour regions (exact up to float32 colour
# rounding, 1e-6) except the zone plate, whose cos(k r^2) Cycles evaluates in float32 with a
# phase up to ~230 rad: ~3e-5 measured, 1e-4 allowed.
VALUE_TOLERANCE = {"zone_plate": 1e-4}
EDGE_PX = 1e-4  # a sample that differs must sit within this many pixels of a colour edge
ALL_SCENES = ["checkerboard", "defocus", "edge", "fence", "moire", "small_objects", "wagon_wheel", "zone_plate"]


def test_every_scene_file_is_listed():
    assert scene_names() == sorted(ALL_SCENES)


@pytest.mark.parametrize("name", ALL_SCENES)
def test_cycles_matches_twin_at_10k_random_positions(name, fresh_blender):
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene

    spec = load_scene(name)
    scene = build_scene(spec)
    rng = np.random.default_rng(1)
    n = 10_000
    pix = np.stack([rng.integers(0, spec.width, n), rng.integers(0, spec.height, n)], axis=1)
    off = rng.random((n, 2))
    moving = spec.frame_range[1] > spec.frame_range[0]
    frame, sub = (7, 0.3) if moving else (spec.frame, 0.0)
    with CyclesEvaluator(scene) as ev:
        cyc = ev.render_points(pix, off, frame, sub)[:, :3]
    twin = TwinEvaluator(spec)
    ref = twin.render_points(pix, off, frame, sub)
    tol = VALUE_TOLERANCE.get(name, 1e-6)
    bad = np.flatnonzero(np.abs(cyc - ref).max(axis=1) > tol)
    assert len(bad) < n * 0.01, len(bad)
    for i in bad:
        near = [twin.render_points(pix[i:i + 1], off[i:i + 1] + d, frame, sub)[0]
                for d in ((EDGE_PX, 0), (-EDGE_PX, 0), (0, EDGE_PX), (0, -EDGE_PX))]
        assert any(np.abs(v - cyc[i]).max() <= tol for v in near), (i, pix[i], off[i], cyc[i], ref[i])
    if moving:  # the same positions at another time differ: the motion is really rendered
        later = twin.render_points(pix, off, frame + 3, 0.0)
        assert np.abs(later - ref).max() > 0.1


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(k for k, v in SCENE_KINDS.items() if v.box_integral is not None))
def test_jitter_1024_converges_to_exact_box_integral_and_1spp_aliases(name):
    """Threshold RMSE < 0.005: 32x32 jitter leaves a pixel error of about
    contrast * sqrt(K/6) / K^2 ~ 0.002 on an edge pixel (K = 32), far less in flat ones."""
    spec = load_scene(name)
    twin = TwinEvaluator(spec)
    exact = twin.box_integral()
    run = RenderSpec(scene=name, method="jitter", spp=1024, mode="shift", width=spec.width, height=spec.height)
    estimate = finish(run_render(run, twin)).image
    assert math.sqrt(np.mean((estimate - exact) ** 2)) < 0.005
    one = finish(run_render(RenderSpec(scene=name, method="regular", spp=1, mode="shared",
                                       width=spec.width, height=spec.height), twin)).image
    assert math.sqrt(np.mean((one - exact) ** 2)) > 0.05


def test_edge_box_integral_is_exact_on_a_constructed_case():
    spec = load_scene("edge")
    spec.params = dict(spec.params, line_offsets=[], edge_angle_deg=90.0, edge_point=[0.0, 0.0])
    exact = TwinEvaluator(spec).box_integral()
    # A vertical edge at x = 0 splits the middle column of pixels exactly in half (96 px wide).
    col = spec.width // 2
    dark, light = np.array(spec.params["dark"]), np.array(spec.params["light"])
    assert np.allclose(exact[:, : col], dark) and np.allclose(exact[:, col:], light)
    spec.params["edge_point"] = [2.0 / 96.0, 0.0]  # half a pixel to the right
    half = TwinEvaluator(spec).box_integral()
    assert np.allclose(half[:, col], (dark + light) / 2)


def ring_profile(image, spec, radius_fraction=0.7, samples=720):
    """Image values around a circle of the wheel (nearest pixel), one value per angle."""
    angles = np.arange(samples) * 2 * np.pi / samples
    r = spec.params["radius"] * radius_fraction
    m = max(spec.width, spec.height)
    scale = m / spec.camera.ortho_scale
    cols = np.clip((spec.width / 2 + r * np.cos(angles) * scale).astype(int), 0, spec.width - 1)
    rows = np.clip((spec.height / 2 - r * np.sin(angles) * scale).astype(int), 0, spec.height - 1)
    return image[rows, cols].mean(axis=1)


def apparent_step(profile_a, profile_b, spokes):
    """Rotation (radians, counter-clockwise positive) that best maps profile a onto b, taken as
    the smallest one modulo the spoke spacing (what the eye sees)."""
    n = len(profile_a)
    corr = np.fft.ifft(np.fft.fft(profile_b - profile_b.mean()) * np.conj(np.fft.fft(profile_a - profile_a.mean())))
    shift = int(np.argmax(corr.real))
    if shift > n // 2:
        shift -= n
    period = 2 * np.pi / spokes
    return (shift * 2 * np.pi / n + period / 2) % period - period / 2


def test_wagon_wheel_turns_backwards_at_one_time_sample_and_blurs_at_16():
    spec = load_scene("wagon_wheel")
    twin = TwinEvaluator(spec)
    spokes = spec.params["spokes"]
    true_step = spec.params["radians_per_frame"]
    expected = (true_step + np.pi / spokes) % (2 * np.pi / spokes) - np.pi / spokes  # aliased step
    assert expected < 0 < true_step

    def frame_image(frame, time_samples, spp=16):
        run = RenderSpec(scene="wagon_wheel", method="jitter", spp=spp, mode="shift", width=spec.width,
                         height=spec.height, frame=frame, time_samples=time_samples)
        return finish(run_render(run, twin)).image

    sharp = [ring_profile(frame_image(f, 1), spec) for f in (10, 11, 12)]
    steps = [apparent_step(a, b, spokes) for a, b in zip(sharp, sharp[1:])]
    for step in steps:
        assert step == pytest.approx(expected, abs=0.02)  # seems to turn slowly backwards
    # 16 time samples across the frame: the spokes smear over almost one spoke spacing.
    blurred = ring_profile(frame_image(10, 16, spp=64), spec)
    assert blurred.std() < 0.2 * sharp[0].std()


def test_build_twice_identical_and_no_stray_datablocks(fresh_blender):
    from addon.blender.scene_builder import build_scene

    bpy = fresh_blender

    def snapshot(scene):
        objects = sorted(scene.objects, key=lambda o: o.name)
        verts = [np.array([v.co[:] for v in o.data.vertices]) for o in objects if o.type == "MESH"]
        return ([o.type for o in objects], [v.shape for v in verts], np.concatenate(verts).tobytes(),
                [len(m.node_tree.nodes) for o in objects if o.type == "MESH" for m in o.data.materials])

    for name in ALL_SCENES:
        before = {k: len(getattr(bpy.data, k)) for k in ("meshes", "materials", "objects", "cameras", "worlds")}
        a = build_scene(name)
        b = build_scene(name)
        assert snapshot(a) == snapshot(b), name
        for kind in ("meshes", "materials", "cameras", "worlds", "objects"):
            orphans = [d.name for d in getattr(bpy.data, kind) if d.users == 0]
            assert orphans == [], (name, kind, orphans)
        after = {k: len(getattr(bpy.data, k)) for k in before}
        assert after["cameras"] - before["cameras"] == 2 and after["worlds"] - before["worlds"] == 2


@pytest.mark.blender
def test_scene_script_saves_a_blend(tmp_path):
    out = tmp_path / "fence.blend"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "scene.py"), "fence", "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert out.stat().st_size > 10_000
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "scene.py"), "nope", "--out", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "scene: unknown 'nope'" in bad.stderr


def test_every_classroom_preset_writes_its_png(tmp_path, installed_addon):
    """All presets at the small size (the --list of scripts/classroom.py is the same registry)."""
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "classroom.py"), "--list"], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    import json

    names = [p["name"] for p in json.loads(done.stdout)]
    assert {"checkerboard", "jaggies", "moire", "fence", "flicker", "wagon_wheel", "mitchell_incremental"} <= set(names)
    assert {f"points_{m}" for m in ("regular", "random", "jitter", "semijitter", "nrooks", "hammersley", "halton",
                                    "lp", "poisson", "best_candidate")} <= set(names)
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "classroom.py"), "all", "--small", "--out",
                           str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from PIL import Image

    for name in names:
        png = tmp_path / f"{name}.png"
        assert png.is_file(), name
        pixels = np.asarray(Image.open(png).convert("RGB"))
        assert pixels.std() > 5, name  # not blank
    assert (tmp_path / "mitchell_incremental.blend").is_file()
