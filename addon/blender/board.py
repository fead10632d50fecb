"""The comparison board: a Blender scene built from a results folder, exported pixel-exact.

World units are output pixels (x right, y = -row). Where everything goes is decided by
``core.figures.board_layout`` (pure, unit-tested): per result a tile with the image and, below it at the
same integer magnification, its error map on one shared colour scale; beside them the worst
window magnified, one pixel's pattern (coverage-weighted discs; the same points as a point-cloud
object beside it in the .blend, hidden from the render), its periodogram and the error spectrum;
a label on every part. The reference is a tile too, with the key (scale and its range, point
colours, inset, dE, the spectrum) under it. This module only draws the plan (quads with
nearest-texel images, text objects). A board one 1920 x 1080 frame cannot hold is drawn as pages
(``board_layout.plan_pages``): one scene each, exported as board.png, board_2.png, ... beside board_layout.json,
board_layout_2.json, ...
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import bpy
import numpy as np
from mathutils import Vector

from ..core.figures import board_layout
from ..core.figures import raster as figures
from ..core.measures.analysis import error_spectrum, periodogram
from ..core.measures.frontier import spectrum_measures
from ..core.measures.metrics import worst_window
from ..core.render.exr_io import read_exr, srgb_bytes, write_png
from ..core.samplers.decorrelation import PixelPattern
from ..core.samplers.registry import METHODS
from ..core.study.comparison import load_reference, load_results
from .compat import node_tree
from .materials import emission_material
from .pointcloud import pattern_object

BACKGROUND = (0.97, 0.97, 0.97)
INK = (0.05, 0.05, 0.05)


@dataclass
class Placement:
    """Where one result's image sits in the exported PNG (pixels, top-left origin)."""

    name: str
    x: int
    y: int
    width: int
    height: int
    magnify: int
    page: int = 1  # board.png is page 1, board_<page>.png the others


SPECTRUM_FIELDS = ("blueness", "low_fraction", "white_low_fraction")  # board.json's error_spectra
# spp for which a tile's label gives its pattern's psa measures (effective Nyquist, oscillation): fewer points have
# no spectrum to speak of; more take the periodogram over a second per tile.
PATTERN_MEASURES = (4, 4096)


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


def _picture(scene, name: str, pixels: np.ndarray, path: Path, box: board_layout.Box):
    """An image drawn at the box's integer magnification (nearest texels: pixel-exact in the PNG)."""
    write_png(path, srgb8=pixels)
    h, w = pixels.shape[:2]
    return _quad(scene, name, box.x, box.y, w * box.magnify, h * box.magnify, _image_material(name, path))


def _frame(scene, name: str, x: int, y: int, w: int, h: int, material, t: int = 2) -> None:
    """A rectangle outline (where the inset's window is, drawn over the error map)."""
    for i, (fx, fy, fw, fh) in enumerate(((x, y, w, t), (x, y + h - t, w, t), (x, y, t, h), (x + w - t, y, t, h))):
        _quad(scene, f"{name} {i}", fx, fy, fw, fh, material, z=0.15)


def _text(scene, name: str, label: board_layout.Label, material):
    curve = bpy.data.curves.new(name, type="FONT")
    curve.body = label.text
    curve.size = label.size
    curve.align_x = label.align
    curve.materials.append(material)
    obj = bpy.data.objects.new(name, curve)
    # Label.y is the top of the line box; the baseline sits about one font size below it.
    obj.location = (label.x, -label.y - round(0.95 * label.size), 0.2)
    scene.collection.objects.link(obj)
    return obj


def _text_widths(scene, objects: dict) -> dict[str, float]:
    """Measured width of each text object (evaluated glyph outlines, board pixels)."""
    depsgraph = scene.view_layers[0].depsgraph
    depsgraph.update()
    widths = {}
    for name, obj in objects.items():
        xs = [v[0] for v in obj.evaluated_get(depsgraph).bound_box]
        widths[name] = round(max(xs) - min(xs), 1)
    return widths


def _display_bytes(png: Path, linear: np.ndarray) -> np.ndarray:
    """The sRGB bytes the run wrote beside its EXR (so the board shows exactly image.png)."""
    if png.is_file():
        from PIL import Image

        with Image.open(png) as im:
            pixels = np.asarray(im.convert("RGB"))
        if pixels.shape[:2] == linear.shape[:2]:
            return pixels
    return srgb_bytes(linear)


def build_board(results_dir, *, magnify: int | None = None, name: str = "SamplingLab Board",
                error_scale: str = "shared"):
    """Build the board scene from a results folder; returns (scene, placements, labels).

    The layout is ``core.figures.board_layout``'s plan; this only draws it. ``error_scale`` is
    ``shared`` (one colour scale over every tile, its range printed in the key) or ``per_tile``
    (each error map scaled to its own maximum, printed in its label)."""
    if error_scale not in ("shared", "per_tile"):
        raise ValueError(f"error-scale: must be shared or per_tile, got {error_scale!r}")
    results_dir = Path(results_dir)
    layout, records = load_results(results_dir)
    arrangement = layout.get("arrangement")
    # A tile's reference sits beside its folder: DIR/reference.exr, or DIR/<scene>/reference.exr
    # when the rows are scenes.
    references, hows = {}, {}
    for rec in records:
        parent = rec.folder.parent
        if parent not in references:
            references[parent] = load_reference(parent)
            how_path = parent / "reference.json"
            hows[parent] = json.loads(how_path.read_text()) if how_path.is_file() else {}
    by_name = {r.folder.relative_to(results_dir).as_posix(): r for r in records}
    images, errors, spectra = {}, {}, {}
    for key in layout["results"]:
        folder = by_name[key].folder
        images[key] = read_exr(folder / "image.exr")[0][..., :3].astype(np.float64)
        errors[key] = np.abs(images[key] - references[folder.parent]).mean(axis=2)
    top = max(float(e.max()) for e in errors.values())
    vmax = max(top, 1e-6)
    ref_keys = {parent: ("reference" if parent == results_dir else
                         f"{parent.relative_to(results_dir).as_posix()}/reference") for parent in references}
    result_items, tables, pattern_measures = {}, {}, {}
    for key in layout["results"]:
        per_tile = (0.0, float(errors[key].max())) if error_scale == "per_tile" else None
        rec = by_name[key]
        ref = references[rec.folder.parent]
        spec, measures = rec.spec, None
        if spec["method"] in METHODS:  # one pixel's pattern: the tile's pattern and periodogram panels
            tables[key] = PixelPattern(spec["method"], spec["spp"], 1, 1, mode="shared", seed=spec["seed"],
                                       **(spec.get("params") or {})).table
            if PATTERN_MEASURES[0] <= spec["spp"] <= PATTERN_MEASURES[1] and tables[key].shape[1] == 2:
                measures = pattern_measures[key] = spectrum_measures(tables[key])
        lines = board_layout.result_lines(rec.label, spec, rec.errors, rec.timing.as_json(), arrangement, per_tile,
                                          measures)
        result_items[key] = board_layout.Item(key, "result", ref.shape[1], ref.shape[0], lines)
    ref_items = {}
    for parent, ref in references.items():
        scene_name = parent.name if arrangement == "scenes" else None
        ref_items[ref_keys[parent]] = board_layout.Item(ref_keys[parent], "reference", ref.shape[1], ref.shape[0],
                                                        board_layout.reference_lines(hows[parent], scene_name))
    h, w = next(iter(references.values())).shape[:2]
    kinds = ", ".join(sorted({board_layout.reference_lines(v, None)[1] for v in hows.values()}))
    seeds = sorted({str(r.spec.get("seed", 0)) for r in by_name.values()})
    # A comparison's numbers are one draw of each pattern (the study gives expected errors with intervals).
    title = (f"{layout['scene']}  {w}x{h}: error = mean |image - reference| ({kinds}), linear; one draw, "
             f"seed {', '.join(seeds)}")
    shared = error_scale == "shared"
    key = {"scale": "mean |error|, one scale" if shared else "mean |error|, per tile",
           "lo": "0", "hi": f"{vmax:.3g}" if shared else "tile max", "first": "order: first",
           "last": "last sample"}
    # One frame-sized board, or several pages (board.png, board_2.png, ...) where one frame cannot hold every
    # tile with pictures >= 192 px, the title on one line and the whole key (board_layout.plan_pages).
    pages = board_layout.plan_pages(layout, result_items, ref_items, title, key=key, magnify=magnify)
    ctx = _Drawing(results_dir, by_name, images, errors, references, ref_keys, vmax, shared, spectra, tables)
    scenes, placements, labels = [], [], {}
    for page in pages:
        scene = bpy.data.scenes.new(name if page.number == 1 else f"{name} page {page.number}")
        page_placements, page_labels, board_json = _draw_page(scene, page, ctx)
        placements += page_placements
        labels.update(page_labels)
        scenes.append((scene, board_json))
    listing = [{"png": page.png_name, "layout": board_layout.page_name(page.number, ".json").replace(
                "board", "board_layout", 1), "columns": [str(c) for c in page.columns],
                "rows": [str(r) for r in page.rows], "size": [page.plan.width, page.plan.height],
                "short_labels": page.short_labels, "faults": page.faults} for page in pages]
    for (scene, board_json), entry in zip(scenes, listing):
        board_json["page"] = {"number": listing.index(entry) + 1, "of": len(listing)}
        board_json["pages"] = listing
        # psa's measures of each tile's one-pixel pattern (its periodogram panel), as its label line gives them
        board_json["pattern_spectra"] = {k: v for k, v in pattern_measures.items() if k in board_json["times"]}
        board_json["error_spectra"] = {k: None if v is None else {f: v[f] for f in SPECTRUM_FIELDS}
                                       for k, v in spectra.items() if k in board_json["times"]}
        scene["sampling_lab_board"] = json.dumps(board_json)
        (results_dir / entry["layout"]).write_text(json.dumps(board_json, indent=2))
    for stale in results_dir.glob("board_layout_*.json"):  # pages of an earlier, larger board
        if stale.name not in {e["layout"] for e in listing}:
            stale.unlink()
    first = scenes[0][0]
    first["sampling_lab_pages"] = json.dumps([s.name for s, _ in scenes])
    return first, placements, labels


@dataclass
class _Drawing:
    """What every page of one board draws from."""

    results_dir: Path
    by_name: dict
    images: dict
    errors: dict
    references: dict
    ref_keys: dict
    vmax: float
    shared: bool
    spectra: dict
    tables: dict  # one pixel's pattern per result of a registry method


def _draw_page(scene, page: board_layout.Page, ctx: _Drawing) -> tuple[list[Placement], dict, dict]:
    """Draw one page's plan into its scene; its placements, tile labels and board_layout JSON."""
    plan, items, results_dir, by_name = page.plan, page.items, ctx.results_dir, ctx.by_name
    images, errors, references, spectra = ctx.images, ctx.errors, ctx.references, ctx.spectra
    _setup_render(scene, plan.width, plan.height)
    ink = _flat_material("SamplingLab Ink", INK)
    white = _flat_material("SamplingLab Frame", (1.0, 1.0, 1.0))
    placements, labels, texts = [], {}, {}
    suffix = "" if page.number == 1 else f"_p{page.number}"  # a page's key pictures are its own files
    for key_name, it in ((it.key, it) for it in items):
        parts = plan.parts(key_name)
        stem = key_name.replace("/", "_") + suffix
        if it.kind == "reference":
            parent = next(p for p, k in ctx.ref_keys.items() if k == (it.source or key_name))  # repeats: same image
            _picture(scene, f"{key_name} image", _display_bytes(parent / "reference.png", references[parent]),
                     results_dir / f"board_{stem}_image.png", parts["image"])
            _draw_key(scene, key_name, parts, results_dir, stem)
            continue
        rec = by_name[key_name]
        folder = rec.folder
        pixels = _display_bytes(folder / "image.png", images[key_name])
        box = parts["image"]
        _picture(scene, f"{key_name} image", pixels, folder / "board_image.png", box)
        placements.append(Placement(key_name, box.x, box.y, box.width, box.height, box.magnify, page.number))
        err = errors[key_name]
        hi = ctx.vmax if ctx.shared else max(float(err.max()), 1e-6)
        _picture(scene, f"{key_name} error", figures.false_colour(err, 0.0, hi), folder / "board_error.png",
                 parts["error"])
        win = plan.inset_window
        r0, c0 = worst_window(err, win)
        _picture(scene, f"{key_name} inset", pixels[r0:r0 + win, c0:c0 + win], folder / "board_inset.png",
                 parts["inset"])
        eb = parts["error"]
        _frame(scene, f"{key_name} inset frame", eb.x + c0 * eb.magnify, eb.y + r0 * eb.magnify,
               win * eb.magnify, win * eb.magnify, white)
        pts, pg = parts["points"], parts["periodogram"]
        if key_name in ctx.tables:  # Cycles' own sampler (a cycles_native column) shows no pattern
            table = ctx.tables[key_name]
            _picture(scene, f"{key_name} pattern", figures.points_image(table, pts.width), folder / "board_points.png",
                     pts)
            cloud = pattern_object(table, f"{key_name} points", size=pts.width, scene=scene)
            cloud.location = (pts.x, -pts.y - pts.height, 0.1)
            cloud.hide_render = True  # the same points to inspect in the .blend; the PNG shows the discs
            k = min(32, (pg.height - 1) // 2)  # as many frequencies as the panel shows at 1x or more
            power = periodogram(table, k)["image"]
            spec_img = figures.periodogram_image(power, pg.height)
            _picture(scene, f"{key_name} periodogram", spec_img, folder / "board_periodogram.png",
                     board_layout.Box(key_name, "periodogram", pg.x + (pg.width - spec_img.shape[1]) // 2,
                                      pg.y + (pg.height - spec_img.shape[0]) // 2, *spec_img.shape[1::-1]))
        signed = (images[key_name] - references[by_name[key_name].folder.parent]).mean(axis=2)
        spectra[key_name] = error_spectrum(signed) if min(signed.shape) >= 2 else None
        sp = parts["spectrum"]
        if spectra[key_name] is not None:
            curve = figures.error_spectrum_image(spectra[key_name], sp.width, sp.height)
            _picture(scene, f"{key_name} error spectrum", curve, folder / "board_error_spectrum.png", sp)
        labels[key_name] = tuple(it.lines)
    names = {"line1": "label", "line2": "figures"}
    for lab in plan.labels:
        name = names.get(lab.part, lab.part)
        if lab.part in ("line3", "line4"):  # the per-tile scale, the pattern's spectrum measures: either may be absent
            name = "error scale" if lab.text.startswith("error scale") else "spectrum measures"
        obj_name = f"Board {lab.part}" if lab.key == "board" else f"{lab.key} {name}"
        texts[obj_name] = _text(scene, obj_name, lab, ink)
    widths = _text_widths(scene, texts)
    shown = [it.key for it in items if it.kind == "result"]
    board_json = {"placements": [{k: v for k, v in p.__dict__.items() if k != "page"} for p in placements],
                  "labels": labels, "title": page.title,
                  "size": [plan.width, plan.height], "tile": list(plan.tile), "magnify": plan.magnify,
                  "label_size": plan.label_size, "inset": {"window": plan.inset_window, "factor": plan.inset_factor},
                  "error_scale": {"mode": "shared" if ctx.shared else "per_tile", "min": 0.0,
                                  "max": ctx.vmax if ctx.shared else None},
                  "empty_planned": dict(zip(("area", "width", "height"), board_layout.largest_empty_area(plan))),
                  "boxes": [b.__dict__ for b in plan.boxes], "part_labels": plan.part_labels,
                  "tiles": {k: [*plan.origins[k], plan.column_widths[plan.cells[k][0]]] for k in plan.origins},
                  # seconds, split, repeats, warm-up
                  "times": {k: by_name[k].timing.as_json() for k in shown},
                  "texts": [dict(lab.__dict__, name=n, measured_width=widths[n])
                            for lab, n in zip(plan.labels, texts)]}
    return placements, labels, board_json


# What the pattern panels' colours mean: generation order, first -> last, as discs of the same kind.
LEGEND_POINTS = 12


def _draw_key(scene, owner: str, parts: dict, results_dir: Path, stem: str) -> None:
    if "scale" in parts:
        bar = parts["scale"]
        _picture(scene, f"{owner} error scale", figures.colour_scale(bar.width, bar.height),
                 results_dir / f"board_{stem}_scale.png", bar)
    if "legend" in parts:
        lg = parts["legend"]
        n = max(3, min(LEGEND_POINTS, lg.width // lg.height))  # discs of 0.8 x the row height, apart
        centres = np.stack([(np.arange(n) + 0.5) * lg.width / n, np.full(n, lg.height / 2)], axis=1)
        strip = np.full((lg.height, lg.width, 3), round(255 * BACKGROUND[0]), np.uint8)
        strip = figures.draw_discs(strip, centres, 0.4 * lg.height, figures.order_colours(n))
        _picture(scene, f"{owner} point legend", strip, results_dir / f"board_{stem}_legend.png", lg)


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


def _needs_samples(obj) -> bool:
    """Whether an object needs more than one sample per pixel: all but quads on whole board pixels
    (a nearest-texel picture or a flat quad is the same wherever in the pixel a sample falls)."""
    if obj.hide_render or obj.type == "CAMERA":
        return False
    if obj.type != "MESH":
        return True
    corners = np.array([obj.matrix_world @ v.co for v in obj.data.vertices])[:, :2]
    return len(corners) != 4 or not np.array_equal(corners, np.round(corners))


def _sample_boxes(scene, margin: int = 2) -> list[tuple[int, int, int, int]]:
    """(x0, y0, x1, y1) board pixels around every object that needs anti-aliasing (text, point discs)."""
    depsgraph = scene.view_layers[0].depsgraph
    depsgraph.update()
    w, h = scene.render.resolution_x, scene.render.resolution_y
    boxes = []
    for obj in scene.objects:
        if _needs_samples(obj):
            ev = obj.evaluated_get(depsgraph)
            xy = np.array([ev.matrix_world @ Vector(c) for c in ev.bound_box])[:, :2]
            x0, x1 = int(np.floor(xy[:, 0].min())) - margin, int(np.ceil(xy[:, 0].max())) + margin
            y0, y1 = int(np.floor(-xy[:, 1].max())) - margin, int(np.ceil(-xy[:, 1].min())) + margin
            box = (max(0, x0), max(0, y0), min(w, x1), min(h, y1))
            if box[0] < box[2] and box[1] < box[3]:
                boxes.append(box)
    return list(dict.fromkeys(boxes))


def _render_png(scene, path: Path) -> np.ndarray:
    from PIL import Image

    from .evaluator import quiet_stdout

    scene.render.filepath = str(path)
    with quiet_stdout(), bpy.context.temp_override(scene=scene):
        bpy.ops.render.render(write_still=True)
    with Image.open(path) as im:
        return np.array(im.convert("RGB"))


def export_board(scene, png_path, blend_path=None) -> Path:
    """Render the board to PNG (8-bit sRGB bytes copied exactly from the tiles) and save the .blend.

    A board of several pages (``build_board``) writes its other pages beside it: board.png, board_2.png, ...
    (the same stem, ``_<page>`` added; board_layout.json lists them under "pages"), and pages of an earlier,
    larger board are removed; the .blend holds every page's scene.

    Pictures and flat quads sit on whole board pixels, so one sample renders them exactly: the board is
    rendered once at 1 sample, then only the boxes around text and point discs at the board's samples
    (render border, cropped) are rendered again and pasted in; the pixels equal one full render's
    (measured: scripts/bench_board.py), at a fraction of the samples."""
    png_path = Path(png_path)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    names = json.loads(scene.get("sampling_lab_pages", "[]"))[1:]
    for number, name in enumerate(names, 2):
        _export_png(bpy.data.scenes[name], png_path.with_name(f"{png_path.stem}_{number}{png_path.suffix}"))
    for stale in png_path.parent.glob(f"{png_path.stem}_*{png_path.suffix}"):
        tail = stale.stem[len(png_path.stem) + 1:]
        if tail.isdigit() and not 2 <= int(tail) <= len(names) + 1:
            stale.unlink()
    _export_png(scene, png_path)
    if blend_path is not None:
        from .evaluator import quiet_stdout

        with quiet_stdout():  # Blender's "Info: Saved copy as ..." is not the script's line
            bpy.ops.wm.save_as_mainfile(filepath=str(Path(blend_path).resolve()), check_existing=False, copy=True)
    return png_path


def _export_png(scene, png_path: Path) -> None:
    from .evaluator import _Settings, scratch_dir

    r = scene.render
    r.image_settings.file_format = "PNG"
    r.image_settings.color_mode = "RGB"
    r.image_settings.color_depth = "8"
    w, h = r.resolution_x, r.resolution_y
    boxes = _sample_boxes(scene)
    tmp, saved = scratch_dir(), _Settings()
    try:
        saved.set(scene.cycles, "samples", 1)
        saved.set(r, "use_persistent_data", True)  # one scene sync for every render below
        pixels = _render_png(scene, tmp / "board.png")
        saved.restore()
        saved.set(r, "use_persistent_data", True)
        saved.set(r, "use_border", True)
        saved.set(r, "use_crop_to_border", True)
        for i, (x0, y0, x1, y1) in enumerate(boxes):  # +0.5: Blender truncates border * size to pixels
            r.border_min_x, r.border_max_x = (x0 + 0.5) / w, (x1 + 0.5) / w
            r.border_min_y, r.border_max_y = (h - y1 + 0.5) / h, (h - y0 + 0.5) / h
            pixels[y0:y1, x0:x1] = _render_png(scene, tmp / f"box{i}.png")
    finally:
        saved.restore()
        shutil.rmtree(tmp, ignore_errors=True)
    r.filepath = str(png_path)
    write_png(png_path, srgb8=pixels)
