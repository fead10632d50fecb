"""Point sets as a teacher shows them: projections of d-D sets, elementary intervals and strata,
from the core, patterns.py --image and the Pattern panel's Add Sampling Pattern."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st

from addon.core.figures import overlays
from addon.core.samplers.registry import generate


def _slow_counts(points2d, nx, ny):
    """Reference: each point's box by floor(x * nx), floor(y * ny) (the definition of the grid)."""
    grid = np.zeros((nx, ny), int)
    for x, y in points2d:
        grid[int(np.floor(x * nx)), int(np.floor(y * ny))] += 1
    return grid.ravel()


@settings(max_examples=25, deadline=None)
@given(m=st.integers(0, 8), a=st.integers(0, 8), seed=st.integers(0, 2**31 - 1))
def test_interval_counts_match_the_definition(m, a, seed):
    a = min(a, m)
    pts = np.random.default_rng(seed).random((1 << m, 2))
    boxes = overlays.interval_boxes(m, a)
    assert np.array_equal(overlays.counts(pts, boxes), _slow_counts(pts, 1 << a, 1 << (m - a)))


def test_nets_fill_every_interval_and_halton_high_dims_do_not():
    points = generate("sobol_owen", 256, dim=4, seed=3)
    net = overlays.projection(points, (0, 1))
    for a in range(9):
        assert (overlays.counts(net, overlays.interval_boxes(8, a)) == 1).all(), a
    # Sobol' dimensions 3 and 4 are not a (0,m,2)-net: some square intervals hold two points
    assert (overlays.counts(overlays.projection(points, (2, 3)), overlays.interval_boxes(8, 4)) != 1).any()
    lines = overlays.projection(generate("halton", 64, dim=10), (8, 9))  # bases 23 and 29: points on lines
    assert (overlays.counts(lines, overlays.strata_boxes(8)) == 1).sum() < 32


def test_bad_overlay_and_projection_arguments_name_the_parameter():
    pts = np.zeros((60, 3))
    with pytest.raises(ValueError, match="overlay: elementary intervals need n = 2\\^m"):
        overlays.parse_overlay("intervals", 60)
    with pytest.raises(ValueError, match="dims: two different dimensions in \\[0, 2\\]"):
        overlays.projection(pts, (1, 1))
    with pytest.raises(ValueError, match="a: the interval shape"):
        overlays.interval_boxes(4, 5)
    with pytest.raises(ValueError, match="overlay: expected intervals"):
        overlays.parse_overlay("circles", 64)


def test_patterns_image_with_overlay(tmp_path):
    out = tmp_path / "net.png"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "patterns.py"), "sobol_owen", "--n", "64",
                           "--dim", "4", "--dims", "0,1", "--overlay", "intervals:2", "--image", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "64 of 64 boxes hold one point" in done.stdout
    from PIL import Image

    pixels = np.asarray(Image.open(out).convert("RGB"))
    assert pixels.shape == (512, 512, 3) and pixels.std() > 20
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "patterns.py"), "halton", "--n", "64",
                          "--dims", "0,5", "--image", str(tmp_path / "x.png")], capture_output=True, text=True)
    assert bad.returncode == 2 and "dims:" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.png").exists()


def test_add_pattern_projects_and_draws_intervals(installed_addon, fresh_blender):
    bpy = fresh_blender
    s = bpy.context.scene.sampling_lab
    s.method, s.count, s.dim = "sobol_owen", 64, 4
    s.project, s.projection, s.overlay, s.overlay_a = True, (1, 0), "INTERVALS", 3
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    cloud = next(o for o in bpy.context.scene.objects if o.type == "POINTCLOUD")
    boxes = next(o for o in bpy.context.scene.objects if o.type == "MESH")
    assert len(cloud.data.points) == 64 and len(boxes.data.polygons) == 64
    counts = np.zeros(64, np.int32)
    boxes.data.attributes["count"].data.foreach_get("value", counts)
    assert (counts == 1).all()
    s.project = False
    with pytest.raises(RuntimeError, match="overlay: boxes are drawn over a 2-D set; this one is 4-D"):
        bpy.ops.sampling.add_pattern()
