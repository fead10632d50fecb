"""Render a scene with our sample positions: DIR/image.exr, DIR/image.png, DIR/run.json.

  ./scripts/lab render --scene checkerboard --method jitter --spp 16 --out out/r1
  blender --background --python scripts/render.py -- --scene checkerboard --spp 16 --out out/r1
"""

from __future__ import annotations

import json

import _cli

from addon.core.render import filters
from addon.core.samplers import decorrelation, registry


def request_of(args):
    """The run request of the parsed options (addon.core.runs.run_request: the one constructor and its door)."""
    from addon.core.runs.run_request import OPTIONS, RunRequest

    options = {k: getattr(args, k) for k in OPTIONS if k != "resolution"}
    options["param"] = _cli.parse_params(args.param) if args.param else None
    return RunRequest.from_options(args.method, args.scene, evaluator=args.evaluator,
                                   resolution=_cli.parse_resolution(args.resolution), **options)


def main(args) -> int:
    from addon.core.render.render_job import checkpoint_seconds
    from addon.core.render.run_folder import claim_folder
    from addon.core.runs.run_request import check_scene

    checkpoint_seconds()  # a bad SAMPLING_LAB_CHECKPOINT_SECONDS is refused before any file is touched
    req = request_of(args)
    check_scene(req.scene, req.evaluator)  # the scene file is checked before Blender starts
    with claim_folder(args.out) as out:  # a refused run leaves no --out folder and no lock file
        from addon.blender.runs import run_request

        with _cli.progress_bar(req.spp or 0, "render", "pass", quiet=args.quiet or req.spp is None) as bar:
            def progress(state):
                bar.update(state.passes_done - bar.n)
                bar.set_postfix_str(f"{state.samples_per_s / 1e6:.2f} Msamples/s", refresh=False)

            done = run_request(req, out, resume=args.resume, progress=progress)
    if not args.quiet:
        print(json.dumps(done, default=str))
    return 0


def build_parser():
    p = _cli.parser(__doc__)
    p.add_argument("--scene", required=True, help="scene name from scenes/ or a .blend file")
    p.add_argument("--method", default="jitter",
                   help=f"one of: {', '.join(registry.METHODS)}, adaptive / whitted, points:FILE (.npy/.csv), "
                        "cycles_native[:PATTERN] or cycles_identity[:PATTERN] (Cycles' own sampler)")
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
                   help="where the lens positions lie: disc (a scene with a thin lens, e.g. defocus); default: the "
                        "scene's own")
    p.add_argument("--evaluator", default="cycles", choices=("cycles", "twin"))
    p.add_argument("--out", required=True)
    p.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
    p.add_argument("--quiet", action="store_true")
    return p


if __name__ == "__main__":
    _cli.run(main, build_parser())
