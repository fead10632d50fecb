"""Cycles' own sampling patterns (scene.cycles.sampling_pattern) as rows of the study.

The enum is dynamic: Cycles lists Automatic, Classic (TABULATED_SOBOL) and Blue-Noise, and its debug
patterns (SOBOL_BURLEY, BLUE_NOISE_FIRST, BLUE_NOISE_ROUND, ...) only while the preferences have
experimental.use_cycles_debug and view.show_developer_ui. Both are switched on only around a render
that asks for a debug pattern, and restored afterwards with the scene's own pattern.
"""

from __future__ import annotations

import contextlib

import bpy


@contextlib.contextmanager
def _debug_preferences(on: bool):
    prefs = bpy.context.preferences
    saved = (prefs.experimental.use_cycles_debug, prefs.view.show_developer_ui)
    try:
        if on:
            prefs.experimental.use_cycles_debug = True
            prefs.view.show_developer_ui = True
        yield
    finally:
        prefs.experimental.use_cycles_debug, prefs.view.show_developer_ui = saved


def sampling_patterns(debug: bool = True) -> list[str]:
    """Every sampling pattern the running Cycles offers (debug ones too where debug=True), in its order."""
    from cycles.properties import enum_sampling_pattern  # Blender's own Cycles add-on

    with _debug_preferences(debug):
        return [item[0] for item in enum_sampling_pattern(bpy.context.scene.cycles, bpy.context)]


@contextlib.contextmanager
def sampling_pattern(scene, pattern: str | None):
    """scene.cycles.sampling_pattern = pattern for the duration (None: the scene's own)."""
    if pattern is None:
        yield
        return
    allowed = sampling_patterns()
    if pattern not in allowed:
        raise ValueError(f"methods: cycles_native:{pattern} is not a sampling pattern of Blender "
                         f"{bpy.app.version_string}; allowed: {', '.join(allowed)}")
    debug = pattern not in sampling_patterns(debug=False)
    with _debug_preferences(debug):
        saved = scene.cycles.sampling_pattern
        scene.cycles.sampling_pattern = pattern
        try:
            yield
        finally:
            scene.cycles.sampling_pattern = saved
