"""Comparison board: built from a results folder, exported pixel-exact, labelled."""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp")
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge", "--evaluator",
                           "twin", "--methods", "regular,jitter,halton", "--spp", "1,16", "--resolution", "48x32",
                           "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out


def test_board_png_holds_every_tile_pixel_exact(results):
    from PIL import Image

    board = np.asarray(Image.open(results / "board.png").convert("RGB"))
    assert board.shape[1] >= 1920 and board.shape[0] >= 1080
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
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge,moire",
                          "--evaluator", "twin", "--spp", "1,4", "--out", str(tmp_path / "bad")],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "give one spp value" in bad.stderr
