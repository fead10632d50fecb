"""The comparison board: a Blender scene built from a results folder, exported pixel-exact.

World units are output pixels (x right, y = -row). Per result a tile: the rendered image at
integer magnification (nearest texels), below it the error map against the reference, a
magnified inset of the most aliased window, the pattern of one pixel as a real point-cloud
object, its periodogram, and text labels. Columns are methods, rows spp (as board.json says).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import bpy
import numpy as np

from ..core import figures
from ..core.analysis import periodogram
from ..core.comparison import load_reference, load_results
from ..core.decorrelation import PixelPattern
from ..core.exr_io import read_exr, srgb_bytes, write_png
from ..core.metrics import worst_window
from .compat import node_tree
from .materials import emission_material
from .pointcloud import pattern_object

GAP = 8
MARGIN = 40
LABEL_H = 34
MIN_SIZE = (1920, 1080)
BACKGROUND = (0.97, 0.97, 0.97)


@dataclass
class Placement:
    """Where one result's image sits in the exported PNG (pixels, top-left origin)."""

    name: str
    x: int
    y: int
    width: int
    height: int
    magnify: int


def _image_material(name: str, image_path: Path):
    image = bpy.data.images.load(str(image_path), check_existing=False)
    image.colorspace_settings.name = "Non-Color"  # bytes pass through unchanged with the Raw view
    mat, nt, emission = emission_material(name)
    tex = nt.nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = "Closest"
    tex.extension = "EXTEND"
    nt.links.new(tex.outputs["Color"], emission.inputs["Color"])
    return mat


def _flat_material(name: str, colour):
    return emission_material(name, colour)[0]


def _quad(scene, name: str, x: float, y: float, w: float, h: float, material, z: float = 0.0):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(x, -y - h, z), (x + w, -y - h, z), (x + w, -y, z), (x, -y, z)], [], [(0, 1, 2, 3)])
    uv = mesh.uv_layers.new()
    for loop, co in zip(uv.data, [(0, 0), (1, 0), (1, 1), (0, 1)]):
        loop.uv = co
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(obj)
    return obj


def _picture(scene, name: str, pixels: np.ndarray, path: Path, x: int, y: int, factor: int):
    write_png(path, srgb8=pixels)
    h, w = pixels.shape[:2]
    return _quad(scene, name, x, y, w * factor, h * factor, _image_material(name, path))


def _text(scene, name: str, body: str, x: float, y: float, size: float, material):
    curve = bpy.data.curves.new(name, type="FONT")
    curve.body = body
    curve.size = size
    curve.materials.append(material)
    obj = bpy.data.objects.new(name, curve)
    obj.location = (x, -y - size, 0.2)
    scene.collection.objects.link(obj)
    return obj


def _fit(max_factor: int, cols: int, rows: int, w: int, h: int) -> int:
    """Largest integer magnification whose grid fits the minimum canvas (at least 1)."""
    for m in range(max_factor, 0, -1):
        panel = (w * m - 3 * GAP) // 4
        tile_h = h * m + GAP + panel + GAP + LABEL_H
        if MARGIN * 2 + cols * (w * m + GAP) <= MIN_SIZE[0] and MARGIN * 2 + rows * (tile_h + GAP) <= MIN_SIZE[1]:
            return m
    return 1


def build_board(results_dir, *, magnify: int | None = None, name: str = "SamplingLab Board"):
    """Build the board scene from a results folder; returns (scene, placements, labels)."""
    results_dir = Path(results_dir)
    layout, records = load_results(results_dir)
    # A tile's reference sits beside its folder: DIR/reference.exr, or DIR/<scene>/reference.exr
    # when the rows are scenes.
    references = {}
    for rec in records:
        parent = Path(rec["folder"]).parent
        if parent not in references:
            references[parent] = load_reference(parent)
    h = max(r.shape[0] for r in references.values())
    w = max(r.shape[1] for r in references.values())
    cols, rows = layout["columns"], layout["rows"]
    n = len(layout["results"])
    if layout.get("arrangement") == "scenes":
        cells = {key: (cols.index(key.split("/")[1].rsplit("_", 1)[0]), rows.index(key.split("/")[0]))
                 for key in layout["results"]}
        grid_cols, grid_rows = len(cols), len(rows)
    elif layout.get("arrangement") == "sequence":
        per_row = min(n, 4)
        cells = {key: (i % per_row, i // per_row) for i, key in enumerate(layout["results"])}
        grid_cols, grid_rows = per_row, math.ceil(n / per_row)
    else:
        cells = {f"{c}_{r}": (cols.index(c), rows.index(r)) for c in cols for r in rows}
        grid_cols, grid_rows = len(cols), len(rows)
    m = magnify or _fit(8, grid_cols, grid_rows, w, h)
    panel = max(8, (w * m - 3 * GAP) // 4)
    tile_w, tile_h = w * m, h * m + GAP + panel + GAP + LABEL_H
    width = max(MIN_SIZE[0], 2 * MARGIN + grid_cols * (tile_w + GAP))
    height = max(MIN_SIZE[1], 2 * MARGIN + grid_rows * (tile_h + GAP))
    scene = bpy.data.scenes.new(name)
    _setup_render(scene, width, height)
    ink = _flat_material("SamplingLab Ink", (0.05, 0.05, 0.05))
    kinds = sorted({json.loads((parent / "reference.json").read_text()).get("kind", "") for parent in references})
    how = ", ".join(kinds)
    _text(scene, "Board title", f"{layout['scene']}: reference {how}", MARGIN, 8, 18, ink)
    placements, labels = [], {}
    by_name = {Path(r["folder"]).relative_to(results_dir).as_posix(): r for r in records}
    for key in layout["results"]:
        rec = by_name[key]
        spec = rec["spec"]
        col, row = cells[key]
        x0, y0 = MARGIN + col * (tile_w + GAP), MARGIN + row * (tile_h + GAP)
        folder = Path(rec["folder"])
        reference = references[folder.parent]
        image = read_exr(folder / "image.exr")[0][..., :3].astype(np.float64)
        h, w = image.shape[:2]
        pixels = srgb_bytes(image)
        _picture(scene, f"{key} image", pixels, folder / "board_image.png", x0, y0, m)
        placements.append(Placement(key, x0, y0, w * m, h * m, m))
        # Panels below the image: error map, inset, points, periodogram.
        py = y0 + h * m + GAP
        error = np.abs(image - reference).mean(axis=2)
        err_small = error[:: max(1, math.ceil(max(w, h) / panel)), :: max(1, math.ceil(max(w, h) / panel))]
        _picture(scene, f"{key} error", figures.false_colour(err_small, 0.0, max(0.05, float(error.max()))),
                 folder / "board_error.png", x0, py, max(1, panel // max(err_small.shape)))
        win = max(4, min(h, w) // 4)
        r0, c0 = worst_window(error, win)
        inset = pixels[r0:r0 + win, c0:c0 + win]
        _picture(scene, f"{key} inset", inset, folder / "board_inset.png", x0 + panel + GAP, py,
                 max(1, panel // win))
        table = PixelPattern(spec["method"], spec["spp"], 1, 1, mode="shared", seed=spec["seed"],
                             **(spec.get("params") or {})).table
        _quad(scene, f"{key} points panel", x0 + 2 * (panel + GAP), py, panel, panel,
              _flat_material("SamplingLab Panel", (1.0, 1.0, 1.0)), z=-0.1)
        cloud = pattern_object(table, f"{key} points", size=panel, scene=scene)
        cloud.location = (x0 + 2 * (panel + GAP), -py - panel, 0.1)
        spec_img = figures.periodogram_image(periodogram(table, 16)["image"], panel)
        _picture(scene, f"{key} periodogram", spec_img, folder / "board_periodogram.png",
                 x0 + 3 * (panel + GAP), py, 1)
        errors, seconds = rec["errors"], rec["timing_s"]["total"]
        line1 = f"{rec['label']}  {spec['spp']} spp  {spec['mode']}"
        if layout.get("arrangement") == "scenes":
            line1 = f"{spec['scene']}: {line1}"
        line2 = f"RMSE {errors['rmse']:.4f}  dE2000 {errors['delta_e_mean']:.2f}  {seconds:.2f} s"
        ty = py + panel + GAP
        _text(scene, f"{key} label", line1, x0, ty, 13, ink)
        _text(scene, f"{key} figures", line2, x0, ty + 16, 12, ink)
        labels[key] = (line1, line2)
    scale_y = MARGIN + grid_rows * (tile_h + GAP)
    if scale_y + 24 <= height:
        _picture(scene, "Error scale", figures.colour_scale(200, 10), results_dir / "board_scale.png",
                 MARGIN, scale_y, 1)
        _text(scene, "Error scale label", "error 0 .. max", MARGIN + 210, scale_y - 2, 12, ink)
    board_layout = {"placements": [p.__dict__ for p in placements], "labels": labels, "size": [width, height]}
    scene["sampling_lab_board"] = json.dumps(board_layout)
    (results_dir / "board_layout.json").write_text(json.dumps(board_layout, indent=2))
    return scene, placements, labels


def _setup_render(scene, width: int, height: int) -> None:
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    r.dither_intensity = 0.0
    r.film_transparent = False
    r.use_compositing = False
    r.use_sequencer = False
    scene.cycles.samples = 16
    scene.cycles.pixel_filter_type = "GAUSSIAN"
    scene.cycles.filter_width = 0.3  # samples stay well inside their pixel (measured: width acts as a radius)
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.max_bounces = 0
    scene.cycles.device = "CPU"
    scene.view_settings.view_transform = "Raw"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    world = bpy.data.worlds.new("SamplingLab Board World")
    bg = node_tree(world).nodes.get("Background")
    bg.inputs["Color"].default_value = (*BACKGROUND, 1.0)
    scene.world = world
    cam_data = bpy.data.cameras.new("SamplingLab Board Camera")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = max(width, height)
    cam_data.clip_start, cam_data.clip_end = 0.1, 100.0
    cam = bpy.data.objects.new("SamplingLab Board Camera", cam_data)
    cam.location = (width / 2, -height / 2, 10.0)
    scene.collection.objects.link(cam)
    scene.camera = cam


def export_board(scene, png_path, blend_path=None) -> Path:
    """Render the board to PNG (8-bit sRGB bytes copied exactly from the tiles) and save the .blend."""
    png_path = Path(png_path)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    r = scene.render
    r.image_settings.file_format = "PNG"
    r.image_settings.color_mode = "RGB"
    r.image_settings.color_depth = "8"
    r.filepath = str(png_path)
    from .evaluator import quiet_stdout

    with quiet_stdout(), bpy.context.temp_override(scene=scene):
        bpy.ops.render.render(write_still=True)
    if blend_path is not None:
        bpy.ops.wm.save_as_mainfile(filepath=str(Path(blend_path).resolve()), check_existing=False, copy=True)
    return png_path
