"""Render several methods x spp of one scene, build the comparison board, export it.

  .venv/bin/python scripts/compare.py --scene checkerboard --methods jitter,halton,poisson \\
      --spp 1,16,256 --out out/cmp          # DIR/board.png, DIR/board.blend, DIR/<method>_<spp>/
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

import _cli


def progress(state) -> None:
    sys.stderr.write(f"\r  pass {state['pass']}/{state['passes']}  ETA {state['eta_s']:.1f} s   ")
    sys.stderr.flush()


def scene_key(spec) -> str:
    from addon.core.scene_spec import scenes_dir

    path = scenes_dir() / f"{spec.name}.toml"
    source = path.read_bytes() if path.is_file() else b""
    return hashlib.sha256(source + repr(spec.resolution).encode()).hexdigest()


def make_reference(spec, evaluator_kind, evaluator, out, reference_spp):
    from addon.core.comparison import write_reference
    from addon.core.render_job import RenderSpec, finish, run_render

    if evaluator_kind == "twin":
        exact = evaluator.box_integral()
        if exact is not None:
            how = {"kind": "exact_box_integral"}
            write_reference(out, exact, how)
            return exact
        run = RenderSpec(scene=spec.name, method="jitter", spp=4096, mode="shift", seed=12345, width=spec.width,
                         height=spec.height)
        image = finish(run_render(run, evaluator))["image"]
        write_reference(out, image, {"kind": "twin_jitter_4096"})
        return image
    from addon.blender.reference import native_reference

    image, how = native_reference(evaluator, scene_key(spec), reference_spp)
    write_reference(out, image, how)
    return image


def run(args, pairs=None):
    """Shared by compare.py and demo.py: renders, reference, board, export. Several scenes
    (--scene a,b) make a board whose rows are the scenes, at one spp."""
    scenes = [s for s in args.scene.split(",") if s]
    if len(scenes) > 1:
        return run_scenes(args, scenes)
    return run_scene(args, pairs)


def run_scenes(args, scenes):
    from addon.core.comparison import write_scenes_layout

    spps = _cli.parse_int_list(args.spp, "--spp")
    if len(spps) != 1:
        raise _cli.UsageError("--spp: with several scenes the rows are scenes; give one spp value")
    out = Path(args.out)
    records, no_board = [], args.no_board
    args.no_board = True
    for scene in scenes:
        sub = argparse.Namespace(**dict(vars(args), scene=scene, out=str(out / scene)))
        records += run_scene(sub)
    args.no_board = no_board
    write_scenes_layout(out, scenes, [m for m in args.methods.split(",") if m], spps[0])
    export(args, out)
    return records


def export(args, out: Path) -> None:
    if args.no_board:
        return
    from addon.blender.board import build_board, export_board

    board, _, _ = build_board(out, magnify=args.magnify)
    export_board(board, out / "board.png", out / "board.blend")
    print(f"==> wrote {out / 'board.png'} and {out / 'board.blend'}")


def run_scene(args, pairs=None):
    from addon.core.comparison import run_comparison
    from addon.core.scene_spec import load_scene

    spec = load_scene(args.scene)
    if args.resolution:
        from render import parse_resolution

        spec.resolution = parse_resolution(args.resolution)
    methods = [m for m in args.methods.split(",") if m]
    spps = _cli.parse_int_list(args.spp, "--spp")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.evaluator == "twin":
        from addon.core.twins import TwinEvaluator

        evaluator = TwinEvaluator(spec)
        scene = None
    else:
        from addon.blender.evaluator import CyclesEvaluator
        from addon.blender.scene_builder import build_scene

        scene = build_scene(spec)
        evaluator = CyclesEvaluator(scene)
    from addon.core.comparison import check_plan

    check_plan(methods if pairs is None else sorted({m for m, _ in pairs}),
               spps if pairs is None else sorted({k for _, k in pairs}))
    records = []
    with evaluator:
        reference = make_reference(spec, args.evaluator, evaluator, out, args.reference_spp)
        for record in run_comparison(spec.name, methods, spps, out, evaluator, reference, mode=args.mode,
                                     filter_name=args.filter, seed=args.seed, width=spec.width, height=spec.height,
                                     pairs=pairs, progress=None if args.quiet else progress):
            records.append(record)
            if not args.quiet:
                e = record["errors"]
                sys.stderr.write(f"\r  {record['spec']['method']:>15} {record['spec']['spp']:>5} spp  "
                                 f"RMSE {e['rmse']:.4f}  dE {e['delta_e_mean']:.2f}  "
                                 f"{record['timing_s']['total']:.2f} s\n")
    export(args, out)
    return records


def add_arguments(p, methods="jitter,halton,poisson", spp="1,16", scene="checkerboard"):
    from addon.core import decorrelation, filters

    p.add_argument("--scene", default=scene, help="a scene, or several (a,b,c) for a board with scenes as rows")
    p.add_argument("--methods", default=methods, help="comma-separated registry names")
    p.add_argument("--spp", default=spp, help="comma-separated sample counts")
    p.add_argument("--mode", default="shift", choices=decorrelation.MODES)
    p.add_argument("--filter", default="box", choices=list(filters.FILTERS))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--resolution", default=None, help="WxH")
    p.add_argument("--evaluator", default="cycles", choices=("cycles", "twin"))
    p.add_argument("--reference-spp", type=int, default=4096)
    p.add_argument("--magnify", type=int, default=None, help="board magnification (default: fit 1920x1080)")
    p.add_argument("--no-board", action="store_true")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--out", required=True)


def main(args) -> int:
    run(args)
    return 0


if __name__ == "__main__":
    parser = _cli.parser("Compare sampling methods on one scene and build the board.", prog="compare.py")
    add_arguments(parser)
    _cli.run(main, parser)
