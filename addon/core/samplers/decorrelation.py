"""Per-pixel sample positions for an H x W image with K samples per pixel, in [0, 1).

shared: one pattern in every pixel; shift: a random toroidal Cranley-Patterson shift per
pixel; rotate_shift: Mitchell's remedy, one table with a random square symmetry (90-degree
rotations and flips) and toroidal shift per pixel; independent: a fresh pattern per pixel;
zsobol: one screen-wide sequence of the method (its registry at_index), pixels in a scrambled
Morton order (Ahmed & Wonka 2020, as pbrt-v4's ZSobolSampler; see zsobol.py), which makes the
error blue noise over the screen. Cycles renders it through the texture camera.

The per-pixel shifts and symmetries come from an integer hash of (pixel index, seed), so the
Cycles film camera can recompute them inside the shader (no texture) and numpy gets the
same numbers for the accumulator.
"""

from __future__ import annotations

import numpy as np

from ..common.hashing import lowbias32
from ..common.unit_interval import clamp_unit
from .registry import METHODS, camera_seeds, check_params, check_seed, generate, generate_many, method

MODES = ("shared", "shift", "rotate_shift", "independent", "zsobol")
TABLE_MODES = ("shared", "shift", "rotate_shift")  # the modes of one table (a point file has no others)
POINTS = "points:"  # a row "points:FILE": a user's own point set (point_files.py) instead of a registry method


def is_points(name) -> bool:
    return isinstance(name, str) and name.startswith(POINTS)


IN_SHADER_TABLE = 4096  # the pattern camera bakes tables of up to this many points; longer ones go by texture
MAX_POSITIONS = 200_000_000  # H*W*K*dim float64 values held at once (1.6 GB), independent mode
GOLDEN = 0x9E3779B9

# The 8 symmetries of the square as 2x2 integer matrices acting on (x - 1/2, y - 1/2).
SQUARE_SYMMETRIES = np.array([
    [[1, 0], [0, 1]], [[0, -1], [1, 0]], [[-1, 0], [0, -1]], [[0, 1], [-1, 0]],
    [[-1, 0], [0, 1]], [[1, 0], [0, -1]], [[0, 1], [1, 0]], [[0, -1], [-1, 0]],
], dtype=np.float64)


def mix32(x) -> np.ndarray:
    """A 32-bit integer finalizer (lowbias32); wraps like the shader's int arithmetic."""
    return lowbias32(x)


def seed_key(seed: int) -> int:
    """The seed folded to 32 bits and mixed once; the shader gets it as a parameter."""
    folded = (seed ^ (seed >> 32)) & 0xFFFFFFFF
    return int(mix32(np.uint32((folded + 1) & 0xFFFFFFFF)))


def pixel_hashes(height: int, width: int, seed: int, count: int) -> np.ndarray:
    """(count, H, W) uint32: h_0 = mix(pixel ^ key), h_{i+1} = mix(h_i ^ golden ratio)."""
    key = np.uint32(seed_key(seed))
    h = mix32(np.arange(height * width, dtype=np.uint32).reshape(height, width) ^ key)
    out = [h]
    for _ in range(count - 1):
        h = mix32(h ^ np.uint32(GOLDEN))
        out.append(h)
    return np.stack(out)


def sample_hashes(height: int, width: int, key, start: int, stop: int, dim: int) -> np.ndarray:
    """(B, H, W, dim) uniforms: h = mix(mix(pixel ^ key) ^ mix(pass * golden)), then one more mix
    per further coordinate; the top 24 bits / 2^24 of each."""
    pixel = mix32(np.arange(height * width, dtype=np.uint32).reshape(height, width) ^ np.uint32(key))
    passes = mix32((np.arange(start, stop, dtype=np.uint64) * GOLDEN & 0xFFFFFFFF).astype(np.uint32))
    h = mix32(pixel[None] ^ passes[:, None, None])
    out = np.empty((stop - start, height, width, dim))
    for d in range(dim):
        out[..., d] = (h >> np.uint32(8)).astype(np.float64) * 2.0**-24
        h = mix32(h ^ np.uint32(GOLDEN))
    return out


def camera_route(name: str, mode: str, spp: int, dim: int = 2, params: dict | None = None) -> str | None:
    """The one rule of how Cycles' pattern camera gets a run's positions without a positions texture:
    "hash" (independent uniforms hashed per pixel and pass), "kernel" (the method's own camera kernel from
    one seed per pixel), "table" (one baked table, shifted or symmetrized per pixel), or None (the
    positions texture: a table per pixel, a screen-wide sequence, or a table over IN_SHADER_TABLE)."""
    if is_points(name):
        return "table" if mode in ("shift", "rotate_shift") and spp <= IN_SHADER_TABLE else None
    m = method(name)
    if mode == "independent" and dim <= 2:
        if m.hashed_in_camera and not params:
            return "hash"
        if m.camera_kernel is not None and dim == 2:
            return "kernel"
    if mode in ("shift", "rotate_shift") and spp <= IN_SHADER_TABLE:
        return "table"
    return None


def check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ValueError(f"mode: unknown {mode!r}; allowed: {', '.join(MODES)}")
    return mode


class PixelPattern:
    """The positions of one run: a table of K points and, per pixel, its decorrelation."""

    def __init__(self, name: str, spp: int, height: int, width: int, *, mode: str = "shift", dim: int = 2,
                 seed: int = 0, table: np.ndarray | None = None, **params):
        check_mode(mode)
        for label, v in (("height", height), ("width", width)):
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{label}: must be an integer >= 1, got {v!r}")
        self.seed = check_seed(seed)
        self.mode, self.dim, self.spp = mode, dim, spp
        self.height, self.width = height, width
        self.shift: np.ndarray | None = None
        self.symmetry: np.ndarray | None = None
        self.full: np.ndarray | None = None
        self.screen = None
        self.table: np.ndarray | None = None
        self.kernel: str | None = None  # the pattern camera's kernel (camera_route "kernel"), with pixel_seeds
        self.camera = camera_route(name, mode, spp, dim, params)  # how the pattern camera computes them, or None
        self.pixel_seeds: np.ndarray | None = None
        if is_points(name):  # a user's point file: one table, spread over the pixels like any table
            if mode not in TABLE_MODES:
                raise ValueError(f"mode: a point file is one pattern; {mode} needs a new pattern per pixel or one "
                                 f"screen-wide sequence; allowed: {', '.join(TABLE_MODES)}")
            if table is None or len(table) != spp:
                raise ValueError(f"spp: {name} holds {0 if table is None else len(table)} points; spp must be that")
            self.hashed = False
            self._table_modes(np.asarray(table, dtype=np.float64)[:, :dim])
            return
        m = method(name)
        self.hashed = self.camera == "hash"
        if self.hashed:
            # Independent uniform samples: each (pixel, pass) hashed, so the film camera can compute
            # them too. 24 random bits per coordinate (6e-8 of a pixel).
            self.table = None
            self.key = np.uint32(seed_key(self.seed))
            return
        if mode == "zsobol":
            if m.at_index is None:
                able = ", ".join(k for k, v in METHODS.items() if v.at_index is not None)
                raise ValueError(f"mode: zsobol needs a method with one screen-wide sequence ({able}); got {name}")
            check_params(m, params)
            from .zsobol import ZSobolPattern

            self.screen = ZSobolPattern(height, width, spp, dim, self.seed, m.at_index)
            self.table = None
            return
        if self.camera == "kernel":
            # One seed per pixel, drawn as generate_many draws them, so passes() equals its rows bit for bit.
            assert m.at_seeds is not None, f"{name}: a camera kernel needs at_seeds"
            self.kernel_params = check_params(m, params)
            self.kernel, self._at_seeds = m.camera_kernel, m.at_seeds
            self.pixel_seeds = camera_seeds(name, height * width, self.seed).reshape(height, width)
            return
        if mode == "independent":
            if m.deterministic and not params.get("scramble"):
                raise ValueError(f"mode: independent needs a randomized pattern; {name} is deterministic "
                                 f"(use shift or rotate_shift, or scramble=true)")
            if height * width * spp * dim > MAX_POSITIONS:
                raise ValueError(f"spp: independent mode holds {height}x{width} pixels x {spp} spp x {dim} dims, "
                                 f"more than {MAX_POSITIONS} values; lower spp or the resolution")
            pts = generate_many(name, spp, height * width, dim=dim, seed=self.seed, **params)
            self.full = pts.reshape(height, width, spp, dim)
            self.table = None
            return
        self._table_modes(generate(name, spp, dim=dim, seed=self.seed, **params))

    def _table_modes(self, table: np.ndarray) -> None:
        """shared / shift / rotate_shift: one table, per-pixel shifts and symmetries from the seed's hashes."""
        self.table, dim, mode = table, self.dim, self.mode
        if mode == "shared":
            return
        hashes = pixel_hashes(self.height, self.width, self.seed, dim + 1)
        self.shift = np.moveaxis((hashes[:dim] >> np.uint32(8)).astype(np.float64) * 2.0**-24, 0, -1)
        if mode == "rotate_shift":
            self.symmetry = (hashes[dim] >> np.uint32(29)).astype(np.int64)

    def passes(self, start: int, stop: int) -> np.ndarray:
        """(stop - start, H, W, dim) positions of passes start .. stop-1."""
        if self.hashed:
            return sample_hashes(self.height, self.width, self.key, start, stop, self.dim)
        if self.screen is not None:
            return clamp_unit(self.screen.passes(start, stop))
        if self.kernel is not None:
            assert self.pixel_seeds is not None
            index = np.arange(start, stop, dtype=np.uint32)[None, :]
            pts = self._at_seeds(index, self.dim, self.pixel_seeds.reshape(-1, 1), **self.kernel_params)
            return clamp_unit(np.ascontiguousarray(np.moveaxis(pts, 1, 0)).reshape(stop - start, self.height,
                                                                                      self.width, self.dim))
        if self.full is not None:
            return np.ascontiguousarray(np.moveaxis(self.full[:, :, start:stop], 2, 0))
        table = self.table[start:stop]  # (B, dim)
        out = np.broadcast_to(table[:, None, None, :], (stop - start, self.height, self.width, self.dim)).copy()
        if self.mode == "shared":
            return out
        if self.symmetry is not None and self.dim >= 2:
            sym = SQUARE_SYMMETRIES[self.symmetry]  # (H, W, 2, 2)
            centred = table[:, :2] - 0.5
            out[..., 0] = sym[None, :, :, 0, 0] * centred[:, None, None, 0] + sym[None, :, :, 0, 1] * centred[
                :, None, None, 1] + 0.5
            out[..., 1] = sym[None, :, :, 1, 0] * centred[:, None, None, 0] + sym[None, :, :, 1, 1] * centred[
                :, None, None, 1] + 0.5
        out += self.shift[None]
        out -= np.floor(out)
        return clamp_unit(out)

    def all(self) -> np.ndarray:
        """(H, W, K, dim) every position of the run (memory H*W*K*dim)."""
        if self.height * self.width * self.spp * self.dim > MAX_POSITIONS:
            raise ValueError(f"spp: {self.height}x{self.width} pixels x {self.spp} spp exceeds {MAX_POSITIONS} "
                             f"values; lower spp or the resolution")
        return np.moveaxis(self.passes(0, self.spp), 0, 2)


def pixel_samples(name: str, spp: int, height: int, width: int, *, mode: str = "shift", dim: int = 2,
                  seed: int = 0, **params) -> np.ndarray:
    """(H, W, K, dim) in-pixel positions of every sample."""
    return PixelPattern(name, spp, height, width, mode=mode, dim=dim, seed=seed, **params).all()
