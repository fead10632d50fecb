"""Analytic twins of the alias scenes: f(x, y, t) in numpy at film positions (pixels, y down).

Each twin matches what Cycles renders for the scene file's camera: the same ray, the same
procedural colour rule.
"""

from __future__ import annotations

import numpy as np

from .scene_spec import SceneSpec, camera_rays


def _checkerboard(spec: SceneSpec, x, y, t):
    p = spec.params
    origin, direction = camera_rays(spec, x, y)
    dz = direction[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = -origin[..., 2] / dz
    hit_x = origin[..., 0] + dist * direction[..., 0]
    hit_y = origin[..., 1] + dist * direction[..., 1]
    extent = p.get("extent", 4000.0)
    hit = (dz < 0) & (np.abs(hit_x) <= extent) & (np.abs(hit_y) <= extent)
    s = p.get("square", 0.5)
    parity = np.mod(np.floor(hit_x / s) + np.floor(hit_y / s), 2.0)
    a, b, bg = (np.asarray(p[k], dtype=np.float64) for k in ("color_a", "color_b", "background"))
    colour = np.where(parity[..., None] < 0.5, a, b)
    return np.where(hit[..., None], colour, bg)


TWINS = {"checkerboard": _checkerboard}


class TwinEvaluator:
    """The evaluator interface on a numpy image function: no Blender needed."""

    def __init__(self, spec: SceneSpec):
        if spec.kind not in TWINS:
            raise ValueError(f"scene: no analytic twin for kind {spec.kind!r}; have {', '.join(TWINS)}")
        self.spec = spec
        self.width, self.height = spec.width, spec.height
        self.timing = {"twin": 0.0}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def values(self, x, y, t=0.0):
        return TWINS[self.spec.kind](self.spec, np.asarray(x, float), np.asarray(y, float), t)

    def render_passes(self, offsets, frame=None, subframe=0.0):
        rows, cols = np.indices((self.height, self.width))
        return self.values(cols + offsets[..., 0], rows + offsets[..., 1], subframe)

    def render_shared(self, offset, frame=None, subframe=0.0):
        off = np.broadcast_to(np.asarray(offset, float), (1, self.height, self.width, 2))
        return self.render_passes(off, frame, subframe)[0]

    def render_points(self, pixel_xy, offsets, frame=None, subframe=0.0):
        return self.values(pixel_xy[:, 0] + offsets[:, 0], pixel_xy[:, 1] + offsets[:, 1], subframe)
