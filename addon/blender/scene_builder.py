"""Builds a Blender scene from a scene file: camera, emission-only procedural materials, world."""

from __future__ import annotations

import math

import bpy

from ..core.scene_spec import SceneSpec, load_scene


def _emission_material(name: str):
    mat = bpy.data.materials.new(name)
    nt = mat.node_tree
    for node in list(nt.nodes):
        nt.nodes.remove(node)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    emission = nt.nodes.new("ShaderNodeEmission")
    nt.links.new(emission.outputs[0], out.inputs["Surface"])
    return mat, nt, emission


def _math(nt, op, a, b=None):
    node = nt.nodes.new("ShaderNodeMath")
    node.operation = op
    for i, v in enumerate((a, b)):
        if v is None:
            continue
        if isinstance(v, (int, float)):
            node.inputs[i].default_value = v
        else:
            nt.links.new(v, node.inputs[i])
    return node.outputs[0]


def _checker_material(p: dict):
    mat, nt, emission = _emission_material("SamplingLab Checker")
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    nt.links.new(geo.outputs["Position"], sep.inputs[0])
    s = float(p.get("square", 0.5))
    fx = _math(nt, "FLOOR", _math(nt, "DIVIDE", sep.outputs[0], s))
    fy = _math(nt, "FLOOR", _math(nt, "DIVIDE", sep.outputs[1], s))
    parity = _math(nt, "FLOORED_MODULO", _math(nt, "ADD", fx, fy), 2.0)
    mix = nt.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.inputs["A"].default_value = (*p["color_a"], 1.0)
    mix.inputs["B"].default_value = (*p["color_b"], 1.0)
    nt.links.new(parity, mix.inputs["Factor"])
    nt.links.new(mix.outputs["Result"], emission.inputs["Color"])
    return mat


def _plane_coordinates(extent: float) -> list[float]:
    """Grid lines: 0.5 apart up to 16, then doubling. Small triangles near the camera keep
    Cycles' float32 hit positions exact to ~2e-6 (one huge quad would give ~2e-4)."""
    near = [0.5 * i for i in range(33)]
    far = [32.0 * 2**i for i in range(int(math.log2(max(extent, 32.0) / 32.0)) + 1)]
    pos = sorted({v for v in near + far if v < extent} | {extent})
    return sorted({-v for v in pos} | set(pos))


def _grid_plane(name: str, extent: float):
    coords = _plane_coordinates(extent)
    n = len(coords)
    verts = [(x, y, 0.0) for y in coords for x in coords]
    faces = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i)
             for j in range(n - 1) for i in range(n - 1)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return mesh


def _build_checkerboard(scene, spec: SceneSpec):
    p = spec.params
    mesh = _grid_plane("SamplingLab Plane", float(p.get("extent", 4000.0)))
    mesh.materials.append(_checker_material(p))
    obj = bpy.data.objects.new("Checkerboard", mesh)
    scene.collection.objects.link(obj)


BUILDERS = {"checkerboard": _build_checkerboard}


def _world(scene, colour):
    world = bpy.data.worlds.new("SamplingLab World")
    nt = world.node_tree
    bg = nt.nodes.get("Background") or nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Color"].default_value = (*colour, 1.0)
    bg.inputs["Strength"].default_value = 1.0
    scene.world = world


def _camera(scene, spec: SceneSpec):
    c = spec.camera
    data = bpy.data.cameras.new("SamplingLab Camera")
    data.type = c.type
    data.lens = c.lens
    data.sensor_width = c.sensor_width
    data.sensor_fit = "AUTO"
    data.ortho_scale = c.ortho_scale
    data.shift_x, data.shift_y = c.shift
    data.clip_start, data.clip_end = 0.01, 1.0e5
    obj = bpy.data.objects.new("SamplingLab Camera", data)
    obj.location = c.location
    obj.rotation_mode = "XYZ"
    obj.rotation_euler = [math.radians(a) for a in c.rotation_deg]
    scene.collection.objects.link(obj)
    scene.camera = obj


def build_scene(name_or_spec, scene=None):
    """Create (or fill) a Blender scene from a scene name, file or SceneSpec; returns the scene."""
    spec = name_or_spec if isinstance(name_or_spec, SceneSpec) else load_scene(name_or_spec)
    if spec.kind not in BUILDERS:
        raise ValueError(f"scene: kind {spec.kind!r} has no builder; have {', '.join(BUILDERS)}")
    scene = scene or bpy.data.scenes.new(f"SamplingLab {spec.name}")
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = spec.width, spec.height, 100
    r.fps = spec.fps
    scene.frame_start, scene.frame_end = spec.frame_range
    scene.frame_current = spec.frame
    scene.cycles.max_bounces = 0  # emission only: nothing here needs light transport
    scene.view_settings.view_transform = "Standard"
    _world(scene, spec.params.get("background", (0.0, 0.0, 0.0)))
    _camera(scene, spec)
    BUILDERS[spec.kind](scene, spec)
    scene["sampling_lab_scene"] = spec.name
    return scene
