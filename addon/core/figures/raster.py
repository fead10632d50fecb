"""Raster figures in numpy + Pillow (both ship with the extension): point sets, false-colour
maps, labelled figures. Used for classroom PNGs and videos and for the board's image tiles.

Point markers are coverage-weighted discs (``draw_discs``): each pixel takes the disc's exact area
inside it (box-filtered coverage), so a marker's ink is its area wherever it falls in a pixel, with
no crosses and no size jumps. Labelled figures are composed by ``compose``,
which sizes every label from the finished figure: at least 2 % of the height of the 16:9 frame
the figure fits (``LABEL_FRACTION``), and returns where each label went.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .palette import OKABE_ITO

# A perceptually ordered dark-blue -> teal -> yellow ramp (viridis-like stops); no colormap
# library ships inside Blender, so the five stops are interpolated here.
_RAMP = np.array([[0.267, 0.005, 0.329], [0.230, 0.322, 0.546], [0.128, 0.567, 0.551],
                  [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]])
# Generation order, first -> last sample: blue -> orange (palette.py: Okabe-Ito, colour-blind safe).
ORDER_FIRST, ORDER_LAST = OKABE_ITO["blue"], OKABE_ITO["orange"]
CURVE = OKABE_ITO["blue"]  # plot lines (the error spectrum)
INK = (20, 20, 20)
LABEL_FRACTION = 0.02  # a label's font size >= 2 % of the height of the 16:9 frame the figure fits
MIN_LABEL = 12  # px: never smaller than this, whatever the figure
LINE = 1.3  # a text row's height, in font sizes


def false_colour(values: np.ndarray, vmin: float | None = None, vmax: float | None = None) -> np.ndarray:
    """(H, W) values -> (H, W, 3) uint8 on the ramp; NaN shows black."""
    v = np.asarray(values, dtype=np.float64)
    lo = np.nanmin(v) if vmin is None else vmin
    hi = np.nanmax(v) if vmax is None else vmax
    t = np.clip((v - lo) / (hi - lo if hi > lo else 1.0), 0.0, 1.0) * (len(_RAMP) - 1)
    i = np.minimum(np.nan_to_num(t).astype(int), len(_RAMP) - 2)
    f = (np.nan_to_num(t) - i)[..., None]
    rgb = _RAMP[i] * (1 - f) + _RAMP[i + 1] * f
    rgb[np.isnan(v)] = 0.0
    return np.round(rgb * 255).astype(np.uint8)


def colour_scale(width: int, height: int) -> np.ndarray:
    return false_colour(np.tile(np.linspace(0, 1, width), (height, 1)), 0.0, 1.0)


def magnify(image: np.ndarray, factor: int) -> np.ndarray:
    """Nearest-neighbour magnification (pixel-exact copies)."""
    return np.repeat(np.repeat(image, factor, axis=0), factor, axis=1)


def order_colours(n: int) -> np.ndarray:
    """(n, 3) uint8: generation order from ORDER_FIRST (first sample) to ORDER_LAST (last)."""
    t = (np.arange(n) / max(1, n - 1))[:, None]
    return np.round(np.array(ORDER_FIRST) * (1 - t) + np.array(ORDER_LAST) * t).astype(np.uint8)


def _below_left(x: np.ndarray, y: np.ndarray, r: float) -> np.ndarray:
    """The area of the disc of radius r at the origin with X <= x and Y <= y (closed form).

    The chord at X is [-h, h], h = sqrt(r^2 - X^2); the part below y is clip(y + h, 0, 2h). Where
    |X| <= s = sqrt(r^2 - y^2) that is y + h, elsewhere 2h (y >= 0) or 0 (y < 0); integrals of h use
    its antiderivative (X h + r^2 asin(X / r)) / 2."""
    x = np.clip(x, -r, r)

    def hh(t):  # the integral of h from 0 to t
        return 0.5 * (t * np.sqrt(np.maximum(r * r - t * t, 0.0)) + r * r * np.arcsin(np.clip(t / r, -1.0, 1.0)))

    def part(a, b):  # the integral of h over [a, b] cut at x, and that interval's length
        top = np.maximum(a, np.minimum(b, x))
        return hh(top) - hh(a), top - a

    s = np.sqrt(np.maximum(r * r - y * y, 0.0))
    mid, length = part(-s, s)
    sides = 2 * (part(-r, -s)[0] + part(s, r)[0])
    return np.where(y >= 0, sides, 0.0) + y * length + mid


def disc_coverage(centres: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The exact area of each disc inside each pixel of its bounding patch (pixel (r, c) is [c, c+1) x
    [r, r+1), centres (n, 2) as (x, y) in pixel units): the closed-form quadrant area at the pixel
    corners, by inclusion-exclusion. Returns (coverage (n, k, k), first row (n,), first column (n,))."""
    c = np.asarray(centres, dtype=np.float64).reshape(-1, 2)
    r = float(radius)
    k = math.ceil(2 * r) + 2
    col0 = np.floor(c[:, 0] - r).astype(np.int64)
    row0 = np.floor(c[:, 1] - r).astype(np.int64)
    edges = np.arange(k + 1)
    x = (col0[:, None] + edges[None, :] - c[:, :1])[:, None, :]  # (n, 1, k + 1) corner offsets
    y = (row0[:, None] + edges[None, :] - c[:, 1:])[:, :, None]  # (n, k + 1, 1)
    f = _below_left(x, y, r)  # (n, k + 1, k + 1)
    cov = f[:, 1:, 1:] - f[:, :-1, 1:] - f[:, 1:, :-1] + f[:, :-1, :-1]
    return np.maximum(cov, 0.0), row0, col0


def draw_discs(canvas: np.ndarray, centres: np.ndarray, radius: float, colours) -> np.ndarray:
    """Coverage-weighted discs of one radius (pixels) over an (H, W, 3) uint8 canvas; colours (3,) or (n, 3).

    Each pixel blends towards the discs' colours by their summed coverage (overlapping discs average
    their colours), so a marker's ink does not depend on where it falls in a pixel."""
    out = np.asarray(canvas, dtype=np.float64)[..., :3].copy()
    h, w = out.shape[:2]
    cov, row0, col0 = disc_coverage(centres, radius)
    n, k = cov.shape[:2]
    if n == 0:
        return out.round().astype(np.uint8)
    rgb = np.broadcast_to(np.asarray(colours, dtype=np.float64), (n, 3))
    rr = row0[:, None, None] + np.arange(k)[None, :, None]
    cc = col0[:, None, None] + np.arange(k)[None, None, :]
    rr, cc = np.broadcast_to(rr, cov.shape), np.broadcast_to(cc, cov.shape)
    keep = (cov > 0) & (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
    flat = rr[keep] * w + cc[keep]
    alpha = np.bincount(flat, weights=cov[keep], minlength=h * w).reshape(h, w)
    paint = np.stack([np.bincount(flat, weights=(cov * rgb[:, i, None, None])[keep], minlength=h * w)
                      for i in range(3)], axis=-1).reshape(h, w, 3)
    a = np.minimum(alpha, 1.0)[..., None]
    colour = paint / np.maximum(alpha, 1.0)[..., None]  # summed coverage above 1: the discs' mean colour
    out = out * (1 - a) + np.where(alpha[..., None] > 1, colour, paint)
    return np.clip(out.round(), 0, 255).astype(np.uint8)


def marker_radius(n: int, size: int) -> float:
    """One marker radius for n points on a size-pixel panel: about a fifth of their spacing, 1 .. 4 px."""
    return float(np.clip(0.2 * size / math.sqrt(max(n, 1)), 1.0, 4.0))


def points_image(points: np.ndarray, size: int = 256, radius: float | None = None, order: bool = True,
                 background=(255, 255, 255), order_total: int | None = None) -> np.ndarray:
    """A point set in the unit square as coverage-weighted discs of one radius (colour by generation
    order when asked, else ink), inside a grey frame. The unit square maps onto the frame's inside.
    order_total: the points are the first of that many, coloured on that one scale (a prefix keeps the
    colours it has in the whole set: a video of growing prefixes keeps one colour scale)."""
    pts = np.asarray(points, dtype=np.float64)[:, :2]
    img = np.empty((size, size, 3), np.uint8)
    img[...] = background
    img[[0, -1], :] = img[:, [0, -1]] = 160
    r = marker_radius(len(pts), size) if radius is None else radius
    centres = np.stack([1 + pts[:, 0] * (size - 2), 1 + (1.0 - pts[:, 1]) * (size - 2)], axis=1)
    colours = order_colours(max(order_total or 0, len(pts)))[:len(pts)] if order else INK
    return draw_discs(img, centres, r, colours)


def periodogram_image(power: np.ndarray, size: int = 256) -> np.ndarray:
    """Log-scaled false-colour periodogram, nearest-neighbour scaled to about size pixels."""
    logp = np.log10(np.maximum(power, 1e-3))
    img = false_colour(logp, -1.0, 1.0)
    return magnify(img, max(1, size // img.shape[0]))


def error_spectrum_image(spectrum: dict, width: int, height: int) -> np.ndarray:
    """The error's radially averaged power spectrum (analysis.error_spectrum) as a small plot without
    text: log power (y) against frequency 0 .. Nyquist (x) between an x and a y axis with ticks at 0,
    half Nyquist and Nyquist, the white level (the mean power) dashed. The caller labels the axes."""
    from PIL import Image, ImageDraw

    img = Image.new("RGB", (width, height), (255, 255, 255))
    draw = ImageDraw.Draw(img)
    left, right, top, bottom = 2, width - 3, 2, height - 4
    radial = np.asarray(spectrum["radial_power"], dtype=np.float64)
    good = np.isfinite(radial) & (radial > 0)
    if good.sum() >= 2:
        logp = np.log10(radial[good])
        white = np.log10(float(np.mean(radial[good])))
        lo, hi = min(logp.min(), white) - 0.1, max(logp.max(), white) + 0.1
        x = np.flatnonzero(good) / max(len(radial) - 1, 1) * (right - left) + left

        def y_of(v):
            return bottom - (v - lo) / (hi - lo) * (bottom - top)

        for x0 in range(left, right - 2, 6):  # the white level, dashed
            draw.line([(x0, y_of(white)), (x0 + 3, y_of(white))], fill=(150, 150, 150))
        draw.line(list(zip(x.tolist(), y_of(logp).tolist())), fill=CURVE, width=2)
    draw.line([(left, top), (left, bottom), (right, bottom)], fill=(60, 60, 60))  # y and x axes
    for tx in (left, (left + right) // 2, right):
        draw.line([(tx, bottom), (tx, height - 1)], fill=(60, 60, 60))
    return np.asarray(img)


# -- labelled figures ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Legend:
    """A cell that shows what the marker colours mean: 'first' [discs, first -> last] 'last sample'."""

    count: int = 8
    first: str = "first"
    last: str = "last sample"


@dataclass
class Figure:
    pixels: np.ndarray
    label_size: int  # the font size of every label, px
    labels: list[dict] = field(default_factory=list)  # text, x, y, width, height (px), size

    @property
    def frame_height(self) -> float:
        """The height of the 16:9 frame this figure fits (the height a projector fits it to)."""
        h, w = self.pixels.shape[:2]
        return max(h, w * 9 / 16)

    def text_json(self) -> dict:
        h, w = self.pixels.shape[:2]
        return {"width": w, "height": h, "frame_height": round(self.frame_height, 1), "label_size": self.label_size,
                "labels": self.labels}


def font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def text_length(text: str, size: int) -> int:
    return math.ceil(font(size).getlength(text))


def _legend_width(cell: Legend, size: int) -> int:
    return text_length(cell.first, size) + text_length(cell.last, size) + 2 * size + cell.count * size


def _cell_size(cell, size: int) -> tuple[int, int]:
    if isinstance(cell, str):
        return text_length(cell, size) + 6, math.ceil(LINE * size)
    if isinstance(cell, Legend):
        return _legend_width(cell, size) + 6, math.ceil(LINE * size)
    if cell is None:
        return 0, 0
    return cell.shape[1], cell.shape[0]


def _measure(rows: list, size: int, gap: int):
    """Column widths, row heights and the figure's size for labels of this font size."""
    grid_rows = [r for r in rows if isinstance(r, list)]
    ncols = max([len(r) for r in grid_rows] + [1])
    widths = [0] * ncols
    for row in grid_rows:
        for i, cell in enumerate(row):
            widths[i] = max(widths[i], _cell_size(cell, size)[0])
    grid_w = sum(widths) + gap * (ncols - 1)
    span_w = max([_cell_size(r, size)[0] for r in rows if not isinstance(r, list)] + [0])
    heights = [max(_cell_size(c, size)[1] for c in r) if isinstance(r, list) else _cell_size(r, size)[1]
               for r in rows]
    width = max(grid_w, span_w) + 2 * gap
    return widths, heights, width, sum(heights) + gap * (len(rows) + 1)


def compose(rows: list, *, gap: int = 6, fraction: float = LABEL_FRACTION, background=(255, 255, 255)) -> Figure:
    """Rows of cells laid out with gaps: a cell is a uint8 image, a text (str), a Legend or None; a row is
    a list of cells (columns as wide as their widest cell) or one cell that spans the figure.

    Every text gets one font size: the smallest whole size >= fraction x the height of the 16:9 frame
    the finished figure fits (and >= MIN_LABEL); text rows and columns grow with it. The Figure keeps
    each label's box, so that rule can be checked on the layout."""
    size = MIN_LABEL
    for _ in range(64):
        widths, heights, width, height = _measure(rows, size, gap)
        need = max(MIN_LABEL, math.ceil(fraction * max(height, width * 9 / 16)))
        if need <= size:
            break
        size = need
    from PIL import Image, ImageDraw

    canvas = Image.new("RGB", (width, height), tuple(background))
    draw = ImageDraw.Draw(canvas)
    face = font(size)
    labels: list[dict] = []
    y = gap
    for row, row_h in zip(rows, heights):
        cells = row if isinstance(row, list) else [row]
        x = gap
        for i, cell in enumerate(cells):
            cw, ch = _cell_size(cell, size)
            if isinstance(cell, (str, Legend)):
                texts = [cell] if isinstance(cell, str) else [cell.first, cell.last]
                tx = x + 3
                for j, text in enumerate(texts):
                    draw.text((tx, y + (ch - size) // 2), text, fill=INK, font=face)
                    labels.append({"text": text, "x": tx, "y": y, "width": text_length(text, size),
                                   "height": ch, "size": size})
                    tx += text_length(text, size) + size + (cell.count * size if isinstance(cell, Legend) else 0)
                if isinstance(cell, Legend):
                    discs = x + 3 + text_length(cell.first, size) + size // 2
                    centres = np.stack([discs + (np.arange(cell.count) + 0.5) * size,
                                        np.full(cell.count, y + ch / 2)], axis=1)
                    strip = draw_discs(np.asarray(canvas), centres, 0.35 * size, order_colours(cell.count))
                    canvas = Image.fromarray(strip)
                    draw = ImageDraw.Draw(canvas)
            elif cell is not None:
                canvas.paste(Image.fromarray(np.ascontiguousarray(cell[..., :3])), (x, y))
            if isinstance(row, list):
                x += widths[i] + gap
        y += row_h + gap
    return Figure(np.asarray(canvas), size, labels)


def grid(cells: list[list[np.ndarray]], gap: int = 6, background=(255, 255, 255)) -> np.ndarray:
    """Rows of uint8 images laid out with gaps (each row as tall as its tallest cell); no text."""
    return compose(cells, gap=gap, background=background).pixels


# -- the classroom's figures ------------------------------------------------------------------------------

def labelled_tiles(tiles: list[np.ndarray], labels: list, factor: int = 1, extra: list | None = None,
                   fraction: float = LABEL_FRACTION) -> Figure:
    """Tiles side by side at one magnification, each with its label lines under it (a label is a text or
    a list of lines); extra: rows spanning the figure below them (a Legend, a note)."""
    lines = [[lab] if isinstance(lab, str) else list(lab) for lab in labels]
    depth = max(map(len, lines))
    rows: list = [[magnify(t, factor) for t in tiles]]
    rows += [[ls[i] if i < len(ls) else None for ls in lines] for i in range(depth)]
    return compose(rows + list(extra or []), fraction=fraction)


def frame_strip(header: list[str], rows: list[tuple[str, list[np.ndarray]]], factor: int, corner: str = "frame",
                fraction: float = LABEL_FRACTION) -> Figure:
    """A table of frames: a header row (corner, then one text per column), then one row per variant:
    its label, then its tiles magnified."""
    return compose([[corner, *header], *[[label, *(magnify(t, factor) for t in tiles)] for label, tiles in rows]],
                   fraction=fraction)


def mean_periodogram(draws: np.ndarray, k: int) -> np.ndarray:
    """The periodogram (measures.analysis.periodogram, DC 0) averaged over independent draws (count, n, 2):
    one draw's periodogram is noise around its expectation (an exponential variable per frequency); the mean of
    D draws has 1/sqrt(D) of that noise, so the structure a method gives (a dark centre, peaks, streaks) shows."""
    from ..measures.analysis import periodogram

    return np.mean([periodogram(d, k)["image"] for d in np.asarray(draws)], axis=0)


def point_set_figure(points: np.ndarray, title: str, size: int, k: int, power: np.ndarray | None = None,
                     draws: int = 1, identical: bool = False, notes: tuple[str, str] | None = None) -> Figure:
    """A point set (coverage-weighted discs coloured by generation order, with their legend) beside its
    periodogram (log power on the integer frequencies -k .. k, 0 at the centre): ``power`` where given (the
    mean over ``draws`` independent draws, mean_periodogram), else the shown set's own. ``notes``: one more
    label under each (the points' measure, the spectrum's), e.g. rho and psa's measures."""
    from ..measures.analysis import periodogram

    power = periodogram(points, k)["image"] if power is None else power
    spectrum = periodogram_image(power, size)[:size, :size]
    what = "periodogram" if draws == 1 else f"mean periodogram of {draws} draws" if not identical else \
        f"periodogram: {draws} draws, one set"
    shown = title + (" (draw 1)" if draws > 1 and not identical else " (deterministic)" if identical else "")
    rows = [[points_image(points, size), spectrum], [shown, f"{what} (log power)"],
            [None, f"frequency -{k} .. {k}, 0 at the centre"]]
    if notes is not None:
        rows.append(list(notes))
    return compose([*rows, Legend()])


def prefix_panels(points: np.ndarray, counts: list[int], size: int) -> Figure:
    """Prefixes of one progressive point set side by side (one marker size per panel), labelled, with
    the legend of the generation-order colours (first -> last sample of each panel)."""
    return labelled_tiles([points_image(points[:n], size) for n in counts], [f"{n} samples" for n in counts],
                          extra=[Legend()])


def reveal_frames(points: np.ndarray, steps: list[int], size: int, caption: str, hold: dict[int, int]) -> list[Figure]:
    """Video frames in which the points arrive in generation order: the first n of them for each n in
    steps (a frame repeated hold[n] times), all at one marker size and on one colour scale (first sample to
    the last of steps[-1]: a point never changes colour), with a caption and the legend."""
    radius = marker_radius(steps[-1], size)
    frames = []
    for n in steps:  # one colour scale for every frame: sample i keeps its colour as the video plays
        panel = points_image(points[:n], size, radius=radius, order_total=steps[-1])
        frame = compose([panel, caption.format(n=n), Legend(last=f"last sample ({steps[-1]})")], fraction=0.035)
        frames += [frame] * hold.get(n, 1)
    return frames


def draw_outline(canvas: np.ndarray, regions: np.ndarray) -> np.ndarray:
    """The boundaries of regions (H, W, C values on the canvas's grid: where a pixel differs from its right or
    lower neighbour) drawn over an (H, W, 3) uint8 canvas, black over light pixels and white over dark ones."""
    out = np.asarray(canvas, dtype=np.uint8)[..., :3].copy()
    r = np.asarray(regions, dtype=np.float64).reshape(out.shape[0], out.shape[1], -1)
    edge = np.zeros(out.shape[:2], bool)
    edge[:, :-1] |= np.any(r[:, :-1] != r[:, 1:], axis=-1)
    edge[:-1, :] |= np.any(r[:-1, :] != r[1:, :], axis=-1)
    light = out.astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722]) > 128
    out[edge & light] = 0
    out[edge & ~light] = 255
    return out


def phase_figure(image8: np.ndarray, samples, factor: int, unit: int, text: str | list[str],
                 colours: dict[int, tuple[int, int, int]], truth: np.ndarray | None = None) -> Figure:
    """Whitted's refinement: the image magnified with each sample as a disc coloured by its phase (phase 1
    largest), positions in 1/unit pixels; truth (the scene's values on the magnified grid, where given) drawn as
    the outline of the true geometry under the discs; text lines under it."""
    canvas = magnify(image8, factor)
    if truth is not None:
        canvas = draw_outline(canvas, truth)
    pts = np.asarray(samples, dtype=np.float64).reshape(-1, 3)
    for phase, colour in colours.items():
        pick = pts[:, 2] == phase
        canvas = draw_discs(canvas, pts[pick, :2] / unit * factor, max(1.0, 4.5 - phase), colour)
    return compose([canvas, *([text] if isinstance(text, str) else text)])
