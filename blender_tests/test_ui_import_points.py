"""Your own points in the UI: Import Points makes a pattern object of a .npy or .csv (the loader render, compare,
study and analyze use), and refuses a bad file in one line naming its first bad line. Through the installed zip."""

import numpy as np
import pytest


def test_import_points_makes_a_pattern_object_and_refuses_a_bad_file(installed_addon, fresh_blender, tmp_path):
    bpy = fresh_blender
    points = np.random.default_rng(2).random((37, 2))
    np.save(tmp_path / "mine.npy", points)
    assert bpy.ops.sampling.import_points(filepath=str(tmp_path / "mine.npy")) == {"FINISHED"}
    obj = bpy.context.view_layer.objects.active
    assert obj.name.startswith("Points mine") and len(obj.data.points) == 37
    co = np.zeros(37 * 3, np.float32)
    obj.data.attributes["position"].data.foreach_get("vector", co)
    assert np.allclose(co.reshape(-1, 3)[:, :2], points, atol=1e-6)
    assert obj["sampling_lab_points_file"] == str(tmp_path / "mine.npy")
    assert len(obj["sampling_lab_points_sha256"]) == 64
    (tmp_path / "bad.csv").write_text("x,y\n0.1,0.2\n0.3,nope\n")
    before = len(bpy.data.objects)
    with pytest.raises(RuntimeError, match=r"line 3: 'nope' is not a number"):
        bpy.ops.sampling.import_points(filepath=str(tmp_path / "bad.csv"))
    assert len(bpy.data.objects) == before  # nothing made
