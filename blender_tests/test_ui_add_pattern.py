"""UI: Add Sampling Pattern makes a point cloud object."""



def test_add_pattern_operator_makes_point_cloud(installed_addon, fresh_blender):
    bpy = fresh_blender
    scene = bpy.context.scene
    s = scene.sampling_lab
    s.method, s.count = "halton", 256
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    obj = next(o for o in scene.objects if o.type == "POINTCLOUD")
    assert len(obj.data.points) == 256
    for attr in ("index", "level", "stratum"):
        assert attr in obj.data.attributes
    s.method, s.count = "jitter", 15  # not a square: an ERROR report (bpy.ops turns it into RuntimeError)
    import pytest

    with pytest.raises(RuntimeError, match=r"n: jitter in 2-D needs n = K\^2"):
        bpy.ops.sampling.add_pattern()
