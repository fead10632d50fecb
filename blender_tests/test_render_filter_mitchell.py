"""Render: the Mitchell-Netravali filter with free B, C (mitchell:B,C), Catmull-Rom, and bad Mitchell names refused."""

from __future__ import annotations

import numpy as np
import pytest
from audit_settings import AUDIT
from hypothesis import given
from hypothesis import strategies as st

# ---------------------------------------------------------------- filters: Mitchell-Netravali with free B, C

def mitchell_netravali(x: float, b: float, c: float) -> float:
    """Mitchell & Netravali 1988, eq. 8 (support |x| < 2)."""
    x = abs(x)
    if x < 1:
        return ((12 - 9 * b - 6 * c) * x**3 + (-18 + 12 * b + 6 * c) * x**2 + (6 - 2 * b)) / 6
    if x < 2:
        return ((-b - 6 * c) * x**3 + (6 * b + 30 * c) * x**2 + (-12 * b - 48 * c) * x + (8 * b + 24 * c)) / 6
    return 0.0


@AUDIT
@given(b=st.floats(0, 1), c=st.floats(0, 1))
def test_mitchell_netravali_free_b_c(b, c):
    from addon.core.render.filters import check_filter, weight_1d

    name = f"mitchell:{b!r},{c!r}"
    check_filter(name, None)
    x = np.linspace(-2, 2, 41, endpoint=False)
    got = weight_1d(name, 2.0, x)
    want = np.array([mitchell_netravali(v, b, c) for v in x])
    assert np.allclose(got, want, atol=1e-9)  # the kernel integrates to 1 for every B, C: no rescaling


def test_catmull_rom_and_bad_mitchell_names():
    from addon.core.render.filters import FILTERS, check_filter, weight_1d

    x = np.linspace(-2, 2, 17)
    assert "catmull_rom" in FILTERS
    assert np.allclose(weight_1d("catmull_rom", 2.0, x), weight_1d("mitchell:0,0.5", 2.0, x))
    assert weight_1d("catmull_rom", 2.0, np.array([0.0, 1.0]))[1] == pytest.approx(0.0, abs=1e-12)  # interpolates
    for bad in ("mitchell:2,0", "mitchell:0.3", "mitchell:a,b", "sinc"):
        with pytest.raises(ValueError, match=r"filter: "):
            check_filter(bad, None)
