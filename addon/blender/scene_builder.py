"""Builds a Blender scene from a scene file: camera, emission-only procedural materials, world."""

from __future__ import annotations

import contextlib
import math

import bpy

from ..core.scenes.scene_spec import SceneSpec, load_scene
from .compat import node_tree
from .materials import emission_material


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


def _position(nt, space: str = "world"):
    """(x, y, z) sockets of the shading point: world position or object-space coordinates."""
    if space == "world":
        source = nt.nodes.new("ShaderNodeNewGeometry").outputs["Position"]
    else:
        source = nt.nodes.new("ShaderNodeTexCoord").outputs["Object"]
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    nt.links.new(source, sep.inputs[0])
    return sep.outputs[0], sep.outputs[1], sep.outputs[2]


def _mix(nt, factor, a, b):
    """Colour a where factor = 0, b where factor = 1."""
    node = nt.nodes.new("ShaderNodeMix")
    node.data_type = "RGBA"
    for socket, value in (("A", a), ("B", b)):
        if isinstance(value, (list, tuple)):
            node.inputs[socket].default_value = (*value, 1.0)
        else:
            nt.links.new(value, node.inputs[socket])
    nt.links.new(factor, node.inputs["Factor"])
    return node.outputs["Result"]


def _linear(nt, a, x, b, y):
    """a*x + b*y for constants a, b and sockets x, y."""
    return _math(nt, "ADD", _math(nt, "MULTIPLY", x, a), _math(nt, "MULTIPLY", y, b))


SIGNATURE_AOV = "sampling_lab_signature"


def _material(name: str, colour_of):
    """An emission material whose colour socket colour_of(node_tree) builds. A builder may also
    return the texture-cell index of the repeating pattern, written to the signature AOV."""
    mat, nt, emission = emission_material(name)
    built = colour_of(nt)
    colour, cell = built if isinstance(built, tuple) else (built, None)
    nt.links.new(colour, emission.inputs["Color"])
    if cell is not None:
        aov = nt.nodes.new("ShaderNodeOutputAOV")
        aov.aov_name = SIGNATURE_AOV
        nt.links.new(cell, aov.inputs["Value"])
    return mat


def _cell_id(nt, a, b=None):
    """(a mod 2048) + 2048 (b mod 2048): a cell index exact in float32 (repeats 2048 cells apart)."""
    cell = _math(nt, "FLOORED_MODULO", a, 2048.0)
    if b is not None:
        cell = _math(nt, "ADD", cell, _math(nt, "MULTIPLY", _math(nt, "FLOORED_MODULO", b, 2048.0), 2048.0))
    return cell


def _checker_colour(p):
    def build(nt):
        x, y, _ = _position(nt)
        s = float(p.get("square", 0.5))
        fx = _math(nt, "FLOOR", _math(nt, "DIVIDE", x, s))
        fy = _math(nt, "FLOOR", _math(nt, "DIVIDE", y, s))
        parity = _math(nt, "FLOORED_MODULO", _math(nt, "ADD", fx, fy), 2.0)
        return _mix(nt, parity, p["color_a"], p["color_b"]), _cell_id(nt, fx, fy)
    return build


def _fence_colour(p):
    def build(nt):
        x, _, _ = _position(nt)
        cells = _math(nt, "DIVIDE", x, p["period"])
        plank = _math(nt, "LESS_THAN", _math(nt, "FRACT", cells), p["plank"])
        return _mix(nt, plank, p["background"], p["plank_color"]), _cell_id(nt, _math(nt, "FLOOR", cells))
    return build


def _moire_colour(p):
    def build(nt):
        x, y, _ = _position(nt)
        a = math.radians(p["angle_deg"])
        u = _linear(nt, math.cos(a), x, math.sin(a), y)
        v = _linear(nt, -math.sin(a), x, math.cos(a), y)
        fw = p["width"] / p["period"]
        cells = [_math(nt, "DIVIDE", w, p["period"]) for w in (u, v)]
        lines = [_math(nt, "LESS_THAN", _math(nt, "FRACT", c), fw) for c in cells]
        cell = _cell_id(nt, *[_math(nt, "FLOOR", c) for c in cells])
        return _mix(nt, _math(nt, "MAXIMUM", *lines), p["background"], p["line_color"]), cell
    return build


def _edge_colour(p):
    from ..core.scenes.twins import _edge_geometry

    def build(nt):
        x, y, _ = _position(nt)
        (enx, eny, ec), lines = _edge_geometry(p)
        colour = _mix(nt, _math(nt, "LESS_THAN", _linear(nt, enx, x, eny, y), ec), p["light"], p["dark"])
        for (ax, ay, ac), (bx, by, bc) in lines:
            inside = _math(nt, "MULTIPLY", _math(nt, "LESS_THAN", _linear(nt, ax, x, ay, y), ac),
                           _math(nt, "LESS_THAN", _linear(nt, bx, x, by, y), bc))
            colour = _mix(nt, inside, colour, p["line_color"])
        return colour
    return build


def _zone_plate_colour(p):
    def build(nt):
        x, y, _ = _position(nt)
        cx, cy = p["centre"]
        dx, dy = _math(nt, "SUBTRACT", x, cx), _math(nt, "SUBTRACT", y, cy)
        r2 = _math(nt, "ADD", _math(nt, "MULTIPLY", dx, dx), _math(nt, "MULTIPLY", dy, dy))
        s = _math(nt, "MULTIPLY_ADD", _math(nt, "COSINE", _math(nt, "MULTIPLY", r2, p["k"])), 0.5)
        s.node.inputs[2].default_value = 0.5
        ring = _math(nt, "FLOOR", _math(nt, "MULTIPLY", r2, p["k"] / (2 * math.pi)))
        return _mix(nt, s, p["low"], p["high"]), _cell_id(nt, ring)
    return build


def _wheel_colour(p):
    def build(nt):
        x, y, _ = _position(nt, "object")
        angle = _math(nt, "ARCTAN2", y, x)
        turns = _math(nt, "MULTIPLY", angle, p["spokes"] / (2 * math.pi))
        spoke = _math(nt, "LESS_THAN", _math(nt, "FRACT", turns), p["spoke_fraction"])
        r = _math(nt, "SQRT", _math(nt, "ADD", _math(nt, "MULTIPLY", x, x), _math(nt, "MULTIPLY", y, y)))
        on = _math(nt, "MULTIPLY", _math(nt, "LESS_THAN", r, p["radius"]),
                   _math(nt, "MAXIMUM", spoke, _math(nt, "LESS_THAN", r, p["hub"])))
        return _mix(nt, on, p["background"], p["spoke_color"]), _cell_id(nt, _math(nt, "FLOOR", turns))
    return build


def _graded(lo: float, hi: float) -> list[float]:
    """Grid lines in [lo, hi]: 0.5 apart within 16 of the origin, then doubling. Small
    triangles near the camera keep Cycles' float32 hit positions exact to ~2e-6."""
    steps = [0.5 * i for i in range(33)] + [32.0 * 2**i for i in range(20)]
    values = {v for s in steps for v in (s, -s) if lo < v < hi}
    return sorted(values | {lo, hi})


def _grid_mesh(name: str, us: list[float], vs: list[float], to_xyz):
    n = len(us)
    verts = [to_xyz(u, v) for v in vs for u in us]
    faces = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i)
             for j in range(len(vs) - 1) for i in range(n - 1)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return mesh


def _add_object(scene, name, mesh, material):
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(obj)
    return obj


def _ground(scene, name, extent, colour_of):
    coords = _graded(-extent, extent)
    mesh = _grid_mesh(f"SamplingLab {name}", coords, coords, lambda u, v: (u, v, 0.0))
    return _add_object(scene, name, mesh, _material(f"SamplingLab {name}", colour_of))


def _build_checkerboard(scene, spec: SceneSpec):
    _ground(scene, "Checkerboard", float(spec.params.get("extent", 4000.0)), _checker_colour(spec.params))


def _build_defocus(scene, spec: SceneSpec):
    """The checkerboard; its thin lens (aperture radius, focus distance) is the OSL film cameras' (the evaluator reads
    it from the scene's sampling_lab_lens), one lens position a pass."""
    _build_checkerboard(scene, spec)
    aperture, focus = float(spec.params["aperture"]), float(spec.params["focus_distance"])
    scene["sampling_lab_lens"] = [aperture, focus]
    # The scene camera gets the same thin lens, for Cycles' own renders (native rows, the BOX reference): Cycles' lens
    # radius is (focal length in m) / (2 f-stop), focused on the plane at focus_distance along the view axis, a round
    # aperture (no blades), as the film cameras' lens.
    dof = scene.camera.data.dof
    dof.use_dof = aperture > 0
    if aperture > 0:
        dof.focus_distance = focus
        dof.aperture_fstop = scene.camera.data.lens * 1e-3 / (2.0 * aperture)
        dof.aperture_blades = 0
        dof.aperture_ratio = 1.0


def _build_fence(scene, spec: SceneSpec):
    p = spec.params
    mesh = _grid_mesh("SamplingLab Fence", _graded(-p["length"] / 20, p["length"]), _graded(0.0, p["height"]),
                      lambda u, v: (u, 0.0, v))
    _add_object(scene, "Fence", mesh, _material("SamplingLab Fence", _fence_colour(p)))


def _top_down_builder(colour):
    def build(scene, spec: SceneSpec):
        extent = spec.camera.ortho_scale  # twice what the camera sees
        _ground(scene, spec.kind, extent, colour(spec.params))
    return build


def _frame_driver(obj, path, index, expression):
    fcurve = obj.driver_add(path, index)
    fcurve.driver.type = "SCRIPTED"
    fcurve.driver.expression = expression  # a simple expression: no Python, subframes included
    return fcurve


def _build_wagon_wheel(scene, spec: SceneSpec):
    p = spec.params
    r = p["radius"] * 1.05
    coords = _graded(-r, r)
    mesh = _grid_mesh("SamplingLab Wheel", coords, coords, lambda u, v: (u, v, 0.0))
    wheel = _add_object(scene, "Wheel", mesh, _material("SamplingLab Wheel", _wheel_colour(p)))
    _frame_driver(wheel, "rotation_euler", 2, f"frame*{p['radians_per_frame']!r}")


def _build_small_objects(scene, spec: SceneSpec):
    p = spec.params
    colour = p["object_color"]
    material = _material("SamplingLab Small", lambda nt: _mix(nt, _math(nt, "ADD", 1.0, 0.0), colour, colour))
    for i, (cx, cy, w, h, vx, vy) in enumerate(p["rectangles"]):
        mesh = _grid_mesh(f"SamplingLab Small {i}", [-w / 2, w / 2], [-h / 2, h / 2], lambda u, v: (u, v, 0.0))
        obj = _add_object(scene, f"Small {i}", mesh, material)
        _frame_driver(obj, "location", 0, f"{cx!r}+{vx!r}*frame")
        _frame_driver(obj, "location", 1, f"{cy!r}+{vy!r}*frame")


# The built-in kinds' builders (kinds.SCENE_KINDS); a kind registered from outside brings its own.
BUILDERS = {"checkerboard": _build_checkerboard, "defocus": _build_defocus, "fence": _build_fence,
            "moire": _top_down_builder(_moire_colour), "edge": _top_down_builder(_edge_colour),
            "zone_plate": _top_down_builder(_zone_plate_colour), "wagon_wheel": _build_wagon_wheel,
            "small_objects": _build_small_objects}


def _world(scene, colour):
    world = bpy.data.worlds.new("SamplingLab World")
    nt = node_tree(world)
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
    from ..core.scenes.kinds import scene_kind

    builder = scene_kind(spec.kind).builder or BUILDERS.get(spec.kind)  # a registered kind brings its own
    if builder is None:
        raise ValueError(f"scene: kind {spec.kind!r} has no Cycles builder; have {', '.join(BUILDERS)}")
    scene = scene or bpy.data.scenes.new(f"SamplingLab {spec.name}")
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = spec.width, spec.height, 100
    if min(spec.width, spec.height) < 4:  # Blender clamps to 4 px; the evaluator reads the true size
        scene["sampling_lab_resolution"] = [spec.width, spec.height]
        scale = math.ceil(4 / min(spec.width, spec.height))
        r.resolution_x, r.resolution_y = spec.width * scale, spec.height * scale
    r.fps = spec.fps
    scene.frame_start, scene.frame_end = spec.frame_range
    scene.frame_current = spec.frame
    scene.cycles.max_bounces = 0  # emission only: nothing here needs light transport
    scene.view_settings.view_transform = "Standard"
    if SIGNATURE_AOV not in {a.name for a in scene.view_layers[0].aovs}:
        aov = scene.view_layers[0].aovs.add()  # read by the adaptive signature criterion
        aov.name, aov.type = SIGNATURE_AOV, "VALUE"
    _world(scene, spec.params.get("background", (0.0, 0.0, 0.0)))
    _camera(scene, spec)
    if "sampling_lab_lens" in scene:  # a lens scene's builder sets it again
        del scene["sampling_lab_lens"]
    builder(scene, spec)
    scene.frame_set(spec.frame)
    scene["sampling_lab_scene"] = spec.name
    return scene


def remove_scene(scene) -> None:
    """Remove a scene build_scene made, with what it made for it: objects, their data and materials, world."""
    objects = list(scene.collection.all_objects)
    data = [o.data for o in objects if o.data is not None]
    materials = [m for d in data for m in getattr(d, "materials", ()) if m is not None]
    bpy.data.batch_remove(list(dict.fromkeys([scene, *objects, *data, *materials, *filter(None, [scene.world])])))


@contextlib.contextmanager
def scratch_scene(name_or_spec):
    """A scene built for one job and removed afterwards (no stray 'SamplingLab checkerboard.001')."""
    scene = build_scene(name_or_spec)
    try:
        yield scene
    finally:
        remove_scene(scene)
