"""One study point as an independent job (serial, or on a Dask worker: one Blender state per
worker process). The twin path needs no Blender; the Cycles path imports bpy when it runs."""

from __future__ import annotations

import time

import numpy as np

from ..core.measures.metrics import error_summary
from ..core.runs.request import CYCLES_ROWS, route
from ..core.study.comparison import native_render, render_once
from ..core.study.sweep import StudyPoint, StudyRecord, alias_energy, parse_row, point_stream, timed

_REFERENCES: dict = {}  # per process: (identity key) -> image; the disk cache is reference_for's


def study_reference(spec, evaluator) -> np.ndarray:
    """The study's reference: the one reference_for of the add-on (keyed by the scene's content)."""
    from ..core.common.cache import identity_key
    from ..core.render.reference import reference_for, reference_identity

    key = identity_key(reference_identity(spec, evaluator))
    if key not in _REFERENCES:
        _REFERENCES[key] = reference_for(spec, evaluator)[0]
    return _REFERENCES[key]


def run_point(point: StudyPoint) -> StudyRecord:
    """One study point; imports bpy only for the Cycles evaluator (one Blender state per process)."""
    from ..core.render.render_job import RenderSpec
    from ..core.scenes.scene_spec import load_scene

    spec = load_scene(point.scene)
    if point.resolution:
        spec.resolution = tuple(point.resolution)
    t0 = time.perf_counter()
    from .evaluators import open_evaluator

    evaluator, scene = open_evaluator(point.evaluator, spec)
    with evaluator:
        reference = study_reference(spec, evaluator)
        t1 = time.perf_counter()
        base, _, pattern = parse_row(point.method)  # method@mode, cycles_native[:PATTERN], cycles_identity[:PATTERN]
        repeats = None if point.timed else 0  # an error-only seed: one render, its seconds kept as they are
        if base in CYCLES_ROWS:
            camera = "identity" if base != "cycles_native" else None
            with evaluator.sampling_pattern(pattern):
                image, timing = timed(lambda: native_render(evaluator, point.spp, point.seed, camera), repeats=repeats)
        else:
            # point.mode is the mode it renders in (request.row_mode, decided when the study was planned)
            run = RenderSpec(scene=spec.source or point.scene, method=base, spp=point.spp, mode=point.mode,
                             seed=point.seed, width=spec.width, height=spec.height, frame=spec.frame)
            final, timing = timed(lambda: render_once(run, evaluator), repeats=repeats)
            image = final.image
    if scene is not None:
        import bpy

        bpy.data.scenes.remove(scene)
    from ..core.render.render_job import evaluator_identity
    from ..core.scenes.scene_spec import content_hash
    from ..core.study.sweep import pattern_fields, spectrum_fields

    # What made the point besides its key: a rerun recomputes points whose scene file or stream has changed.
    return StudyRecord.of(point, timing, **error_summary(image, reference), **spectrum_fields(image, reference),
                          **pattern_fields(point.method, point.spp, point.seed), **evaluator_identity(evaluator),
                          scene_hash=content_hash(spec.source or point.scene), stream=point_stream(point.method),
                          alias_energy=alias_energy(image, reference, spec), setup_seconds=t1 - t0,
                          route=route(base, point.mode, point.spp, point.evaluator))
