"""Per-pixel sample positions for an H x W image with K samples per pixel: (H, W, K, dim) in [0, 1).

shared: one pattern in every pixel; shift: a random toroidal Cranley-Patterson shift per
pixel; rotate_shift: Mitchell's remedy, one table with a random square symmetry (90-degree
rotations and flips) and toroidal shift per pixel; independent: a fresh pattern per pixel.
"""

from __future__ import annotations

import numpy as np

from .registry import check_seed, generate, method
from .unit_interval import clamp_unit

MODES = ("shared", "shift", "rotate_shift", "independent")
MAX_POSITIONS = 200_000_000  # H*W*K*dim float64 values held at once (1.6 GB)

# The 8 symmetries of the square as 2x2 integer matrices acting on (x - 1/2, y - 1/2).
SQUARE_SYMMETRIES = np.array([
    [[1, 0], [0, 1]], [[0, -1], [1, 0]], [[-1, 0], [0, -1]], [[0, 1], [-1, 0]],
    [[-1, 0], [0, 1]], [[1, 0], [0, -1]], [[0, 1], [1, 0]], [[0, -1], [-1, 0]],
], dtype=np.float64)


def check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ValueError(f"mode: unknown {mode!r}; allowed: {', '.join(MODES)}")
    return mode


def pixel_samples(name: str, spp: int, height: int, width: int, *, mode: str = "shift", dim: int = 2,
                  seed: int = 0, **params) -> np.ndarray:
    check_mode(mode)
    for label, v in (("height", height), ("width", width)):
        if not isinstance(v, (int, np.integer)) or v < 1:
            raise ValueError(f"{label}: must be an integer >= 1, got {v!r}")
    if height * width * spp * dim > MAX_POSITIONS:
        raise ValueError(f"spp: {height}x{width} pixels x {spp} spp x {dim} dims exceeds "
                         f"{MAX_POSITIONS} values; lower spp or the resolution")
    seed = check_seed(seed)
    m = method(name)
    rng = np.random.default_rng([seed, 1])  # per-pixel randomization stream, apart from the pattern's
    if mode == "independent":
        if m.deterministic and not params.get("scramble"):
            raise ValueError(f"mode: independent needs a randomized pattern; {name} is deterministic "
                             f"(use shift or rotate_shift, or scramble=true)")
        seeds = rng.integers(0, 2**62, size=height * width)
        pts = np.stack([generate(name, spp, dim=dim, seed=int(s), **params) for s in seeds])
        return pts.reshape(height, width, spp, dim)
    table = generate(name, spp, dim=dim, seed=seed, **params)
    out = np.broadcast_to(table, (height, width, spp, dim)).copy()
    if mode == "shared":
        return out
    if mode == "rotate_shift" and dim >= 2:
        sym = SQUARE_SYMMETRIES[rng.integers(0, 8, size=(height, width))]  # (H, W, 2, 2)
        centred = out[..., :2] - 0.5
        out[..., :2] = np.einsum("hwij,hwkj->hwki", sym, centred) + 0.5
    shift = rng.random((height, width, 1, dim))
    out += shift
    np.mod(out, 1.0, out=out)
    return clamp_unit(out)
