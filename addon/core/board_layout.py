"""The comparison board's layout as plain data: tiles in, rectangles and labels out (no bpy).

A board is a grid of equal cells on a canvas of at least 1920 x 1080 (a projector's frame). Each
cell holds one tile. A *result* tile is

    +-----------------+-------+
    | image  (x m)    | inset |   image and error map at the same integer magnification m,
    |                 +-------+   so pixel i of the image sits above pixel i of its error;
    +-----------------+ points|   the right column: the worst window magnified (pixels visible),
    | error map (x m) +-------+   one pixel's pattern (a point cloud), its periodogram.
    |                 | spectr|
    +-----------------+-------+
    label line 1 (method, spp, mode)
    label line 2 (RMSE, dE2000, seconds)

A *reference* tile has the reference image where a result has its image, and the key (the one
error colour scale with its numbers, what point colours mean, what the inset is) where a result
has its error map. The magnification and the number of columns are chosen from the content so
the grid fills the frame; spare space is spread evenly between cells, so no empty region on the
board is larger than one tile (``largest_empty_rectangle`` measures it). Labels are at least 2 %
of the board height.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

MIN_SIZE = (1920, 1080)
MARGIN = 24
GAP = 8  # inside a tile
CELL_GAP = 16  # between tiles, before spare space is spread
LABEL_FRACTION = 0.02  # label height >= 2 % of the board height
CHAR_WIDTH = 0.56  # a generous average advance of Blender's UI font, in font sizes
LINE = 1.3  # line pitch, in font sizes
INSET_FACTOR = 10  # the inset shows pixels as 10 x 10 blocks (at least 6 when tiles are small)
MIN_INSET_FACTOR = 6
MAX_LINES = 3  # label lines under a tile


@dataclass
class Item:
    """One tile to place: a result or a reference, its image size and (optionally) its cell."""

    key: str
    kind: str  # "result" | "reference"
    width: int
    height: int
    lines: list[str] = field(default_factory=list)
    cell: tuple[int, int] | None = None  # (col, row); None = reading order


@dataclass
class Box:
    key: str  # the item's key
    part: str  # image | error | inset | points | spectrum | key
    x: int
    y: int
    width: int
    height: int
    magnify: int = 1


@dataclass
class Label:
    key: str
    part: str  # title | line1 | line2 | key text
    text: str
    x: int
    y: int  # top of the line box
    size: int
    align: str = "LEFT"

    @property
    def est_width(self) -> int:
        return math.ceil(CHAR_WIDTH * self.size * len(self.text))


@dataclass
class BoardPlan:
    width: int
    height: int
    magnify: int
    columns: int
    rows: int
    tile: tuple[int, int]  # (width, height) of one cell's content
    label_size: int
    inset_window: int
    inset_factor: int
    boxes: list[Box]
    labels: list[Label]
    cells: dict[str, tuple[int, int]]
    origins: dict[str, tuple[int, int]]

    def box(self, key: str, part: str) -> Box:
        return next(b for b in self.boxes if b.key == key and b.part == part)

    def parts(self, key: str) -> dict[str, Box]:
        return {b.part: b for b in self.boxes if b.key == key}

    def to_json(self) -> dict:
        d = asdict(self)
        d["cells"] = {k: list(v) for k, v in self.cells.items()}
        d["origins"] = {k: list(v) for k, v in self.origins.items()}
        return d


@dataclass
class _Geometry:
    m: int
    side: int
    tile_w: int
    tile_h: int
    img_w: int
    img_h: int


def _geometry(w: int, h: int, m: int, label: int, chars: int = 0, lines: int = 2) -> _Geometry:
    img_w, img_h = w * m, h * m
    column = 2 * img_h + GAP  # image + gap + error map
    side = max(24, (column - 2 * GAP) // 3)
    tile_w = max(img_w + GAP + side, math.ceil(CHAR_WIDTH * label * chars))  # the labels fit the tile
    tile_h = column + GAP + _label_block(label, lines)
    return _Geometry(m, side, tile_w, tile_h, img_w, img_h)


def _label_block(label: int, lines: int = 2) -> int:
    return math.ceil(lines * LINE * label)


def _title_block(label: int) -> int:
    return math.ceil(LINE * round(1.4 * label)) + GAP


def _flow_cells(items: list[Item], columns: int) -> dict[str, tuple[int, int]]:
    return {it.key: (i % columns, i // columns) for i, it in enumerate(items)}


def plan_board(items: list[Item], title: str, *, key: dict | None = None, magnify: int | None = None,
               min_size: tuple[int, int] = MIN_SIZE, max_magnify: int = 16) -> BoardPlan:
    """Choose magnification and columns so the tiles fill the frame, then place every part.

    Items with ``cell`` keep it (grids: methods x spp, scenes x methods); otherwise they flow in
    reading order over the number of columns that gives the largest magnification, then the
    fullest frame. Every image dimension is an integer multiple of its pixels."""
    if not items:
        raise ValueError("board: nothing to lay out (no results)")
    w = max(it.width for it in items)
    h = max(it.height for it in items)
    fixed = all(it.cell is not None for it in items)
    label = math.ceil(LABEL_FRACTION * min_size[1])
    chars = max((len(line) for it in items for line in it.lines[:MAX_LINES]), default=0)
    lines = max(2, min(MAX_LINES, max(len(it.lines) for it in items)))
    fallback: tuple | None = None
    # Content too large for the frame grows the frame (16:9 kept) and with it the labels, until it fits.
    for step in range(16):
        frame = (round(min_size[0] * 1.2 ** step), round(min_size[1] * 1.2 ** step))
        label = math.ceil(LABEL_FRACTION * frame[1])
        best = None
        col_choices = [None] if fixed else range(1, len(items) + 1)
        for cols in col_choices:
            cells = {it.key: it.cell for it in items if it.cell is not None} if cols is None else \
                _flow_cells(items, cols)
            ncols = 1 + max(c for c, _ in cells.values())
            nrows = 1 + max(r for _, r in cells.values())
            holes = ncols * nrows - len(items)
            for m in ([magnify] if magnify else range(max_magnify, 0, -1)):
                g = _geometry(w, h, m, label, chars, lines)
                need_w = 2 * MARGIN + ncols * g.tile_w + (ncols - 1) * CELL_GAP
                need_h = 2 * MARGIN + _title_block(label) + nrows * g.tile_h + (nrows - 1) * CELL_GAP
                if fallback is None or need_w * need_h < fallback[0]:
                    fallback = (need_w * need_h, label, (g, cells, ncols, nrows, need_w, need_h))
                if need_w <= frame[0] and need_h <= frame[1]:
                    used = (ncols * g.tile_w * nrows * g.tile_h) / (frame[0] * frame[1])
                    # Prefer bigger pixels, then at most one free cell, then a fuller frame.
                    score = (m, -max(0, holes - 1), used)
                    if best is None or score > best[0]:
                        best = (score, g, cells, ncols, nrows, need_w, need_h)
                    break
        if best is not None:
            break
    if best is not None:
        _, g, cells, ncols, nrows, need_w, need_h = best
    else:  # labels too long for any frame: the board takes the size the content needs
        assert fallback is not None
        _, label, (g, cells, ncols, nrows, need_w, need_h) = fallback
    # A grown frame shrinks back to its content (never below the minimum): labels stay >= 2 %.
    board_w, board_h = max(min_size[0], need_w), max(min_size[1], need_h)
    return _place(items, title, key or {}, g, cells, ncols, nrows, board_w, board_h, need_w, need_h, label, w, h)


def _spread(spare: int, n: int) -> list[int]:
    """Offsets that spread spare pixels evenly over the n + 1 gaps around n cells."""
    return [round(spare * (i + 1) / (n + 1)) for i in range(n)]


def _place(items, title, key, g: _Geometry, cells, ncols, nrows, board_w, board_h, need_w, need_h,
           label, w, h) -> BoardPlan:
    title_size = round(1.4 * label)
    top = MARGIN + _title_block(label)
    dx = _spread(board_w - need_w, ncols)
    dy = _spread(board_h - need_h, nrows)
    boxes: list[Box] = []
    labels = [Label("board", "title", title, MARGIN + (dx[0] if dx else 0), MARGIN, title_size)]
    window = max(min(6, h, w), min(h, w, g.side // INSET_FACTOR))
    inset_factor = max(1, g.side // window)
    origins = {}
    for it in items:
        col, row = cells[it.key]
        x0 = MARGIN + col * (g.tile_w + CELL_GAP) + dx[col]
        y0 = top + row * (g.tile_h + CELL_GAP) + dy[row]
        origins[it.key] = (x0, y0)
        m = g.m
        boxes.append(Box(it.key, "image", x0, y0, it.width * m, it.height * m, m))
        below = y0 + g.img_h + GAP
        sx = x0 + g.img_w + GAP
        if it.kind == "result":
            boxes.append(Box(it.key, "error", x0, below, it.width * m, it.height * m, m))
            boxes.append(Box(it.key, "inset", sx, y0, window * inset_factor, window * inset_factor, inset_factor))
            boxes.append(Box(it.key, "points", sx, y0 + g.side + GAP, g.side, g.side))
            boxes.append(Box(it.key, "spectrum", sx, y0 + 2 * (g.side + GAP), g.side, g.side))
        else:
            kb, kl = _key(it.key, key, x0, below, g.tile_w, g.img_h, label, window, inset_factor)
            boxes += kb
            labels += kl
        ty = y0 + 2 * g.img_h + 2 * GAP
        for i, text in enumerate(it.lines[:MAX_LINES]):
            labels.append(Label(it.key, f"line{i + 1}", text, x0, ty + round(i * LINE * label), label))
    return BoardPlan(board_w, board_h, g.m, ncols, nrows, (g.tile_w, g.tile_h), label, window, inset_factor,
                     boxes, labels, cells, origins)


def _key(owner: str, key: dict, x0: int, y0: int, width: int, height: int, label: int, window: int,
         factor: int) -> tuple[list[Box], list[Label]]:
    """The key under a reference image, row by row: the error scale's name; its colour bar between
    its numeric ends (0 .. max); a row of points coloured as the point clouds are, between what
    the colours mean (first .. last sample); what the inset shows. Rows that do not fit the key's
    height are left out, last first."""
    pitch = round(LINE * label)
    boxes: list[Box] = []
    labels: list[Label] = []
    rows = [("text", key.get("scale", "error"), None, None),
            ("scale", key.get("lo", "0"), key.get("hi", "max"), None),
            ("legend", key.get("first", "first"), key.get("last", "last"), None),
            ("text", key.get("inset", f"inset: worst {window}x{window} px, x{factor}"), None, None)]
    y = y0
    for i, (kind, a, b, _) in enumerate(rows):
        if y + pitch > y0 + height:
            break
        if kind == "text":
            labels.append(Label(owner, f"key{i}", a, x0, y, label))
        else:
            left, right = Label(owner, f"key{i}a", a, x0, y, label), Label(owner, f"key{i}b", b, x0 + width, y,
                                                                              label, align="RIGHT")
            labels += [left, right]
            bx = x0 + left.est_width + GAP
            bw = width - left.est_width - right.est_width - 2 * GAP
            boxes.append(Box(owner, kind, bx, y + (pitch - label) // 2, max(bw, label), label))
        y += pitch
    return boxes, labels


def text_overflow(plan: BoardPlan) -> list[Label]:
    """Labels whose estimated width runs past their tile (or the board, for the title)."""
    out = []
    for lab in plan.labels:
        if lab.key == "board":
            right = plan.width - MARGIN
        else:
            right = plan.origins[lab.key][0] + plan.tile[0]
        left = lab.x - lab.est_width if lab.align == "RIGHT" else lab.x
        if left + lab.est_width > right or left < 0:
            out.append(lab)
    return out


def occupied(plan: BoardPlan) -> list[tuple[int, int, int, int]]:
    """(x, y, w, h) of everything drawn: boxes and the estimated boxes of the labels."""
    rects = [(b.x, b.y, b.width, b.height) for b in plan.boxes]
    rects += [(lab.x - (lab.est_width if lab.align == "RIGHT" else 0), lab.y, lab.est_width, round(LINE * lab.size))
              for lab in plan.labels]
    return rects


def largest_empty_rectangle(mask) -> tuple[int, int, int]:
    """(area, width, height) of the largest axis-aligned all-True rectangle of a 2-D boolean mask.

    The histogram-and-stack method, one pass over the rows (O(H W))."""
    import numpy as np

    mask = np.asarray(mask, dtype=bool)
    rows, cols = mask.shape
    heights = np.zeros(cols + 1, dtype=np.int64)
    best = (0, 0, 0)
    for r in range(rows):
        heights[:cols] = np.where(mask[r], heights[:cols] + 1, 0)
        stack: list[int] = []
        hs = heights.tolist()
        for c in range(cols + 1):
            while stack and hs[stack[-1]] >= hs[c]:
                top = stack.pop()
                width = c - (stack[-1] + 1 if stack else 0)
                area = hs[top] * width
                if area > best[0]:
                    best = (area, width, hs[top])
            stack.append(c)
    return best


def empty_mask(plan: BoardPlan, cell: int = 4):
    """Free space of the planned board on a grid of cell x cell pixels (True = nothing drawn there)."""
    import numpy as np

    gw, gh = math.ceil(plan.width / cell), math.ceil(plan.height / cell)
    free = np.ones((gh, gw), dtype=bool)
    for x, y, w, h in occupied(plan):
        free[y // cell: math.ceil((y + h) / cell), x // cell: math.ceil((x + w) / cell)] = False
    return free


def largest_empty_area(plan: BoardPlan, cell: int = 4) -> tuple[int, int, int]:
    """(area, width, height) in board pixels of the largest empty rectangle of the plan."""
    area, w, h = largest_empty_rectangle(empty_mask(plan, cell))
    return area * cell * cell, w * cell, h * cell


def result_lines(rec: dict, arrangement: str | None, per_tile: tuple[float, float] | None) -> list[str]:
    """A result tile's label lines: method and spp; RMSE, dE2000 and seconds; the per-tile scale."""
    spec, errors, seconds = rec["spec"], rec["errors"], rec["timing_s"]["total"]
    line1 = f"{rec['label']}  {spec['spp']} spp"
    if arrangement == "scenes":
        line1 = f"{spec['scene']}: {line1}"
    line2 = f"RMSE {errors['rmse']:.4f}  dE {errors['delta_e_mean']:.2f}  {seconds:.2f} s"
    if per_tile is not None:
        return [line1, line2, f"error scale 0 .. {per_tile[1]:.3g}"]
    return [line1, line2]


def reference_lines(how: dict, scene_name: str | None) -> list[str]:
    """A reference tile's label lines: what it is and how it was made (reference.json)."""
    kind = how.get("kind", "")
    text = {"cycles_native_box": f"Cycles BOX {how.get('spp', '')} spp", "exact_box_integral": "exact box integral",
            "twin_jitter_4096": "twin, jitter 4096 spp"}.get(kind, kind)
    return [f"{scene_name}: reference" if scene_name else "Reference", text]


def arrange(layout: dict, results: dict[str, Item], references: dict[str, Item]) -> list[Item]:
    """Give each tile its cell from board.json's arrangement; references become tiles too.

    - ``grid`` (methods x spp): the reference in column 0 of the first row, results from column 1;
    - ``scenes`` (scenes x methods): each scene's reference opens its row;
    - ``sequence`` (a hand-picked list): the reference first, then reading order (columns chosen
      by ``plan_board``)."""
    arrangement = layout.get("arrangement", "grid")
    order = list(layout["results"])
    if arrangement == "sequence":
        return list(references.values()) + [results[k] for k in order]
    items = []
    cols, rows = layout["columns"], layout["rows"]
    for key, ref in references.items():
        if arrangement == "scenes":
            ref.cell = (0, rows.index(key.split("/")[0]))
        else:
            ref.cell = (0, 0)
        items.append(ref)
    col_keys = [str(c).replace(":", "-") for c in cols]  # a result key names a column as its folder does
    for key in order:
        res = results[key]
        if arrangement == "scenes":
            scene, tail = key.split("/", 1)
            res.cell = (1 + col_keys.index(tail.rsplit("_", 1)[0]), rows.index(scene))
        else:
            method, spp = key.rsplit("_", 1)
            res.cell = (1 + col_keys.index(method), [str(r) for r in rows].index(spp))
        items.append(res)
    return items


def largest_empty_on_image(pixels, cell: int = 4) -> tuple[int, int, int]:
    """(area, width, height) in pixels of the largest rectangle of background in a board image
    (background = the colour of the top-left pixel; measured on cell x cell blocks)."""
    import numpy as np

    pixels = np.asarray(pixels)
    background = np.all(pixels[..., :3] == pixels[0, 0, :3], axis=-1)
    gh, gw = background.shape[0] // cell, background.shape[1] // cell
    blocks = background[:gh * cell, :gw * cell].reshape(gh, cell, gw, cell).all(axis=(1, 3))
    area, w, h = largest_empty_rectangle(blocks)
    return area * cell * cell, w * cell, h * cell


def board_summary(out) -> str:
    """One line on a board as drawn: size, magnification, the error scale and the largest empty
    rectangle measured on the PNG (smaller than one tile when the frame is filled)."""
    import json
    from pathlib import Path

    import numpy as np
    from PIL import Image

    out = Path(out)
    drawn = json.loads((out / "board_layout.json").read_text())
    with Image.open(out / "board.png") as im:
        area, w, h = largest_empty_on_image(np.asarray(im.convert("RGB")))
    tw, th = drawn["tile"]
    scale = drawn["error_scale"]
    rng = f"0 .. {scale['max']:.3g}" if scale["max"] is not None else "per tile"
    return (f"==> board {drawn['size'][0]}x{drawn['size'][1]}, pixels x{drawn['magnify']}, error scale {rng} "
            f"({scale['mode']}), largest empty region {w}x{h} px = {area / (tw * th):.0%} of a {tw}x{th} tile")
