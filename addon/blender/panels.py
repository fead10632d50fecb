"""The add-on's panels and its Add-menu entry: the sidebar tab "Sampling" and Properties > Render.

The pattern panel draws the chosen method's parameters from the registry (properties.ui_params), so a
new method needs no drawing code.
"""

from __future__ import annotations

import json

import bpy

from ..core.measures.analysis import L2_LABELS
from ..core.samplers.registry import METHODS
from . import operators as ops
from .properties import method_params, param_group, ui_params, use_name

# What the Pattern panel calls each stored measure (the L2 discrepancies, then the frontier measures).
MEASURE_LABELS = {**L2_LABELS, "effective_nyquist": "effective Nyquist (psa)", "oscillation": "oscillation (psa)",
                  "t_value": "t of the (t, m, 2)-net", "diaphony": "diaphony (UTK-normalized)"}


class SidebarPanel:
    """What every sidebar panel shares: the 3D view's N panel, tab Sampling."""

    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sampling"


def draw_method_params(layout, s) -> None:
    """The chosen method's parameters (of any group with the pattern settings); an optional one has a toggle
    (off: the method derives it)."""
    group = param_group(s)
    if group is None:  # registered after the add-on: shown once it is enabled again
        return
    for p in ui_params(METHODS[s.method]):
        if p.optional:
            row = layout.row(align=True)
            row.prop(group, use_name(p), text="")
            value = row.row(align=True)
            value.active = getattr(group, use_name(p))
            value.prop(group, p.name)
        else:
            layout.prop(group, p.name)


PATTERN_FIELDS = ("method", "count", "dim", "seed", "domain")  # drawn first, then the method's own parameters
RENDER_SETTINGS = ("spp", "time_samples", "mode", "filter", "filter_radius", "output_dir")


def draw_pattern_settings(layout, g) -> None:
    """A group's pattern settings (the scene's, a pattern object's, Add's operator properties)."""
    for name in PATTERN_FIELDS:
        layout.prop(g, name)
    draw_method_params(layout, g)
    layout.prop(g, "project")
    if g.project:
        layout.prop(g, "projection")
    layout.prop(g, "overlay")
    if g.overlay == "INTERVALS":
        layout.prop(g, "overlay_a")


def draw_pattern(layout, s, obj=None) -> None:
    """The active pattern object's own settings (live: its points follow every edit), else the scene's for the
    next Add; the Add button; and the active pattern's discrepancies."""
    col = layout.column()
    g = obj.sampling_lab_pattern if obj is not None and getattr(obj, "sampling_lab_pattern", None) is not None \
        and obj.sampling_lab_pattern.live else None
    if g is not None:
        col.label(text=f"{obj.name} (live)", icon="POINTCLOUD_DATA")
    draw_pattern_settings(col, g if g is not None else s)
    if g is not None:
        from .live import live_limit

        limit = live_limit(METHODS[g.method], method_params(g))
        if limit is not None:
            col.label(text=f"{METHODS[g.method].label}: live up to {limit} points (slow per point)", icon="INFO")
        col.prop(g, "spectrum")
        if g.status:
            col.label(text=g.status, icon="ERROR")
        row = col.row(align=True)
        row.operator(ops.SAMPLING_OT_regenerate_pattern.bl_idname, icon="FILE_REFRESH")
        if "sampling_lab_measures" not in obj:
            row.operator(ops.SAMPLING_OT_measure_pattern.bl_idname)
    col.operator(ops.SAMPLING_OT_add_pattern.bl_idname, icon="POINTCLOUD_DATA")
    col.operator(ops.SAMPLING_OT_import_points.bl_idname, icon="IMPORT")
    col.operator(ops.SAMPLING_OT_add_gallery.bl_idname, icon="IMGDISPLAY")
    gallery = getattr(obj, "sampling_lab_gallery", None) if obj is not None else None
    if gallery is not None and gallery.live:
        box = col.box()
        box.label(text=f"{obj.name}: {gallery.family.lower()}")
        box.prop(gallery, "count")
        box.prop(gallery, "seed")
    stored = obj.get("sampling_lab_measures") if obj is not None else None
    if stored:
        measured = json.loads(stored)
        box = col.box()
        on = measured.pop("measured_on", None)
        box.label(text=f"{obj.name} ({measured.pop('dim')}-D): discrepancies" + (f", of its {on}" if on else ""))
        for key, value in measured.items():
            box.label(text=f"{MEASURE_LABELS.get(key, key.replace('_', ' '))}: {value:.4g}")


def draw_render(layout, s) -> None:
    col = layout.column()
    for name in RENDER_SETTINGS:
        col.prop(s, name)
        if name == "filter" and s.filter == "mitchell":
            col.prop(s, "filter_b")
            col.prop(s, "filter_c")
    col.operator(ops.SAMPLING_OT_render.bl_idname, icon="RENDER_STILL")


class VIEW3D_PT_sampling_pattern(SidebarPanel, bpy.types.Panel):
    bl_label = "Pattern"

    def draw(self, context):
        draw_pattern(self.layout, context.scene.sampling_lab, context.active_object)


class VIEW3D_PT_sampling_render(SidebarPanel, bpy.types.Panel):
    bl_label = "Render"

    def draw(self, context):
        draw_render(self.layout, context.scene.sampling_lab)


class VIEW3D_PT_sampling_compare(SidebarPanel, bpy.types.Panel):
    bl_label = "Scenes and Boards"

    def draw(self, context):
        s = context.scene.sampling_lab
        col = self.layout.column()
        col.operator_menu_enum(ops.SAMPLING_OT_add_alias_scene.bl_idname, "scene_name")
        col.prop(s, "scene_name")
        col.prop(s, "compare_methods")
        col.prop(s, "compare_spp")
        col.operator(ops.SAMPLING_OT_render_comparison.bl_idname)
        col.operator(ops.SAMPLING_OT_build_board.bl_idname)
        col.operator(ops.SAMPLING_OT_export_board.bl_idname)


class VIEW3D_PT_sampling_classroom(SidebarPanel, bpy.types.Panel):
    bl_label = "Classroom"

    def draw(self, context):
        from ..core.figures.classroom import PRESETS

        col = self.layout.column(align=True)
        for preset in PRESETS.values():
            row = col.row(align=True)
            row.operator(ops.SAMPLING_OT_classroom.bl_idname, text=preset.title).preset = preset.name
            row.operator(ops.SAMPLING_OT_classroom_open.bl_idname, text="", icon="SCENE_DATA").preset = preset.name


class RENDER_PT_sampling_render(bpy.types.Panel):
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"
    bl_label = "Sampling Lab"

    def draw(self, context):
        s = context.scene.sampling_lab
        self.layout.prop(s, "method")
        draw_render(self.layout, s)


def add_menu(self, context):
    """View3D > Add: Add Sampling Pattern, Import Points, Add Pattern Gallery."""
    self.layout.operator(ops.SAMPLING_OT_add_pattern.bl_idname, icon="POINTCLOUD_DATA")
    self.layout.operator(ops.SAMPLING_OT_import_points.bl_idname, icon="IMPORT")
    self.layout.operator_menu_enum(ops.SAMPLING_OT_add_gallery.bl_idname, "family", icon="IMGDISPLAY")


classes = (VIEW3D_PT_sampling_pattern, VIEW3D_PT_sampling_render, VIEW3D_PT_sampling_compare,
           VIEW3D_PT_sampling_classroom, RENDER_PT_sampling_render)
