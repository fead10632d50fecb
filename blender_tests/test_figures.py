"""Figures ready to project: anti-aliased point markers, labels sized from the finished figure, every part
of a board tile labelled, captions that teach (no Blender needed except where a preset renders)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from addon.core.figures import board_layout as bl
from addon.core.figures import raster as figures

offsets = st.lists(st.tuples(st.floats(0, 1, exclude_max=True), st.floats(0, 1, exclude_max=True)),
                   min_size=4, max_size=12)


def _slow_coverage(cx: float, cy: float, r: float, rows: range, cols: range, sub: int = 256) -> np.ndarray:
    """The definition: the area of the disc inside each pixel [c, c+1) x [r, r+1), by counting a
    sub x sub grid of points per pixel inside (x - cx)^2 + (y - cy)^2 <= r^2."""
    t = (np.arange(sub) + 0.5) / sub
    out = np.zeros((len(rows), len(cols)))
    for i, row in enumerate(rows):
        for j, col in enumerate(cols):
            x, y = np.meshgrid(col + t, row + t)
            out[i, j] = np.mean((x - cx) ** 2 + (y - cy) ** 2 <= r * r)
    return out


@settings(max_examples=25, deadline=None)
@given(x=st.floats(0, 1), y=st.floats(0, 1), r=st.floats(0.5, 3.0))
def test_disc_coverage_is_the_area_inside_each_pixel(x, y, r):
    cov, row0, col0 = figures.disc_coverage(np.array([[5 + x, 7 + y]]), r)
    k = cov.shape[1]
    slow = _slow_coverage(5 + x, 7 + y, r, range(row0[0], row0[0] + k), range(col0[0], col0[0] + k))
    assert np.abs(cov[0] - slow).max() < 0.01  # the counting grid resolves 1/256 px
    assert abs(cov.sum() - math.pi * r * r) < 1e-9 * math.pi * r * r  # nothing of the disc is lost


def _ink(img: np.ndarray) -> np.ndarray:
    return (255.0 - img[..., 0]) / 255.0  # black ink on white


@settings(max_examples=40, deadline=None)
@given(r=st.floats(0.8, 5.0), where=offsets)
def test_one_marker_has_the_same_ink_wherever_it_falls(r, where):
    """The summed ink of one marker, drawn as the figures draw it (uint8), varies < 5 % over sub-pixel
    offsets and is its disc's area; each pixel holds exactly the disc's area inside it (to the byte), so
    no marker turns into a cross or grows with its position."""
    inks = []
    for ox, oy in where:
        centre = np.array([[10 + ox, 10 + oy]])
        ink = _ink(figures.draw_discs(np.full((21, 21, 3), 255, np.uint8), centre, r, (0, 0, 0)))
        inks.append(ink.sum())
        cov, row0, col0 = figures.disc_coverage(centre, r)
        k = cov.shape[1]
        want = np.zeros_like(ink)
        want[row0[0]:row0[0] + k, col0[0]:col0[0] + k] = cov[0]
        assert np.abs(ink - want).max() <= 0.5 / 255 + 1e-9
    inks = np.array(inks)
    assert (inks.max() - inks.min()) / inks.mean() < 0.05, inks
    assert abs(inks.mean() / (math.pi * r * r) - 1) < 0.05


@settings(max_examples=20, deadline=None)
@given(where=offsets, size=st.integers(64, 400), n=st.integers(1, 3000))
def test_point_set_figures_draw_every_marker_with_the_same_ink(where, size, n):
    """points_image (point-set figures, Mitchell, board patterns) and the overlay image: one marker's ink
    is its disc's area wherever the point falls."""
    from addon.core.figures.overlays import overlay_image

    radius = figures.marker_radius(n, size)
    blank = figures.points_image(np.zeros((0, 2)), size, order=False).astype(float)
    depth = 255.0 - figures.INK[0]
    for ox, oy in where:
        p = np.array([[0.3 + ox / size, 0.6 + oy / size]])
        ink = (blank - figures.points_image(p, size, radius=radius, order=False))[..., 0].sum() / depth
        assert abs(ink / (math.pi * radius ** 2) - 1) < 0.05
        ov = (255.0 - overlay_image(p, None, size)[..., 0]).sum() / depth
        assert abs(ov / (math.pi * (size / 12) ** 2) - 1) < 0.05  # one point: radius size / 12


cells = st.one_of(st.text(alphabet="abcdefgh XYZ0123456789:.,()-", min_size=1, max_size=40),
                  st.tuples(st.integers(8, 500), st.integers(8, 500)), st.just(figures.Legend()), st.none())


def _materialise(cell):
    return np.full((*cell, 3), 90, np.uint8) if isinstance(cell, tuple) else cell


@settings(max_examples=40, deadline=None)
@given(rows=st.lists(st.one_of(st.lists(cells, min_size=1, max_size=6), cells), min_size=1, max_size=6))
def test_composed_labels_are_two_percent_of_the_projected_height(rows):
    """Over random layouts (images, texts, legends, spanning rows): every label's font size >= 2 % of the
    height of the 16:9 frame the figure fits (so >= 2 % of its own height), and its box lies inside the
    figure, one label never over another."""
    rows = [[_materialise(c) for c in r] if isinstance(r, list) else _materialise(r) for r in rows]
    fig = figures.compose(rows)
    h, w = fig.pixels.shape[:2]
    assert fig.label_size >= figures.LABEL_FRACTION * max(h, w * 9 / 16) and fig.label_size >= figures.MIN_LABEL
    boxes = [(lab["x"], lab["y"], lab["width"], lab["height"]) for lab in fig.labels]
    for i, (x, y, bw, bh) in enumerate(boxes):
        assert fig.labels[i]["size"] == fig.label_size
        assert 0 <= x and x + bw <= w and 0 <= y and y + bh <= h
        for x2, y2, bw2, bh2 in boxes[i + 1:]:
            assert x + bw <= x2 or x2 + bw2 <= x or y + bh <= y2 or y2 + bh2 <= y
    text = fig.text_json()
    assert text["label_size"] == fig.label_size and text["frame_height"] >= h


def _layouts():
    items = st.builds(lambda n, w, h: [bl.Item("reference", "reference", w, h, ["Reference", "exact box integral"])]
                      + [bl.Item(f"m{i}_16", "result", w, h, ["Best candidate (Mitchell)  16 spp",
                                                                "RMSE 0.0460  dE 1.18  0.06 s"]) for i in range(n)],
                      st.integers(1, 11), st.integers(16, 256), st.integers(16, 256))
    return items


@settings(max_examples=40, deadline=None)
@given(items=_layouts())
def test_board_labels_every_part_at_two_percent_of_the_projected_height(items):
    _check_board_labels(items)


def _check_board_labels(items):
    """Every text on a planned board (title, tile lines, the key, the parts' labels, the spectrum's axis)
    is >= 2 % of the height of the 16:9 frame the board fits; every result tile labels its error map,
    inset, pattern, periodogram and error spectrum and gives the spectrum's axis; the key spells out dE
    (CIEDE2000) and the order colours. (Only a board of many small tiles that no frame holds with labelled
    parts gets compact tiles: the parts unlabelled, the key as much as fits after its scale.)"""
    plan = bl.plan_board(items, "edge  48x32: error = mean |image - reference|", key={"hi": "0.5"})
    frame_h = max(plan.height, plan.width * 9 / 16)
    assert min(lab.size for lab in plan.labels) >= bl.LABEL_FRACTION * frame_h
    assert bl.text_overflow(plan) == []
    for it in items:
        parts = {lab.part: lab.text for lab in plan.labels if lab.key == it.key}
        if it.kind == "result" and plan.part_labels:
            assert parts["error label"] == "error map" and parts["points label"] == "pattern"
            # (the 2 x 2 side grid of a board with many rows says "spectrum": its cells are narrower)
            assert parts["periodogram label"] == "periodogram" and parts["spectrum label"] in ("error spectrum",
                                                                                               "spectrum")
            assert parts["inset label"] == f"inset x{plan.inset_factor}"
            assert (parts["axis0"], parts["axis1"]) == ("0", "Nyquist")
            boxes = plan.parts(it.key)
            for part in ("error", "inset", "points", "periodogram", "spectrum"):  # each label right above its part
                lab = next(lab for lab in plan.labels if lab.key == it.key and lab.part == f"{part} label")
                assert boxes[part].y == lab.y + round(bl.LINE * lab.size)
        elif it.kind == "reference":
            texts = set(parts.values())
            assert "scale" in plan.parts(it.key)
            if plan.part_labels:  # (a compact key, on a board of many small tiles, holds what fits after its scale)
                assert {"order: first", "last sample", "dE = mean CIEDE2000"} <= texts
                assert "legend" in plan.parts(it.key)
    return plan


def test_boards_of_a_few_tiles_label_their_parts():
    """The demo's 8 tiles and a methods x spp grid keep labelled parts (the compact tile is for boards
    with many small tiles only)."""
    from test_figures_board import _demo_items, _grid_items

    assert bl.plan_board(_demo_items(), "checkerboard 96x64", key={"hi": "0.846"}).part_labels
    assert bl.plan_board(_grid_items(2, 3, 48, 32), "edge", key={"hi": "0.5"}).part_labels


def test_captions_teach_what_each_method_does_and_what_to_look_for():
    """Each point-set caption is its method's registry description and look_for text: no two say the
    same once the name is taken out. The adaptive caption compares at the same total samples and
    explains 1/2 spp; Whitted's names its failure on thin features."""
    from addon.core.figures.classroom import PRESETS
    from addon.core.samplers.registry import METHODS

    bodies = []
    for name, preset in PRESETS.items():
        if name.startswith("points_"):
            m = METHODS[name.removeprefix("points_")]
            assert m.description in preset.caption and m.look_for in preset.caption and len(m.look_for) > 80
            bodies.append(preset.caption.replace(m.label, ""))
    assert len(bodies) == len(set(bodies)) == sum(m.min_dim <= 2 <= m.max_dim for m in METHODS.values())
    adaptive, whitted = PRESETS["adaptive"].caption, PRESETS["whitted"].caption
    assert "same total" in adaptive and "1/2 spp" in adaptive and "every other pixel" in adaptive
    assert "thin" in whitted and "failure" in whitted and "missing" in whitted
