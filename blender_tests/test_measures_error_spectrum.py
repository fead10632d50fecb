"""Measures: the error spectrum (white for random, blue for zsobol), and its bad input refused."""

import numpy as np
import pytest

from addon.core.measures.analysis import error_spectrum


# -- error spectrum ---------------------------------------------------------------------------------
def test_error_spectrum_white_and_blue_and_bad_input():
    rng = np.random.default_rng(0)
    white = error_spectrum(rng.normal(size=(128, 128)))
    assert abs(white["blueness"] - 1) < 0.05 and abs(white["white_low_fraction"] - np.pi * 0.25**2) < 0.01
    flat = np.array(white["radial_power"])
    assert abs(flat[4:32].mean() - 1) < 0.1 and abs(flat[32:].mean() - 1) < 0.1  # flat at the variance
    noise = rng.normal(size=(128, 128))
    blue = noise - 0.25 * (np.roll(noise, 1, 0) + np.roll(noise, -1, 0) + np.roll(noise, 1, 1) + np.roll(noise, -1, 1))
    assert error_spectrum(blue)["blueness"] < 0.5
    with pytest.raises(ValueError, match="error: expected"):
        error_spectrum(np.zeros(5))
    with pytest.raises(ValueError, match="low: a frequency"):
        error_spectrum(np.zeros((4, 4)), low=0.9)


SMOOTH_ZONE_PLATE = """kind = "zone_plate"
title = "Zone plate below Nyquist"
resolution = [64, 64]
frame = 1
[camera]
type = "ORTHO"
location = [0.0, 0.0, 5.0]
rotation_deg = [0.0, 0.0, 0.0]
ortho_scale = 4.0
[params]
k = 6.0
centre = [0.0, 0.0]
low = [0.0, 0.0, 0.0]
high = [1.0, 1.0, 1.0]
background = [0.0, 0.0, 0.0]
"""


def twin_errors(scene_file, method, mode, spp, seeds):
    from addon.core.render.render_job import RenderSpec, finish, run_render
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene(str(scene_file))
    with TwinEvaluator(spec) as ev:
        ref = ev.box_integral()
        return [finish(run_render(RenderSpec(scene=str(scene_file), method=method, spp=spp, mode=mode, seed=s,
                                             width=spec.width, height=spec.height), ev)).image - ref for s in seeds]


def test_random_error_is_white_and_zsobol_error_is_blue(tmp_path):
    """Through the twin evaluator (the render job's --evaluator twin path) on a zone plate whose rings stay
    below Nyquist, so that neighbouring pixels integrate similar functions (Ahmed & Wonka's setting)."""
    scene = tmp_path / "smooth_zone_plate.toml"
    scene.write_text(SMOOTH_ZONE_PLATE)
    spp = 16
    random = [error_spectrum(e)["blueness"] for e in twin_errors(scene, "random", "shift", spp, range(3))]
    assert all(0.85 < b < 1.15 for b in random), random
    sobol = twin_errors(scene, "sobol", "shift", spp, range(3))
    zsobol = twin_errors(scene, "sobol_owen", "zsobol", spp, range(3))
    for s, z in zip(sobol, zsobol):
        low_s, low_z = error_spectrum(s), error_spectrum(z)
        assert low_z["blueness"] < 0.7 < 0.85 < low_s["blueness"]
        white = low_s["white_low_fraction"]
        energy_s = low_s["low_fraction"] * np.mean(s.mean(axis=2) ** 2)
        energy_z = low_z["low_fraction"] * np.mean(z.mean(axis=2) ** 2)
        assert energy_z < energy_s and white == low_z["white_low_fraction"]
    # Ahmed & Wonka: the same RMSE as the base sampler (Owen-scrambled Sobol' per pixel), only bluer
    base = twin_errors(scene, "sobol_owen", "independent", spp, range(3))
    rmse = [float(np.sqrt(np.mean(np.square(e)))) for e in base + zsobol]
    assert max(rmse[3:]) < 1.5 * min(rmse[:3]) and min(rmse[3:]) > min(rmse[:3]) / 1.5
