"""Render: the filter support convention audited from its definition (blender_tests/test_samplers_references.py
audits the samplers): one rule (-r <= x < r) for weight_1d and the accumulator's splat, samples exactly on pixel
corners and edges counted once."""

from __future__ import annotations

import numpy as np
import pytest

from addon.core.render.accumulator import Accumulator
from addon.core.render.filters import FILTERS, weight_1d

# ---------------------------------------------------------------- filter support convention

def support_weight(name: str, radius: float, x: np.ndarray) -> np.ndarray:
    """The documented convention: the support is half-open, -r <= x < r (like the pixel [0, 1))."""
    inside = (x >= -radius) & (x < radius)
    return np.where(inside, weight_1d(name, radius, x), 0.0)


@pytest.mark.parametrize("name", list(FILTERS))
@pytest.mark.parametrize("radius", [0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0])
def test_splat_and_weight_agree_on_pixel_corners_and_edges(name, radius):
    """Samples exactly on pixel corners, edges and quarter points reach exactly the pixels whose
    centre lies within the half-open support; weight() and the splat use one rule."""
    if name == "box" and radius < 0.5:
        return
    h = w = 9
    grid = np.array([0.0, 0.25, 0.5, 0.75])
    for ox in grid:
        for oy in grid:
            acc = Accumulator(h, w, 1, name, radius)
            offsets = np.empty((h, w, 2))
            offsets[..., 0], offsets[..., 1] = ox, oy
            values = np.zeros((h, w, 1))
            values[4, 4, 0] = 1.0  # only the centre pixel's sample carries a value
            acc.add_pass(offsets, values)
            # Slow reference: the centre sample at (4 + ox, 4 + oy) seen from every pixel centre.
            cx = np.arange(w) + 0.5
            wx = support_weight(name, radius, (4 + ox) - cx)
            wy = support_weight(name, radius, (4 + oy) - cx)
            expect = np.outer(wy, wx)
            got = acc.sum[..., 0]
            assert np.array_equal(got != 0, expect != 0), (ox, oy, np.abs(got - expect).max())
            assert np.allclose(got, expect, rtol=1e-12, atol=1e-15), (ox, oy)
            # Scattered samples (add_points) follow the same rule.
            acc2 = Accumulator(h, w, 1, name, radius)
            acc2.add_points(np.array([4]), np.array([4]), np.array([[ox, oy]]), np.array([[1.0]]))
            assert np.array_equal(acc2.sum[..., 0] != 0, expect != 0), (ox, oy)
            assert np.allclose(acc2.sum[..., 0], expect, rtol=1e-12, atol=1e-15)
    edge = weight_1d(name, radius, np.array([-radius, radius]))
    assert edge[1] == 0.0  # x = +r is outside the support
    if name == "box":
        assert edge[0] > 0.0  # x = -r is inside
