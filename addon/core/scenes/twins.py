"""Analytic twins of the alias scenes: f(x, y, t) in numpy at film positions (pixels, y down).

Each twin matches what Cycles renders for the scene file's camera: the same ray, the same
procedural colour rule, the same motion (t = frame + subframe). Where the box-filtered pixel
integral has a closed form (edge, zone plate; orthographic, axis-aligned pixels) the twin
gives it exactly, so references need no sampling.
"""

from __future__ import annotations

import math

import numpy as np

from .scene_spec import SceneSpec, camera_rays, euler_xyz_matrix


def _colour(p, key):
    return np.asarray(p[key], dtype=np.float64)


def _plane_hit(spec, x, y, axis=2, value=0.0):
    """Ray hits with the plane coordinate[axis] = value: (the three hit coordinates, hit mask)."""
    origin, direction = camera_rays(spec, x, y)
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = (value - origin[axis]) / direction[axis]
        hit = tuple(o + dist * d for o, d in zip(origin, direction))
        return hit, dist > 0  # NaN and -inf compare False


def _ortho_world(spec, x, y):
    """World (x, y) of film positions for the orthographic top-down scenes (a cheap exact path)."""
    cam = spec.camera
    m = max(spec.width, spec.height)
    half = cam.ortho_scale / 2.0
    wx = cam.location[0] + ((2 * x - spec.width) / m + 2 * cam.shift[0]) * half
    wy = cam.location[1] + ((2 * (spec.height - y) - spec.height) / m + 2 * cam.shift[1]) * half
    return wx, wy


def _is_top_down(spec) -> bool:
    return spec.camera.type == "ORTHO" and tuple(spec.camera.rotation_deg) == (0.0, 0.0, 0.0)


def _ground_homography(spec):
    """Film (x, y) -> ground (z = 0) hit as ((ax, bx, cx), (ay, by, cy), (az, bz, cz)): each
    world coordinate is (a x + b y + c) / (az x + bz y + cz); the ray hits where the denominator < 0."""
    cam = spec.camera
    m = max(spec.width, spec.height)
    rot = euler_xyz_matrix(cam.rotation_deg)
    lx, ly, lz = (float(v) for v in cam.location)
    half = cam.sensor_width / (2.0 * cam.lens)
    alpha, beta = 2.0 * half / m, (2 * cam.shift[0] - spec.width / m) * half
    gamma, delta = -2.0 * half / m, (spec.height / m + 2 * cam.shift[1]) * half
    # Direction d_i = A_i x + B_i y + C_i in world space.
    a = rot[:, 0] * alpha
    b = rot[:, 1] * gamma
    c = rot[:, 0] * beta + rot[:, 1] * delta - rot[:, 2]
    hx = (lx * a[2] - lz * a[0], lx * b[2] - lz * b[0], lx * c[2] - lz * c[0])
    hy = (ly * a[2] - lz * a[1], ly * b[2] - lz * b[1], ly * c[2] - lz * c[1])
    return hx, hy, (a[2], b[2], c[2])


def world_xy(spec, x, y):
    """World (x, y) where each film position's ray meets the ground z = 0 (NaN if it does not)."""
    if _is_top_down(spec):
        return _ortho_world(spec, x, y)
    if spec.camera.type == "ORTHO":
        hit, ok = _plane_hit(spec, x, y)
        return np.where(ok, hit[0], np.nan), np.where(ok, hit[1], np.nan)
    (px, qx, sx), (py, qy, sy), (pz, qz, sz) = _ground_homography(spec)
    denom = pz * x + qz * y + sz
    denom[denom >= 0] = np.nan  # looking up: no hit
    wx = px * x + qx * y + sx
    wx /= denom
    wy = py * x + qy * y + sy
    wy /= denom
    return wx, wy


def _select(mask, a, b):
    return np.where(mask[..., None], a, b)


def _palette(index: np.ndarray, *colours) -> np.ndarray:
    """(..., 3) colours picked by an integer index array: one gather, no per-channel where."""
    return np.asarray(colours, dtype=np.float64).take(index, axis=0)


# -- checkerboard -----------------------------------------------------------------------
def checkerboard(spec, x, y, t):
    return _checker_colour(spec.params, *world_xy(spec, x, y))


def _checker_colour(p, wx, wy):
    extent = p.get("extent", 4000.0)
    square = p.get("square", 0.5)
    with np.errstate(invalid="ignore"):
        index = (np.floor(wx / square) + np.floor(wy / square)).astype(np.int64) & 1  # NaN: masked below
        index[~((np.abs(wx) <= extent) & (np.abs(wy) <= extent))] = 2
    return _palette(index, p["color_a"], p["color_b"], p["background"])


# -- defocus: the checkerboard through a thin lens ------------------------------------------------------------------
def thin_lens_rays(spec, x, y, lens):
    """Rays of a thin lens (depth of field): the pinhole ray of each film position fixes its point on the focus
    plane, at focus_distance along the view axis; the ray starts at the lens point instead and passes through that
    focus point. lens: one position (2,) in the disc of radius 1/2 centred at (1/2, 1/2) (a pattern's --domain disc),
    scaled to the aperture's radius along the camera's right and up axes; None or the centre: the pinhole."""
    origin, direction = camera_rays(spec, x, y)
    if lens is None:
        return origin, direction
    p = spec.params
    rot = euler_xyz_matrix(spec.camera.rotation_deg)
    lu = 2.0 * (float(lens[0]) - 0.5) * p["aperture"]
    lv = 2.0 * (float(lens[1]) - 0.5) * p["aperture"]
    fd = p["focus_distance"]  # each direction's component along the view axis is 1 (camera_rays: (u, v, -1))
    start = tuple(o + lu * rot[i, 0] + lv * rot[i, 1] for i, o in enumerate(origin))
    return start, tuple(o + fd * d - s for o, d, s in zip(origin, direction, start))


def defocus(spec, x, y, t, lens=None):
    """The checkerboard ground z = 0 through a thin lens: each (film position, lens position) ray hits the plane at
    a computable point, coloured as the checkerboard colours it."""
    origin, direction = thin_lens_rays(spec, x, y, lens)
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = -origin[2] / direction[2]
        ok = dist > 0
        wx = np.where(ok, origin[0] + dist * direction[0], np.nan)
        wy = np.where(ok, origin[1] + dist * direction[1], np.nan)
    return _checker_colour(spec.params, wx, wy)


# -- fence --------------------------------------------------------------------------------
def fence(spec, x, y, t):
    p = spec.params
    hit, ok = _plane_hit(spec, x, y, axis=1, value=0.0)
    hx, hz = hit[0], hit[2]
    length = p["length"]
    with np.errstate(invalid="ignore"):
        on_fence = ok & (hx >= -length / 20) & (hx <= length) & (hz >= 0) & (hz <= p["height"])
        plank = np.mod(hx / p["period"], 1.0) < p["plank"]
    return _select(on_fence & plank, _colour(p, "plank_color"), _colour(p, "background"))


# -- moire ------------------------------------------------------------------------------
def _rotated(wx, wy, angle_deg):
    a = math.radians(angle_deg)
    return wx * math.cos(a) + wy * math.sin(a), -wx * math.sin(a) + wy * math.cos(a)


def moire(spec, x, y, t):
    p = spec.params
    u, v = _rotated(*world_xy(spec, x, y), p["angle_deg"])
    frac_w = p["width"] / p["period"]
    line = (np.mod(u / p["period"], 1.0) < frac_w) | (np.mod(v / p["period"], 1.0) < frac_w)
    return _select(line, _colour(p, "line_color"), _colour(p, "background"))


# -- edge -------------------------------------------------------------------------------
def _edge_geometry(p):
    """Half-planes as (nx, ny, c): inside where nx*x + ny*y < c."""
    a = math.radians(p["edge_angle_deg"])
    ex, ey = p["edge_point"]
    edge = (math.sin(a), -math.cos(a), math.sin(a) * ex - math.cos(a) * ey)  # normal to the edge line
    b = math.radians(p["line_angle_deg"])
    nx, ny = -math.sin(b), math.cos(b)
    half = p["line_width"] / 2
    lines = [((nx, ny, off + half), (-nx, -ny, -(off - half))) for off in p["line_offsets"]]
    return edge, lines


def edge(spec, x, y, t):
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    (enx, eny, ec), lines = _edge_geometry(p)
    colour = _select(enx * wx + eny * wy < ec, _colour(p, "dark"), _colour(p, "light"))
    for (ax, ay, ac), (bx, by, bc) in lines:
        inside = (ax * wx + ay * wy < ac) & (bx * wx + by * wy < bc)
        colour = _select(inside, _colour(p, "line_color"), colour)
    return colour


def _clip(poly: list, nx: float, ny: float, c: float) -> list:
    """Sutherland-Hodgman: the part of a convex polygon where nx*x + ny*y <= c."""
    out = []
    for i, (px, py) in enumerate(poly):
        qx, qy = poly[(i + 1) % len(poly)]
        dp, dq = nx * px + ny * py - c, nx * qx + ny * qy - c
        if dp <= 0:
            out.append((px, py))
        if (dp < 0 < dq) or (dq < 0 < dp):
            s = dp / (dp - dq)
            out.append((px + s * (qx - px), py + s * (qy - py)))
    return out


def _area(poly: list) -> float:
    if len(poly) < 3:
        return 0.0
    return 0.5 * abs(sum(px * qy - qx * py for (px, py), (qx, qy) in zip(poly, poly[1:] + poly[:1])))


def _pixel_boxes(spec):
    """World-space corners of every pixel of a top-down orthographic scene."""
    cols = np.arange(spec.width + 1, dtype=np.float64)
    rows = np.arange(spec.height + 1, dtype=np.float64)
    xs, _ = _ortho_world(spec, cols, np.zeros_like(cols))
    _, ys = _ortho_world(spec, np.zeros_like(rows), rows)
    return xs, ys  # pixel (r, c) spans [xs[c], xs[c+1]] x [ys[r+1], ys[r]]


def edge_box_integral(spec) -> np.ndarray:
    """Exact box-filtered pixels of the edge scene: polygon clipping, one pixel at a time
    (a few thousand small convex polygons; nothing in numpy or scipy clips them)."""
    p = spec.params
    xs, ys = _pixel_boxes(spec)
    edge_hp, lines = _edge_geometry(p)
    dark, light, line_c = (_colour(p, k) for k in ("dark", "light", "line_color"))
    out = np.empty((spec.height, spec.width, 3))
    for r in range(spec.height):
        for c in range(spec.width):
            square = [(xs[c], ys[r + 1]), (xs[c + 1], ys[r + 1]), (xs[c + 1], ys[r]), (xs[c], ys[r])]
            total = _area(square)
            dark_part = _area(_clip(square, *edge_hp))
            value = dark * dark_part + light * (total - dark_part)
            for a_hp, b_hp in lines:
                strip = _clip(_clip(square, *a_hp), *b_hp)
                if len(strip) < 3:
                    continue
                s_all = _area(strip)
                s_dark = _area(_clip(strip, *edge_hp))
                value += (line_c - dark) * s_dark + (line_c - light) * (s_all - s_dark)
            out[r, c] = value / total
    return out


# -- zone plate ---------------------------------------------------------------------------
def zone_plate(spec, x, y, t):
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    cx, cy = p["centre"]
    s = 0.5 + 0.5 * np.cos(p["k"] * ((wx - cx) ** 2 + (wy - cy) ** 2))
    lo, hi = _colour(p, "low"), _colour(p, "high")
    return lo + (hi - lo) * s[..., None]


def zone_plate_box_integral(spec) -> np.ndarray:
    """Exact pixel means: cos(k(x^2 + y^2)) = cos kx^2 cos ky^2 - sin kx^2 sin ky^2 (separable),
    and each 1-D integral is a Fresnel integral (scipy.special.fresnel)."""
    from scipy.special import fresnel

    p = spec.params
    k = p["k"]
    cx, cy = p["centre"]
    xs, ys = _pixel_boxes(spec)
    scale = math.sqrt(2 * k / math.pi)

    def integrals(edges, centre):
        s, c = fresnel((edges - centre) * scale)
        return np.diff(c) / scale, np.diff(s) / scale  # integral of cos(k u^2), sin(k u^2) per interval

    cx_int, sx_int = integrals(xs, cx)
    cy_int, sy_int = integrals(ys[::-1], cy)  # ascending y: rows reversed
    cy_int, sy_int = cy_int[::-1], sy_int[::-1]
    area = np.outer(np.abs(np.diff(ys))[:], np.diff(xs))
    cos_mean = (np.outer(cy_int, cx_int) - np.outer(sy_int, sx_int)) / area
    s = 0.5 + 0.5 * cos_mean
    lo, hi = _colour(p, "low"), _colour(p, "high")
    return lo + (hi - lo) * s[..., None]


# -- wagon wheel --------------------------------------------------------------------------
def wheel_angle(spec, t):
    return spec.params["radians_per_frame"] * np.asarray(t, dtype=np.float64)


def wagon_wheel(spec, x, y, t):
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    theta = wheel_angle(spec, t)
    r = np.hypot(wx, wy)
    angle = np.arctan2(wy, wx) - theta  # object-space angle of the rotating wheel
    spoke = np.mod(angle * p["spokes"] / (2 * math.pi), 1.0) < p["spoke_fraction"]
    on = (r < p["radius"]) & (spoke | (r < p["hub"]))
    return _select(on, _colour(p, "spoke_color"), _colour(p, "background"))


# -- small objects ----------------------------------------------------------------------
def small_objects(spec, x, y, t):
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    t = np.asarray(t, dtype=np.float64)
    inside = np.zeros(np.broadcast(wx, t).shape, dtype=bool)
    for cx, cy, w, h, vx, vy in p["rectangles"]:
        ox, oy = cx + vx * t, cy + vy * t
        inside |= (np.abs(wx - ox) <= w / 2) & (np.abs(wy - oy) <= h / 2)
    return _select(inside, _colour(p, "object_color"), _colour(p, "background"))


# -- what each sample hit: object, material and texture-cell ids (adaptive object_id / signature) -----------------
def _cell(a, b=None):
    """(a mod 2048) + 2048 (b mod 2048), as the Cycles scenes' signature AOV writes a texture cell."""
    a = np.mod(np.floor(a), 2048)
    return a if b is None else a + 2048 * np.mod(np.floor(b), 2048)


def _ids(obj, mat, cell=None) -> np.ndarray:
    obj = np.asarray(obj, dtype=np.float64)
    return np.stack([obj, np.broadcast_to(np.asarray(mat, np.float64), obj.shape),
                     np.zeros_like(obj) if cell is None else np.broadcast_to(np.asarray(cell, np.float64), obj.shape)],
                    axis=-1)


def checkerboard_ids(spec, x, y, t):
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    extent, square = p.get("extent", 4000.0), p.get("square", 0.5)
    with np.errstate(invalid="ignore"):
        on = np.isfinite(wx) & (np.abs(wx) <= extent) & (np.abs(wy) <= extent)
        cell = np.where(on, _cell(np.nan_to_num(wx) / square, np.nan_to_num(wy) / square), 0)
    return _ids(on * 1, on * 1, cell)


def fence_ids(spec, x, y, t):
    p = spec.params
    hit, ok = _plane_hit(spec, x, y, axis=1, value=0.0)
    hx, hz = hit[0], hit[2]
    with np.errstate(invalid="ignore"):
        on = ok & (hx >= -p["length"] / 20) & (hx <= p["length"]) & (hz >= 0) & (hz <= p["height"])
        plank = on & (np.mod(hx / p["period"], 1.0) < p["plank"])
        cell = np.where(plank, _cell(np.nan_to_num(hx) / p["period"]), 0)
    return _ids(plank * 1, plank * 1, cell)


def moire_ids(spec, x, y, t):
    p = spec.params
    u, v = _rotated(*world_xy(spec, x, y), p["angle_deg"])
    frac_w = p["width"] / p["period"]
    on_u, on_v = np.mod(u / p["period"], 1.0) < frac_w, np.mod(v / p["period"], 1.0) < frac_w
    line = on_u | on_v
    return _ids(line * 1, line * 1, np.where(line, _cell(u / p["period"], v / p["period"]), 0))


def edge_ids(spec, x, y, t):
    """Dark half-plane 1, light 2, the k-th line 3 + k (objects and materials alike)."""
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    (enx, eny, ec), lines = _edge_geometry(p)
    obj = np.where(enx * wx + eny * wy < ec, 1, 2)
    for k, ((ax, ay, ac), (bx, by, bc)) in enumerate(lines):
        obj = np.where((ax * wx + ay * wy < ac) & (bx * wx + by * wy < bc), 3 + k, obj)
    return _ids(obj, obj)


def one_object_ids(spec, x, y, t):
    """One object with one material everywhere (the zone plate's plane)."""
    return _ids(np.ones(np.broadcast(np.asarray(x), np.asarray(y)).shape), 1)


def wagon_wheel_ids(spec, x, y, t):
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    r = np.hypot(wx, wy)
    angle = np.arctan2(wy, wx) - wheel_angle(spec, t)
    turns = angle * p["spokes"] / (2 * math.pi)
    spoke = np.mod(turns, 1.0) < p["spoke_fraction"]
    on = (r < p["radius"]) & (spoke | (r < p["hub"]))
    return _ids(on * 1, on * 1, np.where(on & (r >= p["hub"]), _cell(np.mod(turns, p["spokes"])), 0))


def small_objects_ids(spec, x, y, t):
    p = spec.params
    wx, wy = world_xy(spec, x, y)
    t = np.asarray(t, dtype=np.float64)
    obj = np.zeros(np.broadcast(wx, t).shape)
    for k, (cx, cy, w, h, vx, vy) in enumerate(p["rectangles"]):
        ox, oy = cx + vx * t, cy + vy * t
        obj = np.where((np.abs(wx - ox) <= w / 2) & (np.abs(wy - oy) <= h / 2), k + 1, obj)
    return _ids(obj, (obj > 0) * 1)


class TwinEvaluator:
    """The evaluator interface on a numpy image function: no Blender needed."""

    kind = "twin"
    capabilities = frozenset({"passes", "points", "ids", "box_integral", "lens"})  # render.contracts.CAPABILITIES

    def __init__(self, spec: SceneSpec):
        from .kinds import SCENE_KINDS

        if spec.kind not in SCENE_KINDS:
            raise ValueError(f"scene: no analytic twin for kind {spec.kind!r}; have {', '.join(SCENE_KINDS)}")
        self.kind_of = SCENE_KINDS[spec.kind]  # the registry's entry: twin, ids, box integral
        self.spec = spec
        self.width, self.height = spec.width, spec.height
        self.timing = {"twin": 0.0}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def values(self, x, y, t=0.0, lens=None):
        """Colours at film positions; lens: a scene with a thin lens takes one lens position (its kind's lens)."""
        if self.kind_of.lens:
            return self.kind_of.twin(self.spec, np.asarray(x, float), np.asarray(y, float), t, lens=lens)
        return self.kind_of.twin(self.spec, np.asarray(x, float), np.asarray(y, float), t)

    def passes_per_batch(self) -> int:
        return max(1, (1 << 22) // (self.width * self.height))

    def render_passes(self, offsets, frame=None, subframe=0.0, lens=None):
        rows, cols = np.indices((self.height, self.width))
        t = (self.spec.frame if frame is None else frame) + subframe
        return self.values(cols + offsets[..., 0], rows + offsets[..., 1], t, lens)

    def render_shared(self, offset, frame=None, subframe=0.0, lens=None):
        off = np.broadcast_to(np.asarray(offset, float), (1, self.height, self.width, 2))
        return self.render_passes(off, frame, subframe, lens)[0]

    def render_points(self, pixel_xy, offsets, frame=None, subframe=0.0, with_ids: bool = False):
        """Values at film positions pixel + offset; with_ids also (N, 3) object, material and texture-cell ids of
        what each sample hit, as the Cycles scene's index passes and signature AOV give them."""
        t = (self.spec.frame if frame is None else frame) + subframe
        x, y = pixel_xy[:, 0] + offsets[:, 0], pixel_xy[:, 1] + offsets[:, 1]
        values = self.values(x, y, t)
        if not with_ids:
            return values
        if self.kind_of.ids is None:
            raise ValueError(f"criterion: the {self.spec.kind} twin has no object ids; use contrast or gradient")
        return values, self.kind_of.ids(self.spec, np.asarray(x, float), np.asarray(y, float), t)

    def box_integral(self) -> np.ndarray | None:
        fn = self.kind_of.box_integral
        return None if fn is None else fn(self.spec)

