"""The add-on's UI: one settings group on the scene, operators, panels; registered from one tuple."""

from __future__ import annotations

from pathlib import Path

import bpy

from ..core.decorrelation import MODES
from ..core.filters import FILTERS
from ..core.registry import METHODS, generate
from .jobs import JobOperator

_METHOD_ITEMS = [(m.name, m.label, m.description) for m in METHODS.values()]
_MODE_ITEMS = [(m, m.replace("_", " ").title(), f"Per-pixel decorrelation: {m}") for m in MODES]
_FILTER_ITEMS = [(f, f.replace("_", " ").title(), f"Reconstruction filter {f}") for f in FILTERS]
# Method parameters the UI offers; which ones a method shows comes from the registry.
_PARAM_PROPS = ("amplitude", "quality", "scramble", "radius", "toroidal")


def _scene_items(self, context):
    from ..core.scene_spec import load_scene, scene_names

    return [(n, load_scene(n).title, f"Alias scene {n}") for n in scene_names()]


def _preset_items(self, context):
    from .classroom import PRESETS

    return [(p.name, p.title, p.title) for p in PRESETS.values()]


def _default_dir() -> str:
    try:
        return bpy.utils.extension_path_user(__package__.rsplit(".", 1)[0], create=True)
    except (ValueError, AttributeError):  # imported from a source tree, not as an extension
        return str(Path(bpy.app.tempdir or "/tmp") / "sampling_lab")


class SamplingSettings(bpy.types.PropertyGroup):
    method: bpy.props.EnumProperty(name="Method", items=_METHOD_ITEMS, description="Sampling method")
    count: bpy.props.IntProperty(name="Points", default=64, min=1, max=1_000_000,
                                 description="Number of points of the pattern")
    dim: bpy.props.IntProperty(name="Dimensions", default=2, min=1, max=10)
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)
    amplitude: bpy.props.FloatProperty(name="Amplitude", default=0.5, min=0.0, max=1.0,
                                       description="Semi-jitter box size as a fraction of the cell")
    quality: bpy.props.IntProperty(name="Quality q", default=10, min=1, max=1000,
                                   description="Best-candidate candidates per existing sample")
    scramble: bpy.props.BoolProperty(name="Scramble", default=False, description="Random digit permutations")
    radius: bpy.props.FloatProperty(name="Radius", default=0.0, min=0.0, max=3.0,
                                    description="Poisson disk minimum distance (0: derived from the count)")
    toroidal: bpy.props.BoolProperty(name="Toroidal", default=True, description="Distances wrap around")
    spp: bpy.props.IntProperty(name="Samples per Pixel", default=16, min=1, max=65536)
    mode: bpy.props.EnumProperty(name="Decorrelation", items=_MODE_ITEMS, default="shift")
    filter: bpy.props.EnumProperty(name="Filter", items=_FILTER_ITEMS, default="box")
    filter_radius: bpy.props.FloatProperty(name="Filter Radius", default=0.0, min=0.0, max=8.0,
                                           description="Pixels (0: the filter's default)")
    scene_name: bpy.props.EnumProperty(name="Alias Scene", items=_scene_items)
    compare_methods: bpy.props.StringProperty(name="Methods", default="regular,jitter,halton,poisson",
                                              description="Comma-separated methods for the comparison")
    compare_spp: bpy.props.StringProperty(name="SPP List", default="1,16", description="Comma-separated spp")
    output_dir: bpy.props.StringProperty(name="Output", subtype="DIR_PATH", default="",
                                         description="Folder for renders, results and boards")
    preset: bpy.props.EnumProperty(name="Preset", items=_preset_items)


def settings(context):
    return context.scene.sampling_lab


def method_params(s) -> dict:
    """The settings that the chosen method has (the registry decides which)."""
    names = {p.name for p in METHODS[s.method].params}
    values = {k: getattr(s, k) for k in _PARAM_PROPS if k in names}
    if values.get("radius") == 0.0:
        values["radius"] = None
    return values


def output_dir(s) -> Path:
    return Path(bpy.path.abspath(s.output_dir) if s.output_dir else _default_dir())


class SAMPLING_OT_add_pattern(bpy.types.Operator):
    """Add the chosen sampling pattern as a point-cloud object"""

    bl_idname = "sampling.add_pattern"
    bl_label = "Add Sampling Pattern"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        from .pointcloud import pattern_object

        s = settings(context)
        try:
            pts = generate(s.method, s.count, dim=s.dim, seed=s.seed, **method_params(s))
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        pattern_object(pts, f"{s.method} {s.count}", scene=context.scene)
        return {"FINISHED"}


class SAMPLING_OT_add_alias_scene(bpy.types.Operator):
    """Build one of the lecture's alias scenes from its scene file"""

    bl_idname = "sampling.add_alias_scene"
    bl_label = "Add Alias Scene"

    scene_name: bpy.props.EnumProperty(name="Scene", items=_scene_items)

    def execute(self, context):
        from .scene_builder import build_scene

        try:
            scene = build_scene(self.scene_name)
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        if context.window is not None:
            context.window.scene = scene
        return {"FINISHED"}


class SAMPLING_OT_render(JobOperator, bpy.types.Operator):
    """Render the active scene with the chosen pattern, pass by pass (Esc cancels)"""

    bl_idname = "sampling.render"
    bl_label = "Render with Pattern"

    def make_job(self, context):
        from ..core.render_job import RenderSpec
        from .evaluator import CyclesEvaluator, effective_resolution

        s = settings(context)
        scene = context.scene
        width, height = effective_resolution(scene)
        params = {k: v for k, v in method_params(s).items() if v is not None}
        spec = RenderSpec(scene=scene.name, method=s.method, spp=s.spp, mode=s.mode, filter=s.filter,
                          radius=s.filter_radius or None, seed=s.seed, width=width, height=height,
                          frame=scene.frame_current, params=params).validate()
        self._evaluator = CyclesEvaluator(scene)  # raises ValueError without a camera
        self._out = output_dir(s) / f"render_{s.method}_{s.spp}"
        return self._job_with_evaluator(spec)

    def _job_with_evaluator(self, spec):
        from ..core.render_job import run_render

        self._out.mkdir(parents=True, exist_ok=True)
        with self._evaluator as ev:
            yield from run_render(spec, ev, checkpoint=self._out / "checkpoint.npz", resume=True)

    def finish(self, context, state):
        from ..core.exr_io import write_exr, write_png

        write_exr(self._out / "image.exr", state["image"])
        write_png(self._out / "image.png", state["image"])
        (self._out / "checkpoint.npz").unlink(missing_ok=True)
        image = bpy.data.images.load(str(self._out / "image.png"), check_existing=False)
        image.name = "Sampling Lab Result"
        self.report({"INFO"}, f"Sampling Lab: {state['stats']['samples']} samples -> {self._out}")


class SAMPLING_OT_render_comparison(JobOperator, bpy.types.Operator):
    """Render the chosen alias scene with several methods and sample counts into a results folder"""

    bl_idname = "sampling.render_comparison"
    bl_label = "Render Comparison"

    def make_job(self, context):
        from ..core.comparison import check_plan
        from ..core.scene_spec import load_scene

        s = settings(context)
        methods = [m.strip() for m in s.compare_methods.split(",") if m.strip()]
        try:
            spps = [int(v) for v in s.compare_spp.split(",") if v.strip()]
        except ValueError:
            raise ValueError(f"spp list: expected comma-separated integers, got {s.compare_spp!r}") from None
        check_plan(methods, spps)
        spec = load_scene(s.scene_name)
        return self._run(spec, methods, spps, output_dir(s) / f"compare_{spec.name}", s)

    def _run(self, spec, methods, spps, out, s):
        from ..core.comparison import run_comparison, write_reference
        from .evaluator import CyclesEvaluator
        from .reference import native_reference
        from .scene_builder import build_scene

        scene = build_scene(spec)
        with CyclesEvaluator(scene) as ev:
            reference, how = native_reference(ev, spec.name + repr(spec.resolution), 1024)
            write_reference(out, reference, how)
            total = len(methods) * len(spps)
            for i, record in enumerate(run_comparison(spec.name, methods, spps, out, ev, reference, mode=s.mode,
                                                      filter_name=s.filter, seed=s.seed, width=spec.width,
                                                      height=spec.height)):
                yield {"pass": i + 1, "passes": total, "label": f"{record['spec']['method']} {record['spec']['spp']}"}
        self._out = out

    def finish(self, context, state):
        settings(context).output_dir = str(self._out.parent)
        self.report({"INFO"}, f"Sampling Lab: results in {self._out}")


class SAMPLING_OT_build_board(bpy.types.Operator):
    """Build the comparison board scene from a results folder"""

    bl_idname = "sampling.build_board"
    bl_label = "Build Board"

    directory: bpy.props.StringProperty(name="Results Folder", subtype="DIR_PATH")

    def execute(self, context):
        from .board import build_board

        folder = Path(bpy.path.abspath(self.directory or str(output_dir(settings(context)))))
        try:
            scene, placements, _ = build_board(folder)
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        scene["sampling_lab_results"] = str(folder)
        if context.window is not None:
            context.window.scene = scene
        self.report({"INFO"}, f"Sampling Lab: board with {len(placements)} tiles")
        return {"FINISHED"}


class SAMPLING_OT_export_board(bpy.types.Operator):
    """Render the active board scene to board.png (pixel-exact tiles) and save board.blend"""

    bl_idname = "sampling.export_board"
    bl_label = "Export Board"

    def execute(self, context):
        from .board import export_board

        scene = context.scene
        if "sampling_lab_board" not in scene:
            self.report({"ERROR"}, "board: the active scene is not a Sampling Lab board; build one first")
            return {"CANCELLED"}
        folder = Path(scene.get("sampling_lab_results", str(output_dir(settings(context)))))
        path = export_board(scene, folder / "board.png", folder / "board.blend")
        self.report({"INFO"}, f"Sampling Lab: wrote {path}")
        return {"FINISHED"}


class SAMPLING_OT_classroom(bpy.types.Operator):
    """Run a classroom preset: one figure of the lecture, written as a PNG"""

    bl_idname = "sampling.classroom"
    bl_label = "Classroom Preset"

    preset: bpy.props.EnumProperty(name="Preset", items=_preset_items)

    def execute(self, context):
        from .classroom import run_preset

        try:
            path = run_preset(self.preset, output_dir(settings(context)) / "classroom")
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        image = bpy.data.images.load(str(path), check_existing=False)
        image.name = f"Sampling Lab {self.preset}"
        self.report({"INFO"}, f"Sampling Lab: wrote {path}")
        return {"FINISHED"}


def _draw_pattern(layout, s):
    col = layout.column()
    col.prop(s, "method")
    col.prop(s, "count")
    col.prop(s, "dim")
    col.prop(s, "seed")
    for name in METHODS[s.method].params:
        if name.name in _PARAM_PROPS:
            col.prop(s, name.name)
    col.operator(SAMPLING_OT_add_pattern.bl_idname, icon="POINTCLOUD_DATA")


def _draw_render(layout, s):
    col = layout.column()
    col.prop(s, "spp")
    col.prop(s, "mode")
    col.prop(s, "filter")
    col.prop(s, "filter_radius")
    col.prop(s, "output_dir")
    col.operator(SAMPLING_OT_render.bl_idname, icon="RENDER_STILL")


class VIEW3D_PT_sampling_pattern(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sampling"
    bl_label = "Pattern"

    def draw(self, context):
        _draw_pattern(self.layout, settings(context))


class VIEW3D_PT_sampling_render(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sampling"
    bl_label = "Render"

    def draw(self, context):
        _draw_render(self.layout, settings(context))


class VIEW3D_PT_sampling_compare(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sampling"
    bl_label = "Scenes and Boards"

    def draw(self, context):
        s = settings(context)
        col = self.layout.column()
        col.operator_menu_enum(SAMPLING_OT_add_alias_scene.bl_idname, "scene_name")
        col.prop(s, "scene_name")
        col.prop(s, "compare_methods")
        col.prop(s, "compare_spp")
        col.operator(SAMPLING_OT_render_comparison.bl_idname)
        col.operator(SAMPLING_OT_build_board.bl_idname)
        col.operator(SAMPLING_OT_export_board.bl_idname)


class VIEW3D_PT_sampling_classroom(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sampling"
    bl_label = "Classroom"

    def draw(self, context):
        from .classroom import PRESETS

        col = self.layout.column(align=True)
        for preset in PRESETS.values():
            col.operator(SAMPLING_OT_classroom.bl_idname, text=preset.title).preset = preset.name


class RENDER_PT_sampling_render(bpy.types.Panel):
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"
    bl_label = "Sampling Lab"

    def draw(self, context):
        s = settings(context)
        self.layout.prop(s, "method")
        _draw_render(self.layout, s)


classes = (SamplingSettings, SAMPLING_OT_add_pattern, SAMPLING_OT_add_alias_scene, SAMPLING_OT_render,
           SAMPLING_OT_render_comparison, SAMPLING_OT_build_board, SAMPLING_OT_export_board, SAMPLING_OT_classroom,
           VIEW3D_PT_sampling_pattern, VIEW3D_PT_sampling_render, VIEW3D_PT_sampling_compare,
           VIEW3D_PT_sampling_classroom, RENDER_PT_sampling_render)


def _add_menu(self, context):
    self.layout.operator(SAMPLING_OT_add_pattern.bl_idname, icon="POINTCLOUD_DATA")


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.sampling_lab = bpy.props.PointerProperty(type=SamplingSettings)
    bpy.types.VIEW3D_MT_add.append(_add_menu)


def unregister():
    bpy.types.VIEW3D_MT_add.remove(_add_menu)
    del bpy.types.Scene.sampling_lab
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
