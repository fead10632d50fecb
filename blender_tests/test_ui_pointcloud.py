"""Pattern point clouds: attributes, a real Cycles render, in-place updates."""

import numpy as np

from addon.core.samplers.registry import generate


def test_point_cloud_attributes_render_and_update(installed_addon, fresh_blender, tmp_path):
    bpy = fresh_blender
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.pointcloud import pattern_object, update_pattern_object

    scene = bpy.context.scene
    pts = generate("best_candidate", 200, seed=1)
    obj = pattern_object(pts, "pattern", scene=scene)
    assert obj.type == "POINTCLOUD" and len(obj.data.points) == 200
    for name in ("index", "level", "stratum", "radius"):
        assert name in obj.data.attributes
    index = np.zeros(200, np.int32)
    obj.data.attributes["index"].data.foreach_get("value", index)
    assert np.array_equal(index, np.arange(200))
    positions = np.zeros(600, np.float32)
    obj.data.attributes["position"].data.foreach_get("vector", positions)
    assert np.allclose(positions.reshape(-1, 3)[:, :2], pts, atol=1e-6)

    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    cam.data.type, cam.data.ortho_scale = "ORTHO", 1.2
    cam.location = (0.5, 0.5, 3.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.engine = "CYCLES"
    scene.render.resolution_x = scene.render.resolution_y = 64
    scene.world = bpy.data.worlds.new("black")
    from addon.blender.compat import node_tree

    node_tree(scene.world).nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    with CyclesEvaluator(scene) as ev:
        image = ev.render_native(4, "BOX")
    lit = (image.max(axis=2) > 0.05).mean()
    assert 0.02 < lit < 0.9  # points are really rendered (as spheres), not empty, not everything

    update_pattern_object(obj, generate("halton", 200))  # same count: positions in place
    obj.data.attributes["position"].data.foreach_get("vector", positions)
    assert np.allclose(positions.reshape(-1, 3)[:, :2], generate("halton", 200), atol=1e-6)
    same = obj.name
    update_pattern_object(obj, generate("random", 50, seed=3))
    assert obj.name == same and len(obj.data.points) == 50 and obj.data.materials
    assert not [c for c in bpy.data.pointclouds if c.users == 0]
