"""Adaptive refinement and Whitted's recursive refinement."""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from addon.core.refine.adaptive import AdaptiveSpec, adaptive_render
from addon.core.refine.whitted import WhittedSpec, possible_samples, whitted_render
from addon.core.render.render_job import finish


class HorizontalEdge:
    """f = 1 above y = 0.2 (film y down), else 0: the lecture's Whitted figure in one pixel."""

    calls = 0

    def render_points(self, pix, off, frame=None):
        self.calls += len(pix)
        y = pix[:, 1] + off[:, 1]
        return np.repeat((y < 0.2).astype(float)[:, None], 3, axis=1)


def test_whitted_reproduces_the_lecture_count():
    ev = HorizontalEdge()
    result = finish(whitted_render(WhittedSpec(depth=2, threshold=0.5), ev, 1, 1))
    assert result.counts == [5, 5, 9]
    assert result.total == 19 == ev.calls  # each sample rendered once
    assert result.possible == 41
    assert result.sample_map.sum() == 19


def test_whitted_shares_corners_between_pixels_and_counts_possible():
    ev = HorizontalEdge()
    result = finish(whitted_render(WhittedSpec(depth=0, threshold=0.5), ev, 3, 2))
    assert result.counts == [(3 + 1) * (2 + 1) + 3 * 2]
    assert possible_samples(3, 2, 0) == 18 and possible_samples(1, 1, 2) == 41
    flat = finish(whitted_render(WhittedSpec(depth=3, threshold=0.5), type("C", (), {
        "render_points": lambda self, p, o, f=None: np.full((len(p), 3), 0.3)})(), 4, 4))
    assert flat.counts == [25 + 16] and np.allclose(flat.image, 0.3)  # nothing to refine


@pytest.mark.parametrize("depth, threshold, message", [(-1, 0.1, "depth"), (9, 0.1, "depth"), (2, -1.0, "threshold")])
def test_whitted_bad_input(depth, threshold, message):
    with pytest.raises(ValueError, match=message):
        finish(whitted_render(WhittedSpec(depth, threshold), HorizontalEdge(), 2, 2))


def twin(name, resolution=None):
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene(name)
    if resolution:
        spec.resolution = resolution
    return spec, TwinEvaluator(spec)


def test_adaptive_reuses_every_earlier_sample():
    spec, ev = twin("edge", (32, 24))
    phase1 = finish(adaptive_render(AdaptiveSpec(initial=3, budget=32 * 24 * 3, seed=4), ev, 32, 24))
    assert len(phase1.phases) == 1
    full = finish(adaptive_render(AdaptiveSpec(initial=3, budget=32 * 24 * 12, seed=4), ev, 32, 24))
    assert len(full.phases) > 1
    first, later = phase1.samples, full.samples
    keep = later.phase == 1
    assert np.array_equal(later.offsets[keep], first.offsets) and np.array_equal(later.values[keep], first.values)
    assert full.total_samples <= 32 * 24 * 12 and full.spp_map.max() > 3


@pytest.mark.slow
@pytest.mark.parametrize("scene", ["edge", "checkerboard"])
def test_adaptive_beats_uniform_jitter_at_equal_samples(scene):
    from addon.core.refine.adaptive import compare_with_uniform
    from addon.core.render.reference import reference_for
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene(scene)
    evaluator = TwinEvaluator(spec)
    result = compare_with_uniform(spec, evaluator, reference_for(spec, evaluator)[0], 16)
    assert result.adaptive_samples <= result.total_samples
    assert result.adaptive_rmse < result.uniform_jitter_rmse, result


@pytest.mark.parametrize("spec, message", [
    (AdaptiveSpec(initial=0), "initial"), (AdaptiveSpec(initial=6), "initial"),
    (AdaptiveSpec(budget=10), "budget: 10 is below phase 1"), (AdaptiveSpec(criteria={"colour": 1}), "criterion"),
])
def test_adaptive_bad_input(spec, message):
    _, ev = twin("edge", (8, 8))
    with pytest.raises(ValueError, match=message):
        finish(adaptive_render(spec, ev, 8, 8))


def two_objects_scene(bpy):
    """Two touching planes of the same colour, pass indices 1 and 2, seen from above."""
    from addon.blender.materials import emission_material
    from addon.blender.scene_builder import _camera
    from addon.core.scenes.scene_spec import CameraSpec, SceneSpec

    scene = bpy.data.scenes.new("two objects")
    scene.render.engine = "CYCLES"
    scene.render.resolution_x, scene.render.resolution_y = 24, 16
    scene.cycles.max_bounces = 0
    _camera(scene, SceneSpec("two", "two", "two", (24, 16), CameraSpec("ORTHO", (0.1, 0, 5), (0, 0, 0),
                                                                       ortho_scale=3.0)))
    mat, _, emission = emission_material("same colour")
    emission.inputs["Color"].default_value = (0.6, 0.5, 0.4, 1.0)
    for index, (x0, x1) in enumerate(((-3.0, 0.0), (0.0, 3.0)), start=1):
        mesh = bpy.data.meshes.new(f"half {index}")
        mesh.from_pydata([(x0, -3, 0), (x1, -3, 0), (x1, 3, 0), (x0, 3, 0)], [], [(0, 1, 2, 3)])
        mesh.materials.append(mat)
        obj = bpy.data.objects.new(f"half {index}", mesh)
        obj.pass_index = index
        scene.collection.objects.link(obj)
    scene.world = bpy.data.worlds.new("w")
    return scene


def test_object_id_refines_an_edge_that_contrast_cannot_see(fresh_blender):
    from addon.blender.evaluator import CyclesEvaluator

    scene = two_objects_scene(fresh_blender)
    with CyclesEvaluator(scene) as ev:
        contrast = finish(adaptive_render(AdaptiveSpec(initial=2, criteria={"contrast": 1.0}), ev, 24, 16))
        ids = finish(adaptive_render(AdaptiveSpec(initial=2, criteria={"object_id": 1.0}, max_spp=16), ev, 24, 16))
    assert len(contrast.phases) == 1 and contrast.spp_map.max() == 2  # equal colours: nothing seen
    refined_cols = np.flatnonzero(ids.spp_map.max(axis=0) > 2)
    # The boundary x = 0 falls in column 11 or 12 (camera at x = 0.1): only columns next to it refine.
    assert len(refined_cols) > 0 and set(refined_cols) <= {10, 11, 12, 13}
    assert (ids.spp_map[:, :8] == 2).all() and (ids.spp_map[:, 16:] == 2).all()


@pytest.mark.slow
def test_render_cli_adaptive_and_whitted(tmp_path):
    for method, extra in (("adaptive", ["--criterion", "contrast,gradient:0.5", "--budget", "20000"]),
                          ("whitted", ["--depth", "3", "--threshold", "0.2"])):
        out = tmp_path / method
        done = subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), "--scene", "edge", "--evaluator",
                               "twin", "--method", method, *extra, "--out", str(out), "--quiet"],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        for name in ("image.exr", "image.png", "spp_map.png", "run.json"):
            assert (out / name).is_file(), (method, name)
    assert (tmp_path / "adaptive" / "figure.png").is_file()
    stats = json.loads((tmp_path / "whitted" / "run.json").read_text())["stats"]
    assert stats["computed"] < stats["possible"]


def test_texture_signature_refines_cells_of_equal_colour(fresh_blender):
    """A checkerboard whose two colours are equal: contrast sees a flat image; the signature
    (the texture cell written to an AOV) still finds the cell boundaries."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene
    from addon.core.scenes.scene_spec import load_scene

    spec = load_scene("checkerboard")
    spec.resolution = (32, 24)
    spec.params = dict(spec.params, color_b=spec.params["color_a"], background=spec.params["color_a"])
    scene = build_scene(spec)
    with CyclesEvaluator(scene) as ev:
        pix = np.array([[16, 23], [16, 23]])
        _, ids = ev.render_points(pix, np.array([[0.1, 0.5], [0.9, 0.5]]), with_ids=True)
        flat = finish(adaptive_render(AdaptiveSpec(initial=2, criteria={"contrast": 1.0}), ev, 32, 24))
        sig = finish(adaptive_render(AdaptiveSpec(initial=2, criteria={"signature": 1.0}, max_spp=8,
                                              budget=32 * 24 * 6), ev, 32, 24))
    assert ids.shape == (2, 3)
    assert flat.spp_map.max() == 2  # one colour everywhere: nothing to refine
    ground = sig.spp_map[14:]  # rows below the horizon see the plane's cells
    assert sig.spp_map.max() > 2 and 0 < (ground > 2).mean() < 1
    assert (sig.spp_map[:6] == 2).all()  # the sky has no cells
