"""Boards of every shape fill the frame: a board one 1920 x 1080 frame cannot hold (12 method columns, 8 spp rows)
becomes frame-sized pages (board.png, board_2.png, ...), each filling >= 85 % of the frame one way, pictures >=
192 px wide, the title on one line, every row's reference with its whole key, no label past its tile."""

import json
import subprocess
import sys

import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st
from run_helpers import check_board_page

FRAME = (1920, 1080)
LINE2 = {"total": 0.06, "repeats": 1, "generation": 0.0, "render": 0.05, "accumulate": 0.01}
METHODS = ["regular", "jitter", "random", "halton", "sobol", "poisson", "best_candidate", "lattice", "sobol_owen",
           "nrooks", "semijitter", "pmj02bn"]
SCENES = ["edge", "zone_plate", "moire", "fence", "checkerboard", "wagon_wheel", "thin_line", "whitted"]


def _board(arrangement, rows, cols, w, h):
    """(layout, results, references, title) as build_board makes them for this shape."""
    from addon.core.figures import board_layout as bl

    methods = METHODS[:cols]
    spps = [4 ** i for i in range(rows)]
    if arrangement == "scenes":
        scenes = SCENES[:rows]
        layout = {"arrangement": "scenes", "columns": methods, "rows": scenes,
                  "results": [f"{s}/{m}_16" for s in scenes for m in methods]}
        refs = {f"{s}/reference": bl.Item(f"{s}/reference", "reference", w, h,
                                          bl.reference_lines({"kind": "exact_box_integral"}, s)) for s in scenes}
        scene = ",".join(scenes)
    else:
        layout = {"arrangement": arrangement, "columns": methods, "rows": spps,
                  "results": [f"{m}_{s}" for s in spps for m in methods]}
        if arrangement == "sequence":
            layout["results"] = layout["results"][:cols]
        refs = {"reference": bl.Item("reference", "reference", w, h,
                                     bl.reference_lines({"kind": "cycles_native_box", "spp": 4096}, None))}
        scene = "checkerboard"
    res = {}
    for k in layout["results"]:
        tail = k.split("/")[-1]
        method, spp = tail.rsplit("_", 1)
        res[k] = bl.Item(k, "result", w, h, bl.result_lines(method.title(), {"scene": k.split("/")[0], "spp": spp},
                                                             {"rmse": 0.0461, "delta_e_mean": 11.18}, LINE2,
                                                             arrangement, None,
                                                             {"effective_nyquist": 0.5, "oscillation": 11.52}))
    title = f"{scene}  {w}x{h}: error = mean |image - reference| (exact box integral), linear; one draw, seed 0"
    return layout, res, refs, title


def _check_page(plan, items):
    check_board_page(plan, items)  # run_helpers: the one page check


@pytest.mark.slow
@settings(max_examples=40, deadline=None)
@given(arrangement=st.sampled_from(["grid", "scenes", "sequence"]), rows=st.integers(1, 8), cols=st.integers(1, 12),
       size=st.sampled_from([(96, 64), (48, 32), (64, 64), (128, 96)]))
def test_boards_of_every_shape_fill_the_frame_page_by_page(arrangement, rows, cols, size):
    from addon.core.figures import board_layout as bl

    layout, res, refs, title = _board(arrangement, rows, cols, *size)
    pages = bl.plan_pages(layout, res, refs, title, key={"hi": "0.254"})
    shown = []
    for page in pages:
        assert page.faults == []
        _check_page(page.plan, page.items)
        results = [it for it in page.items if it.kind == "result"]
        shown += [it.key for it in results]
        # every row of a page opens with its reference: the page reads on its own
        rows_with_results = {page.plan.cells[it.key][1] for it in results}
        rows_with_reference = {page.plan.cells[it.key][1] for it in page.items if it.kind == "reference"}
        assert arrangement == "sequence" or rows_with_results <= rows_with_reference
        if len(pages) > 1:
            assert page.title.endswith(f"page {page.number}/{len(pages)}")
    assert sorted(shown) == sorted(layout["results"])  # every result on exactly one page
    assert [p.png_name for p in pages] == ["board.png", *(f"board_{i}.png" for i in range(2, len(pages) + 1))]


def test_a_board_that_fits_one_frame_stays_one_page():
    from addon.core.figures import board_layout as bl

    layout, res, refs, title = _board("scenes", 3, 2, 96, 64)  # the README's three-scene board
    pages = bl.plan_pages(layout, res, refs, title, key={"hi": "0.254"})
    assert len(pages) == 1 and pages[0].faults == [] and not pages[0].short_labels
    _check_page(pages[0].plan, pages[0].items)


def test_twelve_columns_are_split_into_equal_pages():
    from addon.core.figures import board_layout as bl

    layout, res, refs, title = _board("grid", 1, 12, 96, 64)
    pages = bl.plan_pages(layout, res, refs, title, key={"hi": "0.254"})
    assert len(pages) > 1
    assert max(len(p.columns) for p in pages) - min(len(p.columns) for p in pages) <= 1
    assert [c for p in pages for c in p.columns] == layout["columns"]  # in order


@pytest.mark.blender
@pytest.mark.slow
def test_a_twelve_method_board_is_written_as_frame_sized_pages(tmp_path):
    """compare with 12 methods (the twin evaluator, 24x16 pictures): board.png, board_2.png, ... each inside
    1920 x 1080 and >= 85 % of it one way, pictures >= 192 px wide in the PNG's own layout, one title line;
    board_layout.json lists the pages and the run's output says so."""
    from PIL import Image

    out = tmp_path / "b"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge",
                           "--methods", ",".join(METHODS), "--spp", "4", "--evaluator", "twin", "--resolution",
                           "24x16", "--quiet", "--summary", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    listing = json.loads((out / "board_layout.json").read_text())["pages"]
    assert len(listing) > 1 and "board_2.png" in done.stdout
    for entry in listing:
        drawn = json.loads((out / entry["layout"]).read_text())
        with Image.open(out / entry["png"]) as im:
            w, h = im.size
        assert [w, h] == drawn["size"] == entry["size"] and entry["faults"] == []
        assert w <= FRAME[0] and h <= FRAME[1] and max(w / FRAME[0], h / FRAME[1]) >= 0.85
        assert min(p["width"] for p in drawn["placements"]) >= 192
        assert [t["part"] for t in drawn["texts"] if t["part"].startswith("title")] == ["title"]
        from addon.core.figures.board_layout import text_width

        for t in drawn["texts"]:  # Blender's glyphs no wider than the layout measured them
            assert t["measured_width"] <= text_width(t["text"], t["size"]), t
    assert sorted(k for e in listing for k in json.loads((out / e["layout"]).read_text())["times"]) == sorted(
        f"{m}_4" for m in METHODS)
