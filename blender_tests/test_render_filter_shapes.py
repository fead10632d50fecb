"""Each reconstruction filter's shape against its closed form, written here from the published definition
(not from addon/core/render/filters.py): weight_1d(name, r, x) must equal h(x) / integral of h over [-r, r]
at points across the support, at the default radius and at another one. A shape with the wrong width (a
Gaussian sigma of r/2 instead of r/3, a Lanczos of 2 lobes, a Blackman-Harris with a wrong term) fails here
even though it still integrates to one and keeps constants (test_render_evaluator.py checks those)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from addon.core.render.filters import FILTERS, weight_1d


def tent(x, r):  # the triangle of half-width r
    return max(0.0, 1.0 - abs(x) / r)


def gaussian(x, r):  # PBRT's truncated Gaussian: sigma = r / 3, shifted to reach 0 at the support's edge
    sigma = r / 3.0
    return max(0.0, math.exp(-x * x / (2 * sigma * sigma)) - math.exp(-r * r / (2 * sigma * sigma)))


def lanczos(x, r, a=3):  # sinc(x) sinc(x / a), a = 3 lobes, stretched from [-a, a] to [-r, r]
    def sinc(u):
        return 1.0 if u == 0 else math.sin(math.pi * u) / (math.pi * u)

    t = x * a / r
    return sinc(t) * sinc(t / a) if abs(t) < a else 0.0


def blackman_harris(x, r):  # Harris (1978), the 4-term 92 dB window over the support [-r, r]
    n = (x + r) / (2 * r)
    return (0.35875 - 0.48829 * math.cos(2 * math.pi * n) + 0.14128 * math.cos(4 * math.pi * n)
            - 0.01168 * math.cos(6 * math.pi * n))


CLOSED_FORMS = {"tent": tent, "gaussian": gaussian, "lanczos": lanczos, "blackman_harris": blackman_harris}


@pytest.mark.parametrize("name", sorted(CLOSED_FORMS))
def test_filter_shape_is_its_closed_form(name):
    h = CLOSED_FORMS[name]
    for r in (FILTERS[name].default_radius, 2.5):
        norm, _ = quad(h, -r, r, args=(r,), points=[0.0], limit=200)
        xs = np.linspace(-r, r, 97, endpoint=False)  # the support is half-open: -r counts, +r does not
        want = np.array([h(float(x), r) for x in xs]) / norm
        got = weight_1d(name, r, xs)
        assert np.allclose(got, want, rtol=1e-9, atol=1e-12), (name, r, float(np.abs(got - want).max()))
        assert weight_1d(name, r, np.array([r, r + 0.1, -r - 0.1])).tolist() == [0.0, 0.0, 0.0]
