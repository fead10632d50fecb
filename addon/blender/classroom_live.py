"""Classroom presets as live Blender scenes: the alias scene with camera, timeline and the preset's
sampling settings, or a point set as a real point cloud under an orthographic camera (Mitchell's
revealed over the timeline), to scrub, orbit and re-render."""

from __future__ import annotations

import json

import bpy
import numpy as np

from ..core.figures.classroom import preset
from ..core.samplers.registry import generate, nearest_n
from ..core.scenes.scene_spec import load_scene
from .compat import node_tree
from .pointcloud import pattern_object

MITCHELL = {"method": "best_candidate", "n": 2560, "seed": 3, "quality": 10}  # the figure's point set


def mitchell_points(n: int = MITCHELL["n"]) -> np.ndarray:
    return generate(MITCHELL["method"], n, seed=MITCHELL["seed"], quality=MITCHELL["quality"])


POINT_SCENE_SAMPLES = 16  # Cycles samples of a point-set scene (emission only: F12 needs no more)


def open_live(name: str, context=None):
    """Build the preset as a live scene set up as the figure was: its alias scene with camera and timeline
    (the preset's frames, e.g. the wagon wheel's one 24-frame loop; fps), the current scene's Sampling Lab
    settings (Output above all) with the preset's on top (method, spp, mode, time samples, which Render with
    Pattern reads), Cycles at the preset's spp; or for point sets a live pattern object in front of an
    orthographic camera. It becomes the window's scene when there is a window. Returns the scene."""
    from .properties import copy_settings

    p = preset(name)
    live = p.live
    source = getattr(context or bpy.context, "scene", None)
    if live is not None:
        from .scene_builder import build_scene

        scene = build_scene(load_scene(live["scene"]))
        if source is not None:
            copy_settings(source, scene)
        settings = getattr(scene, "sampling_lab", None)
        time_samples = int(live.get("time_samples", 1))
        if settings is not None:
            settings.scene_name = live["scene"]
            settings.method = live["method"]
            settings.spp = live["spp"]
            settings.mode = live["mode"]
            settings.time_samples = time_samples
        scene.cycles.samples = int(live["spp"]) * time_samples  # F12 at the figure's samples, not 4096
        scene["sampling_lab_time_samples"] = time_samples
        scene["sampling_lab_live"] = json.dumps(live)
        if p.kind == "frames":
            scene.frame_start, scene.frame_end = min(p.frames), max(p.frames)  # the figure's frames: one loop
    else:
        scene = _point_scene(name, p.method, p.domain)
        if source is not None:
            copy_settings(source, scene)
    scene.name = f"SamplingLab {name}"
    scene["sampling_lab_preset"] = name
    window = getattr(context or bpy.context, "window", None)
    if window is not None:
        window.scene = scene
    return scene


def _point_scene(name: str, method: str | None, domain: str = "square"):
    """A point set as a real point cloud under an orthographic camera (Mitchell's: revealed over frames); domain
    as the preset's (a disc set lies in the disc of radius 1/2 centred at (1/2, 1/2))."""
    scene = bpy.data.scenes.new(f"SamplingLab {name}")
    if method is None:
        reveal_scene(mitchell_points(), 48, scene)
    else:
        n = nearest_n(method, 256)
        pts = generate(method, n, seed=1, domain=domain)  # the registry's default parameters
        obj = pattern_object(pts, name, scene=scene)
        g = getattr(obj, "sampling_lab_pattern", None)
        if g is not None:  # live: edit its settings in the Pattern panel
            g.method, g.count, g.seed, g.domain = method, n, 1, domain
            g.live = True
    cam_data = bpy.data.cameras.new(f"{name} camera")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = 1.1
    cam = bpy.data.objects.new(f"{name} camera", cam_data)
    cam.location = (0.5, 0.5, 3.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.engine = "CYCLES"
    scene.cycles.samples = POINT_SCENE_SAMPLES
    scene.render.resolution_x = scene.render.resolution_y = 512
    scene.frame_start, scene.frame_end = 1, 48
    return scene


def reveal_scene(points: np.ndarray, frames: int, scene=None):
    """A point cloud whose material hides points with index >= frame * N / frames."""
    scene = scene or bpy.data.scenes.new("SamplingLab Mitchell reveal")
    scene.frame_start, scene.frame_end = 1, frames
    obj = pattern_object(points, "Best candidate", scene=scene)
    mat = obj.data.materials[0].copy()
    obj.data.materials[0] = mat
    nt = node_tree(mat)
    emission = next(n for n in nt.nodes if n.type == "EMISSION")
    out = next(n for n in nt.nodes if n.type == "OUTPUT_MATERIAL")
    index = nt.nodes.new("ShaderNodeAttribute")
    index.attribute_type, index.attribute_name = "GEOMETRY", "index"
    shown = nt.nodes.new("ShaderNodeMath")
    shown.operation = "LESS_THAN"
    nt.links.new(index.outputs["Fac"], shown.inputs[0])
    driver = shown.inputs[1].driver_add("default_value").driver
    driver.type = "SCRIPTED"
    driver.expression = f"frame*{len(points) / frames!r}"
    mix = nt.nodes.new("ShaderNodeMixShader")
    transparent = nt.nodes.new("ShaderNodeBsdfTransparent")
    nt.links.new(shown.outputs[0], mix.inputs["Fac"])
    nt.links.new(transparent.outputs[0], mix.inputs[1])
    nt.links.new(emission.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])
    return scene
