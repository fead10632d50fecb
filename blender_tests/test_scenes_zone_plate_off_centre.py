"""The zone plate's exact box integral (Fresnel integrals, rows reversed to ascending y) on an OFF-CENTRE
plate: the shipped scene is centred, so it is symmetric top to bottom and a twin that forgot to reverse its
rows back would still match it. Here the centre is moved up and right, and the closed form must equal the
pixel means of the twin's own point function f(x, y) (a fine midpoint sum per pixel, an independent rule)."""

from __future__ import annotations

import numpy as np

from addon.core.scenes.scene_spec import load_scene
from addon.core.scenes.twins import TwinEvaluator

OFF_CENTRE = """kind = "zone_plate"
title = "Zone plate, off centre"
resolution = [24, 16]
frame = 1

[camera]
type = "ORTHO"
location = [0.0, 0.0, 5.0]
rotation_deg = [0.0, 0.0, 0.0]
ortho_scale = 4.0

[params]
k = 6.0
centre = [0.7, 0.55]
low = [0.1, 0.2, 0.3]
high = [0.9, 0.8, 1.0]
background = [0.0, 0.0, 0.0]
"""


def test_off_centre_zone_plate_box_integral_equals_pixel_means(tmp_path):
    path = tmp_path / "zone_plate_off_centre.toml"
    path.write_text(OFF_CENTRE)
    spec = load_scene(str(path))
    assert tuple(spec.params["centre"]) == (0.7, 0.55)
    twin = TwinEvaluator(spec)
    exact = twin.box_integral()
    assert exact.shape == (16, 24, 3)
    sub = 32  # a sub x sub midpoint grid in every pixel
    u = (np.arange(sub) + 0.5) / sub
    rows, cols = np.indices((spec.height, spec.width))
    x = cols[..., None, None] + u[None, None, None, :]
    y = rows[..., None, None] + u[None, None, :, None]
    means = twin.values(np.broadcast_to(x, (16, 24, sub, sub)), np.broadcast_to(y, (16, 24, sub, sub))).mean(
        axis=(2, 3))
    assert np.abs(exact - means).max() < 2e-4
    assert np.abs(exact - exact[::-1]).max() > 0.05  # not symmetric top to bottom: the test can see a flip
