"""The one colour palette of the figures, boards and plots: Okabe & Ito's eight colours ("Color Universal
Design", 2008), told apart with every common colour-vision deficiency and on a washed-out projector.

``PALETTE`` is the order to use for categories (methods, phases, curves): the eight colours without black
and yellow first (yellow is weak on white), then those two. ``OKABE_ITO`` names each as sRGB bytes; ``hex``
and ``unit`` give matplotlib's forms. Ramps (error maps, periodograms) use the viridis-like ramp of raster.py,
which is colour-blind safe and perceptually ordered.
"""

from __future__ import annotations

OKABE_ITO: dict[str, tuple[int, int, int]] = {
    "black": (0, 0, 0),
    "orange": (230, 159, 0),
    "sky_blue": (86, 180, 233),
    "bluish_green": (0, 158, 115),
    "yellow": (240, 228, 66),
    "blue": (0, 114, 178),
    "vermillion": (213, 94, 0),
    "reddish_purple": (204, 121, 167),
}
PALETTE_NAMES = ("blue", "orange", "bluish_green", "vermillion", "reddish_purple", "sky_blue", "black", "yellow")
PALETTE: tuple[tuple[int, int, int], ...] = tuple(OKABE_ITO[n] for n in PALETTE_NAMES)


def colour(i: int) -> tuple[int, int, int]:
    """The i-th category colour (sRGB bytes), cycling past the eighth."""
    return PALETTE[i % len(PALETTE)]


def hex(i: int) -> str:  # noqa: A001 (matplotlib's word for it)
    """The i-th category colour as '#rrggbb'."""
    return "#{:02x}{:02x}{:02x}".format(*colour(i))


def unit(i: int) -> tuple[float, float, float]:
    """The i-th category colour as sRGB floats in [0, 1] (matplotlib's RGB tuples)."""
    r, g, b = colour(i)
    return r / 255, g / 255, b / 255
