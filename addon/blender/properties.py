"""The settings on the scene: one SamplingSettings group (scene.sampling_lab); on each pattern object its own
PatternSettings (obj.sampling_lab_pattern), whose every edit regenerates that object's points (live.py).

The pattern's settings (method, count, dim, seed, the method's parameters, projection, overlay) are one
definition, pattern_annotations(), shared by the scene's group (the next Add), the object's group (live, with
update callbacks) and Add Sampling Pattern's own operator properties (F9).

Each method's parameters are generated from the registry's Param (kind, range, default,
description) into a group of their own, s.params.<method>.<param>, so a new method needs no
UI code. They are generated when the add-on registers (properties.classes()), so a method
added to METHODS shows after the add-on is enabled again.
"""

import tempfile
import zlib
from pathlib import Path

import bpy

from ..core.render.filters import FILTERS, MITCHELL_PREFIX
from ..core.samplers.decorrelation import MODES
from ..core.samplers.registry import METHODS, Method, Param
from .runs import METHOD_MODE  # the method's own mode (runs.request.resolve_mode): default_mode, else shift

_MODE_ITEMS = [(METHOD_MODE, "Method's Own", "The method's own decorrelation (regular: shared, sobol_owen: "
                                             "independent, else shift), as render, compare and the study use")] + [
    (m, m.replace("_", " ").title(), f"Per-pixel decorrelation: {m}") for m in MODES]
_FILTER_ITEMS = [(f, f.replace("_", " ").title(), f"Reconstruction filter {f}") for f in FILTERS]
UI_KINDS = (bool, int, float, str)  # Param kinds a property can hold (not arrays such as a density map)


def scene_items(self, context):
    from ..core.scenes.scene_spec import load_scene, scene_names

    return [(n, load_scene(n).title, f"Alias scene {n}") for n in scene_names()]


def preset_items(self, context):
    from ..core.figures.classroom import PRESETS

    return [(p.name, p.title, p.title) for p in PRESETS.values()]


ADDON_PACKAGE = __package__.rsplit(".", 1)[0]  # the extension's package: its preferences' bl_idname
DEFAULT_FOLDER = "sampling_lab"  # under the system's temporary folder when neither Output nor the preference is set


def preferences():
    """The add-on's preferences, or None when it is not enabled as an add-on (imported from a source tree)."""
    addon = bpy.context.preferences.addons.get(ADDON_PACKAGE)
    return addon.preferences if addon is not None else None


def _default_dir() -> str:
    """Where files go when the scene's Output is empty: the preference's Output, else Blender's way for renders
    (render output defaults to the temporary folder): <system temp>/sampling_lab. Never the extension's folder
    unless the user chose it."""
    prefs = preferences()
    if prefs is not None and prefs.output_dir:
        return bpy.path.abspath(prefs.output_dir)
    return str(Path(tempfile.gettempdir()) / DEFAULT_FOLDER)


class SamplingLabPreferences(bpy.types.AddonPreferences):
    """Sampling Lab's preferences: the default Output of every scene."""

    bl_idname = ADDON_PACKAGE

    output_dir: bpy.props.StringProperty(
        name="Default Output", subtype="DIR_PATH", default="",
        description="Folder for renders, results and boards when a scene's Output is empty "
                    f"(empty: the system's temporary folder, {DEFAULT_FOLDER})")

    def draw(self, context):
        self.layout.prop(self, "output_dir")
        self.layout.label(text=f"Files go to: {_default_dir()} (when a scene's Output is empty)")


def ui_params(m: Method) -> list[Param]:
    """The parameters of a method that the UI shows, in registry order."""
    return [p for p in m.params if p.kind in UI_KINDS]


def label(p: Param) -> str:
    return p.name.replace("_", " ").title()


def _bounds(p: Param) -> dict:
    out = {}
    if p.minimum is not None:
        out["min"] = p.kind(p.minimum)
    if p.maximum is not None:
        out["max"] = p.kind(p.maximum)
    return out


def _param_changed(self, context):
    """A method parameter changed: regenerate the pattern object that owns it (a scene's or an operator's
    parameters belong to no pattern object: nothing to do)."""
    owner = self.id_data
    if isinstance(owner, bpy.types.Object):
        _pattern_changed(owner.sampling_lab_pattern, context)


def _pattern_changed(self, context):
    """A live pattern object's setting changed: its points (and overlay, spectrum) follow, in place."""
    owner = self.id_data
    if isinstance(owner, bpy.types.Object) and self.live:
        from .live import regenerate

        regenerate(owner)
        scene = getattr(context, "scene", None)
        if scene is not None and getattr(scene, "sampling_lab", None) is not None:
            remember(self, scene.sampling_lab)


def remember(g, s) -> None:
    """A pattern object's settings become the scene's (what Add Sampling Pattern starts from next): the pattern
    settings and the chosen method's parameters."""
    for key in PATTERN_SETTINGS:
        if key == "params":
            source, target = param_group(g), param_group(s, g.method)
            if source is not None and target is not None:
                copy_group(source, target)
            continue
        value = getattr(g, key)
        value = tuple(value) if key == "projection" else value
        if (tuple(getattr(s, key)) if key == "projection" else getattr(s, key)) != value:
            setattr(s, key, value)


def param_property(p: Param):
    """The bpy property of one registry parameter: its kind, range, default and description."""
    update = _param_changed
    if p.kind is bool:
        return bpy.props.BoolProperty(name=label(p), default=bool(p.default), description=p.description,
                                      update=update)
    if p.kind is str:  # one of p.choices
        items = [(c, c.replace("_", " ").title(), f"{label(p)}: {c}") for c in p.choices]
        return bpy.props.EnumProperty(name=label(p), items=items, default=p.default, description=p.description,
                                      update=update)
    bounds = _bounds(p)
    if p.default is not None:
        default = p.kind(p.default)
    else:  # optional ("derived" when None): the value shown once the user sets it
        default = bounds.get("min", p.kind(0))
    if p.kind is int:
        return bpy.props.IntProperty(name=label(p), default=default, description=p.description, update=update,
                                     **bounds)
    return bpy.props.FloatProperty(name=label(p), default=default, description=p.description, update=update,
                                   **bounds)


def use_name(p: Param) -> str:
    """The toggle of an optional parameter: off means None (the method derives the value)."""
    return f"use_{p.name}"


def _param_group(m: Method) -> type:
    annotations = {}
    for p in ui_params(m):
        annotations[p.name] = param_property(p)
        if p.optional:
            annotations[use_name(p)] = bpy.props.BoolProperty(
                name=f"Set {label(p)}", default=False, description=f"Off: {p.description}", update=_param_changed)
    return type(f"SAMPLING_PG_params_{m.name}", (bpy.types.PropertyGroup,),
                {"__annotations__": annotations, "__module__": __name__, "__doc__": f"Parameters of {m.label}"})


def _enum_number(name: str) -> int:
    """A stable number per method name: a .blend stores the number, so reordering the registry keeps it."""
    return zlib.crc32(name.encode()) & 0x7FFFFFFF


def method_items() -> list[tuple[str, str, str, int]]:
    items = [(m.name, m.label, m.description, _enum_number(m.name)) for m in METHODS.values()]
    assert len({i[3] for i in items}) == len(items), "two method names share an enum number"
    return items


PATTERN_SETTINGS = ("method", "count", "dim", "seed", "params", "domain", "project", "projection", "overlay",
                    "overlay_a")


def pattern_annotations(update=None, method_params_type=None) -> dict:
    """The pattern's settings as bpy properties, one definition for the scene's group, a pattern object's
    group (update: its regeneration) and Add Sampling Pattern's operator properties. `method` and `params` come
    from the registry (method_params_type: the generated group of every method's parameters)."""
    kw = {"update": update} if update is not None else {}
    out = {
        "count": bpy.props.IntProperty(name="Points", default=64, min=1, max=1_000_000,
                                       description="Number of points of the pattern", **kw),
        "dim": bpy.props.IntProperty(name="Dimensions", default=2, min=1, max=10, **kw),
        "seed": bpy.props.IntProperty(name="Seed", default=0, min=0, **kw),
        "projection": bpy.props.IntVectorProperty(name="Show Dimensions", size=2, default=(0, 1), min=0, max=9,
                                                  description="The two dimensions (0-based) a d-D set is shown in "
                                                              "when Project is on", **kw),
        "project": bpy.props.BoolProperty(name="Project to 2-D", default=False,
                                          description="Show the projection onto Show Dimensions instead of the "
                                                      "first three dimensions", **kw),
        "overlay": bpy.props.EnumProperty(name="Overlay", default="NONE", items=[
            ("NONE", "None", "No boxes"),
            ("INTERVALS", "Elementary Intervals", "The 2^-a x 2^-(m-a) boxes of a (0,m,2)-net of n = 2^m points"),
            ("STRATA", "Strata", "The sqrt(n) x sqrt(n) strata of a jittered grid")], **kw),
        "domain": bpy.props.EnumProperty(name="Domain", default="square", items=[
            ("square", "Unit Square", "The pattern in the unit square"),
            ("disc", "Disc", "Dimensions 0, 1 in the disc of radius 0.5 centred at (0.5, 0.5): Shirley & Chiu's "
                             "concentric map (strata survive); Poisson disk and best candidate natively")], **kw),
        "overlay_a": bpy.props.IntProperty(name="Interval Shape a", default=-1, min=-1, max=16,
                                           description="Boxes 2^-a wide and 2^-(m-a) high (-1: a = m // 2)", **kw),
    }
    if method_params_type is not None:
        out["method"] = bpy.props.EnumProperty(name="Method", items=method_items(), default=next(iter(METHODS)),
                                               description="Sampling method", **kw)
        out["params"] = bpy.props.PointerProperty(type=method_params_type)
    return out


class PatternSettings(bpy.types.PropertyGroup):
    """A pattern object's own settings (obj.sampling_lab_pattern): every edit regenerates its points in place.
    The pattern settings are added by classes(); `live` marks an object the add-on made (and keeps live)."""

    live: bpy.props.BoolProperty(name="Live", default=False,
                                 description="Regenerate the points when a setting changes")
    spectrum: bpy.props.BoolProperty(name="Show Spectrum", default=False, update=_pattern_changed,
                                     description="Keep the pattern's periodogram as an image (updated with the "
                                                 "points, shown in an Image Editor)")
    status: bpy.props.StringProperty(name="Status", default="",
                                     description="Why the last edit was not applied (empty when it was)")
    overlay_object: bpy.props.PointerProperty(name="Overlay Object", type=bpy.types.Object)


def _gallery_changed(self, context):
    from .live import gallery_changed

    gallery_changed(self, context)


def family_items(self=None, context=None):
    families = sorted({m.family for m in METHODS.values()})
    return [("ALL", "All", "Every method"),
            *((f, f.replace("-", " ").title(), f"The {f} methods") for f in families)]


_FAMILY_ITEMS = family_items()  # kept alive: Blender holds the strings of an enum's items


class GallerySettings(bpy.types.PropertyGroup):
    """A gallery's settings (on its empty, obj.sampling_lab_gallery): its count and seed drive every member."""

    live: bpy.props.BoolProperty(name="Live", default=False)
    family: bpy.props.EnumProperty(name="Family", items=_FAMILY_ITEMS, default="ALL",
                                   description="The methods shown: one family of the registry, or all")
    count: bpy.props.IntProperty(name="Points", default=256, min=1, max=1_000_000, update=_gallery_changed,
                                 description="Points of every pattern (each method's nearest allowed count)")
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0, update=_gallery_changed)


def _time_samples_changed(self, context):
    """Kept as the scene's sampling_lab_time_samples too (what a live scene stores and Render reads)."""
    owner = self.id_data
    if isinstance(owner, bpy.types.Scene):
        owner[TIME_SAMPLES_KEY] = int(self.time_samples)


TIME_SAMPLES_KEY = "sampling_lab_time_samples"


def time_samples(scene) -> int:
    """The time samples Render with Pattern takes: the scene's sampling_lab_time_samples (a live scene's, or the
    panel's Time Samples), else 1."""
    return int(scene.get(TIME_SAMPLES_KEY, getattr(scene.sampling_lab, "time_samples", 1)))


class SamplingSettings(bpy.types.PropertyGroup):
    """Sampling Lab's settings; the pattern's (method, count, ..., params) are added by classes()."""

    spp: bpy.props.IntProperty(name="Samples per Pixel", default=16, min=1, max=65536)
    time_samples: bpy.props.IntProperty(name="Time Samples", default=1, min=1, max=1024, update=_time_samples_changed,
                                        description="Times within the frame's shutter each pixel is sampled at "
                                                    "(motion blur; 1: the frame's time)")
    mode: bpy.props.EnumProperty(name="Decorrelation", items=_MODE_ITEMS, default=METHOD_MODE)
    filter: bpy.props.EnumProperty(name="Filter", items=_FILTER_ITEMS, default="box")
    filter_radius: bpy.props.FloatProperty(name="Filter Radius", default=0.0, min=0.0, max=8.0,
                                           description="Pixels (0: the filter's default)")
    filter_b: bpy.props.FloatProperty(name="Mitchell B", default=1.0 / 3.0, min=0.0, max=1.0,
                                      description="Mitchell-Netravali B (B = C = 1/3: Mitchell's choice; "
                                                  "B = 0, C = 0.5: Catmull-Rom; B = 1, C = 0: cubic B-spline)")
    filter_c: bpy.props.FloatProperty(name="Mitchell C", default=1.0 / 3.0, min=0.0, max=1.0,
                                      description="Mitchell-Netravali C")
    scene_name: bpy.props.EnumProperty(name="Alias Scene", items=scene_items)
    compare_methods: bpy.props.StringProperty(name="Methods", default="regular,jitter,halton,poisson",
                                              description="Comma-separated methods for the comparison")
    compare_spp: bpy.props.StringProperty(name="SPP List", default="1,16", description="Comma-separated spp")
    output_dir: bpy.props.StringProperty(name="Output", subtype="DIR_PATH", default="",
                                         description="Folder for renders, results and boards")
    preset: bpy.props.EnumProperty(name="Preset", items=preset_items)


def classes() -> tuple:
    """The property groups in registration order (parameter groups before the groups that point to them),
    generated from METHODS as it is now."""
    groups = {name: _param_group(m) for name, m in METHODS.items()}
    params = type("SAMPLING_PG_method_params", (bpy.types.PropertyGroup,), {
        "__annotations__": {name: bpy.props.PointerProperty(type=g) for name, g in groups.items()},
        "__module__": __name__, "__doc__": "Every method's parameters"})
    global METHOD_PARAMS_TYPE
    METHOD_PARAMS_TYPE = params
    SamplingSettings.__annotations__.update(pattern_annotations(method_params_type=params))
    PatternSettings.__annotations__.update(pattern_annotations(_pattern_changed, params))
    return (*groups.values(), params, SamplingSettings, PatternSettings, GallerySettings, SamplingLabPreferences)


METHOD_PARAMS_TYPE = None  # the generated group of every method's parameters (classes() makes it)


def copy_group(source, target) -> None:
    """Copy a property group's values (nested groups too) onto another of the same type; read-only and
    pointer-to-ID properties are left alone."""
    have = target.bl_rna.properties
    for prop in source.bl_rna.properties:
        key = prop.identifier
        if key == "rna_type" or key not in have:
            continue
        if prop.type == "POINTER":
            sub = getattr(source, key)
            if isinstance(sub, bpy.types.PropertyGroup):
                copy_group(sub, getattr(target, key))
            continue
        if prop.is_readonly:
            continue
        value = getattr(source, key)
        if getattr(prop, "is_array", False):
            value = tuple(value)
        try:
            setattr(target, key, value)
        except (TypeError, ValueError):  # a dynamic enum whose item is gone: keep the target's
            pass


def copy_settings(source_scene, target_scene) -> None:
    """The Sampling Lab settings of one scene onto another (a scene the add-on creates follows the user's)."""
    source = getattr(source_scene, "sampling_lab", None)
    target = getattr(target_scene, "sampling_lab", None)
    if source is not None and target is not None and source_scene != target_scene:
        copy_group(source, target)


def settings(context) -> SamplingSettings:
    return context.scene.sampling_lab


def param_group(s: SamplingSettings, name: str | None = None):
    """The parameter group of a method (the chosen one by default), or None if the registry got the
    method after the add-on registered."""
    return getattr(s.params, name or s.method, None)


def method_params(s: SamplingSettings) -> dict:
    """The chosen method's parameters as generate() takes them; an optional one left unset is omitted."""
    group = param_group(s)
    values = {}
    for p in ui_params(METHODS[s.method]) if group is not None else ():
        if p.optional and not getattr(group, use_name(p)):
            continue
        value = getattr(group, p.name)
        if p.kind is float:  # Blender keeps floats in float32: a value at a bound may round past it
            lo = -float("inf") if p.minimum is None else p.minimum
            hi = float("inf") if p.maximum is None else p.maximum
            value = min(max(float(value), lo), hi)
        values[p.name] = value
    return values


def filter_name(s: SamplingSettings) -> str:
    """The filter the settings name: the enum's, or "mitchell:B,C" for a Mitchell filter with its own B, C
    (B = C = 1/3, as float32 stores them, is plain "mitchell")."""
    if s.filter != "mitchell" or max(abs(s.filter_b - 1 / 3), abs(s.filter_c - 1 / 3)) < 1e-6:
        return s.filter
    return f"{MITCHELL_PREFIX}{s.filter_b:.6g},{s.filter_c:.6g}"


def output_dir(s: SamplingSettings) -> Path:
    return Path(bpy.path.abspath(s.output_dir) if s.output_dir else _default_dir())
