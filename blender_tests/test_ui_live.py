"""Blender as the lab bench (issue 28): live pattern objects, F9, undo, settings that follow, the modal
classroom preset, the spectrum inside Blender, results in view, the pattern gallery. Through the installed zip."""

import importlib
import json

import numpy as np
import pytest


@pytest.fixture
def lab(installed_addon, fresh_blender, tmp_path):
    bpy = fresh_blender
    bpy.context.scene.sampling_lab.output_dir = str(tmp_path)
    return bpy, bpy.context.scene.sampling_lab, tmp_path


def _module(installed_addon, name):
    return importlib.import_module(f"{installed_addon.__name__}.{name}")


def _positions(obj):
    co = np.zeros(len(obj.data.points) * 3, np.float32)
    obj.data.attributes["position"].data.foreach_get("vector", co)
    return co.reshape(-1, 3)


def _pattern(bpy, s, **settings):
    for key, value in settings.items():
        setattr(s, key, value)
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    return bpy.context.view_layer.objects.active


def test_editing_a_pattern_object_regenerates_it_in_place(lab):
    """Every setting of obj.sampling_lab_pattern (method, count, dim, seed, a method parameter, projection)
    regenerates the same object's points, as the registry makes them: no new object."""
    from addon.core.samplers.registry import generate

    bpy, s, _ = lab
    obj = _pattern(bpy, s, method="halton", count=64)
    g = obj.sampling_lab_pattern
    assert g.live and (g.method, g.count) == ("halton", 64)
    objects = set(bpy.data.objects)
    g.count = 100
    assert len(obj.data.points) == 100
    np.testing.assert_array_equal(_positions(obj)[:, :2], generate("halton", 100).astype(np.float32))
    g.method = "sobol"
    g.seed = 5
    np.testing.assert_array_equal(_positions(obj)[:, :2], generate("sobol", 100, seed=5).astype(np.float32))
    g.params.sobol.randomize = "owen"
    np.testing.assert_array_equal(_positions(obj)[:, :2],
                                  generate("sobol", 100, seed=5, randomize="owen").astype(np.float32))
    g.dim = 4
    g.projection = (3, 1)
    g.project = True
    np.testing.assert_array_equal(_positions(obj)[:, :2],
                                  generate("sobol", 100, dim=4, seed=5, randomize="owen")[:, [3, 1]].astype(np.float32))
    assert set(bpy.data.objects) == objects and bpy.data.objects[obj.name] == obj
    stored = json.loads(obj["sampling_lab_measures"])  # small: measured live, of the 4-D set as generated
    assert stored["dim"] == 4


def test_a_slow_method_above_its_live_size_is_refused_with_a_message(lab, installed_addon):
    """Best candidate searches: an edit above its live size leaves the points as they were and says why (the
    limit from the registry's properties); Regenerate Pattern computes it on demand; a count the method does
    not allow is refused the same way, naming the rule."""
    bpy, s, _ = lab
    live = _module(installed_addon, "blender.live")
    registry = _module(installed_addon, "core.samplers.registry")
    limit = live.live_limit(registry.METHODS["best_candidate"], {})
    assert limit is not None and live.live_limit(registry.METHODS["halton"], {}) is None
    obj = _pattern(bpy, s, method="best_candidate", count=64, seed=7)
    g = obj.sampling_lab_pattern
    before = _positions(obj)
    from types import SimpleNamespace

    from conftest import RecordingLayout

    drawn: list = []
    _module(installed_addon, "blender.panels").VIEW3D_PT_sampling_pattern.draw(
        SimpleNamespace(layout=RecordingLayout(drawn)), bpy.context)
    assert f"Best candidate (Mitchell): live up to {limit} points (slow per point)" in drawn  # said before an edit
    g.count = limit + 1
    assert len(obj.data.points) == 64 and np.array_equal(_positions(obj), before)
    assert f"live up to {limit} points" in g.status and "Regenerate Pattern" in g.status
    g.count = 80  # back under the limit: applied, the message gone
    assert len(obj.data.points) == 80 and g.status == ""
    g.method = "jitter"  # 80 is no square: refused, named
    assert len(obj.data.points) == 80 and g.status.startswith("n: jitter in 2-D needs n = K^2")
    g.count = 81
    assert len(obj.data.points) == 81 and g.status == ""
    with bpy.context.temp_override(active_object=obj):
        g.live = False
        g.method, g.count = "korobov", 4096  # searched a: above its live size
        g.live = True
        assert bpy.ops.sampling.regenerate_pattern() == {"FINISHED"}
    assert len(obj.data.points) == 4096 and g.status == ""


def test_the_overlay_follows_the_pattern_and_the_panel_edits_the_active_object(lab, installed_addon):
    """The overlay is a child of its pattern, rebuilt with it (one at a time); the Pattern panel draws the
    active pattern object's own settings, its status and discrepancies."""
    from types import SimpleNamespace

    from conftest import RecordingLayout

    bpy, s, _ = lab
    obj = _pattern(bpy, s, method="sobol_owen", count=64, overlay="INTERVALS")
    g = obj.sampling_lab_pattern
    first = g.overlay_object
    assert first is not None and first.parent == obj and len(first.data.polygons) == 64
    g.count = 256
    boxes = g.overlay_object
    assert boxes.parent == obj and len(boxes.data.polygons) == 256
    assert [o for o in bpy.data.objects if o.type == "MESH"] == [boxes]
    assert len([m for m in bpy.data.materials if m.name.endswith("boxes")]) == 1  # the old ones went with them
    counts = np.zeros(256, np.int32)
    boxes.data.attributes["count"].data.foreach_get("value", counts)
    assert (counts == 1).all()
    g.overlay = "NONE"
    assert g.overlay_object is None and not [o for o in bpy.data.objects if o.type == "MESH"]
    panels = _module(installed_addon, "blender.panels")
    drawn: list = []
    s.method = "random"  # the scene's settings (the next Add) differ from the object's
    panels.VIEW3D_PT_sampling_pattern.draw(SimpleNamespace(layout=RecordingLayout(drawn)), bpy.context)
    assert f"{obj.name} (live)" in drawn and "spectrum" in drawn and "shuffle" in drawn  # sobol_owen's parameter
    assert "sampling.regenerate_pattern" in drawn and f"{obj.name} (2-D): discrepancies" in drawn
    g.count = 99  # sobol_owen allows any n
    g.method = "jitter"  # 99 is no square: refused; the panel says why
    drawn.clear()
    panels.VIEW3D_PT_sampling_pattern.draw(SimpleNamespace(layout=RecordingLayout(drawn)), bpy.context)
    assert "n: jitter in 2-D needs n = K^2 (e.g. 81, 100, 121), got 99" in drawn
    assert len(obj.data.points) == 99


def test_add_pattern_has_its_own_properties_for_adjust_last_operation(lab):
    """F9: Add Sampling Pattern's own properties are the pattern settings (the method's parameters too),
    initialised from the scene's when invoked; run again with one changed (what Adjust Last Operation does)
    it makes that pattern, the rest as before."""
    from addon.core.samplers.registry import generate

    bpy, s, _ = lab
    rna = bpy.ops.sampling.add_pattern.get_rna_type().properties
    assert {"method", "count", "dim", "seed", "params", "project", "projection", "overlay"} <= set(rna.keys())
    s.method, s.count, s.seed = "halton", 100, 3
    s.params.halton.scramble = True
    assert bpy.ops.sampling.add_pattern("INVOKE_DEFAULT") == {"FINISHED"}
    first = bpy.context.view_layer.objects.active
    g = first.sampling_lab_pattern
    assert (g.method, g.count, g.seed, g.params.halton.scramble) == ("halton", 100, 3, True)
    np.testing.assert_array_equal(_positions(first)[:, :2],
                                  generate("halton", 100, seed=3, scramble=True).astype(np.float32))
    # Adjust Last Operation: the same call with the count changed
    # (the method's parameters come from the scene's settings: Blender 4.5 takes no nested dict for a pointer)
    assert bpy.ops.sampling.add_pattern(method="halton", count=50, seed=3) == {"FINISHED"}
    second = bpy.context.view_layer.objects.active
    g2 = second.sampling_lab_pattern
    assert second != first and (g2.count, g2.seed, g2.params.halton.scramble) == (50, 3, True)
    np.testing.assert_array_equal(_positions(second)[:, :2],
                                  generate("halton", 50, seed=3, scramble=True).astype(np.float32))
    g2.method, g2.count = "sobol", 32  # an edit of the pattern: the scene remembers it, the next Add starts there
    g2.params.sobol.randomize = "owen"
    assert (s.method, s.count, s.seed, s.params.sobol.randomize) == ("sobol", 32, 3, "owen")
    assert bpy.ops.sampling.add_pattern("INVOKE_DEFAULT") == {"FINISHED"}
    g4 = bpy.context.view_layer.objects.active.sampling_lab_pattern
    assert (g4.method, g4.count, g4.seed, g4.params.sobol.randomize) == ("sobol", 32, 3, "owen")
    s.seed = 9  # a script's call with some settings: the scene's for the others
    assert bpy.ops.sampling.add_pattern(method="jitter", count=49) == {"FINISHED"}
    g3 = bpy.context.view_layer.objects.active.sampling_lab_pattern
    assert (g3.method, g3.count, g3.seed) == ("jitter", 49, 9)


def test_every_operator_that_changes_data_can_be_undone(installed_addon):
    import bpy

    operators = _module(installed_addon, "blender.operators")
    read_only = {"sampling.export_board"}  # writes files (board.png, board.blend), no Blender data
    for cls in operators.classes:
        if cls.bl_idname not in read_only:
            assert "UNDO" in getattr(bpy.types, cls.__name__).bl_options, cls.bl_idname


def _render(bpy, scene):
    with bpy.context.temp_override(scene=scene):
        return bpy.ops.sampling.render()


def test_scenes_the_add_on_creates_take_the_current_settings(lab):
    """The issue's steps: Output, halton, 4 spp, then Add Alias Scene (edge), then Render with Pattern in the new
    scene: the run is halton at 4 spp in Output, and the report says where; Open Classroom Scene keeps Output
    and puts the preset's own settings on top."""
    bpy, s, out = lab
    s.method, s.spp, s.seed = "halton", 4, 2
    s.params.halton.scramble = True
    start = bpy.context.scene
    assert bpy.ops.sampling.add_alias_scene(scene_name="edge") == {"FINISHED"}
    edge = next(sc for sc in bpy.data.scenes if sc.get("sampling_lab_scene") == "edge")
    e = edge.sampling_lab
    assert (e.output_dir, e.method, e.spp, e.seed, e.params.halton.scramble) == (str(out), "halton", 4, 2, True)
    edge.render.resolution_x, edge.render.resolution_y = 24, 16
    assert _render(bpy, edge) == {"FINISHED"}
    (run,) = out.glob("SamplingLab_edge_halton_*")
    spec = json.loads((run / "run.json").read_text())["identity"]["spec"]
    assert (spec["method"], spec["spp"], spec["seed"]) == ("halton", 4, 2)
    with bpy.context.temp_override(scene=start):
        assert bpy.ops.sampling.classroom_open(preset="wagon_wheel") == {"FINISHED"}
    wheel = bpy.data.scenes["SamplingLab wagon_wheel"]
    w = wheel.sampling_lab
    assert (w.output_dir, w.method, w.spp) == (str(out), "jitter", 16)


def test_output_defaults_to_the_preference_never_the_extension_folder(lab, installed_addon, tmp_path_factory):
    """An empty Output: the add-on preference's folder; neither set: the system's temporary folder, not the
    extension's user folder. The render's report names the folder."""
    import tempfile
    from pathlib import Path

    import bpy
    from conftest import ADDON_MODULE

    _, s, _ = lab
    properties = _module(installed_addon, "blender.properties")
    prefs = bpy.context.preferences.addons[ADDON_MODULE].preferences
    s.output_dir = ""
    assert properties.output_dir(s) == Path(tempfile.gettempdir()) / "sampling_lab"
    extension_folder = Path(bpy.utils.extension_path_user(ADDON_MODULE, create=False))
    chosen = tmp_path_factory.mktemp("preferred")
    prefs.output_dir = str(chosen)
    try:
        assert properties.output_dir(s) == chosen
        assert bpy.ops.sampling.add_alias_scene(scene_name="edge") == {"FINISHED"}
        edge = next(sc for sc in bpy.data.scenes if sc.get("sampling_lab_scene") == "edge")
        edge.render.resolution_x, edge.render.resolution_y = 24, 16
        edge.sampling_lab.method, edge.sampling_lab.spp = "random", 1
        assert _render(bpy, edge) == {"FINISHED"}
        assert (chosen / "SamplingLab_edge_random_shift_1spp_seed0" / "run.json").is_file()
        assert not extension_folder.exists() or not any(extension_folder.rglob("run.json"))
    finally:
        prefs.output_dir = ""


def test_live_scenes_are_set_up_as_the_figure_was(lab):
    """Modest Cycles samples (the preset's spp, not 4096), time samples the render reads, the wheel's one loop."""
    bpy, s, out = lab
    assert bpy.ops.sampling.classroom_open(preset="flicker") == {"FINISHED"}
    flicker = bpy.data.scenes["SamplingLab flicker"]
    assert flicker.cycles.samples == 1 and (flicker.frame_start, flicker.frame_end) == (1, 48)
    assert bpy.ops.sampling.classroom_open(preset="points_halton") == {"FINISHED"}
    points = bpy.data.scenes["SamplingLab points_halton"]
    assert points.cycles.samples <= 16
    cloud = next(o for o in points.objects if o.type == "POINTCLOUD")
    assert cloud.sampling_lab_pattern.live and cloud.sampling_lab_pattern.method == "halton"
    assert bpy.ops.sampling.classroom_open(preset="wagon_wheel") == {"FINISHED"}
    wheel = bpy.data.scenes["SamplingLab wagon_wheel"]
    assert (wheel.frame_start, wheel.frame_end) == (1, 24) and wheel.cycles.samples == 16
    wheel.render.resolution_x = wheel.render.resolution_y = 8
    w = wheel.sampling_lab
    w.spp, w.time_samples = 1, 4  # the panel's Time Samples: kept as the scene's sampling_lab_time_samples
    assert wheel["sampling_lab_time_samples"] == 4
    assert _render(bpy, wheel) == {"FINISHED"}
    (run,) = out.glob("SamplingLab_wagon_wheel_*")
    record = json.loads((run / "run.json").read_text())
    assert record["identity"]["spec"]["time_samples"] == 4


def test_classroom_preset_runs_as_a_job_and_a_cancel_leaves_nothing(lab, installed_addon):
    """Classroom Preset is the one job runner's: its steps are progress items (the modal operator's bar); closing
    the job between steps (Esc) leaves nothing in Output and no scratch scene; run to the end, the figure, its
    .json and the image (preset, method, spp, RMSE per variant) are in place."""
    bpy, s, out = lab
    operators = _module(installed_addon, "blender.operators")
    classroom = _module(installed_addon, "blender.classroom")
    scenes = {sc.name for sc in bpy.data.scenes}
    steps = classroom.preset_steps("zone_plate", out / "direct", small=True)
    assert next(steps) == (1, 2)  # one rendered tile of two
    steps.close()
    assert {sc.name for sc in bpy.data.scenes} == scenes  # its scratch scene is gone
    op = operators.SAMPLING_OT_classroom
    assert issubclass(op, operators.JobOperator) and op.cancelled_text.endswith("nothing written")
    assert bpy.ops.sampling.classroom(preset="zone_plate") == {"FINISHED"}
    folder = out / "classroom"
    assert sorted(p.name for p in folder.iterdir()) == ["zone_plate.json", "zone_plate.png"]  # no partial folder
    image = bpy.data.images["Sampling Lab zone_plate"]
    assert image.size[0] > 0  # the PNG, loaded
    record = json.loads((folder / "zone_plate.json").read_text())
    assert (image["preset"], image["method"], image["spp"]) == ("zone_plate", "poisson", 64)
    assert image["rmse"].to_dict() == pytest.approx(record["errors"], rel=1e-4)


def test_a_cancelled_classroom_job_writes_nothing(lab, installed_addon):
    """The operator's own job closed after its first step (what Esc does): Output/classroom holds nothing."""
    from types import MethodType, SimpleNamespace

    bpy, s, out = lab
    op = _module(installed_addon, "blender.operators").SAMPLING_OT_classroom
    runner = SimpleNamespace(preset="jaggies")  # the operator's state, as the modal handler holds it
    runner._job = MethodType(op._job, runner)
    job = op.make_job(runner, bpy.context)
    first = next(job)
    assert (first.passes_done, first.passes) == (1, 3)
    job.close()
    assert list((out / "classroom").iterdir()) == []


def test_render_result_carries_method_spp_and_rmse(lab, installed_addon):
    """Render with Pattern's image datablock: method, spp (and mode, seed, filter) and the RMSE against the alias
    scene's exact box integral, the same number as image.exr's; the next render reuses the datablock."""
    from addon.core.render.exr_io import read_exr
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    bpy, s, out = lab
    s.method, s.spp = "sobol", 4
    assert bpy.ops.sampling.add_alias_scene(scene_name="edge") == {"FINISHED"}
    edge = next(sc for sc in bpy.data.scenes if sc.get("sampling_lab_scene") == "edge")
    edge.render.resolution_x, edge.render.resolution_y = 24, 16
    area = bpy.context.window_manager.windows[0].screen.areas[0]
    area.type = "IMAGE_EDITOR"  # an Image Editor is open: the result shows there
    assert _render(bpy, edge) == {"FINISHED"}
    image = bpy.data.images["Sampling Lab Result"]
    assert area.spaces.active.image == image
    assert (image["method"], image["spp"], image["mode"]) == ("sobol", 4, "shift")
    (run,) = out.glob("SamplingLab_edge_sobol_*")
    spec = load_scene("edge")
    spec.resolution = (24, 16)
    exact = TwinEvaluator(spec).box_integral()[..., :3]
    ours = read_exr(run / "image.exr")[0][..., :3]
    assert image["rmse"] == pytest.approx(float(np.sqrt(np.mean((ours - exact) ** 2))), rel=1e-3)
    assert 0 < image["rmse"] < 0.5
    edge.sampling_lab.method = "random"
    assert _render(bpy, edge) == {"FINISHED"}
    assert [i.name for i in bpy.data.images if i.name.startswith("Sampling Lab Result")] == ["Sampling Lab Result"]
    assert bpy.data.images["Sampling Lab Result"]["method"] == "random"


def test_the_spectrum_is_an_image_that_follows_the_pattern(lab):
    """Show Spectrum: the active pattern's periodogram as the Image '<object> periodogram' (the figures' colour
    map of analysis.periodogram), rewritten with every edit and shown in an open Image Editor."""
    from addon.core.figures.raster import periodogram_image
    from addon.core.measures.analysis import periodogram
    from addon.core.samplers.registry import generate

    bpy, s, _ = lab
    area = bpy.context.window_manager.windows[0].screen.areas[0]
    area.type = "IMAGE_EDITOR"  # an Image Editor is open
    obj = _pattern(bpy, s, method="jitter", count=64)
    g = obj.sampling_lab_pattern

    def pixels(image):
        w, h = image.size
        rgba = np.zeros(w * h * 4, np.float32)
        image.pixels.foreach_get(rgba)
        return np.rint(rgba.reshape(h, w, 4)[::-1, :, :3] * 255).astype(np.uint8)

    g.spectrum = True
    image = bpy.data.images[f"{obj.name} periodogram"]
    expected = periodogram_image(periodogram(generate("jitter", 64), 32)["image"])
    np.testing.assert_array_equal(pixels(image), expected)
    assert area.spaces.active.image == image and image["method"] == "jitter"
    g.method, g.count = "poisson", 200
    assert bpy.data.images[f"{obj.name} periodogram"] == image and image["method"] == "poisson"
    np.testing.assert_array_equal(pixels(image),
                                  periodogram_image(periodogram(generate("poisson", 200), 32)["image"]))


def test_a_gallery_lays_out_a_family_driven_by_one_count_and_seed(lab, installed_addon):
    """Add Pattern Gallery: one live, labelled point cloud per method of the family, side by side; the gallery's
    count and seed regenerate every member (each at its method's nearest allowed count)."""
    from addon.core.samplers.registry import METHODS, generate, nearest_n

    bpy, s, _ = lab
    assert bpy.ops.sampling.add_gallery(family="lattice", count=100, seed=2) == {"FINISHED"}
    root = bpy.context.view_layer.objects.active
    members = sorted(root.children, key=lambda o: o.sampling_lab_pattern.method)
    lattice = sorted(n for n, m in METHODS.items() if m.family == "lattice")
    assert [o.sampling_lab_pattern.method for o in members] == lattice
    assert len({tuple(o.location) for o in members}) == len(members)  # side by side, none on another
    for obj in members:
        assert obj.children and obj.children[0].type == "FONT"
        assert obj.children[0].data.body.startswith(METHODS[obj.sampling_lab_pattern.method].label)
    from types import SimpleNamespace

    from conftest import RecordingLayout

    drawn: list = []
    _module(installed_addon, "blender.panels").VIEW3D_PT_sampling_pattern.draw(
        SimpleNamespace(layout=RecordingLayout(drawn)), bpy.context)
    assert f"{root.name}: lattice" in drawn  # the active gallery's count and seed in the Pattern panel
    root.sampling_lab_gallery.count = 300
    root.sampling_lab_gallery.seed = 4
    for obj in members:
        name = obj.sampling_lab_pattern.method
        n = nearest_n(name, 300)
        assert obj.sampling_lab_pattern.count == n and obj.children[0].data.body.endswith(str(n))
        np.testing.assert_array_equal(_positions(obj)[:, :2], generate(name, n, seed=4).astype(np.float32))
    assert bpy.ops.sampling.add_gallery(family="ALL", count=64) == {"FINISHED"}
    everything = bpy.context.view_layer.objects.active
    assert len(everything.children) == sum(m.min_dim <= 2 for m in METHODS.values())
