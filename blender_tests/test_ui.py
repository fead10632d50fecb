"""The UI: operators run headless, report bad input, the modal step works, settings persist."""

import json

import numpy as np
import pytest


@pytest.fixture
def ui(installed_addon, fresh_blender, tmp_path):
    bpy = fresh_blender
    s = bpy.context.scene.sampling_lab
    s.output_dir = str(tmp_path)
    return bpy, s, tmp_path


def test_operators_are_registered_and_searchable(installed_addon):
    import bpy

    for op in ("add_pattern", "add_alias_scene", "render", "render_comparison", "build_board", "export_board",
               "classroom"):
        rna = getattr(bpy.ops.sampling, op).get_rna_type()
        assert rna.description, op  # the tooltip F3 search shows


def _alias(bpy, name, out, **settings):
    bpy.ops.sampling.add_alias_scene(scene_name=name)
    scene = [sc for sc in bpy.data.scenes if sc.get("sampling_lab_scene") == name][-1]
    scene.render.resolution_x, scene.render.resolution_y = 24, 16
    s = scene.sampling_lab
    s.output_dir = str(out)
    for key, value in dict(method="jitter", spp=4).items() | settings.items():
        setattr(s, key, value)
    return scene


def _render(bpy, scene):
    with bpy.context.temp_override(scene=scene):
        return bpy.ops.sampling.render()


def test_render_operator_writes_a_run_folder_named_by_its_identity(ui):
    """Each UI render goes to OUTPUT/<scene>_<method>_<mode>_<spp>spp_seed<seed> with the CLI's run.json;
    a finished run is never overwritten (the same settings again get -2)."""
    bpy, s, out = ui
    edge = _alias(bpy, "edge", out)
    assert _render(bpy, edge) == {"FINISHED"}
    first = out / "SamplingLab_edge_jitter_shift_4spp_seed0"
    record = json.loads((first / "run.json").read_text())
    assert record["files"] == ["image.exr", "image.png"] and (first / "image.exr").is_file()
    assert record["identity"]["spec"] | {"scene": "SamplingLab edge", "method": "jitter", "spp": 4, "seed": 0} \
        == record["identity"]["spec"] and record["samples"] == 24 * 16 * 4
    assert sorted(p.name for p in first.iterdir()) == ["image.exr", "image.png", "run.json"]  # no lock, no checkpoint
    assert "Sampling Lab Result" in bpy.data.images
    before = (first / "image.exr").read_bytes()
    assert _render(bpy, edge) == {"FINISHED"}  # the same run again: a new folder, the first one untouched
    assert (out / f"{first.name}-2" / "run.json").is_file() and (first / "image.exr").read_bytes() == before
    edge.sampling_lab.seed, edge.sampling_lab.mode = 3, "rotate_shift"
    assert _render(bpy, edge) == {"FINISHED"}
    assert (out / "SamplingLab_edge_jitter_rotate_shift_4spp_seed3" / "run.json").is_file()
    fence = _alias(bpy, "fence", out)  # another scene after the first: nothing of the edge is replaced
    assert _render(bpy, fence) == {"FINISHED"}  # built from the edge's window: its settings followed (seed 3, ...)
    assert (out / "SamplingLab_fence_jitter_rotate_shift_4spp_seed3" / "run.json").is_file()
    assert json.loads((first / "run.json").read_text()) == record


def test_render_operator_resumes_only_its_own_checkpoint(installed_addon, fresh_blender, tmp_path):
    """A folder holding the unfinished checkpoint of this very run is resumed; one of another run is left alone."""
    import importlib

    bpy = fresh_blender
    run_folder = importlib.import_module(f"{installed_addon.__name__}.core.render.run_folder")
    edge = _alias(bpy, "edge", tmp_path)
    name = "SamplingLab_edge_jitter_shift_4spp_seed0"
    (tmp_path / name).mkdir()
    (tmp_path / name / "checkpoint.npz").write_bytes(b"not this run's")
    assert _render(bpy, edge) == {"FINISHED"}
    assert (tmp_path / name / "checkpoint.npz").read_bytes() == b"not this run's"
    assert (tmp_path / f"{name}-2" / "run.json").is_file()
    assert run_folder.run_folder_for(tmp_path, {"spec": {"scene": "SamplingLab edge", "method": "jitter",
                                                         "mode": "shift", "spp": 4, "seed": 0}}) \
        == tmp_path / f"{name}-3"


def _this_runs_checkpoint(bpy, installed_addon, scene, doctor=None):
    """The unfinished checkpoint the render operator would leave for these settings (its first pass, as after
    Esc), made by the operator's own make_job and the core's run_render; doctor(arrays) may edit its sums
    before the file is signed again. Returns the run folder the operator will pick."""
    import importlib
    from types import SimpleNamespace

    ops = importlib.import_module(f"{installed_addon.__name__}.blender.operators")
    rj = importlib.import_module(f"{installed_addon.__name__}.core.render.render_job")
    caught = SimpleNamespace(_job=lambda spec, evaluator, identity: (spec, evaluator, identity))
    with bpy.context.temp_override(scene=scene):
        spec, evaluator, identity = ops.SAMPLING_OT_render.make_job(caught, bpy.context)
    folder = caught._out
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "checkpoint.npz"
    with evaluator as ev:
        job = rj.run_render(spec, ev, checkpoint=path, identity=identity)
        next(job)
        job.close()  # the UI's Esc: the finished pass stays in the checkpoint
    if doctor is not None:
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files if k != "checksum"}
        doctor(arrays)
        arrays["checksum"] = np.asarray(rj._digest(arrays))
        with open(path, "wb") as f:
            np.savez(f, **arrays)
    assert sorted(p.name for p in folder.iterdir()) == ["checkpoint.npz"]
    return folder


def test_render_operator_resumes_its_own_unfinished_checkpoint(installed_addon, fresh_blender, tmp_path):
    """The resume half: a folder holding only this very run's unfinished checkpoint is the one the operator
    renders into; it continues from the kept passes (the image equals the uninterrupted run's bit for bit, and
    a kept pass whose sums were doubled shows in the image, so the passes were not rendered again) and leaves
    run.json and no checkpoint behind."""
    import OpenEXR

    def pixels(folder):
        with OpenEXR.File(str(folder / "image.exr")) as f:
            return f.channels()["RGB"].pixels.copy()

    bpy = fresh_blender
    edge = _alias(bpy, "edge", tmp_path / "whole", spp=16)
    assert _render(bpy, edge) == {"FINISHED"}
    (whole,) = (tmp_path / "whole").iterdir()
    for out, doctor in (("resumed", None), ("doctored", lambda a: a["sum"].__imul__(2.0))):
        edge.sampling_lab.output_dir = str(tmp_path / out)
        folder = _this_runs_checkpoint(bpy, installed_addon, edge, doctor)
        assert folder.name == whole.name
        assert _render(bpy, edge) == {"FINISHED"}
        assert sorted(p.name for p in (tmp_path / out).iterdir()) == [folder.name]  # no -2: this folder
        assert sorted(p.name for p in folder.iterdir()) == ["image.exr", "image.png", "run.json"]
        same = np.array_equal(pixels(folder), pixels(whole))
        assert same if doctor is None else not same, out


def test_output_that_is_a_file_is_one_error_report(ui):
    """Output pointing at a file: an ERROR report naming Output, never a Python traceback."""
    bpy, s, out = ui
    a_file = out / "a_file"
    a_file.write_text("I am a file")
    edge = _alias(bpy, "edge", a_file)
    for operator in (lambda: _render(bpy, edge), bpy.ops.sampling.render_comparison,
                     lambda: bpy.ops.sampling.classroom(preset="points_halton")):
        s.output_dir = edge.sampling_lab.output_dir = str(a_file)
        with pytest.raises(RuntimeError) as caught:
            operator()
        text = str(caught.value)
        assert "Traceback" not in text and f"Output: {a_file} is an existing file, not a folder" in text, text
        assert len(text.strip().splitlines()) == 1, text
    edge.sampling_lab.output_dir = str(a_file / "sub")
    with pytest.raises(RuntimeError, match=r"Output: .*a_file is a file, so .*sub cannot be a folder"):
        _render(bpy, edge)
    assert a_file.read_text() == "I am a file"


def test_bad_input_is_reported_not_raised_as_traceback(ui):
    bpy, s, out = ui
    s.method, s.spp = "jitter", 15
    with pytest.raises(RuntimeError, match=r"spp: jitter in 2-D needs spp = K\^2"):
        bpy.ops.sampling.render()  # an ERROR report (bpy.ops raises it as RuntimeError headless)
    s.method, s.spp = "random", 4
    with pytest.raises(RuntimeError, match="scene: has no camera"):
        bpy.ops.sampling.render()
    with pytest.raises(RuntimeError, match="results: .* not a results folder"):
        bpy.ops.sampling.build_board(directory=str(out))
    s.compare_methods, s.compare_spp = "jitter,nope", "1"
    with pytest.raises(RuntimeError, match="method: unknown 'nope'"):
        bpy.ops.sampling.render_comparison()
    with pytest.raises(RuntimeError, match="board: the active scene is not a Sampling Lab board"):
        bpy.ops.sampling.export_board()
    assert [p.name for p in out.iterdir()] == []  # nothing was written by a refused run


def test_comparison_board_and_export_operators(ui):
    """Render Comparison leaves no scene or object behind; Export Board's PNG is pixel for pixel one full
    render of the board at its samples (the cheap path renders only text and points at full samples)."""
    import importlib

    import numpy as np
    from PIL import Image

    bpy, s, out = ui
    s.scene_name, s.compare_methods, s.compare_spp = "zone_plate", "regular,jitter", "1,4"
    def names():  # Blender's own Render Result image comes with any render
        return {k: sorted(i.name for i in getattr(bpy.data, k) if i.name not in ("Render Result", "Viewer Node"))
                for k in ("scenes", "objects", "meshes", "materials", "worlds", "cameras", "images", "texts")}

    before = names()
    assert bpy.ops.sampling.render_comparison() == {"FINISHED"}
    assert names() == before  # no 'SamplingLab zone_plate' left
    folder = out / "compare_zone_plate"
    assert json.loads((folder / "board.json").read_text())["results"] == ["regular_1", "jitter_1", "regular_4",
                                                                          "jitter_4"]
    assert bpy.ops.sampling.build_board(directory=str(folder)) == {"FINISHED"}
    board = next(sc for sc in bpy.data.scenes if "sampling_lab_board" in sc)
    with bpy.context.temp_override(scene=board):
        assert bpy.ops.sampling.export_board() == {"FINISHED"}
    assert (folder / "board.png").is_file() and (folder / "board.blend").is_file()
    assert (board.cycles.samples, board.render.use_border) == (16, False)  # the .blend renders the whole board
    board_module = importlib.import_module("bl_ext.user_default.sampling_lab.blender.board")
    full = board_module._render_png(board, out / "full.png")
    with Image.open(folder / "board.png") as im:
        assert np.array_equal(np.asarray(im.convert("RGB")), full)


def test_classroom_operator_and_add_pattern(ui):
    bpy, s, out = ui
    assert bpy.ops.sampling.classroom(preset="points_halton") == {"FINISHED"}
    assert (out / "classroom" / "points_halton.png").is_file()
    s.method, s.count, s.params.semijitter.amplitude = "semijitter", 49, 0.3
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}


def test_modal_step_function_and_progress_text(installed_addon):
    import importlib

    jobs = importlib.import_module("bl_ext.user_default.sampling_lab.blender.jobs")
    Progress = importlib.import_module("bl_ext.user_default.sampling_lab.core.render.contracts").Progress

    def job():
        for k in range(1, 4):
            yield Progress(k, 3, eta_s=3 - k)

    gen, steps, state = job(), 0, None
    while (item := jobs.step(gen)) is not None:
        steps, state = steps + 1, item
    assert steps == 3 and state.passes_done == 3
    assert jobs.format_progress(Progress(2, 8, eta_s=4.0)) == "Sampling Lab: pass 2/8, ETA 4 s"
    assert jobs.format_progress(Progress(1, 4, label="jitter 16")) == "Sampling Lab: jitter 16 - pass 1/4"


def test_settings_live_in_the_blend(ui):
    bpy, s, out = ui
    s.method, s.spp, s.mode, s.filter = "poisson", 64, "rotate_shift", "mitchell"
    path = out / "settings.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.wm.open_mainfile(filepath=str(path))
    s2 = bpy.context.scene.sampling_lab
    assert (s2.method, s2.spp, s2.mode, s2.filter) == ("poisson", 64, "rotate_shift", "mitchell")


def test_method_parameters_in_the_ui_are_the_registrys(installed_addon, fresh_blender):
    """Every UI parameter is generated from its registry Param: kind, range, default and description."""
    import importlib
    import math

    registry = importlib.import_module(f"{installed_addon.__name__}.core.samplers.registry")
    s = fresh_blender.context.scene.sampling_lab
    kinds = {bool: "BOOLEAN", int: "INT", float: "FLOAT", str: "ENUM"}
    for name, m in registry.METHODS.items():
        props = getattr(s.params, name).bl_rna.properties
        for p in m.params:
            if p.kind not in kinds:
                assert p.name not in props, (name, p.name)  # arrays (a density map) stay API-only
                continue
            prop = props[p.name]
            assert (prop.type, prop.description) == (kinds[p.kind], p.description), (name, p.name)
            if p.kind is str:
                assert [i.identifier for i in prop.enum_items] == list(p.choices), (name, p.name)
            elif p.kind is not bool:
                for bound, value in (("hard_min", p.minimum), ("hard_max", p.maximum)):
                    if value is not None:
                        assert getattr(prop, bound) == pytest.approx(value, rel=1e-6), (name, p.name, bound)
            if p.default is not None:
                assert prop.default == pytest.approx(p.default), (name, p.name)
            assert (p.optional and p.default is None) == (f"use_{p.name}" in props), (name, p.name)
    assert s.params.poisson.bl_rna.properties["radius"].hard_max == pytest.approx(math.sqrt(10), rel=1e-6)


def test_add_pattern_shows_its_discrepancies_in_the_pattern_panel(ui):
    """Add Sampling Pattern measures the pattern it adds (scipy's centred, wrap-around and mixture L2 discrepancies,
    and the symmetric one) and the Pattern panel shows them for the active object; above MEASURE_UP_TO points it
    says where to measure instead and shows none."""
    import importlib
    from types import SimpleNamespace

    import bpy
    from conftest import ADDON_MODULE, RecordingLayout
    from scipy.stats import qmc

    from addon.core.samplers.registry import generate

    s = bpy.context.scene.sampling_lab
    s.method, s.count, s.dim = "halton", 256, 3
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    obj = bpy.context.view_layer.objects.active
    assert obj.type == "POINTCLOUD" and obj.name.startswith("halton 256")
    stored = json.loads(obj["sampling_lab_measures"])
    pts = generate("halton", 256, dim=3, seed=s.seed)
    for key, code in (("centered", "CD"), ("wraparound", "WD"), ("mixture", "MD")):
        assert stored[f"{key}_l2_discrepancy"] == pytest.approx(qmc.discrepancy(pts, method=code) ** 0.5, rel=1e-12)
    assert stored["dim"] == 3 and stored["symmetric_l2_discrepancy"] > 0
    panels = importlib.import_module(f"{ADDON_MODULE}.blender.panels")
    drawn: list = []
    panels.VIEW3D_PT_sampling_pattern.draw(SimpleNamespace(layout=RecordingLayout(drawn)), bpy.context)
    assert f"{obj.name} (3-D): discrepancies" in drawn
    assert f"centred L2: {stored['centered_l2_discrepancy']:.4g}" in drawn
    assert len([d for d in drawn if " L2: " in d]) == 4  # the four, one line each

    ops = importlib.import_module(f"{ADDON_MODULE}.blender.operators")
    s.count, s.dim = ops.MEASURE_UP_TO + 1, 2
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    big = bpy.context.view_layer.objects.active
    assert big != obj and "sampling_lab_measures" not in big
    drawn.clear()
    panels.VIEW3D_PT_sampling_pattern.draw(SimpleNamespace(layout=RecordingLayout(drawn)), bpy.context)
    assert not any("discrepancies" in d for d in drawn)


def test_mitchell_b_c_in_the_render_panel_reach_the_run(ui):
    """With filter Mitchell the Render panel shows B and C; a render with B = 0.5, C = 0.25 runs the filter
    "mitchell:0.5,0.25" (run.json) and differs from Mitchell's B = C = 1/3, which stays plain "mitchell"."""
    import importlib

    from conftest import ADDON_MODULE, RecordingLayout

    bpy, s, out = ui
    edge = _alias(bpy, "edge", out, filter="mitchell")
    panels = importlib.import_module(f"{ADDON_MODULE}.blender.panels")
    drawn: list = []
    panels.draw_render(RecordingLayout(drawn), edge.sampling_lab)
    assert drawn[drawn.index("filter") + 1:drawn.index("filter") + 3] == ["filter_b", "filter_c"]
    assert _render(bpy, edge) == {"FINISHED"}
    edge.sampling_lab.filter_b, edge.sampling_lab.filter_c = 0.5, 0.25
    assert _render(bpy, edge) == {"FINISHED"}
    plain, free = sorted(out.glob("SamplingLab_edge_*"))  # another filter: another run, its own folder
    records = {json.loads((d / "run.json").read_text())["identity"]["spec"]["filter"]: d for d in (plain, free)}
    assert set(records) == {"mitchell", "mitchell:0.5,0.25"}
    from addon.core.render.exr_io import read_exr

    assert not np.array_equal(read_exr(records["mitchell"] / "image.exr")[0],
                              read_exr(records["mitchell:0.5,0.25"] / "image.exr")[0])
    edge.sampling_lab.filter = "box"
    drawn.clear()
    panels.draw_render(RecordingLayout(drawn), edge.sampling_lab)
    assert "filter_b" not in drawn
