"""Classroom presets: one per figure of the lecture, each a function that writes a PNG.

Every preset takes (out_dir, small, name) and returns the PNG path; `small` shrinks it for tests.
Renders go through the Cycles evaluator; figures are composed with addon.core.figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..core import figures
from ..core.analysis import periodogram
from ..core.exr_io import srgb_bytes, write_png
from ..core.registry import METHODS, generate
from ..core.render_job import RenderSpec, finish, run_render
from ..core.scene_spec import load_scene
from .compat import node_tree


@dataclass(frozen=True)
class Preset:
    name: str
    title: str
    run: Callable


def _render(name: str, runs: list[dict], small: bool):
    """Render several RenderSpec variants of one scene through Cycles; returns sRGB tiles."""
    from .evaluator import CyclesEvaluator
    from .scene_builder import build_scene

    spec = load_scene(name)
    if small:
        spec.resolution = (max(8, spec.width // 2), max(8, spec.height // 2))
    scene = build_scene(spec)
    tiles = []
    with CyclesEvaluator(scene) as ev:
        for r in runs:
            run = RenderSpec(scene=name, width=spec.width, height=spec.height, frame=r.pop("frame", spec.frame), **r)
            tiles.append(srgb_bytes(finish(run_render(run, ev))["image"]))
    import bpy

    bpy.data.scenes.remove(scene)
    return tiles


def _labelled(tile: np.ndarray, text: str, factor: int) -> list[np.ndarray]:
    big = figures.magnify(tile, factor)
    return [big, figures.text_image(text, big.shape[1])]


def _side_by_side(out: Path, name: str, tiles: list[np.ndarray], labels: list[str], factor: int) -> Path:
    cells = [[figures.grid([[c] for c in _labelled(t, lab, factor)], gap=2) for t, lab in zip(tiles, labels)]]
    path = out / f"{name}.png"
    write_png(path, srgb8=figures.grid(cells))
    return path


def _comparison(scene: str, variants: list[tuple[str, dict]]):
    def run(out: Path, small: bool, name: str) -> Path:
        tiles = _render(scene, [dict(v) for _, v in variants], small)
        return _side_by_side(out, name, tiles, [label for label, _ in variants], 2 if small else 4)
    return run


def _frames(scene: str, frames: list[int], rows: list[tuple[str, dict]]):
    """A strip of consecutive frames per row (temporal alias)."""
    def run(out: Path, small: bool, name: str) -> Path:
        cells = []
        for label, variant in rows:
            tiles = _render(scene, [dict(variant, frame=f) for f in frames], small)
            cells.append([figures.text_image(label, 150)] + [figures.magnify(t, 2 if small else 3) for t in tiles])
        path = out / f"{name}.png"
        write_png(path, srgb8=figures.grid(cells))
        return path
    return run


def _point_set(method_name: str):
    def run(out: Path, small: bool, name: str) -> Path:
        n = 64 if small else 256  # squares: valid for every n rule in 2-D
        pts = generate(method_name, n, seed=1)  # the registry's default parameters
        size = 160 if small else 320
        spectrum = figures.periodogram_image(periodogram(pts, 16 if small else 32)["image"], size)
        cells = [[figures.points_image(pts, size, radius=2.5), spectrum[:size, :size]],
                 [figures.text_image(f"{METHODS[method_name].label}: {n} points", size),
                  figures.text_image("periodogram (log)", size)]]
        path = out / f"{name}.png"
        write_png(path, srgb8=figures.grid(cells))
        return path
    return run


def _mitchell_incremental(out: Path, small: bool, name: str) -> Path:
    """Best candidate (q = 10) at 10, 40, 160, 640, 2560 samples: prefixes of one progressive run,
    plus a .blend in which the points appear in generation order (driven by the index attribute)."""
    counts = [10, 40, 160] if small else [10, 40, 160, 640, 2560]
    pts = generate("best_candidate", counts[-1], seed=3, quality=10)
    size = 150 if small else 300
    cells = [[figures.points_image(pts[:n], size, radius=2.0 if n < 1000 else 1.2) for n in counts],
             [figures.text_image(f"{n} samples", size) for n in counts]]
    path = out / f"{name}.png"
    write_png(path, srgb8=figures.grid(cells))
    _reveal_animation(pts, out / f"{name}.blend", frames=48)
    return path


def _reveal_animation(points: np.ndarray, blend_path: Path, frames: int) -> None:
    """A point cloud whose material hides points with index >= frame * N / frames."""
    import bpy

    from .pointcloud import pattern_object

    scene = bpy.data.scenes.new("SamplingLab Mitchell reveal")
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
    bpy.ops.wm.save_as_mainfile(filepath=str(blend_path.resolve()), check_existing=False, copy=True)
    bpy.data.scenes.remove(scene)


def _cycles_scene(name: str, resolution):
    from .evaluator import CyclesEvaluator
    from .scene_builder import build_scene

    spec = load_scene(name)
    spec.resolution = resolution
    return spec, CyclesEvaluator(build_scene(spec))


def _adaptive(out: Path, small: bool, name: str) -> Path:
    """The lecture's adaptive example: 1 spp | 1/2 spp | adaptive | map of the resampling."""
    from ..core.adaptive import AdaptiveSpec, adaptive_render, half_spp_image
    from ..core.refinement_outputs import four_panels

    spec, ev = _cycles_scene("edge", (48, 32) if small else (96, 64))
    w, h = spec.width, spec.height
    with ev:
        rows, cols = np.indices((h, w))
        centres = np.stack([cols.ravel(), rows.ravel()], axis=1)
        one = ev.render_points(centres, np.full((w * h, 2), 0.5))[:, :3].reshape(h, w, 3)
        half = half_spp_image(ev, w, h)
        result = finish(adaptive_render(AdaptiveSpec(base="sobol", initial=2, budget=w * h * 6,
                                                     criteria={"contrast": 1.0, "gradient": 0.5}), ev, w, h))
    path = out / f"{name}.png"
    write_png(path, srgb8=four_panels(one, half, result["image"], result["spp_map"], 2 if small else 4,
                                      result["stats"]))
    return path


def _whitted(out: Path, small: bool, name: str) -> Path:
    """Whitted's recursive refinement: the samples of phases I, II, III over the image."""
    from PIL import Image, ImageDraw

    from ..core.whitted import WhittedSpec, whitted_render

    spec, ev = _cycles_scene("edge", (12, 8) if small else (24, 16))
    with ev:
        result = finish(whitted_render(WhittedSpec(depth=2, threshold=0.2), ev, spec.width, spec.height))
    factor = 16 if small else 32
    canvas = Image.fromarray(figures.magnify(srgb_bytes(result["image"]), factor))
    draw = ImageDraw.Draw(canvas)
    unit = 2 ** 3
    colours = {1: (30, 90, 255), 2: (20, 180, 60), 3: (240, 60, 30)}
    for x, y, phase in result["samples"]:
        cx, cy = x / unit * factor, y / unit * factor
        r = 4 - phase
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=colours[phase])
    counts = " + ".join(str(c) for c in result["counts"])
    label = f"phases I (blue), II (green), III (red): {counts} = {result['total']} of {result['possible']} samples"
    path = out / f"{name}.png"
    write_png(path, srgb8=figures.grid([[np.asarray(canvas)], [figures.text_image(label, canvas.width)]]))
    return path


PRESETS: dict[str, Preset] = {}


def _add(name: str, title: str, run: Callable) -> None:
    PRESETS[name] = Preset(name, title, run)


_add("checkerboard", "Checkerboard: 1 spp vs 256 spp jittering", _comparison("checkerboard", [
    ("1 spp (pixel centre)", {"method": "regular", "spp": 1, "mode": "shared"}),
    ("256 spp jittering", {"method": "jitter", "spp": 256, "mode": "shift"})]))
_add("jaggies", "Jaggies: a slanted edge and thin lines", _comparison("edge", [
    ("1 spp", {"method": "regular", "spp": 1, "mode": "shared"}),
    ("16 spp jitter", {"method": "jitter", "spp": 16, "mode": "shift"}),
    ("256 spp jitter", {"method": "jitter", "spp": 256, "mode": "shift"})]))
_add("moire", "Moire of a dense line grid", _comparison("moire", [
    ("1 spp", {"method": "regular", "spp": 1, "mode": "shared"}),
    ("64 spp jitter", {"method": "jitter", "spp": 64, "mode": "shift"})]))
_add("fence", "Picket fence in perspective", _comparison("fence", [
    ("1 spp", {"method": "regular", "spp": 1, "mode": "shared"}),
    ("64 spp jitter", {"method": "jitter", "spp": 64, "mode": "shift"})]))
_add("zone_plate", "Zone plate past Nyquist", _comparison("zone_plate", [
    ("1 spp", {"method": "regular", "spp": 1, "mode": "shared"}),
    ("64 spp Poisson disk", {"method": "poisson", "spp": 64, "mode": "rotate_shift"})]))
_add("flicker", "Slow motion: small objects flicker at 1 spp", _frames("small_objects", [1, 2, 3, 4, 5, 6], [
    ("1 spp", {"method": "regular", "spp": 1, "mode": "shared"}),
    ("16 spp + 16 times", {"method": "jitter", "spp": 16, "mode": "shift", "time_samples": 16})]))
_add("wagon_wheel", "Wagon wheel: one time sample per frame vs 16", _frames("wagon_wheel", [10, 11, 12, 13, 14], [
    ("1 time sample", {"method": "jitter", "spp": 16, "mode": "shift"}),
    ("16 time samples", {"method": "jitter", "spp": 64, "mode": "shift", "time_samples": 16})]))
for _name, _method in METHODS.items():  # every registered method that makes 2-D points
    if _method.min_dim <= 2 <= _method.max_dim:
        _add(f"points_{_name}", f"Point set: {_method.label}, with its periodogram", _point_set(_name))
_add("mitchell_incremental", "Mitchell's incremental demo: 10, 40, 160, 640, 2560 samples", _mitchell_incremental)
_add("adaptive", "Adaptive refinement: 1 spp | 1/2 spp | adaptive | map", _adaptive)
_add("whitted", "Whitted's recursive refinement: phases I, II, III", _whitted)


def run_preset(name: str, out_dir, small: bool = False) -> Path:
    if name not in PRESETS:
        raise ValueError(f"preset: unknown {name!r}; allowed: {', '.join(PRESETS)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return PRESETS[name].run(out, small, name)
