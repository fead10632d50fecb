"""The add-on's operators (F3 finds each by its description); long work runs on the one job runner (jobs.py)."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import bpy

from ..core.render.contracts import Progress, RenderResult
from .jobs import JobOperator, error_text
from .properties import (
    METHOD_MODE,
    PATTERN_SETTINGS,
    copy_group,
    copy_settings,
    family_items,
    filter_name,
    method_params,
    output_dir,
    preset_items,
    scene_items,
    settings,
    time_samples,
)


def reports_errors(execute):
    """An operator's execute whose ValueError (bad input, named by the core) or OSError (a path problem)
    becomes one ERROR report line and CANCELLED; headless, bpy.ops raises that report as RuntimeError."""
    @functools.wraps(execute)
    def run(self, context):
        try:
            return execute(self, context)
        except (ValueError, OSError) as exc:
            self.report({"ERROR"}, error_text(exc))
            return {"CANCELLED"}
    return run


def asked_mode(s) -> str | None:
    """The Decorrelation setting as a request's mode: None for "the method's own" (request.resolve_mode decides, as
    render, compare and the study do)."""
    return None if s.mode == METHOD_MODE else s.mode


def output_folder(s, *parts: str) -> Path:
    """Output (or a folder inside it), made and probed for writing; ValueError naming Output if it cannot be."""
    from ..core.render.run_folder import check_out_dir

    folder = check_out_dir(output_dir(s), "Output")
    return check_out_dir(folder.joinpath(*parts), "Output") if parts else folder


MEASURE_UP_TO = 4096  # points: the discrepancies are O(n^2 d) sums, about a second at 4096 points in 2-D


def fill_pattern_settings(props, source, only_unset: bool) -> None:
    """Add's operator properties from a group holding the pattern settings (the scene's, an object's);
    only_unset: those the caller did not give (a script's bpy.ops call with some of them)."""
    for key in PATTERN_SETTINGS:
        if only_unset and props.is_property_set(key):
            continue
        value = getattr(source, key)
        if key == "params":
            copy_group(value, props.params)
        else:
            setattr(props, key, tuple(value) if key == "projection" else value)


def active_pattern(context):
    """The active object if it is a live pattern object, else None."""
    obj = getattr(context, "active_object", None)
    g = getattr(obj, "sampling_lab_pattern", None) if obj is not None else None
    return obj if g is not None and g.live else None


class SAMPLING_OT_add_pattern(bpy.types.Operator):
    """Add a sampling pattern as a live point-cloud object (edit its settings in the panel: the points follow),
    with its discrepancies. Starts from the scene's pattern settings (the last pattern edited); F9 adjusts it"""

    bl_idname = "sampling.add_pattern"
    bl_label = "Add Sampling Pattern"
    bl_options = {"REGISTER", "UNDO"}
    # method, count, dim, seed, params, project, projection, overlay, overlay_a: added at registration
    # (properties.pattern_annotations, the same definition as the scene's and the object's settings)
    filled: bpy.props.BoolProperty(default=False, options={"HIDDEN"})  # invoke set them all (F9 re-runs with them)

    def invoke(self, context, event):
        fill_pattern_settings(self.properties, settings(context), False)  # the scene's: the last pattern edited
        self.filled = True
        return self.execute(context)

    def draw(self, context):
        from .panels import draw_pattern_settings

        draw_pattern_settings(self.layout, self.properties)

    @reports_errors
    def execute(self, context):
        from ..core.measures.analysis import L2_LABELS
        from .live import add_pattern_object, store_measures

        if not self.filled:  # a script's call: the scene's settings for those it did not give
            fill_pattern_settings(self.properties, settings(context), True)
        obj, pts, whole, boxes = add_pattern_object(self.properties, context.scene)  # checks before any object
        if context.view_layer.objects.get(obj.name) is not None:
            for other in context.view_layer.objects:
                other.select_set(False)
            obj.select_set(True)
            context.view_layer.objects.active = obj  # the panel shows the active object's settings, discrepancies
        if store_measures(obj, whole, MEASURE_UP_TO):
            measured = {k: v for k, v in json.loads(obj["sampling_lab_measures"]).items() if k != "dim"}
            self.report({"INFO"}, f"{obj.name}: " + ", ".join(f"{L2_LABELS.get(k, k.replace('_', ' '))} {v:.4g}"
                                                              for k, v in measured.items()
                                                              if isinstance(v, (int, float))))
        else:
            self.report({"INFO"}, f"discrepancies: shown up to {MEASURE_UP_TO} points (./scripts/lab analyze "
                                  "measures any set)")
        if boxes is not None:
            one, total = obj["sampling_lab_boxes"]
            self.report({"INFO"}, f"{one} of {total} boxes hold exactly one point")
        return {"FINISHED"}


class SAMPLING_OT_regenerate_pattern(bpy.types.Operator):
    """Regenerate the active pattern object from its settings, whatever its size (slow methods too)"""

    bl_idname = "sampling.regenerate_pattern"
    bl_label = "Regenerate Pattern"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return active_pattern(context) is not None

    @reports_errors
    def execute(self, context):
        from .live import pattern_points, regenerate

        obj = active_pattern(context)
        pattern_points(obj.sampling_lab_pattern)  # a setting at fault: its ValueError, one report line
        regenerate(obj, force=True)
        self.report({"INFO"}, f"{obj.name}: {len(obj.data.points)} points")
        return {"FINISHED"}


class SAMPLING_OT_measure_pattern(bpy.types.Operator):
    """Measure the active pattern's L2 discrepancies (centred, wrap-around, mixture, symmetric)"""

    bl_idname = "sampling.measure_pattern"
    bl_label = "Measure Discrepancies"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return active_pattern(context) is not None

    @reports_errors
    def execute(self, context):
        from .live import pattern_points, store_measures

        obj = active_pattern(context)
        whole = pattern_points(obj.sampling_lab_pattern)[1]
        if not store_measures(obj, whole, MEASURE_UP_TO):
            raise ValueError(f"Points: discrepancies are measured up to {MEASURE_UP_TO} points here, this pattern "
                             f"has {len(whole)} (./scripts/lab analyze measures any set)")
        return {"FINISHED"}


class SAMPLING_OT_add_gallery(bpy.types.Operator):
    """Lay out every method of a family (or all) as live point clouds side by side, labelled; the gallery's
    Points and Seed drive them all"""

    bl_idname = "sampling.add_gallery"
    bl_label = "Add Pattern Gallery"
    bl_options = {"REGISTER", "UNDO"}

    family: bpy.props.EnumProperty(name="Family", items=family_items(), default="ALL")
    count: bpy.props.IntProperty(name="Points", default=256, min=1, max=1_000_000)
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)

    @reports_errors
    def execute(self, context):
        from .live import add_gallery

        root = add_gallery(self.family, self.count, self.seed, context.scene)
        if context.view_layer.objects.get(root.name) is not None:
            context.view_layer.objects.active = root
        refused = [o.name for o in root.children if o.sampling_lab_pattern.status]
        self.report({"INFO"}, f"Sampling Lab: {len(root.children)} patterns in {root.name}"
                              + (f" ({', '.join(refused)}: above their live size, see their status)" if refused
                                 else ""))
        return {"FINISHED"}


class SAMPLING_OT_add_alias_scene(bpy.types.Operator):
    """Build one of the lecture's alias scenes from its scene file"""

    bl_idname = "sampling.add_alias_scene"
    bl_label = "Add Alias Scene"
    bl_options = {"REGISTER", "UNDO"}

    scene_name: bpy.props.EnumProperty(name="Scene", items=scene_items)

    @reports_errors
    def execute(self, context):
        from .scene_builder import build_scene

        scene = build_scene(self.scene_name)
        copy_settings(context.scene, scene)  # the user's settings follow (Output above all)
        scene.sampling_lab.scene_name = self.scene_name
        if context.window is not None:
            context.window.scene = scene
        self.report({"INFO"}, f"Sampling Lab: built {scene.name}; renders go to {output_dir(scene.sampling_lab)}")
        return {"FINISHED"}


class SAMPLING_OT_render(JobOperator, bpy.types.Operator):
    """Render the active scene with the chosen pattern, pass by pass (Esc cancels)"""

    bl_idname = "sampling.render"
    bl_label = "Render with Pattern"
    bl_options = {"UNDO"}

    def make_job(self, context):
        from ..core.render.run_folder import run_folder_for
        from .evaluator import effective_resolution
        from .evaluators import open_evaluator
        from .runs import ui_request

        s = settings(context)
        scene = context.scene
        params = {k: v for k, v in method_params(s).items() if v is not None}
        name = scene.name
        if "sampling_lab_lens" in scene and scene.get("sampling_lab_scene"):  # a lens scene (defocus): its passes
            name = scene["sampling_lab_scene"]  # take lens positions as its kind says (render_job.lens_positions)
        req = ui_request(s, name, resolution=effective_resolution(scene), frame=scene.frame_current,
                         time_samples=time_samples(scene), params=params, filter_name=filter_name(s))
        spec = req.render_spec().validate()  # the run request: the CLI's door, mode rule and identity
        evaluator = open_evaluator("cycles", None, scene)[0]  # raises ValueError without a camera
        identity = req.identity()
        self._out = run_folder_for(output_folder(s), identity)  # named by the run; never another run's folder
        self._spec = spec
        return self._job(spec, evaluator, identity)

    def _job(self, spec, evaluator, identity):
        """The CLI's render (run_folder.render_run): checkpoint, image.exr, image.png, run.json."""
        from ..core.render.run_folder import claim_folder, render_run

        with claim_folder(self._out, "Output"), evaluator as ev:
            yield from render_run(spec, ev, self._out, identity=identity,
                                  restart_hint=f"delete {self._out / 'checkpoint.npz'} to start over",
                                  continue_hint="render again with the same settings to continue")

    def finish(self, context, state: RenderResult):
        from .results import render_properties, result_image

        props = render_properties(context.scene, self._spec, state.image)
        image, shown = result_image(self._out / "image.png", "Sampling Lab Result", props)
        rmse = f", RMSE {props['rmse']:.4g} ({props['rmse_reference']})" if "rmse" in props else ""
        self.report({"INFO"}, f"Sampling Lab: {state.stats['samples']} samples{rmse} -> {self._out}"
                              + (" (shown in the Image Editor)" if shown else ""))


class SAMPLING_OT_render_comparison(JobOperator, bpy.types.Operator):
    """Render the chosen alias scene with several methods and sample counts into a results folder"""

    bl_idname = "sampling.render_comparison"
    bl_label = "Render Comparison"
    bl_options = {"UNDO"}

    def make_job(self, context):
        from ..core.common.lists import parse_int_list, parse_list
        from ..core.scenes.scene_spec import load_scene
        from ..core.study.comparison import check_plan

        s = settings(context)
        methods = parse_list(s.compare_methods, "Methods")  # the CLI's list rule: the same lists refused
        spps = parse_int_list(s.compare_spp, "SPP list")
        check_plan(methods, spps, "cycles", mode=asked_mode(s), filter_name=filter_name(s), seed=s.seed)  # the door
        spec = load_scene(s.scene_name)
        return self._run(spec, methods, spps, output_folder(s, f"compare_{spec.name}"), s)

    def _run(self, spec, methods, spps, out, s):
        from ..core.render.reference import reference_for
        from ..core.study.comparison import run_comparison, write_reference
        from .evaluators import open_evaluator
        from .scene_builder import scratch_scene

        with scratch_scene(spec) as scene, open_evaluator("cycles", spec, scene)[0] as ev:  # no scene left behind
            reference, how = reference_for(spec, ev)  # the one reference: same key as the CLI and the study
            write_reference(out, reference, how)
            total, self._lines = len(methods) * len(spps), []
            for i, result in enumerate(run_comparison(spec.name, methods, spps, out, ev, reference, mode=asked_mode(s),
                                                      filter_name=filter_name(s), seed=s.seed, width=spec.width,
                                                      height=spec.height)):
                self._lines.append(f"{result.spec['method']} {result.spec['spp']}: {result.timing.total:.2f} s")
                yield Progress(i + 1, total, label=self._lines[-1])
        self._out = out

    def finish(self, context, state):
        settings(context).output_dir = str(self._out.parent)
        self.report({"INFO"}, f"Sampling Lab: results in {self._out} ({'; '.join(self._lines)}; each the median "
                              "of timed renders after a warm-up)")


class SAMPLING_OT_build_board(bpy.types.Operator):
    """Build the comparison board scene from a results folder"""

    bl_idname = "sampling.build_board"
    bl_label = "Build Board"
    bl_options = {"REGISTER", "UNDO"}

    directory: bpy.props.StringProperty(name="Results Folder", subtype="DIR_PATH")

    @reports_errors
    def execute(self, context):
        from .board import build_board

        folder = Path(bpy.path.abspath(self.directory or str(output_dir(settings(context)))))
        scene, placements, _ = build_board(folder)
        copy_settings(context.scene, scene)  # the user's settings follow (Output above all)
        scene["sampling_lab_results"] = str(folder)
        if context.window is not None:
            context.window.scene = scene
        self.report({"INFO"}, f"Sampling Lab: board with {len(placements)} tiles")
        return {"FINISHED"}


class SAMPLING_OT_export_board(bpy.types.Operator):
    """Render the active board scene to board.png (pixel-exact tiles) and save board.blend"""

    bl_idname = "sampling.export_board"
    bl_label = "Export Board"

    @reports_errors
    def execute(self, context):
        from .board import export_board

        scene = context.scene
        if "sampling_lab_board" not in scene:
            raise ValueError("board: the active scene is not a Sampling Lab board; build one first")
        from ..core.render.run_folder import check_out_dir

        folder = check_out_dir(scene.get("sampling_lab_results", str(output_dir(settings(context)))), "Output")
        path = export_board(scene, folder / "board.png", folder / "board.blend")
        self.report({"INFO"}, f"Sampling Lab: wrote {path}")
        return {"FINISHED"}


class PresetOperator:
    """What the classroom operators share: the preset they act on."""

    preset: bpy.props.EnumProperty(name="Preset", items=preset_items)


class SAMPLING_OT_classroom(PresetOperator, JobOperator, bpy.types.Operator):
    """Run a classroom preset: one figure of the lecture as a PNG (moving ones also as MP4 and GIF); Esc cancels
    between steps and leaves nothing written"""

    bl_idname = "sampling.classroom"
    bl_label = "Classroom Preset"
    bl_options = {"UNDO"}
    cancelled_text = "Sampling Lab: cancelled; nothing written"

    def make_job(self, context):
        import tempfile

        from ..core.figures.classroom import preset

        self._title = preset(self.preset).title  # an unknown preset: its ValueError before any folder
        out = output_folder(settings(context), "classroom")
        return self._job(out, Path(tempfile.mkdtemp(prefix=f".{self.preset}-partial-", dir=out)))

    def _job(self, out: Path, partial: Path):
        """The preset written into a hidden folder inside Output/classroom, moved into place only when it is
        complete: a cancel (or an error) leaves nothing of it behind."""
        import os
        import shutil

        from .classroom import preset_steps

        steps = preset_steps(self.preset, partial)
        try:
            while True:
                try:
                    done, total = next(steps)
                except StopIteration as stop:
                    figure = stop.value
                    break
                yield Progress(done, total, label=self._title)
            for path in sorted(partial.iterdir()):
                os.replace(path, out / path.name)  # files only (the figure, videos, .json, .blend): same disk
            self._path = out / figure.name
        finally:
            steps.close()  # cancelled: the preset stops, its scratch scenes removed
            shutil.rmtree(partial, ignore_errors=True)

    def finish(self, context, state):
        from .results import result_image

        record = json.loads((self._path.parent / f"{self.preset}.json").read_text())
        image, shown = result_image(self._path, f"Sampling Lab {self.preset}", classroom_properties(self.preset,
                                                                                                  record))
        self.report({"INFO"}, f"Sampling Lab: wrote {self._path}" + (" (shown in the Image Editor)" if shown else ""))


def classroom_properties(name: str, record: dict) -> dict:
    """The custom properties of a preset's image: the preset, its live variant's method and spp, the RMSE of each
    variant against the twin's reference."""
    from ..core.figures.classroom import preset

    p = preset(name)
    shown = p.live or ({"method": p.method} if p.method else {})
    props = {"preset": name, "method": shown.get("method", ""), "spp": int(shown.get("spp", 0))}
    if record.get("errors"):
        props["rmse"] = {label: float(v) for label, v in record["errors"].items()}
    return props


class SAMPLING_OT_classroom_open(PresetOperator, bpy.types.Operator):
    """Open a classroom preset as a live scene: camera, timeline and sampling settings ready"""

    bl_idname = "sampling.classroom_open"
    bl_label = "Open Classroom Scene"
    bl_options = {"REGISTER", "UNDO"}

    @reports_errors
    def execute(self, context):
        from .classroom_live import open_live

        scene = open_live(self.preset, context)
        self.report({"INFO"}, f"Sampling Lab: opened {scene.name}")
        return {"FINISHED"}


class SAMPLING_OT_import_points(bpy.types.Operator):
    """Import your own point set (.npy or .csv, as ./scripts/lab analyze reads it) as a pattern object; render it
    with --method points:FILE"""

    bl_idname = "sampling.import_points"
    bl_label = "Import Points"
    bl_options = {"REGISTER", "UNDO"}

    filepath: bpy.props.StringProperty(subtype="FILE_PATH", options={"SKIP_SAVE"})
    filter_glob: bpy.props.StringProperty(default="*.npy;*.csv", options={"HIDDEN"})

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    @reports_errors
    def execute(self, context):
        from pathlib import Path

        from ..core.samplers.point_files import file_sha256, load_point_file
        from .pointcloud import pattern_object

        if not self.filepath:
            raise ValueError("filepath: choose a .npy or .csv point set")
        points = load_point_file(bpy.path.abspath(self.filepath), label="filepath", max_points=1 << 20)
        path = Path(bpy.path.abspath(self.filepath))
        obj = pattern_object(points, name=f"Points {path.stem}", scene=context.scene)
        obj["sampling_lab_points_file"] = str(path)  # the run row: points:FILE, identified by its content
        obj["sampling_lab_points_sha256"] = file_sha256(path)
        for other in context.view_layer.objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        self.report({"INFO"}, f"imported {len(points)} {points.shape[1]}-D points from {path} as {obj.name}")
        return {"FINISHED"}


classes = (SAMPLING_OT_add_pattern, SAMPLING_OT_import_points, SAMPLING_OT_regenerate_pattern,
           SAMPLING_OT_measure_pattern, SAMPLING_OT_add_gallery, SAMPLING_OT_add_alias_scene, SAMPLING_OT_render,
           SAMPLING_OT_render_comparison, SAMPLING_OT_build_board, SAMPLING_OT_export_board, SAMPLING_OT_classroom,
           SAMPLING_OT_classroom_open)
