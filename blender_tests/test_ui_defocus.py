"""UI: Render with Pattern on the defocus scene samples its thin lens (one lens position a pass), as the CLI does."""

import json

import numpy as np


def test_render_with_pattern_on_a_lens_scene_samples_the_lens(installed_addon, fresh_blender, tmp_path):
    bpy, out = fresh_blender, tmp_path
    from addon.core.render.exr_io import read_exr
    from addon.core.render.render_job import RenderSpec, finish, run_render
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    bpy.ops.sampling.add_alias_scene(scene_name="defocus")
    scene = [sc for sc in bpy.data.scenes if sc.get("sampling_lab_scene") == "defocus"][-1]
    scene.render.resolution_x, scene.render.resolution_y = 24, 16
    settings = scene.sampling_lab
    settings.output_dir, settings.method, settings.spp, settings.seed = str(out), "jitter", 16, 3
    with bpy.context.temp_override(scene=scene):
        assert bpy.ops.sampling.render() == {"FINISHED"}
    folder = next(p for p in out.iterdir() if (p / "run.json").is_file())
    run = json.loads((folder / "run.json").read_text())
    assert run["stats"]["lens"]["domain"] == "disc"
    image = read_exr(folder / "image.exr")[0][..., :3]
    spec = load_scene("defocus")
    spec.resolution = (24, 16)
    with TwinEvaluator(spec) as ev:
        twin = finish(run_render(RenderSpec(scene="defocus", method="jitter", spp=16, width=24, height=16, seed=3),
                                 ev)).image
    # The same lens positions through Cycles and the twin: near the horizon a grazing lens ray may land a sample on
    # the other side of a checker edge (test_scenes_defocus.py allows 5e-3 px there), so a pixel may differ by one
    # sample of 16; without the lens most pixels off the focus plane differ.
    diff = np.abs(image - twin).max(axis=-1)
    assert np.mean(diff > 1e-4) < 0.02 and diff.max() <= 1 / 16 + 1e-6
