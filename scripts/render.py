"""Render a scene with our sample positions: DIR/image.exr, DIR/image.png, DIR/run.json.

  ./scripts/lab render --scene checkerboard --method jitter --spp 16 --out out/r1
  blender --background --python scripts/render.py -- --scene checkerboard --spp 16 --out out/r1
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict
from pathlib import Path

import _cli

from addon.core.render import filters
from addon.core.render.render_job import RenderSpec
from addon.core.samplers import decorrelation, registry


def parse_resolution(text: str | None):
    return _cli.parse_resolution(text)


def open_scene(args):
    """The Blender scene (or twin) and the resolution to use."""
    from addon.core.scenes.scene_spec import load_scene

    if args.scene.endswith(".blend"):
        if args.evaluator == "twin":
            raise _cli.UsageError("--evaluator twin needs a scene name, not a .blend")
        check_blend(args.scene)
        import bpy

        from addon.blender.evaluator import quiet_stdout

        try:
            with quiet_stdout():  # Blender prints "Read blend: ..." on stdout; stdout is the JSON's alone
                bpy.ops.wm.open_mainfile(filepath=os.path.abspath(args.scene))
        except RuntimeError as exc:
            reason = " ".join(str(exc).split())[:200]
            raise _cli.UsageError(f"--scene: {args.scene} cannot be opened by Blender ({reason})") from None
        scene = bpy.context.scene
        if scene.camera is None:
            raise _cli.UsageError(f"--scene: {args.scene} has no camera")
        return scene, None
    spec = load_scene(args.scene)
    res = parse_resolution(args.resolution)
    if res:
        spec.resolution = res
    if args.evaluator == "twin":
        return None, spec
    from addon.blender.scene_builder import build_scene

    return build_scene(spec), spec  # the Cycles evaluator of it: make_evaluator (the one factory)


BLEND_MAGIC = (b"BLENDER", b"\x1f\x8b", b"\x28\xb5\x2f\xfd")  # plain, gzip, zstd


def check_blend(path: str) -> None:
    """A .blend at the door: it exists, is readable and starts like a .blend (plain, gzip or zstd)."""
    _cli.in_file(path, (".blend",), "--scene")
    with open(path, "rb") as f:
        head = f.read(8)
    if not head.startswith(BLEND_MAGIC):
        raise _cli.UsageError(f"--scene: {path} is not a .blend file (it does not start with a Blender header)")


def make_evaluator(args, scene, spec):
    from addon.blender.evaluators import open_evaluator

    return open_evaluator(args.evaluator, spec, scene)[0]


REFINEMENT = ("adaptive", "whitted")


def parse_criteria(text: str) -> dict:
    from addon.core.refine.requests import parse_criteria as parse

    return parse(text)


def refinement_spec(args, width: int, height: int):
    """The adaptive or Whitted spec (addon.core.refine.requests), validated before any work."""
    from addon.core.refine.requests import refinement_spec as make

    return make(args.method, width, height, threshold=args.threshold, depth=args.depth, base=args.base,
                initial=args.initial, max_spp=args.max_spp, budget=args.budget, criterion=args.criterion,
                seed=args.seed, filter=args.filter)


DEFAULTS = {"spp": 16, "filter": "box", "seed": 0, "time_samples": 1, "base": "sobol", "criterion": "contrast",
            "budget": 0, "initial": 2, "max_spp": 64, "depth": 2}
ROW_DESTS = ("spp", "mode", "filter", "radius", "seed", "time_samples", "param", "base", "criterion", "budget",
             "initial", "max_spp", "depth", "threshold")


def at_the_door(args) -> None:
    """The run request's door (addon.core.runs.request.check_options): an option the row does not use is refused,
    naming it; then the row's defaults fill what was not given and its mode is the one rule's (resolve_mode)."""
    from addon.core.runs.request import check_options, points_row, resolve_mode, row_kind
    from addon.core.samplers.decorrelation import is_points

    if is_points(args.method):
        args.method = points_row(args.method.partition(":")[2])
    check_options(args.method, {k: getattr(args, k) for k in ROW_DESTS})
    if not args.scene.endswith(".blend"):
        from addon.core.runs.request import check_domain

        if check_domain(args.method, args.scene, args.domain) == "disc":  # --domain disc: a scene with a thin lens
            from addon.blender.evaluators import require

            require(args.evaluator, {"lens"}, f"scene {args.scene} (a thin lens)")
    for key, value in DEFAULTS.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    kind = row_kind(args.method)
    if kind in ("method", "points"):
        args.mode = resolve_mode(args.method, args.mode)  # the one mode rule (a point file: shift)
    if kind == "points":
        from addon.core.runs.request import point_count

        args.spp = point_count(args.method)  # main() refuses an --spp given that is not this count


def main(args) -> int:
    from addon.core.render.render_job import MAX_FRAME, checkpoint_seconds
    from addon.core.render.run_folder import claim_folder

    checkpoint_seconds()  # a bad SAMPLING_LAB_CHECKPOINT_SECONDS is refused before any file is touched
    spp_given = args.spp
    at_the_door(args)
    from addon.core.samplers.decorrelation import is_points

    if is_points(args.method):
        if spp_given is not None and spp_given != args.spp:
            raise _cli.UsageError(f"--spp: {args.method} holds {args.spp} points; spp is that count, got {spp_given}")
    elif args.method not in REFINEMENT:
        registry.method(args.method)
    else:
        _cli.named("--base", registry.method, args.base)
    res = parse_resolution(args.resolution)
    if args.scene.endswith(".blend") and args.evaluator == "twin":
        raise _cli.UsageError("--evaluator twin needs a scene name, not a .blend")
    if args.frame is not None:
        _cli.check_int(args.frame, "--frame", -MAX_FRAME, MAX_FRAME)
    if args.method not in REFINEMENT:  # everything but the resolution checked before any file is touched
        w, h = res or (1, 1)
        RenderSpec(scene=args.scene, method=args.method, spp=args.spp, mode=args.mode, filter=args.filter,
                   radius=args.radius, seed=args.seed, width=w, height=h, frame=args.frame or 1,
                   time_samples=args.time_samples, params=_cli.parse_params(args.param)).validate()
    else:
        _cli.check_float(1.0 if args.threshold is None else args.threshold, "--threshold", 0.0, 1e6)
        if args.method == "adaptive":
            parse_criteria(args.criterion)
    if args.scene.endswith(".blend"):
        check_blend(args.scene)
    elif args.evaluator == "twin" or args.method not in REFINEMENT:
        from addon.core.scenes.scene_spec import load_scene

        load_scene(args.scene)  # the scene file is checked before Blender starts
    with claim_folder(args.out) as out:  # a refused run leaves no --out folder and no lock file
        return render_into(args, out, res)


def render_into(args, out: Path, res) -> int:
    from addon.core.render.run_folder import check_not_another_run, render_run, write_run

    scene, spec = open_scene(args)
    if scene is not None:
        from addon.blender.evaluator import effective_resolution

        if res:
            scene.render.resolution_x, scene.render.resolution_y = res
            scene.render.resolution_percentage = 100
        width, height = effective_resolution(scene)
    else:
        width, height = spec.width, spec.height
    frame = args.frame if args.frame is not None else (spec.frame if spec else 1)
    if args.threshold is None:
        args.threshold = 0.1 if args.method == "whitted" else 1.0
    if args.method in REFINEMENT:
        rspec = refinement_spec(args, width, height)
        t0 = time.perf_counter()
        args.frame = frame
        (out / "run.json").unlink(missing_ok=True)
        with make_evaluator(args, scene, spec) as evaluator:
            from addon.core.render.render_job import evaluator_identity
            from addon.core.samplers.registry import stream_of
            from addon.core.scenes.scene_spec import content_hash

            identity = {"spec": dict(asdict(rspec), method=args.method, width=width, height=height, frame=frame),
                        "scene": args.scene, "scene_hash": content_hash(args.scene),
                        "stream": stream_of(args.method), **evaluator_identity(evaluator)}
            check_not_another_run(out, identity)
            from addon.core.refine.requests import run_refinement

            result = run_refinement(args.method, rspec, evaluator, width, height, args.frame, out)
        record = {"method": args.method, "scene": args.scene, "stats": result["stats"],
                  "seconds": time.perf_counter() - t0}
        write_run(out, result["image"], identity, record)
        if not args.quiet:
            print(json.dumps({"out": str(out), "stats": result["stats"]}, default=str))
        return 0
    run = RenderSpec(scene=args.scene, method=args.method, spp=args.spp, mode=args.mode, filter=args.filter,
                     radius=args.radius, seed=args.seed, width=width, height=height, frame=frame,
                     time_samples=args.time_samples, params=_cli.parse_params(args.param)).validate()
    with make_evaluator(args, scene, spec) as evaluator:
        job = render_run(run, evaluator, out, resume=args.resume, restart_hint="rerun without --resume to start over",
                         continue_hint="rerun with --resume to continue")
        with _cli.progress_bar(run.spp, "render", "pass", quiet=args.quiet) as bar:
            for state in job:
                if not state.done:
                    bar.update(state.passes_done - bar.n)
                    bar.set_postfix_str(f"{state.samples_per_s / 1e6:.2f} Msamples/s", refresh=False)
    if not args.quiet:
        print(json.dumps({"out": str(out), "samples": state.stats["samples"], "timing_s": state.timing}))
    return 0


def build_parser():
    p = _cli.parser(__doc__)
    p.add_argument("--scene", required=True, help="scene name from scenes/ or a .blend file")
    p.add_argument("--method", default="jitter",
                   help=f"one of: {', '.join(registry.METHODS)}, adaptive / whitted, or points:FILE (.npy/.csv)")
    p.add_argument("--base", default=None, help="adaptive: the base pattern (a registry name)")
    p.add_argument("--criterion", default=None,
                   help="adaptive: comma-separated criteria with optional weights, e.g. contrast,object_id:2")
    p.add_argument("--budget", type=int, default=None, help="adaptive: total samples (0: a quarter of max-spp)")
    p.add_argument("--initial", type=int, default=None, help="adaptive: phase-1 samples per pixel (1-5)")
    p.add_argument("--max-spp", type=int, default=None, help="adaptive: per-pixel cap")
    p.add_argument("--depth", type=int, default=None, help="whitted: maximum subdivision depth (0-8)")
    p.add_argument("--threshold", type=float, default=None,
                   help="adaptive: score threshold (default 1); whitted: value difference (default 0.1)")
    p.add_argument("--spp", type=int, default=None, help="samples per pixel (default 16; points:FILE: its count)")
    p.add_argument("--mode", default=None, choices=decorrelation.MODES,
                   help="decorrelation mode (default: the method's own, else shift)")
    p.add_argument("--filter", default=None, type=filters.filter_name,
                   help=f"{', '.join(filters.FILTERS)} or mitchell:B,C (default box)")
    p.add_argument("--radius", type=float, default=None, help="filter radius in pixels")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--resolution", default=None, help="WxH")
    p.add_argument("--frame", type=int, default=None)
    p.add_argument("--time-samples", type=int, default=None)
    p.add_argument("--param", action="append", help="method parameter key=value (repeatable)")
    p.add_argument("--domain", default=None, choices=("square", "disc"),
                   help="disc: the lens positions of a scene with a thin lens (defocus; implied there), one a pass")
    p.add_argument("--evaluator", default="cycles", choices=("cycles", "twin"))
    p.add_argument("--out", required=True)
    p.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
    p.add_argument("--quiet", action="store_true")
    return p


if __name__ == "__main__":
    _cli.run(main, build_parser())
