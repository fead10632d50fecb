"""OSL source of the pattern camera: the film camera that computes each sample's position
itself (table point, per-pixel hash shift and square symmetry), so a batched render reads no
texture. The same numbers come out of addon.core.samplers.decorrelation for the accumulator."""

from __future__ import annotations

import numpy as np

from ..core.samplers import owen
from ..core.samplers.decorrelation import GOLDEN, IN_SHADER_TABLE, SQUARE_SYMMETRIES

MAX_TABLE = IN_SHADER_TABLE
MODE_CODES = {"shared": 0, "shift": 1, "rotate_shift": 2, "independent": 3, "kernel": 4}


# The film cameras' frame (set by the evaluator from the scene camera's view_frame) and outputs.
FRAME_PARAMETERS = """    int orthographic = 0,
    float origin_x = 0, float origin_y = 0, float origin_z = 1,
    float step_x_x = 0, float step_x_y = 0, float step_x_z = 0,
    float step_y_x = 0, float step_y_y = 0, float step_y_z = 0,
    output point position = point(0, 0, 0),
    output vector direction = vector(0, 0, 1),
    output color throughput = color(1, 1, 1)"""


# A thin lens (scenes whose kind has lens=True): the ray starts at (lens_x, lens_y, 0) in camera space (the aperture's
# radius times the pass's lens position in the unit disc) and passes through the film ray's point at focus_distance
# along the view axis; focus_distance 0 is the pinhole. One lens position a render (a pass), set per call.
LENS_PARAMETERS = """    float lens_x = 0, float lens_y = 0, float focus_distance = 0,"""


# A generated film camera's ray from its film point (camera space): orthographic, through a thin lens, or pinhole.
RAY_FROM_FILM = """    if (orthographic) {
        position = point(film[0], film[1], 0.0);
        direction = vector(0, 0, 1);
    } else if (focus_distance > 0) {
        position = point(lens_x, lens_y, 0.0);
        direction = normalize(film * (focus_distance / film[2]) - vector(lens_x, lens_y, 0.0));
    } else {
        position = point(0, 0, 0);
        direction = normalize(film);
    }
"""


def lens_parameters(lens, aperture: float = 0.0, focus_distance: float = 0.0) -> dict:
    """The shader parameters of one lens position (2,) in the disc of radius 1/2 centred at (1/2, 1/2); None: the
    pinhole (focus_distance 0)."""
    if lens is None:
        return {"lens_x": 0.0, "lens_y": 0.0, "focus_distance": 0.0}
    return {"lens_x": float(2.0 * (lens[0] - 0.5) * aperture), "lens_y": float(2.0 * (lens[1] - 0.5) * aperture),
            "focus_distance": float(focus_distance)}


def pinhole_camera_source() -> str:
    """An OSL camera that does just the pinhole (no table, hash or tiles): the film point is the frame at
    the raster position, so a render of any size samples the scene camera's frame at its pixel centres.
    The benchmark's measure of what an OSL camera call costs (scripts/bench_render.py --decompose)."""
    return f"""shader pinhole_camera(
    int base_width = 1, int base_height = 1,
{FRAME_PARAMETERS})
{{
    point raster = camera_shader_raster_position();
    float x = raster[0] * base_width;
    float y = (1.0 - raster[1]) * base_height;
    vector film = vector(origin_x + x * step_x_x + y * step_y_x, origin_y + x * step_x_y + y * step_y_y,
                         origin_z + x * step_x_z + y * step_y_z);
    if (orthographic) {{
        position = point(film[0], film[1], 0.0);
        direction = vector(0, 0, 1);
    }} else {{
        direction = normalize(film);
    }}
}}
"""


# Texture offsets in units of 2^-20 px: integers below 2^20, which a bilinear blend of equal float32 texels (a few
# ulps off, 2.4e-7 relative) leaves within 0.25 of themselves, so rounding recovers them.
OFFSET_SCALE = 1 << 20


def quantized_offsets(offsets: np.ndarray) -> np.ndarray:
    """In-pixel offsets [0, 1] as float32 integers in [0, 2^20) (units of 2^-20 px, nearest): what the film and
    passes cameras read back exactly on every line, even where 2 x 2 blocks of equal texels get blended."""
    offsets = np.asarray(offsets, dtype=np.float64)
    if offsets.size and not (offsets.min() >= 0.0 and offsets.max() <= 1.0):
        raise ValueError("offsets: in-pixel offsets must lie in [0, 1]")
    return np.minimum(np.rint(offsets * OFFSET_SCALE), OFFSET_SCALE - 1).astype(np.float32)


def passes_camera_source() -> str:
    """An OSL camera for a batch of per-pixel passes read from a positions texture that holds only the
    in-pixel offsets (quantized_offsets), two positions a texel: render pixel X's offset is in texel X // 2,
    in R, G (X even) or B, A (X odd); the pixel index comes from the raster position, tile by tile, as in the
    pattern camera. Half the texels of the film camera's (pixel, offset) texture for the same film points."""
    return f"""shader passes_camera(
    string positions = "", int flip_v = 0,
    int render_width = 1, int render_height = 1, int base_width = 1, int base_height = 1,
{LENS_PARAMETERS}
{FRAME_PARAMETERS})
{{
    point raster = camera_shader_raster_position();
    int X = (int)floor(raster[0] * render_width);
    int Y = (int)floor((1.0 - raster[1]) * render_height);
    int col = X - (X / base_width) * base_width;
    int row = Y - (Y / base_height) * base_height;
    int texels_x = (render_width + 1) / 2;
    // Each texel's centre (or its 2 x 2 block's, where lookups blend: compat difference 4).
    float s = ((X / 2) + 0.5) / texels_x;
    float t = (Y + 0.5) / render_height;
    float a = 0.0;
    color texel = texture(positions, s, flip_v ? 1.0 - t : t, "interp", "closest", "wrap", "clamp",
                          "width", 0.0, "alpha", a);
    // Offsets are whole multiples of 2^-20 px stored as integers: rounding undoes any blend of equal texels.
    float px = floor(((X & 1) ? texel[2] : texel[0]) + 0.5) / {OFFSET_SCALE:.1f};
    float py = floor(((X & 1) ? a : texel[1]) + 0.5) / {OFFSET_SCALE:.1f};
    vector film = vector(origin_x + col * step_x_x + px * step_x_x + row * step_y_x + py * step_y_x,
                         origin_y + col * step_x_y + px * step_x_y + row * step_y_y + py * step_y_y,
                         origin_z + col * step_x_z + px * step_x_z + row * step_y_z + py * step_y_z);
{RAY_FROM_FILM}}}
"""


def _int32(value: int) -> int:
    value &= 0xFFFFFFFF
    return value - (1 << 32) if value >= 1 << 31 else value


def _floats(values) -> str:
    return ", ".join(f"{float(np.float32(v))!r}" for v in values)


def _owen_sobol_kernel() -> tuple[str, str]:
    """Burley 2020's shuffled, Owen-scrambled Sobol' (dims 1-2) of pass k from the pixel's seed, as
    addon.core.samplers.owen.shuffled_scrambled_sobol computes it: (functions, body setting px, py).

    No loop over index bits: the nested uniform scramble is reverse, Laine-Karras, reverse, and Sobol's
    first two dimensions are the bit reversal and the reversal of the Pascal matrix mod 2 (Lucas: bit i of
    the product is the XOR of the index bits whose positions contain i's bits), a superset transform in five
    shift-and-xor steps; so each reversal pair cancels (test_render_camera_kernels.py checks it on numpy)."""
    functions = f"""int rev32(int v) {{
    int x = (lsr(v, 1) & 0x55555555) | ((v & 0x55555555) << 1);
    x = (lsr(x, 2) & 0x33333333) | ((x & 0x33333333) << 2);
    x = (lsr(x, 4) & 0x0F0F0F0F) | ((x & 0x0F0F0F0F) << 4);
    x = (lsr(x, 8) & 0x00FF00FF) | ((x & 0x00FF00FF) << 8);
    return lsr(x, 16) | (x << 16);
}}
int laine_karras(int v, int seed) {{
    int x = v + seed;
{"".join(f"    x = x ^ (x * {_int32(int(c))});{chr(10)}" for c in owen.LK_MULTIPLIERS)}    return x;
}}
int pascal_superset(int v) {{
    int x = v ^ (lsr(v, 1) & 0x55555555);
    x = x ^ (lsr(x, 2) & 0x33333333);
    x = x ^ (lsr(x, 4) & 0x0F0F0F0F);
    x = x ^ (lsr(x, 8) & 0x00FF00FF);
    return x ^ lsr(x, 16);
}}
int hash_combine(int seed, int v) {{ return seed ^ (v + (seed << 6) + lsr(seed, 2)); }}
// x / 2^32 rounded to the nearest float32 (as numpy's cast of the same value; hi + lo / 256 is exact before
// its one rounding), then below 1 as clamp_unit keeps it.
float unit_float(int x) {{ return min((lsr(x, 8) + (x & 255) / 256.0) / 16777216.0, 1.0 - 1.0 / 16777216.0); }}
"""
    h0, h1 = (_int32(int(owen.hash32(np.uint32(d)))) for d in (0, 1))
    body = f"""        // The pixel's seed: two 16-bit halves in R and G, read at its texel's (or 2 x 2 block's) centre.
        float seed_s = (col + 0.5) / base_width;
        float seed_t = (row + 0.5) / base_height;
        color texel = texture(seeds, seed_s, flip_v ? 1.0 - seed_t : seed_t, "interp", "closest", "wrap", "clamp",
                              "width", 0.0);
        int seed = (int)floor(texel[0] + 0.5) | ((int)floor(texel[1] + 0.5) << 16);
        int index = shuffle ? rev32(laine_karras(rev32(k), seed)) : k;
        px = unit_float(rev32(laine_karras(index, hash_combine(seed, {h0}))));
        py = unit_float(rev32(laine_karras(pascal_superset(index), hash_combine(seed, {h1}))));
"""
    return functions, body


KERNELS = {"owen_sobol": _owen_sobol_kernel}  # the registry's camera_kernel names


def pattern_camera_source(table: np.ndarray | None, mode: str, kernel: str | None = None) -> str:
    """Shader source with the K x 2 table baked in as constants (one compile per run); without a
    table (independent random) every (pixel, pass) is hashed instead; with a kernel (the registry's
    camera_kernel) the method's own points are computed from each pixel's seed, read from a texture."""
    functions, kernel_body = KERNELS[kernel]() if kernel is not None else ("", "")
    if kernel is not None:
        mode = "kernel"
    if table is None:
        table = np.zeros((1, 2))
    k = len(table)
    if k > MAX_TABLE:
        raise ValueError(f"spp: the pattern camera bakes at most {MAX_TABLE} table points, got {k}")
    sym = SQUARE_SYMMETRIES.reshape(8, 4).astype(int)
    return f"""// Generated by Sampling Lab: see addon/blender/pattern_camera.py.
int lsr(int x, int n) {{ return (x >> n) & ((1 << (32 - n)) - 1); }}
int mix32(int v) {{
    int x = v ^ lsr(v, 16);
    x = x * {_int32(0x7FEB352D)};
    x = x ^ lsr(x, 15);
    x = x * {_int32(0x846CA68B)};
    return x ^ lsr(x, 16);
}}
{functions}shader pattern_camera(
    int render_width = 1, int render_height = 1,
    int base_width = 1, int base_height = 1, int tiles_x = 1, int first_pass = 0, int pass_count = 1,
    int seed_key = 0, string seeds = "", int flip_v = 0, int shuffle = 1,
{LENS_PARAMETERS}
{FRAME_PARAMETERS})
{{
    float table_x[{k}] = {{{_floats(table[:, 0])}}};
    float table_y[{k}] = {{{_floats(table[:, 1])}}};
    int sa[8] = {{{", ".join(str(v) for v in sym[:, 0])}}};
    int sb[8] = {{{", ".join(str(v) for v in sym[:, 1])}}};
    int sc[8] = {{{", ".join(str(v) for v in sym[:, 2])}}};
    int sd[8] = {{{", ".join(str(v) for v in sym[:, 3])}}};
    point raster = camera_shader_raster_position();
    int X = (int)floor(raster[0] * render_width);
    int Y = (int)floor((1.0 - raster[1]) * render_height);
    int tx = X / base_width;
    int ty = Y / base_height;
    int col = X - tx * base_width;
    int row = Y - ty * base_height;
    int slot = ty * tiles_x + tx;
    if (slot >= pass_count) {{
        throughput = color(0, 0, 0);
        return;
    }}
    int k = first_pass + slot;
    int mode = {MODE_CODES[mode]};
    float px = mode >= 3 ? 0.0 : table_x[k];
    float py = mode >= 3 ? 0.0 : table_y[k];
    if (mode == 4) {{
{kernel_body}    }} else if (mode == 3) {{
        int h = mix32(mix32((row * base_width + col) ^ seed_key) ^ mix32(k * {_int32(GOLDEN)}));
        px = lsr(h, 8) / 16777216.0;
        py = lsr(mix32(h ^ {_int32(GOLDEN)}), 8) / 16777216.0;
    }} else if (mode >= 1) {{
        int h0 = mix32((row * base_width + col) ^ seed_key);
        int h1 = mix32(h0 ^ {_int32(GOLDEN)});
        if (mode == 2) {{
            int s = lsr(mix32(h1 ^ {_int32(GOLDEN)}), 29);
            float cx = px - 0.5;
            float cy = py - 0.5;
            px = sa[s] * cx + sb[s] * cy + 0.5;
            py = sc[s] * cx + sd[s] * cy + 0.5;
        }}
        px += lsr(h0, 8) / 16777216.0;
        py += lsr(h1, 8) / 16777216.0;
        px -= floor(px);
        py -= floor(py);
    }}
    // Pixel index and in-pixel offset enter separately: col + px in float32 would lose ~1e-4 px.
    vector film = vector(origin_x + col * step_x_x + px * step_x_x + row * step_y_x + py * step_y_x,
                         origin_y + col * step_x_y + px * step_x_y + row * step_y_y + py * step_y_y,
                         origin_z + col * step_x_z + px * step_x_z + row * step_y_z + py * step_y_z);
{RAY_FROM_FILM}}}
"""

