"""Running a run request (addon.core.runs.run_request.RunRequest) into a run folder: the scene opened (a .blend, or
a scene file built for Cycles, or its twin), the evaluator from the one factory (evaluators.py), the render or the
refinement, image.exr / image.png / run.json. scripts/render.py parses and prints; the UI renders its own scene
through the same request (operators.py). bpy is imported only for a .blend or the Cycles evaluator."""

from __future__ import annotations

import os
import time
from pathlib import Path


def open_scene(req):
    """(the Blender scene or None, the SceneSpec or None) of a request: a .blend opened (Blender's 'Read blend:'
    line kept off stdout), a scene file built for Cycles, or only its spec for the twin."""
    from ..core.runs.run_request import check_scene

    spec = check_scene(req.scene, req.evaluator)
    if spec is None:
        import bpy

        from .evaluator import quiet_stdout

        try:
            with quiet_stdout():  # stdout is the JSON's alone
                bpy.ops.wm.open_mainfile(filepath=os.path.abspath(req.scene))
        except RuntimeError as exc:
            reason = " ".join(str(exc).split())[:200]
            raise ValueError(f"scene: {req.scene} cannot be opened by Blender ({reason})") from None
        scene = bpy.context.scene
        if scene.camera is None:
            raise ValueError(f"scene: {req.scene} has no camera")
        if req.resolution:
            scene.render.resolution_x, scene.render.resolution_y = req.resolution
            scene.render.resolution_percentage = 100
        return scene, None
    if req.resolution:
        spec.resolution = req.resolution
    if req.evaluator == "twin":
        return None, spec
    from .scene_builder import build_scene

    return build_scene(spec), spec


def opened(req):
    """(the request at the opened scene's resolution and frame, its evaluator, the Blender scene or None)."""
    from .evaluators import open_evaluator

    scene, spec = open_scene(req)
    if scene is not None:
        from .evaluator import effective_resolution

        width, height = effective_resolution(scene)
    else:
        width, height = spec.width, spec.height
    frame = req.frame if req.frame is not None else (spec.frame if spec else 1)
    evaluator, _ = open_evaluator(req.evaluator, spec, scene)
    return req.resolved(width, height, frame), evaluator, scene


def run_request(req, out: Path, *, resume: bool = False, progress=None) -> dict:
    """Render the request into out (its lock held by the caller): what the CLI prints ({'out', 'samples',
    'timing_s'} or, for adaptive / Whitted, {'out', 'stats'}). progress(state) after each pass of a render."""
    from ..core.render.run_folder import check_not_another_run, render_run, write_run

    req, evaluator, _ = opened(req)
    width, height = req.resolution
    if req.kind in ("adaptive", "whitted"):
        rspec = req.refinement_spec(width, height)
        t0 = time.perf_counter()
        with evaluator:
            identity = req.identity()
            check_not_another_run(out, identity)
            (out / "run.json").unlink(missing_ok=True)
            from ..core.refine.requests import run_refinement

            result = run_refinement(req.method, rspec, evaluator, width, height, req.frame, out)
        record = {"method": req.method, "scene": req.scene, "stats": result["stats"], "route": req.route,
                  "seconds": time.perf_counter() - t0}
        write_run(out, result["image"], identity, record)
        return {"out": str(out), "stats": result["stats"]}
    if req.kind in ("cycles_native", "cycles_identity"):  # Cycles' own sampler (BOX), its own camera or ours
        from ..core.study.comparison import native_render

        with evaluator, evaluator.sampling_pattern(req.pattern):
            identity = req.identity()
            check_not_another_run(out, identity)
            image, timing = native_render(evaluator, req.spp, req.seed,
                                          "identity" if req.kind == "cycles_identity" else None)
        samples = width * height * req.spp
        write_run(out, image, identity, {"method": req.row, "scene": req.scene, "route": req.route,
                                         "stats": {"samples": samples}}, timing)
        return {"out": str(out), "samples": samples, "timing_s": timing}
    spec = req.render_spec(width, height, req.frame).validate()
    with evaluator:
        job = render_run(spec, evaluator, out, resume=resume, identity=req.identity(),
                         restart_hint="rerun without --resume to start over",
                         continue_hint="rerun with --resume to continue")
        for state in job:
            if not state.done and progress is not None:
                progress(state)
    return {"out": str(out), "samples": state.stats["samples"], "timing_s": state.timing}


METHOD_MODE = "method"  # the Decorrelation setting "the method's own" (properties.py): no mode asked


def ui_request(s, scene: str, *, resolution, frame: int, time_samples: int, params: dict | None, filter_name: str):
    """Render with Pattern's run request: the panel's settings s (method, spp, mode, seed, filter radius) and what
    the operator reads from the scene (its resolution, frame, time samples, the method's parameters and the filter
    the settings name), through the one constructor the CLI uses."""
    from ..core.runs.run_request import RunRequest

    return RunRequest.from_options(s.method, scene, evaluator="cycles", spp=s.spp,
                                   mode=None if s.mode == METHOD_MODE else s.mode, filter=filter_name,
                                   radius=s.filter_radius or None, seed=s.seed, time_samples=time_samples,
                                   param=params or None, frame=frame, resolution=resolution)


def reference_image(scene: str, evaluator: str, spp: int, resolution=None):
    """(image, how) of a scene's one reference (core reference_for) through the factory's evaluator."""
    from ..core.common.options import check_int
    from ..core.render.reference import reference_for
    from ..core.render.render_job import MAX_SPP
    from ..core.scenes.scene_spec import load_scene
    from .evaluators import open_evaluator

    spec = load_scene(scene)
    if resolution:
        spec.resolution = resolution
    check_int(spp, "--spp", 1, MAX_SPP)
    ev, _ = open_evaluator(evaluator, spec)
    with ev:
        return reference_for(spec, ev, spp=spp)
