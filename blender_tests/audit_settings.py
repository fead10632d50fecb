"""Hypothesis settings and the seed strategy shared by the research-family audits (samplers, measures, render)."""

from __future__ import annotations

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

AUDIT = settings(max_examples=10, deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(0, 2**32 - 1)
