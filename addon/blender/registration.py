"""Registration of the add-on's classes: one tuple, registered in order, unregistered in reverse."""

from __future__ import annotations

import bpy

from ..core.registry import METHODS, generate


def _method_items(self, context):
    return [(m.name, m.label, m.description) for m in METHODS.values()]


class SamplingSettings(bpy.types.PropertyGroup):
    method: bpy.props.EnumProperty(name="Method", items=_method_items, description="Sampling method")
    count: bpy.props.IntProperty(name="Samples", default=64, min=1, max=1_000_000,
                                 description="Number of points of the pattern")
    dim: bpy.props.IntProperty(name="Dimensions", default=2, min=1, max=10)
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)
    amplitude: bpy.props.FloatProperty(name="Amplitude", default=0.5, min=0.0, max=1.0,
                                       description="Semi-jitter box size as a fraction of the cell")
    quality: bpy.props.IntProperty(name="Quality q", default=10, min=1, max=1000,
                                   description="Best-candidate candidates per existing sample")
    scramble: bpy.props.BoolProperty(name="Scramble", default=False)


def method_params(settings) -> dict:
    """The settings that the chosen method has (the registry decides which)."""
    names = {p.name for p in METHODS[settings.method].params}
    return {k: getattr(settings, k) for k in ("amplitude", "quality", "scramble") if k in names}


class SAMPLING_OT_add_pattern(bpy.types.Operator):
    """Add the chosen sampling pattern as a point-cloud object"""

    bl_idname = "sampling.add_pattern"
    bl_label = "Add Sampling Pattern"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        from .pointcloud import pattern_object

        s = context.scene.sampling_lab
        try:
            pts = generate(s.method, s.count, dim=s.dim, seed=s.seed, **method_params(s))
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        pattern_object(pts, f"{s.method} {s.count}")
        return {"FINISHED"}


class SAMPLING_OT_add_alias_scene(bpy.types.Operator):
    """Build one of the lecture's alias scenes from its scene file"""

    bl_idname = "sampling.add_alias_scene"
    bl_label = "Add Alias Scene"

    scene_name: bpy.props.EnumProperty(
        name="Scene", items=lambda self, ctx: [(n, n, "") for n in _scene_names()])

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


def _scene_names():
    from ..core.scene_spec import scene_names

    return scene_names()


class VIEW3D_PT_sampling_pattern(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sampling"
    bl_label = "Sampling Pattern"

    def draw(self, context):
        s = context.scene.sampling_lab
        col = self.layout.column()
        col.prop(s, "method")
        col.prop(s, "count")
        col.prop(s, "dim")
        col.prop(s, "seed")
        for name in method_params(s):
            col.prop(s, name)
        col.operator(SAMPLING_OT_add_pattern.bl_idname)
        col.operator_menu_enum(SAMPLING_OT_add_alias_scene.bl_idname, "scene_name")


classes = (SamplingSettings, SAMPLING_OT_add_pattern, SAMPLING_OT_add_alias_scene, VIEW3D_PT_sampling_pattern)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.sampling_lab = bpy.props.PointerProperty(type=SamplingSettings)


def unregister():
    del bpy.types.Scene.sampling_lab
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
