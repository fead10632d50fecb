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


def test_the_pattern_panel_shows_the_frontier_measures(installed_addon, fresh_blender):
    """Add Sampling Pattern stores psa's effective Nyquist and oscillation, the t-value and the diaphony of the
    pattern beside its discrepancies (addon.core.measures.frontier, the same numbers analyze prints)."""
    import importlib
    import json

    from conftest import ADDON_MODULE, RecordingLayout

    from addon.core.measures.frontier import frontier_measures
    from addon.core.samplers.registry import generate

    bpy = fresh_blender
    s = bpy.context.scene.sampling_lab
    s.method, s.count, s.dim = "sobol_owen", 256, 2
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    obj = bpy.context.view_layer.objects.active
    stored = json.loads(obj["sampling_lab_measures"])
    want = frontier_measures(generate("sobol_owen", 256, dim=2, seed=s.seed))
    for key in ("effective_nyquist", "oscillation", "t_value", "diaphony"):
        assert stored[key] == pytest.approx(want[key], rel=1e-12), key
    assert stored["t_value"] == 0  # Owen-scrambled Sobol' is a (0, 8, 2)-net
    panels = importlib.import_module(f"{ADDON_MODULE}.blender.panels")
    drawn: list = []
    panels.draw_pattern(RecordingLayout(drawn), s, obj)
    assert any(str(d).startswith("effective Nyquist (psa): ") for d in drawn)
    assert any(str(d) == "t of the (t, m, 2)-net: 0" for d in drawn)


def test_a_live_pattern_in_the_disc(installed_addon, fresh_blender):
    """The pattern's Domain: the disc (Shirley & Chiu's concentric map, as generate(domain='disc') makes it), its
    measures said to be of the preimage in the square."""
    import json

    from addon.core.samplers.registry import generate

    bpy = fresh_blender
    s = bpy.context.scene.sampling_lab
    s.method, s.count, s.dim = "jitter", 64, 2
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    obj = bpy.context.view_layer.objects.active
    obj.sampling_lab_pattern.domain = "disc"
    co = np.zeros(64 * 3, np.float32)
    obj.data.attributes["position"].data.foreach_get("vector", co)
    xy = co.reshape(-1, 3)[:, :2]
    assert np.allclose(xy, generate("jitter", 64, dim=2, seed=s.seed, domain="disc"), atol=1e-6)
    assert (np.hypot(xy[:, 0] - 0.5, xy[:, 1] - 0.5) <= 0.5 + 1e-6).all()
    assert json.loads(obj["sampling_lab_measures"])["measured_on"] == "preimage in the square"
