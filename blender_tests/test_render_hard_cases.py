"""Render: numerical hard cases, each with its stated expected behaviour (listed in the README): huge values in a
pass, 1x1 images and extreme aspect ratios through Cycles, EXR half-float overflow, corner samples by one rule."""

import numpy as np

from addon.core.render.accumulator import Accumulator
from addon.core.render.exr_io import HALF_MAX, read_exr, write_exr


def test_huge_values_in_a_pass_stay_local():
    acc = Accumulator(6, 6, 3, "tent")
    vals = np.full((6, 6, 3), 0.5)
    vals[0, 0] = 1e30
    acc.add_pass(np.full((6, 6, 2), 0.5), vals)
    img, stats = acc.image()
    assert np.isfinite(img).all() and stats["nonfinite_samples"] == 0
    assert np.allclose(img[3:, 3:], 0.5)  # beyond the tent's reach nothing changes


def test_one_by_one_image_and_extreme_aspect_ratios_through_cycles(fresh_blender):
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene
    from addon.core.render.render_job import RenderSpec, finish, run_render
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    for res in ((1, 1), (200, 2), (2, 200)):
        spec = load_scene("zone_plate")
        spec.resolution = res
        scene = build_scene(spec)
        twin = TwinEvaluator(spec)
        for mode in ("shared", "shift"):
            run = RenderSpec(scene="zone_plate", method="halton", spp=4, mode=mode, width=res[0], height=res[1])
            with CyclesEvaluator(scene) as ev:
                ours = finish(run_render(run, ev)).image
            ref = finish(run_render(run, twin)).image
            assert ours.shape == (res[1], res[0], 3)
            assert np.abs(ours - ref).max() < 1e-4, (res, mode)


def test_exr_half_float_overflow_is_clamped_and_counted(tmp_path):
    data = np.ones((4, 4, 3))
    data[0, 0] = 1e6
    data[1, 1] = -7e4
    info = write_exr(tmp_path / "half.exr", data, half=True)
    assert info["clamped"] == 6
    back, _ = read_exr(tmp_path / "half.exr")
    assert np.isfinite(back).all() and back.max() == HALF_MAX and back.min() == -HALF_MAX


def test_corner_sample_counts_by_one_rule_for_every_box_radius():
    """A sample on a pixel corner (offset 0, 0) counts for the pixels with -r <= x < r: for a box
    of radius r with 2r integer that is (2r)^2 pixels, for r = 0.5, 1 and 1.5 alike."""
    for radius in (0.5, 1.0, 1.5, 2.0):
        acc = Accumulator(9, 9, 1, "box", radius)
        values = np.zeros((9, 9, 1))
        values[4, 4] = 1.0
        acc.add_pass(np.zeros((9, 9, 2)), values)
        assert np.count_nonzero(acc.sum[..., 0]) == int(2 * radius) ** 2, radius
