"""The comparison board's layout as plain data: tiles in, rectangles and labels out (no bpy).

A board is a grid of cells: rows of one height, each column as wide as its widest content (the
pictures, or label lines longer than them). Each cell holds one tile. A *result* tile is

    +-----------------+ inset xF         every part is labelled (labels >= 2 % of the board height):
    | image  (x m)    | [worst window]   image and error map at the same integer magnification m,
    |                 | pattern          so pixel i of the image sits above pixel i of its error;
    +-----------------+ [one pixel's]    the right column: the worst window magnified (pixels visible),
    error map         | periodogram      one pixel's pattern (coverage-weighted discs, coloured by
    +-----------------+ [its power]      generation order), its periodogram, and the error's radially
    | error map (x m) | error spectrum   averaged power spectrum: 0 .. Nyquist on the x axis, log
    |                 | [plot]           power up, the white level dashed.
    +-----------------+ 0      Nyquist
    label line 1 (method, spp, mode)
    label line 2 (RMSE, dE2000, seconds = generation + render + accumulate)

(the pictures centred in a column that its labels made wider). A *reference* tile has the
reference image where a result has its image, and the key (the one error colour scale with its
numbers, what point colours mean, what the inset is, dE spelled out as CIEDE2000, how to read the
spectrum) where a result has its error map; the tile grows rather than drop a row of the key. In a
methods x spp grid every row opens with the reference (the same image and key, repeated), so each
row reads "reference | method A | method B ..." and column 0 has no empty cell.

Boards of many rows (three scenes, three spp) use the *beside* form: the error map to the right of its
image (both under one row of part labels), the side column one column or a 2 x 2 grid, a reference's key
to the right of its image; a tile is then about one image tall, so three rows of 192-px pictures fit the
frame. The key is always drawn whole (compact tiles on boards of very many tiles excepted). The title
stays on one line (shrinking to no smaller than the labels) unless even that is too wide.

Size rule. The magnification and the number of columns are chosen so the content fits a
1920 x 1080 frame (a projector's) with the biggest pixels, then with at most one free cell, then
filling most of the screen when shown fitted to it; content too large for the frame grows the
frame (16:9, labels with it) until it fits. Labels are sized from that frame: 2 % of its height.
The board is then exactly its content (tiles, title, one 16 px gap around and between tiles) on
both axes, never stretched to the frame. So it is never larger than the frame: a projector that
fits it to the screen shows every pixel and label at least as large as a 1920 x 1080 board would,
one shown 1:1 keeps its integer magnification, and labels are at least 2 % of the board height
(at most the frame's). No band of spare space is left on either axis: a board stretched along one
axis would hold up to one magnification step of spare space there, and at 1x that is more than a
tile. (Only when no 16:9 frame holds the labels' width, e.g. 7 label-bound columns, is the board
wider than its frame: the narrowest whose height fits, with the biggest pixels that width allows.)
The title wraps onto as many lines as the tiles' width needs, centred. In reading order
(``sequence``) at most one cell is left free, and a short last row is centred, so the free space
splits into two halves. No empty region on the board is larger than one tile
(``largest_empty_area`` measures the plan, ``largest_empty_on_image`` the exported PNG).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, field, replace

MIN_SIZE = (1920, 1080)
MARGIN = CELL_GAP = 16  # around the board and between tiles: one gap everywhere
GAP = 8  # inside a tile
LABEL_FRACTION = 0.02  # label height >= 2 % of the board height
# Glyph advances of the font Blender draws text objects with ('Bfont Regular'), in font sizes, for
# printable ASCII: measured on 4.5.15 and 5.3.0 (equal) as the width of "a" + 20 x c + "a" less "aa",
# over 20. A string's width is the sum of its advances (slightly above its glyphs' extent), plus
# TEXT_SAFETY; a character outside the table counts as UNKNOWN_ADVANCE (wider than any in it).
_ADVANCE_CHARS = '0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ!"#$%&\'()*+,-./:;<=>?@[\\]^_`{|}~ '
_ADVANCE_VALUES = (
    0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.427, 0.5, 0.438, 0.51, 0.479, 0.25,
    0.427, 0.5, 0.219, 0.219, 0.479, 0.219, 0.771, 0.5, 0.552, 0.5, 0.5, 0.396, 0.385, 0.333, 0.5, 0.438,
    0.719, 0.5, 0.438, 0.417, 0.667, 0.563, 0.708, 0.75, 0.5, 0.469, 0.74, 0.729, 0.25, 0.25, 0.656, 0.49,
    0.781, 0.781, 0.823, 0.51, 0.823, 0.604, 0.458, 0.604, 0.708, 0.604, 1.042, 0.708, 0.604, 0.646, 0.271, 0.354,
    0.584, 0.542, 0.68, 0.625, 0.188, 0.323, 0.323, 0.417, 0.584, 0.219, 0.323, 0.219, 0.281, 0.219, 0.219, 0.584,
    0.584, 0.584, 0.333, 1.01, 0.333, 0.281, 0.333, 0.469, 0.5, 0.333, 0.333, 0.26, 0.333, 0.584, 0.278,
)
ADVANCE = dict(zip(_ADVANCE_CHARS, _ADVANCE_VALUES))
UNKNOWN_ADVANCE = 1.1
TEXT_SAFETY = 1.03
LINE = 1.3  # line pitch, in font sizes
INSET_FACTOR = 10  # the inset shows pixels as 10 x 10 blocks (at least 6 when tiles are small)
MIN_INSET_FACTOR = 6
MAX_LINES = 4  # label lines under a tile
MIN_PANEL = 24  # px: the side column's pictures are never smaller
ERROR_LABEL = "error map"
SIDE_LABELS = {"points": "pattern", "periodogram": "periodogram", "spectrum": "error spectrum"}
SIDE_LABELS_BESIDE = {**SIDE_LABELS, "spectrum": "spectrum"}  # the 2 x 2 grid's narrower cells
AXIS_LABELS = ("0", "Nyquist")  # the error spectrum's x axis: frequency from 0 to Nyquist (0.5 cycles/px)
KEY_ROWS = 7  # the key's rows (with labelled parts; a compact tile's key has COMPACT_KEY too): always all shown
COMPACT_KEY = [("text", "right: inset, pattern,", ""), ("text", "periodogram, spectrum", "")]
COMPACT_KEY_BESIDE = [("text", "right: inset, pattern /", ""), ("text", "periodogram, spectrum", "")]


@dataclass
class Item:
    """One tile to place: a result or a reference, its image size and (optionally) its cell."""

    key: str
    kind: str  # "result" | "reference"
    width: int
    height: int
    lines: list[str] = field(default_factory=list)
    cell: tuple[int, int] | None = None  # (col, row); None = reading order
    source: str | None = None  # the key of the tile this one repeats (a grid's reference in every row)


@dataclass
class Box:
    key: str  # the item's key
    part: str  # image | error | inset | points | periodogram | spectrum | scale | legend
    x: int
    y: int
    width: int
    height: int
    magnify: int = 1


@dataclass
class Label:
    key: str
    part: str  # title | line1 .. line3 | key<i> | <picture part> label | axis0, axis1
    text: str
    x: int
    y: int  # top of the line box
    size: int
    align: str = "LEFT"  # LEFT: x is the left end; RIGHT: the right end; CENTER: the middle

    @property
    def est_width(self) -> int:
        return text_width(self.text, self.size)

    @property
    def left(self) -> int:
        return self.x - {"RIGHT": self.est_width, "CENTER": self.est_width // 2}.get(self.align, 0)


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
    column_widths: list[int] = field(default_factory=list)  # tile is (the widest, the height)
    part_labels: bool = True  # every part of a result tile carries its label (False: the key names them)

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
    pitch: int  # a label line's height
    img_w: int
    img_h: int
    main_w: int  # the image column: the image, or the error map's label where that is wider
    panel: int  # the side column's pictures: panel x panel (the error spectrum: side x panel)
    side: int  # the side column's width: the panels, or their labels where those are wider
    window: int  # the inset's window (pixels) and magnification
    factor: int
    column: int  # the pictures' height (image column, side column or the reference's key, the tallest)
    tile_w: int  # the pictures' width (image column + side column)
    tile_h: int
    labelled: bool  # the parts carry their labels (else the key names them: a compact tile)
    beside: bool = False  # the error map beside the image (not below it)
    side_grid: bool = False  # (beside) the side column as a 2 x 2 grid, not one column

    @property
    def part_pitch(self) -> int:
        return self.pitch if self.labelled else 0


def _geometry(w: int, h: int, m: int, label: int, lines: int = 2, key_rows: int = 0,
              labelled: bool = True, beside: bool = False, side_grid: bool = False) -> _Geometry:
    """The pictures of a tile at magnification m. Image column: image, the error map's label, error map.
    Side column: four labelled sections (inset, pattern, periodogram, error spectrum with its x axis
    below), as tall as the image column where the panels can stay >= MIN_PANEL, else taller. A compact
    tile (labelled False) has the same parts without their labels.

    ``beside`` (boards of many rows): the error map sits to the right of the image (its label above it),
    the side column is one column or (``side_grid``) a 2 x 2 grid of the same sections (inset, pattern /
    periodogram, spectrum) and a reference's key stands to the right of its image; the tile is then about
    one image tall."""
    img_w, img_h = w * m, h * m
    pitch = round(LINE * label)
    part = pitch if labelled else 0
    side_grid = beside and side_grid
    texts = [*(SIDE_LABELS_BESIDE if side_grid else SIDE_LABELS).values()] if labelled else []
    axis_w = text_width(AXIS_LABELS[0], label) + GAP + text_width(AXIS_LABELS[1], label) if labelled else 0
    key_beside = key_rows * pitch - GAP - _label_block(label, lines)  # the key may run down to the tile's foot
    # Stacked tiles: the side column's panels grow to the tile's height where the key makes it taller than the
    # pictures (no band of spare space under every result); beside, the key runs down into the label lines.
    key_need = key_beside if beside else img_h + GAP + key_rows * pitch
    if side_grid:
        main = img_h + part
        panel = max(MIN_PANEL, (main - 3 * part - GAP) // 2)
        window, factor = _inset(panel, w, h)
        cell = max([panel, axis_w, text_width(_inset_label(factor), label) if labelled else 0,
                    *(text_width(t, label) for t in texts)])
        side = 2 * cell + GAP
        column = max(main, 3 * part + 2 * panel + GAP, key_need)
        main_w = 2 * img_w + GAP
    else:
        main = img_h + part if beside else 2 * img_h + GAP + part
        panel = max(MIN_PANEL, ((main if beside else max(main, key_need)) - 5 * part - 3 * GAP) // 4)
        window, factor = _inset(panel, w, h)
        side = max([panel, axis_w, text_width(_inset_label(factor), label) if labelled else 0,
                    *(text_width(t, label) for t in texts)])
        column = max(main, 5 * part + 4 * panel + 3 * GAP, key_need)
        main_w = 2 * img_w + GAP if beside else max(img_w, text_width(ERROR_LABEL, label) if labelled else 0)
    return _Geometry(m, pitch, img_w, img_h, main_w, panel, side, window, factor, column, main_w + GAP + side,
                     column + GAP + _label_block(label, lines), labelled, beside, side_grid)


def _inset_label(factor: int) -> str:
    return f"inset x{factor}"


def _column_widths(items: list[Item], cells: dict, ncols: int, g: _Geometry, label: int,
                   key_width: int) -> list[int]:
    """Each column as wide as its widest content: the pictures (a reference has no side column), or a
    tile's label lines, or a reference's key (below its image, or beside it on a ``beside`` board)."""
    widths = [0] * ncols
    for it in items:
        col = cells[it.key][0]
        need = max([_picture_width(it, g, key_width, label), *(text_width(t, label) for t in it.lines[:MAX_LINES])])
        widths[col] = max(widths[col], need, key_width if it.kind == "reference" else 0)
    return widths


def _picture_width(it: Item, g: _Geometry, key_width: int = 0, label: int = 0) -> int:
    if it.kind == "result":
        return g.tile_w
    return _reference_left(it, g, label) + GAP + key_width if g.beside else g.img_w


def _reference_left(it: Item, g: _Geometry, label: int) -> int:
    """A beside reference's left part: its image over its label lines (the key stands right of both)."""
    return max([g.img_w, *(text_width(t, label) for t in it.lines[:MAX_LINES])]) if g.beside else g.img_w


def _label_block(label: int, lines: int = 2) -> int:
    return math.ceil(lines * LINE * label)


def _title_size(label: int) -> int:
    return round(1.4 * label)


def _title_block(size: int, lines: int = 1) -> int:
    """The title's height (its lines at this font size) and the gap under it."""
    return math.ceil(lines * LINE * size) + GAP


@functools.lru_cache(maxsize=65536)
def text_width(text: str, size: int) -> int:
    """A text's width in board pixels at this font size (the advances table, a little generous)."""
    return math.ceil(TEXT_SAFETY * size * sum(ADVANCE.get(c, UNKNOWN_ADVANCE) for c in text))


def wrap_title(title: str, size: int, width: int) -> list[str]:
    """The title's lines: words packed greedily into lines no wider than width (a longer word
    keeps a line of its own)."""
    lines: list[str] = []
    for word in title.split():
        if lines and text_width(f"{lines[-1]} {word}", size) <= width:
            lines[-1] = f"{lines[-1]} {word}"
        else:
            lines.append(word)
    return lines or [""]


def _screen_fill(width: int, height: int, frame: tuple[int, int]) -> float:
    """The part of the frame a width x height board covers when shown fitted to it (aspect kept)."""
    fit = min(frame[0] / width, frame[1] / height)
    return width * height * fit * fit / (frame[0] * frame[1])


def _flow_cells(items: list[Item], columns: int) -> dict[str, tuple[int, int]]:
    return {it.key: (i % columns, i // columns) for i, it in enumerate(items)}


def plan_board(items: list[Item], title: str, *, key: dict | None = None, magnify: int | None = None,
               min_size: tuple[int, int] = MIN_SIZE, max_magnify: int = 16, frames: int = 16) -> BoardPlan:
    """Choose magnification and columns so the tiles fill the frame, then place every part.

    Items with ``cell`` keep it (grids: methods x spp, scenes x methods); otherwise they flow in
    reading order over the number of columns that gives the largest magnification, then at most
    one free cell, then the fullest screen. The board is its content's size (the module's size
    rule). Every image dimension is an integer multiple of its pixels. ``frames``: how many frame sizes (each
    1.2 x the last) are tried before the board takes the size its content needs (1: the first frame only)."""
    if not items:
        raise ValueError("board: nothing to lay out (no results)")
    key = key or {}
    w = max(it.width for it in items)
    h = max(it.height for it in items)
    fixed = all(it.cell is not None for it in items)
    lines = max(2, min(MAX_LINES, max(len(it.lines) for it in items)))
    has_key = any(it.kind == "reference" for it in items)
    n = len(items)
    # Reading order leaves at most one cell free (one row of n always qualifies).
    flow_choices = [c for c in range(1, n + 1) if -(-n // c) * c - n <= 1]
    best = fallback = None
    # Content too large for the frame grows the frame (16:9 kept) and with it the labels, until it fits. In each
    # frame every tile form is tried (error map below or beside the image; parts labelled, or compact: the key
    # names them) at every magnification; the best that fits wins (``_score``).
    shapes = ((False, False), (True, True), (True, False))  # (beside, side_grid)
    forms = [(lab, bes, grid, full) for lab, full in ((True, True), (False, True), (False, False))
             for bes, grid in shapes]
    target = min(MIN_IMAGE, w * (magnify or max_magnify))
    chosen = None  # the first frame's best; replaced by a later frame's only where that one is ideal
    for step in range(frames):
        if best is not None:
            chosen = chosen or best
            if best[0][:2] == (True, target):  # the whole key and pictures MIN_IMAGE wide: this frame
                chosen = best
                break
            best = None
        frame = (round(min_size[0] * 1.2 ** step), round(min_size[1] * 1.2 ** step))
        label = math.ceil(LABEL_FRACTION * frame[1])
        for (labelled, beside, side_grid, full_key), cols in ((f, c) for f in forms
                                                                for c in ([None] if fixed else flow_choices)):
            cells = {it.key: it.cell for it in items if it.cell is not None} if cols is None else \
                _flow_cells(items, cols)
            ncols = 1 + max(c for c, _ in cells.values())
            nrows = 1 + max(r for _, r in cells.values())
            holes = ncols * nrows - n
            for m in ([magnify] if magnify else range(max_magnify, 0, -1)):
                g = _geometry(w, h, m, label, lines, _key_minimum(labelled, full_key) if has_key else 0, labelled,
                              beside, side_grid)
                key_w = _key_width(_key_rows(key, g), label) if has_key else 0
                widths = _column_widths(items, cells, ncols, g, label, key_w)
                tiles_w = sum(widths) + (ncols - 1) * CELL_GAP
                title_size, title_lines = fit_title(title, label, tiles_w)
                need_w = 2 * MARGIN + max(tiles_w, max(text_width(t, title_size) for t in title_lines))
                need_h = (2 * MARGIN + _title_block(title_size, len(title_lines)) + nrows * g.tile_h
                          + (nrows - 1) * CELL_GAP)
                found = (label, g, cells, widths, nrows, need_w, need_h, title_lines, title_size)
                # If no frame holds the labels' width: the narrowest board whose height fits its frame (labels
                # >= 2 %), with the biggest pixels that width allows; failing that, the smallest board.
                rank = (need_h > frame[1], need_w if need_h <= frame[1] else need_w * need_h, -m)
                if fallback is None or rank < fallback[0]:
                    fallback = (rank, found)
                if need_w <= frame[0] and need_h <= frame[1]:
                    score = _score(g, w, holes, len(title_lines), _screen_fill(need_w, need_h, frame),
                                   not has_key or len(_key_rows(key, g)) == _key_minimum(labelled, True))
                    if best is None or score > best[0]:
                        best = (score, found)
                    break
    assert fallback is not None
    if best is not None and (chosen is None or best[0][:2] == (True, target)):
        chosen = best
    # Labels too long for any frame: the board takes the size the content needs.
    label, g, cells, widths, nrows, need_w, need_h, title_lines, title_size = (chosen or fallback)[1]
    return _place(items, title_lines, key, g, cells, widths, nrows, need_w, need_h, label, w, h,
                  centre_last=not fixed, title_size=title_size)


MIN_IMAGE = 192  # px: a board's pictures are at least this wide where the frame allows (a 200-seat hall)


def _score(g: _Geometry, w: int, holes: int, title_lines: int, fill: float, full_key: bool) -> tuple:
    """How good a plan that fits its frame is, in this order: the whole key shown, pictures at least MIN_IMAGE
    wide (then as close to it as they get), the title on one line, parts labelled, bigger pixels, at most one
    free cell, the fuller screen, the error map below its image (the plain form) rather than beside it."""
    return (full_key, min(g.m * w, MIN_IMAGE), title_lines == 1, g.labelled, g.m, -max(0, holes - 1),
            round(fill, 2), not g.beside)


def fit_title(title: str, label: int, width: int) -> tuple[int, list[str]]:
    """The title's font size and lines: one line at the title size if it fits the tiles' width, else one line
    at the largest size down to the label size that fits, else wrapped at the title size."""
    for size in range(_title_size(label), label - 1, -1):
        if text_width(title, size) <= width:
            return size, [title]
    return _title_size(label), wrap_title(title, _title_size(label), width)


def _place(items, title_lines, key, g: _Geometry, cells, widths, nrows, board_w, board_h, label, w, h,
           centre_last: bool = False, title_size: int | None = None) -> BoardPlan:
    """Every box and label, on a board exactly as large as its content."""
    ncols = len(widths)
    title_size = title_size or _title_size(label)
    top = MARGIN + _title_block(title_size, len(title_lines))
    pitch = round(LINE * title_size)
    # The title is centred over the board: what its lines leave free splits into two halves.
    labels = [Label("board", "title" if i == 0 else f"title{i + 1}", text, board_w // 2, MARGIN + i * pitch,
                    title_size, align="CENTER") for i, text in enumerate(title_lines)]
    window, inset_factor = g.window, g.factor
    col_x = [MARGIN + sum(widths[:c]) + c * CELL_GAP for c in range(ncols)]
    last_row = sum(1 for c, r in cells.values() if r == nrows - 1)
    # A short last row in reading order is centred: its free cell splits into two halves at its ends.
    shift = (sum(widths[last_row:]) + (ncols - last_row) * CELL_GAP) // 2 if centre_last else 0
    boxes: list[Box] = []
    origins = {}
    for it in items:
        col, row = cells[it.key]
        x0 = col_x[col] + (shift if row == nrows - 1 else 0)
        y0 = top + row * (g.tile_h + CELL_GAP)
        origins[it.key] = (x0, y0)
        m = g.m
        # Pictures (image, error map, side column) centred in a column its labels made wider than them.
        left = _reference_left(it, g, label)
        px = x0 + (widths[col] - _picture_width(it, g, _key_width(_key_rows(key, g), label), label)) // 2
        # Beside: the image level with its error map (and the row's reference image), under the part labels.
        iy = y0 + (g.part_pitch if g.beside else 0)
        boxes.append(Box(it.key, "image", px, iy, it.width * m, it.height * m, m))
        below = y0 + g.img_h + GAP
        if it.kind == "result":
            ex, ey = (px + g.img_w + GAP, y0) if g.beside else (px, below)
            if g.labelled:
                labels.append(Label(it.key, "error label", ERROR_LABEL, ex, ey, label))
            boxes.append(Box(it.key, "error", ex, ey + g.part_pitch, it.width * m, it.height * m, m))
            sb, sl = _side_column(it.key, px + g.main_w + GAP, y0, g, label)
            boxes += sb
            labels += sl
        else:
            kx, ky = (px + left + GAP, y0) if g.beside else (x0, below)
            kb, kl = _key(it.key, key, kx, ky, x0 + widths[col] - kx, label, g)
            boxes += kb
            labels += kl
        ty = y0 + g.column + GAP
        for i, text in enumerate(it.lines[:MAX_LINES]):
            labels.append(Label(it.key, f"line{i + 1}", text, x0, ty + round(i * LINE * label), label))
    return BoardPlan(board_w, board_h, g.m, ncols, nrows, (max(widths), g.tile_h), label, window, inset_factor,
                     boxes, labels, cells, origins, widths, g.labelled)


def _side_column(owner: str, sx: int, y0: int, g: _Geometry, label: int) -> tuple[list[Box], list[Label]]:
    """The labelled sections of a result's side column, top down: the inset, one pixel's pattern, its
    periodogram, the error spectrum with its x axis (0 .. Nyquist) under it (a compact tile: no labels).
    On a ``beside`` board the same sections in a 2 x 2 grid: inset, pattern / periodogram, spectrum."""
    boxes, labels = [], []
    inset = g.window * g.factor
    sections = [("inset", _inset_label(g.factor), inset, inset, g.factor),
                *((part, text, g.panel, g.panel, 1)
                  for part, text in (SIDE_LABELS_BESIDE if g.side_grid else SIDE_LABELS).items())]
    if g.side_grid:
        cell = (g.side - GAP) // 2
        spots = [(sx, y0), (sx + cell + GAP, y0)]
        row2 = y0 + g.part_pitch + max(inset, g.panel) + GAP
        spots += [(sx, row2), (sx + cell + GAP, row2)]
        spectrum_w = cell
    else:
        spots, y = [], y0
        for _, _, height, _, _ in sections:
            spots.append((sx, y))
            y += g.part_pitch + height + GAP
        spectrum_w = g.side
    for (part, text, height, width, factor), (x, y) in zip(sections, spots):
        if g.labelled:
            labels.append(Label(owner, f"{part} label", text, x, y, label))
        boxes.append(Box(owner, part, x, y + g.part_pitch, spectrum_w if part == "spectrum" else width, height,
                         factor))
    if g.labelled:
        x, y = spots[-1]
        y += g.part_pitch + g.panel
        labels.append(Label(owner, "axis0", AXIS_LABELS[0], x, y, label))
        labels.append(Label(owner, "axis1", AXIS_LABELS[1], x + spectrum_w, y, label, align="RIGHT"))
    return boxes, labels


def _inset(side: int, w: int, h: int) -> tuple[int, int]:
    """The inset's window (pixels) and magnification for a panel of this width."""
    window = max(min(6, h, w), min(h, w, side // INSET_FACTOR))
    return window, max(1, side // window)


def _key_rows(key: dict, g: _Geometry) -> list[tuple[str, str, str]]:
    """The key's rows (kind, left text, right text), all of them, in this order: the
    error scale's name and its colour bar, the legend of the generation-order colours, dE spelled out;
    for compact tiles the side column's parts; the inset; how to read the spectrum."""
    rows = [("text", key.get("scale", "error"), ""),
            ("scale", key.get("lo", "0"), key.get("hi", "max")),
            ("legend", key.get("first", "order: first"), key.get("last", "last sample")),
            ("text", key.get("dE", "dE = mean CIEDE2000"), ""),
            ("text", key.get("seconds", "s = points+render+accumulate"), "")]
    if not g.labelled:
        rows += COMPACT_KEY_BESIDE if g.side_grid else COMPACT_KEY
    rows += [("text", key.get("inset", f"inset: worst {g.window}x{g.window} px, x{g.factor}"), ""),
             ("text", key.get("spectrum", "spectrum dashed = white noise"), "")]
    room = g.tile_h if g.beside else g.column - g.img_h - GAP  # beside: the key may run down to the tile's foot
    return rows[:max(_key_minimum(g.labelled, False), room // g.pitch)]


def _key_minimum(labelled: bool, full: bool = True) -> int:
    """Rows the tile grows for: every row of the key (with labelled parts always; a compact tile, on a board of
    many small tiles, may keep only the error scale and its bar, and the rows that fit after them)."""
    return KEY_ROWS + (0 if labelled else len(COMPACT_KEY)) if labelled or full else 2


def _key_width(rows: list[tuple[str, str, str]], label: int) -> int:
    """The width the key's rows need: a text row its text, a bar row its two ends and a short bar."""
    return max([0, *(text_width(a, label) if kind == "text" else
                     text_width(a, label) + text_width(b, label) + 2 * GAP + label for kind, a, b in rows)])


def _key(owner: str, key: dict, x0: int, y0: int, width: int, label: int,
         g: _Geometry) -> tuple[list[Box], list[Label]]:
    """The key under a reference image, row by row (``_key_rows``): a bar row has its colour bar (or
    its row of discs coloured as the patterns are) between its two end labels."""
    pitch = round(LINE * label)
    boxes: list[Box] = []
    labels: list[Label] = []
    for i, (kind, a, b) in enumerate(_key_rows(key, g)):
        y = y0 + i * pitch
        if kind == "text":
            labels.append(Label(owner, f"key{i}", a, x0, y, label))
        else:
            left, right = Label(owner, f"key{i}a", a, x0, y, label), Label(owner, f"key{i}b", b, x0 + width, y,
                                                                              label, align="RIGHT")
            labels += [left, right]
            bx = x0 + left.est_width + GAP
            bw = width - left.est_width - right.est_width - 2 * GAP
            boxes.append(Box(owner, kind, bx, y + (pitch - label) // 2, max(bw, label), label))
    return boxes, labels


def text_overflow(plan: BoardPlan) -> list[Label]:
    """Labels whose estimated width runs past their tile (or the board, for the title)."""
    out = []
    for lab in plan.labels:
        if lab.key == "board":
            right = plan.width - MARGIN
        else:
            right = plan.origins[lab.key][0] + plan.column_widths[plan.cells[lab.key][0]]
        if lab.left + lab.est_width > right or lab.left < 0:
            out.append(lab)
    return out


def occupied(plan: BoardPlan) -> list[tuple[int, int, int, int]]:
    """(x, y, w, h) of everything drawn: boxes and the estimated boxes of the labels."""
    rects = [(b.x, b.y, b.width, b.height) for b in plan.boxes]
    rects += [(lab.left, lab.y, lab.est_width, round(LINE * lab.size))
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


def result_lines(label: str, spec: dict, errors: dict, t: dict, arrangement: str | None,
                 per_tile: tuple[float, float] | None, pattern: dict | None = None) -> list[str]:
    """A result tile's label lines: method and spp; RMSE, dE2000 and seconds (t: run.json's timing_s); the
    pattern's spectrum measures (``pattern``: measures.frontier.spectrum_measures of the one pixel's pattern its
    periodogram panel shows, psa's effective Nyquist frequency and oscillation) last, after the per-tile scale."""
    seconds = t["total"]
    line1 = f"{label}  {spec['spp']} spp"
    if arrangement == "scenes":
        line1 = f"{spec['scene']}: {line1}"
    line2 = f"RMSE {errors['rmse']:.4f} dE {errors['delta_e_mean']:.2f} {seconds:.2f} s"  # one space: fits 4 columns
    if "repeats" in t:  # the split (the key's "s = generation+render+accumulate"); older results have none
        line2 += f" = {t['generation']:.2f}+{t['render']:.2f}+{t['accumulate']:.2f}"
    lines = [line1, line2]
    if per_tile is not None:
        lines.append(f"error scale 0 .. {per_tile[1]:.3g}")
    if pattern is not None:
        lines.append(spectrum_line(pattern))
    return lines


def spectrum_line(measures: dict) -> str:
    """The label of a periodogram's psa measures (effective Nyquist in units of sqrt(N) / 2, oscillation)."""
    return f"eff. Nyquist {measures['effective_nyquist']:.2f}  oscillation {measures['oscillation']:.1f}"


def reference_lines(how: dict, scene_name: str | None) -> list[str]:
    """A reference tile's label lines: what it is and how it was made (reference.json)."""
    kind = how.get("kind", "")
    text = {"cycles_native_box": f"Cycles BOX {how.get('spp', '')} spp", "exact_box_integral": "exact box integral",
            "twin_jitter_4096": "twin, jitter 4096 spp"}.get(kind, kind)
    return [f"{scene_name}: reference" if scene_name else "Reference", text]


def arrange(layout: dict, results: dict[str, Item], references: dict[str, Item]) -> list[Item]:
    """Give each tile its cell from board.json's arrangement; references become tiles too.

    - ``grid`` (methods x spp): every row opens with the reference (column 0; the first row's is
      the reference item itself, the others repeat it: same image and key, key ``<key>@row<r>``,
      ``source`` naming the original), results from column 1;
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
            items.append(ref)
            continue
        ref.cell = (0, 0)
        items.append(ref)
        items += [replace(ref, key=f"{key}@row{r + 1}", lines=list(ref.lines), cell=(0, r), source=key)
                  for r in range(1, len(rows))]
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
    pages = drawn.get("pages", [])
    paged = (f"; {len(pages)} pages of at most 1920x1080 ({', '.join(p['png'] for p in pages)})"
             if len(pages) > 1 else "")
    return (f"==> board {drawn['size'][0]}x{drawn['size'][1]}, pixels x{drawn['magnify']}, error scale {rng} "
            f"({scale['mode']}), largest empty region {w}x{h} px = {area / (tw * th):.0%} of a {tw}x{th} tile"
            f"{paged}")


# -- pages: a board too big for one frame becomes several frame-sized boards -------------------------------------

FILL = 0.85  # a page covers at least this part of the frame in one dimension


@dataclass
class Page:
    """One frame-sized board of a paged board: its tiles, its plan and which columns and rows of the whole it
    shows (``columns``/``rows`` are the layout's; a sequence board's columns are its results)."""

    number: int  # 1-based
    of: int
    items: list[Item]
    plan: BoardPlan
    title: str
    columns: list
    rows: list
    short_labels: bool = False  # the tiles' second line without the time split (the key still names it)
    faults: list[str] = field(default_factory=list)  # the frame criteria this page misses (empty: all met)

    @property
    def png_name(self) -> str:
        """board.png, board_2.png, board_3.png, ..."""
        return page_name(self.number)


def page_name(number: int, suffix: str = ".png") -> str:
    return f"board{suffix}" if number == 1 else f"board_{number}{suffix}"


def frame_faults(plan: BoardPlan, items: list[Item], frame: tuple[int, int] = MIN_SIZE,
                 max_magnify: int = 16) -> list[str]:
    """What keeps a plan from filling a frame as a slide should, one phrase per criterion missed: inside the
    frame, >= FILL of it in one dimension, pictures >= MIN_IMAGE wide (or as wide as max_magnify makes them),
    the title on one line, every reference's whole key, no label past its tile (by ``text_width``, the advances
    Blender's font draws), labels >= 2 % of the frame height."""
    faults = []
    if plan.width > frame[0] or plan.height > frame[1]:
        faults.append(f"{plan.width}x{plan.height} is larger than the {frame[0]}x{frame[1]} frame")
    elif max(plan.width / frame[0], plan.height / frame[1]) < FILL:
        faults.append(f"{plan.width}x{plan.height} fills under {FILL:.0%} of the frame both ways")
    w = max(it.width for it in items)
    pictures = [b.width for b in plan.boxes if b.part in ("image", "error")]
    if min(pictures) < min(MIN_IMAGE, w * max_magnify):
        faults.append(f"pictures {min(pictures)} px wide (< {MIN_IMAGE})")
    if sum(1 for lab in plan.labels if lab.key == "board") != 1:
        faults.append("the title takes more than one line")
    need = KEY_ROWS + (0 if plan.part_labels else len(COMPACT_KEY))
    for it in items:
        if it.kind == "reference":
            rows = {lab.part[3:].rstrip("ab") for lab in plan.labels
                    if lab.key == it.key and lab.part.startswith("key")}
            if len(rows) < need:
                faults.append(f"{it.key}'s key shows {len(rows)} of {need} rows")
    if text_overflow(plan):
        faults.append(f"{len(text_overflow(plan))} labels run past their tiles")
    if min(lab.size for lab in plan.labels) < LABEL_FRACTION * frame[1]:
        faults.append("labels under 2 % of the frame height")
    return faults


def _split(values: list, parts: int) -> list[list]:
    """values in ``parts`` runs of sizes as equal as they get (the longer first), order kept."""
    size, extra = divmod(len(values), parts)
    out, i = [], 0
    for p in range(parts):
        n = size + (1 if p < extra else 0)
        out.append(values[i:i + n])
        i += n
    return out


def _grid_position(arrangement: str, key: str) -> tuple[str, str]:
    """A result key's (column, row) names in a grid/scenes layout (as ``arrange`` reads them)."""
    if arrangement == "scenes":
        scene, tail = key.split("/", 1)
        return tail.rsplit("_", 1)[0], scene
    method, spp = key.rsplit("_", 1)
    return method, spp


def _page(layout: dict, results: dict[str, Item], references: dict[str, Item], columns: list, rows: list,
          short: bool) -> tuple[dict, list[Item]]:
    """The sub-layout and its tiles (copies) for these columns and rows of the whole."""
    arrangement = layout.get("arrangement", "grid")

    def copy(it: Item) -> Item:
        lines = list(it.lines)
        if short and it.kind == "result" and len(lines) > 1:
            lines[1] = lines[1].split(" = ", 1)[0]  # "RMSE .. dE .. 0.06 s" without "= gen+render+acc"
        return replace(it, lines=lines, cell=None)

    if arrangement == "sequence":
        sub = dict(layout, results=list(columns))
        return sub, arrange(sub, {k: copy(results[k]) for k in columns}, {k: copy(v) for k, v in references.items()})
    col_names = [str(c).replace(":", "-") for c in columns]
    row_names = [str(r) for r in rows]
    keys = [k for k in layout["results"]
            if _grid_position(arrangement, k)[0] in col_names and _grid_position(arrangement, k)[1] in row_names]
    sub = dict(layout, columns=list(columns), rows=list(rows), results=keys)
    refs = {k: copy(v) for k, v in references.items()
            if arrangement != "scenes" or k.split("/")[0] in row_names}
    return sub, arrange(sub, {k: copy(results[k]) for k in keys}, refs)


def plan_pages(layout: dict, results: dict[str, Item], references: dict[str, Item], title: str, *,
               key: dict | None = None, magnify: int | None = None, frame: tuple[int, int] = MIN_SIZE,
               max_magnify: int = 16) -> list[Page]:
    """The board as one or more frame-sized pages, each meeting ``frame_faults``' criteria where any split does.

    The whole board is one page where it fills the frame. Otherwise its result columns and its rows are split
    into runs of equal length (every page keeps each of its rows' reference tile, so each page reads on its own
    and names its place in its title: "page 2/3"), the fewest pages first (then fewer rows split, then the tiles'
    full second line before the short one, which drops the time split). Where no split meets every criterion
    (pictures so large that no integer magnification fills 85 % of the frame with whole tiles), the fewest pages
    that each fit inside the frame are used; where none fits (one tile larger than the frame) the board stays one
    page. Either way each page lists the criteria it misses (``faults``)."""
    arrangement = layout.get("arrangement", "grid")
    if arrangement == "sequence":
        columns, rows = list(layout["results"]), [None]
    else:
        columns, rows = list(layout["columns"]), list(layout["rows"])

    def build(col_parts: int, row_parts: int, short: bool, fill_only: bool = False) -> tuple[list[Page], tuple | None]:
        """The pages of this split, or (the pages so far, the shape and faults of the first that misses); with
        ``fill_only`` a page that only fills too little of the frame does not stop the split."""
        chunks = [(c, r) for r in _split(rows, row_parts) for c in _split(columns, col_parts)]
        pages: list[Page] = []
        for i, (cc, rr) in enumerate(chunks, 1):
            _, items = _page(layout, results, references, cc, rr, short)
            text = title if len(chunks) == 1 else f"{title}; page {i}/{len(chunks)}"
            plan = plan_board(items, text, key=key, magnify=magnify, max_magnify=max_magnify,
                              frames=16 if len(chunks) == 1 else 1)
            faults = frame_faults(plan, items, frame, magnify or max_magnify)  # a forced magnify: its pictures
            pages.append(Page(i, len(chunks), items, plan, text, cc, rr, short, faults))
            if faults and not (fill_only and all("fills under" in f for f in faults)):
                return pages, (len(cc), len(rr), short, faults)
        return pages, None

    whole, miss = build(1, 1, False)
    if miss is None:
        return whole
    # (columns, rows, short) of pages that missed for a reason a larger page would share (too large, pictures
    # too small, the title wrapped, labels past their tiles); a page that only fills too little is no such sign.
    too_big = [miss[:3]] if any("fills under" not in f for f in miss[3]) else []
    candidates = sorted(((c, r, s) for c in range(1, len(columns) + 1) for r in range(1, len(rows) + 1)
                         for s in (False, True) if (c, r, s) != (1, 1, False)),
                        key=lambda t: (t[0] * t[1], t[1], t[2]))
    inside: list[Page] | None = None  # the first split whose pages all fit inside the frame (some underfilled)
    for c, r, short in candidates:
        size = (-(-len(columns) // c), -(-len(rows) // r))
        if any(size[0] >= fc and size[1] >= fr and short == fs for fc, fr, fs in too_big):
            continue
        pages, miss = build(c, r, short)
        if miss is None:
            return pages
        if any("fills under" not in f for f in miss[3]):
            too_big.append(miss[:3])
        elif inside is None:
            pages, miss = build(c, r, short, fill_only=True)
            inside = pages if miss is None else None
    return inside or whole
