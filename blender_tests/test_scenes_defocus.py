"""Scenes: defocus, the checkerboard through a thin lens. The twin's colour of a (film position, lens position)
against a brute-force ray/plane reference written from the thin-lens definition; renders draw one lens position per pass
from the row's pattern in the disc, and each pixel is the mean of its samples' brute-force colours; the reference
converges; the door refuses --domain disc for a scene without a lens, square for a lens scene and adaptive on it;
Cycles' film camera with a lens position agrees with the twin, sample by sample and in a tiny render."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation


def _spec():
    from addon.core.scenes.scene_spec import load_scene

    return load_scene("defocus")


def _brute_force_colour(spec, x: float, y: float, lens) -> np.ndarray:
    """One sample from the definitions: Blender's perspective camera (sensor fit AUTO: the larger side spans
    sensor_width at distance lens; film y down), its XYZ Euler rotation (scipy, extrinsic xyz), a thin lens of radius
    aperture in the camera's right/up plane, the ray from the lens point through the pinhole ray's point at
    focus_distance along the view axis, its hit with the ground z = 0 and the checkerboard's parity rule."""
    cam, p = spec.camera, spec.params
    w, h = spec.width, spec.height
    m = max(w, h)
    half = cam.sensor_width / (2 * cam.lens)
    u = (2 * x / m - w / m + 2 * cam.shift[0]) * half
    v = (h / m - 2 * y / m + 2 * cam.shift[1]) * half
    rot = Rotation.from_euler("xyz", cam.rotation_deg, degrees=True).as_matrix()
    right, up, forward = rot[:, 0], rot[:, 1], -rot[:, 2]
    centre = np.asarray(cam.location, dtype=float)
    pinhole = rot @ np.array([u, v, -1.0])
    focus = centre + pinhole * (p["focus_distance"] / float(pinhole @ forward))
    lu, lv = 2 * (lens[0] - 0.5), 2 * (lens[1] - 0.5)
    start = centre + p["aperture"] * (lu * right + lv * up)
    d = focus - start
    if d[2] >= 0:
        return np.asarray(p["background"], dtype=float)
    hit = start + d * (-start[2] / d[2])
    if max(abs(hit[0]), abs(hit[1])) > p["extent"]:
        return np.asarray(p["background"], dtype=float)
    parity = (math.floor(hit[0] / p["square"]) + math.floor(hit[1] / p["square"])) % 2
    return np.asarray(p["color_b"] if parity else p["color_a"], dtype=float)


@settings(max_examples=60, deadline=None)
@given(st.floats(0, 95.999), st.floats(0, 63.999), st.floats(0, 1), st.floats(0, 2 * math.pi))
def test_twin_colour_against_brute_force_thin_lens(x, y, r, angle):
    from addon.core.scenes.twins import defocus

    spec = _spec()
    lens = (0.5 + 0.5 * math.sqrt(r) * math.cos(angle), 0.5 + 0.5 * math.sqrt(r) * math.sin(angle))
    want = _brute_force_colour(spec, x, y, lens)
    got = defocus(spec, np.array([x]), np.array([y]), 1.0, lens=np.array(lens))[0]
    if not np.allclose(got, want, atol=1e-12):  # only on a checker edge, where float rounding may pick either side
        near = [_brute_force_colour(spec, x + dx, y + dy, lens) for dx, dy in ((1e-7, 0), (-1e-7, 0), (0, 1e-7),
                                                                                (0, -1e-7))]
        assert any(np.allclose(got, c, atol=1e-12) for c in near), (x, y, lens, got, want)


def test_lens_centre_is_the_pinhole_checkerboard_and_the_lens_blurs():
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import checkerboard, defocus

    spec = _spec()
    rng = np.random.default_rng(4)
    x, y = rng.uniform(0, 96, 5000), rng.uniform(0, 64, 5000)
    board = checkerboard(load_scene("checkerboard"), x, y, 1.0)
    assert np.array_equal(defocus(spec, x, y, 1.0, lens=np.array([0.5, 0.5])), board)
    assert np.array_equal(defocus(spec, x, y, 1.0), board)
    edge = defocus(spec, x, y, 1.0, lens=np.array([0.5, 1.0]))  # the lens's top edge: a shifted view
    assert (np.abs(edge - board).max(axis=1) > 0.5).mean() > 0.02


def _render(spp: int, seed: int = 0, method: str = "jitter", width: int = 24, height: int = 16):
    from addon.core.render.render_job import RenderSpec, finish, run_render
    from addon.core.scenes.twins import TwinEvaluator

    spec = RenderSpec(scene="defocus", method=method, spp=spp, mode="shift", seed=seed, width=width, height=height)
    twin_spec = _spec()
    twin_spec.resolution = (width, height)
    return spec, finish(run_render(spec, TwinEvaluator(twin_spec)))


def test_render_pairs_one_disc_lens_position_per_pass_and_records_it():
    """Each box-filtered pixel is the mean over passes of the brute-force colour of (its film position in pass k, the
    k-th lens position): the lens positions are the row's pattern in the disc, permuted, one per pass."""
    from addon.core.render.render_job import lens_positions, pattern_for
    from addon.core.samplers.domain import inside_disc

    spec, result = _render(16, seed=3)
    assert "one lens position per pass" in result.stats["lens"]["positions"]
    assert result.stats["lens"]["domain"] == "disc"
    lens = lens_positions(spec)
    assert lens.shape == (16, 2) and inside_disc(lens, 1e-12).all()
    offsets = pattern_for(spec).passes(0, 16)
    scaled = _spec()
    scaled.resolution = (24, 16)
    for row, col in [(0, 0), (5, 7), (11, 20), (15, 23)]:
        want = np.mean([_brute_force_colour(scaled, col + offsets[k, row, col, 0], row + offsets[k, row, col, 1],
                                            lens[k]) for k in range(16)], axis=0)
        assert np.allclose(result.image[row, col], want, atol=1e-9), (row, col)
    _, again = _render(16, seed=3)
    assert np.array_equal(again.image, result.image)  # same seed, same bits
    _, other = _render(16, seed=4)
    assert not np.array_equal(other.image, result.image)


@pytest.mark.slow
def test_defocus_reference_converges():
    """reference_for on the twin: a jitter render at 4096 passes (4096 disc lens positions); more passes come
    closer to it."""
    from addon.core.render.reference import reference_for
    from addon.core.scenes.twins import TwinEvaluator

    spec = _spec()
    spec.resolution = (24, 16)
    ref, how = reference_for(spec, TwinEvaluator(spec))
    assert how["kind"] == "twin_jitter" and ref.shape == (16, 24, 3)
    errors = {spp: float(np.sqrt(np.mean((_render(spp, seed=1)[1].image - ref) ** 2))) for spp in (4, 64, 1024)}
    assert errors[4] > errors[64] > errors[1024]


def _lab(*args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), *args], capture_output=True,
                          text=True)


@pytest.mark.parametrize("args, words", [
    (("--scene", "checkerboard", "--domain", "disc"), "--domain: scene checkerboard has no lens"),
    (("--scene", "defocus", "--domain", "square"), "--domain: scene defocus has a thin lens"),
    (("--scene", "defocus", "--method", "adaptive"), "adaptive samples through a pinhole"),
])
def test_the_door_refuses_the_disc_without_a_lens(tmp_path, args, words):
    done = _lab(*args, "--evaluator", "twin", "--out", str(tmp_path / "out"))
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and words in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


def test_render_domain_disc_on_the_twin(tmp_path):
    import json

    done = _lab("--scene", "defocus", "--domain", "disc", "--method", "poisson", "--spp", "8", "--resolution",
                "24x16", "--evaluator", "twin", "--out", str(tmp_path / "out"), "--quiet")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    record = json.loads((tmp_path / "out" / "run.json").read_text())
    assert record["stats"]["lens"]["domain"] == "disc"


@pytest.mark.blender
def test_cycles_thin_lens_matches_the_twin_at_random_positions(fresh_blender):
    """The OSL film camera with a lens position against the twin: 4 lens positions x 2500 random film positions;
    fewer than 1 % differ, each within 5e-3 px of a checker edge: near the horizon a lens ray meets the ground at
    grazing incidence hundreds of units away (one such sample hit at (746, 2529)), where Cycles' float32 ray from the
    lens point moves the hit across a square (the pinhole's test holds 1e-4 px: there both sides share the film
    ray)."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import scratch_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = _spec()
    rng = np.random.default_rng(2)
    twin = TwinEvaluator(spec)
    with scratch_scene(spec) as scene, CyclesEvaluator(scene) as ev:
        for lens in [(0.5, 0.5), (0.5, 1.0), (0.1, 0.3), (0.86, 0.75)]:
            lens = np.array(lens)
            pix = np.stack([rng.integers(0, spec.width, 2500), rng.integers(0, spec.height, 2500)], axis=1)
            off = rng.random((2500, 2))
            cyc = ev.render_points(pix, off, lens=lens)[:, :3]
            want = twin.values(pix[:, 0] + off[:, 0], pix[:, 1] + off[:, 1], 1.0, lens)
            bad = np.flatnonzero(np.abs(cyc - want).max(axis=1) > 1e-6)
            assert len(bad) < 25, (lens, len(bad))
            for i in bad:
                near = [twin.values(pix[i:i + 1, 0] + off[i:i + 1, 0] + dx, pix[i:i + 1, 1] + off[i:i + 1, 1] + dy,
                                    1.0, lens)[0] for dx, dy in ((5e-3, 0), (-5e-3, 0), (0, 5e-3), (0, -5e-3))]
                assert any(np.abs(v - cyc[i]).max() <= 1e-6 for v in near), (lens, pix[i], off[i], cyc[i], want[i])


@pytest.mark.blender
@pytest.mark.slow
def test_a_tiny_cycles_defocus_render_agrees_with_the_twin(tmp_path):
    """./scripts/lab render --scene defocus --domain disc at 24x16, 16 spp, through Cycles and the twin: the same
    lens positions a pass, the images equal but where a sample falls on a checker edge (one sample of 16)."""
    from addon.core.render.exr_io import read_exr

    images = {}
    for evaluator in ("twin", "cycles"):
        done = _lab("--scene", "defocus", "--domain", "disc", "--method", "jitter", "--spp", "16", "--resolution",
                    "24x16", "--seed", "2", "--evaluator", evaluator, "--out", str(tmp_path / evaluator), "--quiet")
        assert done.returncode == 0, done.stderr
        images[evaluator] = read_exr(tmp_path / evaluator / "image.exr")[0][..., :3]
    d = np.abs(images["cycles"] - images["twin"]).max(axis=2)
    assert (d > 1e-4).mean() < 0.03 and d.max() <= 0.86 / 16 + 1e-4, ((d > 1e-4).mean(), d.max())


@pytest.mark.blender
@pytest.mark.slow
def test_cycles_own_depth_of_field_agrees_with_the_twin_reference(fresh_blender):
    """The builder gives the scene camera the same thin lens (f-stop = focal length / (2 aperture), round, focused at
    focus_distance), so Cycles' own BOX render, the Cycles reference, estimates the twin's reference, not the pinhole
    checkerboard's."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import scratch_scene
    from addon.core.render.reference import reference_for
    from addon.core.scenes.twins import TwinEvaluator, checkerboard

    spec = _spec()
    spec.resolution = (48, 32)
    ref, _ = reference_for(spec, TwinEvaluator(spec))
    with scratch_scene(spec) as scene, CyclesEvaluator(scene) as ev:
        native = ev.render_native(1024, "BOX", 1.0, seed=3)[..., :3]
        with pytest.raises(ValueError, match="cycles_identity renders through a pinhole"):
            ev.render_native(4, camera="identity")
    rows, cols = np.indices((32, 48))
    rng = np.random.default_rng(0)
    pinhole = np.mean([checkerboard(spec, cols + rng.random(cols.shape), rows + rng.random(rows.shape), 1.0)
                       for _ in range(256)], axis=0)
    rmse = float(np.sqrt(np.mean((native - ref) ** 2)))
    assert rmse < 0.012 and rmse < 0.3 * float(np.sqrt(np.mean((pinhole - ref) ** 2))), rmse
