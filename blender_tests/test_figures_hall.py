"""The lecture hall, second round: boards that fill a 1920 x 1080 frame, colours a projector keeps, averaged
periodograms, the same-sample-count figure, captions citing their panels' numbers, a handout to present,
videos that loop."""

import json
import subprocess
import sys

import pytest
from conftest import ROOT

FRAME = (1920, 1080)
LINE2 = {"total": 0.06, "repeats": 1, "generation": 0.0, "render": 0.05, "accumulate": 0.01}


def _scenes_items(scenes, methods, w=96, h=64):
    from addon.core.figures import board_layout as bl

    layout = {"arrangement": "scenes", "columns": methods, "rows": scenes,
              "results": [f"{s}/{m}_16" for s in scenes for m in methods]}
    res = {k: bl.Item(k, "result", w, h, bl.result_lines(k.split("/")[1].rsplit("_")[0].title(),
                                                         {"scene": k.split("/")[0], "spp": 16},
                                                         {"rmse": 0.046, "delta_e_mean": 1.18}, LINE2, "scenes", None))
           for k in layout["results"]}
    refs = {f"{s}/reference": bl.Item(f"{s}/reference", "reference", w, h,
                                      bl.reference_lines({"kind": "exact_box_integral"}, s)) for s in scenes}
    title = f"{', '.join(scenes)}  {w}x{h}: error = mean |image - reference| (exact box integral), linear"
    return bl.arrange(layout, res, refs), title


def _grid_items(methods, spps, w=96, h=64):
    from addon.core.figures import board_layout as bl

    layout = {"arrangement": "grid", "columns": methods, "rows": spps,
              "results": [f"{m}_{s}" for s in spps for m in methods]}
    res = {k: bl.Item(k, "result", w, h, bl.result_lines(k.rsplit("_", 1)[0].title(),
                                                         {"scene": "x", "spp": k.rsplit("_", 1)[1]},
                                                         {"rmse": 0.046, "delta_e_mean": 1.18}, LINE2, "grid", None))
           for k in layout["results"]}
    ref = bl.Item("reference", "reference", w, h, bl.reference_lines({"kind": "cycles_native_box", "spp": 4096}, None))
    title = f"checkerboard  {w}x{h}: error = mean |image - reference| (Cycles BOX 4096 spp), linear"
    return bl.arrange(layout, res, {"reference": ref}), title


def _check_fills_the_frame(plan, items):
    """Inside 1920 x 1080, >= 85 % of it in one dimension, pictures >= 192 px wide, the title on one line, the
    whole key under every reference, no label past its tile."""
    from addon.core.figures import board_layout as bl

    assert plan.width <= FRAME[0] and plan.height <= FRAME[1], (plan.width, plan.height)
    assert max(plan.width / FRAME[0], plan.height / FRAME[1]) >= 0.85, (plan.width, plan.height)
    assert min(b.width for b in plan.boxes if b.part in ("image", "error")) >= 192
    assert [lab.part for lab in plan.labels if lab.key == "board"] == ["title"]
    for it in items:
        if it.kind == "reference":
            texts = [lab.text for lab in plan.labels if lab.key == it.key and lab.part.startswith("key")]
            assert {"order: first", "last sample", "dE = mean CIEDE2000 difference"} <= set(texts)
            assert any(t.startswith("inset: worst") for t in texts) and any(t.startswith("spectrum") for t in texts)
            assert {"scale", "legend"} <= set(plan.parts(it.key))
    assert bl.text_overflow(plan) == []
    assert min(lab.size for lab in plan.labels) >= 0.02 * FRAME[1]


SHAPES = {
    "readme scenes x methods": lambda: _scenes_items(["edge", "zone_plate", "moire"], ["jitter", "halton"]),
    "four scenes x methods": lambda: _scenes_items(["edge", "zone_plate", "moire", "fence"], ["jitter", "halton"]),
    "methods x spp, 3 rows": lambda: _grid_items(["jitter", "halton", "sobol"], [1, 16, 256]),
    "methods x spp, 3 rows, 48x32": lambda: _grid_items(["jitter", "halton", "sobol"], [1, 16, 256], 48, 32),
    "methods x spp, 4 rows": lambda: _grid_items(["jitter", "halton"], [1, 4, 16, 64]),
    "methods x spp, 2 rows": lambda: _grid_items(["regular", "jitter", "halton"], [1, 16]),
    "one row": lambda: _grid_items(["jitter", "halton"], [16]),
    "one tile": lambda: _grid_items(["jitter"], [16]),
}


@pytest.mark.parametrize("shape", SHAPES)
def test_boards_of_every_shape_fill_the_frame(shape):
    from addon.core.figures import board_layout as bl

    items, title = SHAPES[shape]()
    plan = bl.plan_board(items, title, key={"hi": "0.254"})
    _check_fills_the_frame(plan, items)
    boxes = plan.boxes
    for i, a in enumerate(boxes):  # nothing overlaps, all inside the board
        assert 0 <= a.x and a.x + a.width <= plan.width and 0 <= a.y and a.y + a.height <= plan.height
        for b in boxes[i + 1:]:
            assert (a.x + a.width <= b.x or b.x + b.width <= a.x or a.y + a.height <= b.y
                    or b.y + b.height <= a.y), (a, b)
    area, _, _ = bl.largest_empty_area(plan)
    assert area <= plan.tile[0] * plan.tile[1]


def test_the_readmes_three_scene_board_fills_the_frame(tmp_path):
    """The README's `compare --scene edge,zone_plate,moire --methods jitter,halton --spp 16`, built for real
    (the twin evaluator): board.png inside 1920 x 1080 and >= 85 % of it one way, pictures 192 px wide, one
    title line, the key's every row drawn in each reference tile."""
    out = tmp_path / "b"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge,zone_plate,moire",
                           "--methods", "jitter,halton", "--spp", "16", "--evaluator", "twin", "--quiet",
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from PIL import Image

    drawn = json.loads((out / "board_layout.json").read_text())
    with Image.open(out / "board.png") as im:
        assert list(im.size) == drawn["size"]
    w, h = drawn["size"]
    assert w <= FRAME[0] and h <= FRAME[1] and max(w / FRAME[0], h / FRAME[1]) >= 0.85
    assert min(p["width"] for p in drawn["placements"]) >= 192
    assert [t["part"] for t in drawn["texts"] if t["part"].startswith("title")] == ["title"]
    for scene in ("edge", "zone_plate", "moire"):
        keys = [t["text"] for t in drawn["texts"] if t["name"].startswith(f"{scene}/reference key")]
        assert len(keys) >= 7 and "dE = mean CIEDE2000 difference" in keys
    from addon.core.figures.board_layout import text_width

    for t in drawn["texts"]:  # the glyphs Blender drew are no wider than the plan allowed them
        assert t["measured_width"] <= text_width(t["text"], t["size"]), t


# -- colours a projector keeps --------------------------------------------------------------------------------

def _relative_luminance(rgb) -> float:
    """WCAG 2.x relative luminance of a linear RGB colour (the scenes' colours are linear): 0.2126 R + 0.7152 G
    + 0.0722 B."""
    r, g, b = (float(c) for c in rgb)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def _contrast(a, b) -> float:
    lo, hi = sorted((_relative_luminance(a), _relative_luminance(b)))
    return (hi + 0.05) / (lo + 0.05)


def _scene_colours(path):
    import tomllib

    params = tomllib.loads(path.read_text())["params"]
    return [(k, v) for k, v in params.items() if isinstance(v, list) and len(v) == 3
            and all(isinstance(c, (int, float)) for c in v) and ("colo" in k or k in (
                "dark", "light", "low", "high", "background"))]


@pytest.mark.parametrize("path", sorted((ROOT / "scenes").glob("*.toml")), ids=lambda p: p.stem)
def test_every_scenes_two_main_colours_contrast_at_least_3_to_1(path):
    """Every scene file in scenes/ (read, not listed here): its two main colours, the first two colours of its
    [params] by the scenes' convention (the pattern and what it lies on), have a WCAG contrast ratio >= 3:1."""
    colours = _scene_colours(path)
    assert len(colours) >= 2, colours
    (na, a), (nb, b) = colours[:2]
    assert _contrast(a, b) >= 3.0, (path.stem, na, nb, round(_contrast(a, b), 2))


def test_contrast_oracle_matches_wcag_examples():
    assert _contrast([1, 1, 1], [0, 0, 0]) == pytest.approx(21.0)
    assert _contrast([0.5, 0.5, 0.5], [0.5, 0.5, 0.5]) == pytest.approx(1.0)
    # The old fence (plank [0.85, 0.62, 0.38] on sky [0.35, 0.55, 0.85]) was 1.2:1.
    assert _contrast([0.85, 0.62, 0.38], [0.35, 0.55, 0.85]) == pytest.approx(1.21, abs=0.01)


def test_figures_use_the_one_colour_blind_safe_palette():
    """The palette (addon/core/figures/palette.py, Okabe-Ito) keeps its first six colours apart (CIEDE2000 >= 10
    between every two) for full protanomaly and deuteranomaly (Machado et al. 2009, colour-science); the order
    colours, the spectrum curve and Whitted's phases are palette colours."""
    import itertools

    import colour
    import numpy as np

    from addon.blender.classroom import WHITTED_PHASES
    from addon.core.figures import raster
    from addon.core.figures.palette import PALETTE, hex

    linear = colour.cctf_decoding(np.array(PALETTE[:6]) / 255, function="sRGB")
    for kind in ("Protanomaly", "Deuteranomaly"):
        seen = np.clip(linear @ colour.blindness.matrix_cvd_Machado2009(kind, 1.0).T, 0, 1)
        lab = colour.XYZ_to_Lab(colour.RGB_to_XYZ(seen, "sRGB", apply_cctf_decoding=False))
        worst = min(float(colour.delta_E(lab[i], lab[j], method="CIE 2000"))
                    for i, j in itertools.combinations(range(6), 2))
        assert worst >= 10, (kind, worst)
    for c in (raster.ORDER_FIRST, raster.ORDER_LAST, raster.CURVE, *WHITTED_PHASES.values()):
        assert tuple(c) in PALETTE
    assert hex(0) == "#0072b2"
