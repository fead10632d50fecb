"""Comparison board: built from a results folder, exported pixel-exact, labelled."""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp")
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge", "--evaluator",
                           "twin", "--methods", "regular,jitter,halton", "--spp", "1,16", "--resolution", "48x32",
                           "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out


def _demo_items(n=7, w=96, h=64):
    from addon.core.figures.board_layout import Item

    ref = Item("reference", "reference", w, h, ["Reference", "Cycles BOX 4096 spp"])
    return [ref] + [Item(f"m{i}_16", "result", w, h, ["Best candidate (Mitchell)  16 spp",
                                                        "RMSE 0.0460  dE 1.18  0.06 s = 0.00+0.05+0.01"])
                    for i in range(n)]


def test_layout_fills_the_frame_without_blender():
    """The demo's content (reference + 7 results of 96x64): 4 x 2 tiles at 3x on a board of its
    content's size inside the 1920 x 1080 frame, no empty region larger than one tile, labels >= 2 %
    of the height, nothing overlapping, insets show pixels."""
    from addon.core.figures import board_layout as bl

    plan = bl.plan_board(_demo_items(), "checkerboard 96x64", key={"hi": "0.846"})
    assert plan.width <= 1920 and plan.height <= 1080
    assert (plan.columns, plan.rows, plan.magnify) == (4, 2, 3)
    area, w, h = bl.largest_empty_area(plan)
    assert area <= plan.tile[0] * plan.tile[1] and not (w >= plan.tile[0] and h >= plan.tile[1])
    assert min(lab.size for lab in plan.labels) >= 0.02 * plan.height
    assert bl.text_overflow(plan) == []
    assert plan.inset_factor >= 6 and plan.inset_window >= 6
    boxes = plan.boxes
    for i, a in enumerate(boxes):  # no two drawn boxes overlap, all inside the board
        assert 0 <= a.x and a.x + a.width <= plan.width and 0 <= a.y and a.y + a.height <= plan.height
        for b in boxes[i + 1:]:
            assert (a.x + a.width <= b.x or b.x + b.width <= a.x or a.y + a.height <= b.y
                    or b.y + b.height <= a.y), (a, b)
    image, error = plan.box("m0_16", "image"), plan.box("m0_16", "error")
    assert (image.width, image.height) == (error.width, error.height) == (96 * 3, 64 * 3)
    assert {b.part for b in boxes if b.key == "reference"} == {"image", "scale", "legend"}
    assert any(lab.text == "0.846" and lab.align == "RIGHT" for lab in plan.labels)


def test_layout_adapts_to_content():
    from addon.core.figures import board_layout as bl

    one = bl.plan_board(_demo_items(1), "one")  # two tiles: big pixels
    assert one.magnify > 3 and (one.columns, one.rows) == (2, 1)
    many = bl.plan_board(_demo_items(30, 64, 64), "thirty")  # the frame grows, labels grow with it
    assert many.magnify == 1 and many.height >= 1080
    assert min(lab.size for lab in many.labels) >= 0.02 * many.height
    assert bl.text_overflow(many) == []
    more = [bl.plan_board(_demo_items(5, 256, 256), "big"), bl.plan_board(_demo_items(14, 48, 32), "x")]
    for plan in (one, many, *more):
        _, w, h = bl.largest_empty_area(plan)  # no free space could hold a tile
        assert not (w >= plan.tile[0] and h >= plan.tile[1]), (plan.width, plan.height, plan.tile, w, h)
    fixed = bl.plan_board(_demo_items(2), "fixed", magnify=2)
    assert fixed.magnify == 2
    with pytest.raises(ValueError, match="board: nothing"):
        bl.plan_board([], "none")


def test_arrangements_give_references_their_cells():
    from addon.core.figures import board_layout as bl

    layout = {"arrangement": "scenes", "columns": ["regular", "jitter"], "rows": ["edge", "moire"],
              "results": ["edge/regular_4", "edge/jitter_4", "moire/regular_4", "moire/jitter_4"]}
    res = {k: bl.Item(k, "result", 32, 24) for k in layout["results"]}
    refs = {f"{s}/reference": bl.Item(f"{s}/reference", "reference", 32, 24) for s in ("edge", "moire")}
    cells = {it.key: it.cell for it in bl.arrange(layout, res, refs)}
    assert cells == {"edge/reference": (0, 0), "moire/reference": (0, 1), "edge/regular_4": (1, 0),
                     "edge/jitter_4": (2, 0), "moire/regular_4": (1, 1), "moire/jitter_4": (2, 1)}
    grid = {"arrangement": "grid", "columns": ["regular", "jitter"], "rows": [1, 16],
            "results": ["regular_1", "jitter_1", "regular_16", "jitter_16"]}
    res = {k: bl.Item(k, "result", 48, 32) for k in grid["results"]}
    items = bl.arrange(grid, res, {"reference": bl.Item("reference", "reference", 48, 32)})
    cells = {it.key: it.cell for it in items}
    assert cells["jitter_16"] == (2, 1)
    # Every row of a methods x spp grid opens with the reference (a repeat of the same tile).
    assert cells["reference"] == (0, 0) and cells["reference@row2"] == (0, 1)
    assert next(it for it in items if it.key == "reference@row2").source == "reference"


def _grid_items(rows: int, methods: int, w: int, h: int):
    from addon.core.figures import board_layout as bl

    names = ["regular", "jitter", "halton", "sobol", "poisson", "best_candidate"][:methods]
    spps = [4 ** i for i in range(rows)]
    layout = {"arrangement": "grid", "columns": names, "rows": spps,
              "results": [f"{m}_{s}" for s in spps for m in names]}
    res = {k: bl.Item(k, "result", w, h, [f"{k.rsplit('_', 1)[0].title()}  {k.rsplit('_', 1)[1]} spp",
                                          "RMSE 0.0460  dE 1.18  0.06 s"]) for k in layout["results"]}
    ref = bl.Item("reference", "reference", w, h, ["Reference", "twin, jitter 4096 spp"])
    return bl.arrange(layout, res, {"reference": ref})


TITLE = "edge  48x32: error = mean |image - reference| (twin, jitter 4096 spp), linear; one draw, seed 0"


@pytest.mark.slow  # several seconds: CI runs it, the fast tier does not
@settings(max_examples=30, deadline=None)
@given(rows=st.integers(1, 5), methods=st.integers(1, 6), w=st.sampled_from([24, 48, 96]),
       h=st.sampled_from([16, 32, 64]))
def test_grid_boards_leave_no_empty_region_larger_than_a_tile(rows, methods, w, h):
    """methods x spp grids of 1..5 rows x 1..6 method columns: every row opens with the reference,
    so no cell is free and no empty region on the board is larger than one tile."""
    from addon.core.figures import board_layout as bl

    plan = bl.plan_board(_grid_items(rows, methods, w, h), TITLE, key={"hi": "0.5"})
    assert (plan.columns, plan.rows) == (1 + methods, rows)
    assert sorted(r for k, (c, r) in plan.cells.items() if k.startswith("reference")) == list(range(rows))
    area, ew, eh = bl.largest_empty_area(plan)
    assert area <= plan.tile[0] * plan.tile[1], (area, ew, eh, plan.tile, plan.width, plan.height)
    assert bl.text_overflow(plan) == []


@pytest.mark.slow
@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 12), w=st.integers(32, 256), h=st.integers(32, 256))
def test_sequence_boards_fill_their_frame(n, w, h):
    """A sequence of 1..12 tiles (the reference + n - 1 results) of any size from 32 to 256 px: no
    empty region larger than one tile (no band of spare space around a short row), labels >= 2 % of
    the board height, no label past its tile, every picture at an integer magnification."""
    from addon.core.figures import board_layout as bl

    items = _demo_items(n - 1, w, h)
    plan = bl.plan_board(items, TITLE, key={"hi": "0.846"})
    area, ew, eh = bl.largest_empty_area(plan)
    assert area <= plan.tile[0] * plan.tile[1], (area, ew, eh, plan.tile, plan.width, plan.height)
    assert min(lab.size for lab in plan.labels) >= 0.02 * plan.height
    assert bl.text_overflow(plan) == []
    assert isinstance(plan.magnify, int) and plan.magnify >= 1
    for it in items:
        for part in ("image", "error") if it.kind == "result" else ("image",):
            box = plan.box(it.key, part)
            assert (box.width, box.height, box.magnify) == (w * plan.magnify, h * plan.magnify, plan.magnify)
    for box in (b for b in plan.boxes if b.part == "inset"):
        assert box.width == plan.inset_window * box.magnify and box.magnify == plan.inset_factor >= 1


def test_largest_empty_rectangle_against_brute_force():
    from addon.core.figures.board_layout import largest_empty_rectangle

    rng = np.random.default_rng(4)
    for _ in range(20):
        mask = rng.random((rng.integers(1, 9), rng.integers(1, 9))) < 0.7
        best = 0
        for r0 in range(mask.shape[0]):
            for r1 in range(r0 + 1, mask.shape[0] + 1):
                for c0 in range(mask.shape[1]):
                    for c1 in range(c0 + 1, mask.shape[1] + 1):
                        if mask[r0:r1, c0:c1].all():
                            best = max(best, (r1 - r0) * (c1 - c0))
        area, w, h = largest_empty_rectangle(mask)
        assert area == best == w * h


def _empty_on_png(board: np.ndarray, cell: int = 4):
    """Largest rectangle of board-background pixels in the exported PNG, in board pixels."""
    from addon.core.figures.board_layout import largest_empty_on_image

    return largest_empty_on_image(board, cell)


@pytest.mark.blender
def test_board_png_holds_every_tile_pixel_exact(results):
    from PIL import Image

    board = np.asarray(Image.open(results / "board.png").convert("RGB"))
    drawn = json.loads((results / "board_layout.json").read_text())
    assert [board.shape[1], board.shape[0]] == drawn["size"] and board.shape[1] <= 1920 and board.shape[0] <= 1080
    tile_w, tile_h = drawn["tile"]
    area, w, h = _empty_on_png(board)
    # A methods x spp grid opens every row with the reference: no free cell, no empty region larger
    # than one tile.
    assert area <= tile_w * tile_h, (area, w, h, drawn["tile"])
    for text in drawn["texts"]:  # measured glyph widths stay inside the tile; labels >= 2 % high
        assert text["size"] >= 0.02 * board.shape[0]
        if text["key"] != "board":
            x0, _, column_w = drawn["tiles"][text["key"]]  # the tile's cell: its left end and its column's width
            left = text["x"] - (text["measured_width"] if text["align"] == "RIGHT" else 0)
            assert x0 <= left and left + text["measured_width"] <= x0 + column_w, text
    assert drawn["error_scale"]["mode"] == "shared" and drawn["error_scale"]["max"] > 0
    assert any(t["text"] == f"{drawn['error_scale']['max']:.3g}" for t in drawn["texts"])
    # Every tile shows its error's radial spectrum (white error: blueness about 1)
    assert set(drawn["error_spectra"]) == {p["name"] for p in drawn["placements"]}
    assert all(0 < v["blueness"] < 5 and 0 < v["white_low_fraction"] < 1 for v in drawn["error_spectra"].values())
    assert sum(b.get("part") == "spectrum" for b in drawn["boxes"]) == len(drawn["error_spectra"])
    layout = json.loads((results / "board.json").read_text())
    placements = json.loads((results / "board_layout.json").read_text())["placements"]
    assert sorted(p["name"] for p in placements) == sorted(layout["results"])
    for p in placements:
        tile = np.asarray(Image.open(results / p["name"] / "image.png").convert("RGB"))
        m = p["magnify"]
        assert m >= 2
        want = np.repeat(np.repeat(tile, m, axis=0), m, axis=1)
        got = board[p["y"]:p["y"] + p["height"], p["x"]:p["x"] + p["width"]]
        assert np.array_equal(got, want), p["name"]
    reference = np.asarray(Image.open(results / "reference.png").convert("RGB"))  # the reference is a tile
    refs = [b for b in drawn["boxes"] if b["key"].startswith("reference") and b["part"] == "image"]
    assert len(refs) == len({b["y"] for b in refs}) == 2  # one per row (spp 1, 16)
    for box in refs:
        m = box["magnify"]
        assert np.array_equal(board[box["y"]:box["y"] + box["height"], box["x"]:box["x"] + box["width"]],
                              np.repeat(np.repeat(reference, m, axis=0), m, axis=1)), box["key"]
    inset = next(b for b in drawn["boxes"] if b["part"] == "inset")
    assert inset["magnify"] >= 6


@pytest.mark.blender
def test_three_row_grid_board_png_has_no_empty_region_larger_than_a_tile(tmp_path):
    """A real methods x spp board of three rows (spp 1, 4, 16): each row opens with the reference,
    drawn pixel-exact; the exported PNG has no background region larger than one tile."""
    from PIL import Image

    out = tmp_path / "three"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge", "--evaluator",
                           "twin", "--methods", "regular,jitter", "--spp", "1,4,16", "--resolution", "32x24",
                           "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    board = np.asarray(Image.open(out / "board.png").convert("RGB"))
    drawn = json.loads((out / "board_layout.json").read_text())
    tile_w, tile_h = drawn["tile"]
    area, w, h = _empty_on_png(board)
    assert area <= tile_w * tile_h, (area, w, h, drawn["tile"], drawn["size"])
    reference = np.asarray(Image.open(out / "reference.png").convert("RGB"))
    refs = [b for b in drawn["boxes"] if b["key"].startswith("reference") and b["part"] == "image"]
    rows = sorted({p["y"] for p in drawn["placements"]})
    assert sorted(b["y"] for b in refs) == rows and len(rows) == 3
    assert len({b["x"] for b in refs}) == 1 and refs[0]["x"] < min(p["x"] for p in drawn["placements"])
    for box in refs:
        m = box["magnify"]
        assert np.array_equal(board[box["y"]:box["y"] + box["height"], box["x"]:box["x"] + box["width"]],
                              np.repeat(np.repeat(reference, m, axis=0), m, axis=1)), box["key"]
    assert {b["key"] for b in drawn["boxes"] if b["part"] == "scale"} == {b["key"] for b in refs}  # keys repeat


def test_board_blend_has_labels_point_clouds_and_reruns_reuse(results, fresh_blender):
    bpy = fresh_blender
    bpy.ops.wm.open_mainfile(filepath=str(results / "board.blend"))
    scene = next(s for s in bpy.data.scenes if "sampling_lab_board" in s)
    texts = {o.name: o.data.body for o in scene.objects if o.type == "FONT"}
    for name in ("jitter_16", "halton_1", "regular_16"):
        record = json.loads((results / name / "run.json").read_text())
        assert texts[f"{name} label"].startswith(f"{record['label']}  {record['spec']['spp']} spp")
        assert f"RMSE {record['errors']['rmse']:.4f}" in texts[f"{name} figures"]
        cloud = scene.objects[f"{name} points"]
        assert cloud.type == "POINTCLOUD" and len(cloud.data.points) == record["spec"]["spp"]
    bpy.ops.wm.read_homefile(use_empty=True)
    mtime = (results / "jitter_16" / "image.exr").stat().st_mtime_ns
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge", "--evaluator",
                           "twin", "--methods", "regular,jitter,halton", "--spp", "1,16", "--resolution", "48x32",
                           "--quiet", "--no-board", "--out", str(results)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (results / "jitter_16" / "image.exr").stat().st_mtime_ns == mtime  # reused, not rendered again


def test_board_from_a_folder_that_is_not_results(tmp_path, fresh_blender):
    from addon.blender.board import build_board

    with pytest.raises(ValueError, match="results: .* not a results folder"):
        build_board(tmp_path)


@pytest.mark.blender
def test_board_with_scenes_as_rows(tmp_path):
    from PIL import Image

    out = tmp_path / "rows"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge,zone_plate",
                           "--evaluator", "twin", "--methods", "regular,jitter", "--spp", "4", "--resolution", "32x24",
                           "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    layout = json.loads((out / "board_layout.json").read_text())
    names = [p["name"] for p in layout["placements"]]
    assert names == ["edge/regular_4", "edge/jitter_4", "zone_plate/regular_4", "zone_plate/jitter_4"]
    rows = sorted({p["y"] for p in layout["placements"]})
    assert len(rows) == 2  # one row per scene
    board = np.asarray(Image.open(out / "board.png").convert("RGB"))
    for p in layout["placements"]:
        tile = np.asarray(Image.open(out / p["name"] / "image.png").convert("RGB"))
        m = p["magnify"]
        assert np.array_equal(board[p["y"]:p["y"] + p["height"], p["x"]:p["x"] + p["width"]],
                              np.repeat(np.repeat(tile, m, axis=0), m, axis=1))
    assert layout["labels"]["zone_plate/jitter_4"][0].startswith("zone_plate: Jittered  4 spp")
    refs = [b for b in layout["boxes"] if b["part"] == "image" and b["key"].endswith("/reference")]
    assert [b["key"] for b in refs] == ["edge/reference", "zone_plate/reference"]  # each row opens with its own
    tiles = layout["tiles"]  # each row opens with its reference: the leftmost tile
    assert len({b["y"] for b in refs}) == 2
    assert {tiles[b["key"]][0] for b in refs} == {min(t[0] for t in tiles.values())}
    _, w, h = _empty_on_png(board)  # a full grid: no free space could hold a tile
    assert not (w >= layout["tile"][0] and h >= layout["tile"][1]), (w, h, layout["tile"])
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge,moire",
                          "--evaluator", "twin", "--spp", "1,4", "--out", str(tmp_path / "bad")],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "give one spp value" in bad.stderr


def test_board_with_one_error_scale_per_tile(results, fresh_blender):
    from addon.blender.board import build_board

    scene, placements, labels = build_board(results, error_scale="per_tile", name="per tile")
    drawn = json.loads(scene["sampling_lab_board"])
    assert drawn["error_scale"] == {"mode": "per_tile", "min": 0.0, "max": None}
    texts = {o.name: o.data.body for o in scene.objects if o.type == "FONT"}
    assert texts["reference key0"] == "mean |error|, per tile"
    for name in ("regular_1", "jitter_16"):
        assert texts[f"{name} error scale"] == labels[name][2] == f"error scale 0 .. {labels[name][2].split()[-1]}"
        assert float(labels[name][2].split()[-1]) > 0
    with pytest.raises(ValueError, match="error-scale: must be shared or per_tile"):
        build_board(results, error_scale="log")


def test_label_lines_without_blender():
    from addon.core.figures.board_layout import reference_lines, result_lines

    spec, errors = {"spp": 16, "scene": "edge"}, {"rmse": 0.01234, "delta_e_mean": 0.5}
    assert result_lines("Halton", spec, errors, {"total": 0.25}, "grid", None) == [
        "Halton  16 spp", "RMSE 0.0123 dE 0.50 0.25 s"]
    assert result_lines("Halton", spec, errors, {"total": 0.25}, "scenes", (0.0, 0.4567))[::2] == [
        "edge: Halton  16 spp", "error scale 0 .. 0.457"]
    timing = {"generation": 0.011, "render": 0.2, "accumulate": 0.039, "total": 0.25, "repeats": 3}
    assert result_lines("Halton", spec, errors, timing, "grid", (0.0, 0.4567))[1:] == [
        "RMSE 0.0123 dE 0.50 0.25 s = 0.01+0.20+0.04", "error scale 0 .. 0.457"]
    assert reference_lines({"kind": "cycles_native_box", "spp": 4096}, None) == ["Reference", "Cycles BOX 4096 spp"]
    assert reference_lines({"kind": "exact_box_integral"}, "edge") == ["edge: reference", "exact box integral"]


@pytest.mark.blender
def test_cycles_own_patterns_are_board_columns(tmp_path):
    """compare.py --methods ...,cycles_native:PATTERN: Cycles' own sampler at the same spp as a board tile
    (no pattern panel, its error spectrum shown); the twin evaluator refuses such a column."""
    out = tmp_path / "native"
    args = [sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "checkerboard", "--methods",
            "jitter,cycles_native:TABULATED_SOBOL,cycles_native:BLUE_NOISE", "--spp", "4", "--resolution", "24x16",
            "--reference-spp", "64", "--out", str(out)]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    drawn = json.loads((out / "board_layout.json").read_text())
    assert {p["name"] for p in drawn["placements"]} == {"jitter_4", "cycles_native-TABULATED_SOBOL_4",
                                                         "cycles_native-BLUE_NOISE_4"}
    assert all(drawn["error_spectra"][k] is not None for k in drawn["error_spectra"])
    record = json.loads((out / "cycles_native-BLUE_NOISE_4" / "run.json").read_text())
    assert record["label"] == "Cycles blue noise" and record["identity"]["spec"]["method"] == "cycles_native:BLUE_NOISE"
    for name in drawn["times"]:  # ours and Cycles' own columns alike: a discarded warm-up, then timed renders
        times = json.loads((out / name / "run.json").read_text())["timing_s"]
        assert drawn["times"][name] == times and times["repeats"] == len(times["runs"]) == 3
        assert times["warmup"] > 0  # the first render's seconds, kept apart from the median
        for part in ("generation", "render", "accumulate"):
            assert times[part] == float(np.median([run[part] for run in times["runs"]]))
        assert times["total"] == pytest.approx(times["generation"] + times["render"] + times["accumulate"], abs=1e-12)
        assert drawn["labels"][name][1].endswith(  # the tile's seconds and their split (the key says which)
            f"{times['total']:.2f} s = {times['generation']:.2f}+{times['render']:.2f}+{times['accumulate']:.2f}")
    assert "cycles" in drawn["times"]["jitter_4"]  # Cycles' part of the render time, split off too
    assert drawn["times"]["cycles_native-BLUE_NOISE_4"]["generation"] == 0.0
    again = subprocess.run(args, capture_output=True, text=True)  # same identity: reused, not rendered again
    assert again.returncode == 0 and json.loads((out / "cycles_native-BLUE_NOISE_4" / "run.json").read_text()) == record
    twin = subprocess.run([*args[:-2], "--evaluator", "twin", "--out", str(tmp_path / "twin")], capture_output=True,
                          text=True)
    assert twin.returncode == 2 and "cycles_native" in twin.stderr and "Traceback" not in twin.stderr
