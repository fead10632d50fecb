"""Render: the zsobol mode through Cycles equals the twin evaluator's image."""

import numpy as np


def test_zsobol_through_cycles_equals_the_twin(fresh_blender):
    """zsobol positions are not computed in the pattern camera: they go through the texture camera,
    and land where the twin evaluates them."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene
    from addon.core.render.render_job import RenderSpec, finish, run_render
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene("edge")
    spec.resolution = (24, 16)
    run = RenderSpec(scene="edge", method="sobol_owen", spp=16, mode="zsobol", width=24, height=16, seed=2)
    with TwinEvaluator(spec) as ev:
        twin = finish(run_render(run, ev)).image
    with CyclesEvaluator(build_scene(spec)) as ev:
        cycles = finish(run_render(run, ev)).image
    assert np.abs(cycles - twin).max() < 0.02
