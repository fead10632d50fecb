"""One study point as an independent job (serial, or on a Dask worker: one Blender state per
worker process). The twin path needs no Blender; the Cycles path imports bpy when it runs."""

from __future__ import annotations

import time

import numpy as np

from ..core.measures.metrics import error_summary
from ..core.runs.request import CYCLES_ROWS
from ..core.study.comparison import native_render, render_once
from ..core.study.sweep import StudyPoint, StudyRecord, alias_energy, parse_row, timed

_REFERENCES: dict = {}  # per process: (identity key) -> image; the disk cache is reference_for's


def study_reference(spec, evaluator) -> np.ndarray:
    """The study's reference: the one reference_for of the add-on (keyed by the scene's content)."""
    from ..core.common.cache import identity_key
    from ..core.render.reference import reference_for, reference_identity

    key = identity_key(reference_identity(spec, evaluator))
    if key not in _REFERENCES:
        _REFERENCES[key] = reference_for(spec, evaluator)[0]
    return _REFERENCES[key]


def point_request(point: StudyPoint, spec):
    """The point's run request (runs.run_request: the one door and identity): its row, scene, spp, seed and mode
    (point.mode, decided when the study was planned: request.row_mode), at the scene's resolution and frame."""
    from ..core.runs.run_request import RunRequest

    cycles = parse_row(point.method)[0] in CYCLES_ROWS
    req = RunRequest.from_options(point.method, spec.source or point.scene, evaluator=point.evaluator, spp=point.spp,
                                  seed=point.seed, mode=None if cycles else point.mode,
                                  resolution=(spec.width, spec.height), frame=spec.frame)
    return req.resolved(spec.width, spec.height, spec.frame)


def run_point(point: StudyPoint) -> StudyRecord:
    """One study point; imports bpy only for the Cycles evaluator (one Blender state per process)."""
    from ..core.scenes.scene_spec import load_scene

    spec = load_scene(point.scene)
    if point.resolution:
        spec.resolution = tuple(point.resolution)
    req = point_request(point, spec)
    t0 = time.perf_counter()
    from .evaluators import open_evaluator

    evaluator, scene = open_evaluator(point.evaluator, spec)
    with evaluator:
        reference = study_reference(spec, evaluator)
        t1 = time.perf_counter()
        repeats = None if point.timed else 0  # an error-only seed: one render, its seconds kept as they are
        if req.kind in CYCLES_ROWS:
            camera = "identity" if req.kind != "cycles_native" else None
            with evaluator.sampling_pattern(req.pattern):
                image, timing = timed(lambda: native_render(evaluator, point.spp, point.seed, camera), repeats=repeats)
        else:
            run = req.render_spec().validate()
            final, timing = timed(lambda: render_once(run, evaluator), repeats=repeats)
            image = final.image
    if scene is not None:
        import bpy

        bpy.data.scenes.remove(scene)
    from ..core.study.sweep import pattern_fields, spectrum_fields

    # What made the point besides its key (its request's identity): a rerun recomputes points whose scene file or
    # stream has changed.
    identity = req.identity()
    return StudyRecord.of(point, timing, **error_summary(image, reference), **spectrum_fields(image, reference),
                          **pattern_fields(point.method, point.spp, point.seed), evaluator=identity["evaluator"],
                          blender=identity["blender"], scene_hash=identity["scene_hash"], stream=identity["stream"],
                          alias_energy=alias_energy(image, reference, spec), setup_seconds=t1 - t0, route=req.route)
