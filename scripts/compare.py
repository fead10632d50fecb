"""Render several methods x spp of one scene, build the comparison board, export it.

  ./scripts/lab compare --scene checkerboard --methods jitter,halton,poisson \\
      --spp 1,16,256 --out out/cmp          # DIR/board.png, DIR/board.blend, DIR/<method>_<spp>/

Each result's seconds are the method's: its first render (which makes the image) is a discarded
warm-up, then the median of 3 renders (SAMPLING_LAB_TIME_REPEATS) split into generation / render /
accumulate, printed, in run.json's timing_s, in board_layout.json and on the board.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import _cli

MAX_MAGNIFY = 32
MAX_BOARD_SIDE = 16384


def _bar(total: int, quiet: bool, scene: str = ""):
    """The scripts' one progress bar (tqdm, ETA), over every pass of every render, naming the scene."""
    return _cli.progress_bar(total, f"  {scene}: renders" if scene else "  renders", "pass", quiet=quiet)


def make_reference(spec, evaluator, out, reference_spp):
    """The one reference_for of the add-on, written into the results folder."""
    from addon.core.render.reference import reference_for
    from addon.core.study.comparison import write_reference

    image, how = reference_for(spec, evaluator, spp=reference_spp)
    write_reference(out, image, how)
    return image


def check_args(args, pairs=None) -> list[str]:
    """Every argument checked before any work: one line naming the bad one."""
    from addon.core.render.render_job import MAX_SPP, RenderSpec
    from addon.core.samplers.registry import check_seed
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.study.comparison import check_plan, native_pattern
    from addon.core.study.sweep import time_repeats

    scenes = _cli.parse_list(args.scene, "--scene")
    methods = _cli.parse_list(args.methods, "--methods")
    spps = _cli.parse_int_list(args.spp, "--spp")
    if len(scenes) > 1 and len(spps) != 1:
        raise _cli.UsageError("--spp: with several scenes the rows are scenes; give one spp value")
    check_plan(methods if pairs is None else sorted({m for m, _ in pairs}),
               spps if pairs is None else sorted({k for _, k in pairs}))
    native = [m for m in (methods if pairs is None else [m for m, _ in pairs]) if native_pattern(m)[0]]
    if native:  # refused before the reference is made: nothing is written
        from addon.blender.evaluators import require

        _cli.named("--methods", require, args.evaluator, {"native"}, f"the column {native[0]}")
    _cli.check_int(args.reference_spp, "--reference-spp", 1, MAX_SPP)
    check_seed(args.seed)
    time_repeats()  # SAMPLING_LAB_TIME_REPEATS, checked before any render
    res = _cli.parse_resolution(args.resolution)
    for name in scenes:
        spec = load_scene(name)
        w, h = res or spec.resolution
        probe = next((m for m in methods if not native_pattern(m)[0]), "random")  # cycles_native: any spp
        RenderSpec(scene=name, method=probe, spp=max(spps), width=w, height=h).validate()
        if args.magnify is not None:
            _cli.check_int(args.magnify, "--magnify", 1, MAX_MAGNIFY)
            side = max(w, h) * args.magnify
            if side > MAX_BOARD_SIDE:
                raise _cli.UsageError(f"--magnify: {args.magnify}x makes {w}x{h} tiles {side} px wide; "
                                      f"the limit is {MAX_BOARD_SIDE} px")
    return scenes


def parse_pairs(text: str | None) -> list[tuple[str, int]] | None:
    """--pairs 'regular:1,jitter:256': exactly these (method, spp) results, in reading order."""
    if not text:
        return None
    pairs = []
    for item in _cli.parse_list(text, "--pairs"):
        method, _, spp = item.partition(":")
        if not method or not spp.strip().isdigit():
            raise _cli.UsageError(f"--pairs expects METHOD:SPP items like regular:1,jitter:256, got {item!r}")
        pairs.append((method, int(spp)))
    return pairs


def run(args, pairs=None):
    """Renders, reference, board, export. Several scenes (--scene a,b) make a board whose rows are
    the scenes, at one spp; --pairs gives exactly these (method, spp) results in reading order."""
    from addon.core.render.run_folder import claim_folder
    from addon.core.runs.request import points_row
    from addon.core.samplers.decorrelation import is_points

    args.methods = ",".join(points_row(m.partition(":")[2]) if is_points(m) else m
                            for m in _cli.parse_list(args.methods, "--methods"))  # point files: absolute paths
    pairs = pairs if pairs is not None else parse_pairs(getattr(args, "pairs", None))
    if pairs is not None:
        args.methods = ",".join(dict.fromkeys(m for m, _ in pairs))
        args.spp = ",".join(str(k) for k in dict.fromkeys(k for _, k in pairs))
    scenes = check_args(args, pairs)
    with claim_folder(args.out):  # a refused run leaves no --out folder and no lock file
        if len(scenes) > 1:
            return run_scenes(args, scenes)
        return run_scene(args, pairs)


def run_scenes(args, scenes):
    from addon.core.study.comparison import write_scenes_layout

    spps = _cli.parse_int_list(args.spp, "--spp")
    out = Path(args.out)
    records, no_board = [], args.no_board
    args.no_board = True
    for scene in scenes:
        sub = argparse.Namespace(**dict(vars(args), scene=scene, out=str(out / scene)))
        records += run_scene(sub)
    args.no_board = no_board
    write_scenes_layout(out, scenes, _cli.parse_list(args.methods, "--methods"), spps[0])
    export(args, out)
    return records


def export(args, out: Path) -> None:
    if args.no_board:
        return
    from addon.blender.board import build_board, export_board

    board, _, _ = build_board(out, magnify=args.magnify, error_scale=getattr(args, "error_scale", "shared"))
    export_board(board, out / "board.png", out / "board.blend")
    pages = len(json.loads(board.get("sampling_lab_pages", "[]")))  # one frame-sized board per page
    more = f" (and pages 2..{pages}: board_2.png ..., listed in board_layout.json)" if pages > 1 else ""
    print(f"==> wrote {out / 'board.png'}{more} and {out / 'board.blend'}")
    for page in json.loads(board["sampling_lab_board"]).get("pages", []):
        if page["faults"]:  # pictures too large for a frame at any integer magnification, said rather than hidden
            print(f"==> {page['png']} misses the frame rule: {'; '.join(page['faults'])}")


def run_scene(args, pairs=None):
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.study.comparison import run_comparison

    spec = load_scene(args.scene)
    if args.resolution:
        spec.resolution = _cli.parse_resolution(args.resolution)
    methods = _cli.parse_list(args.methods, "--methods")
    spps = _cli.parse_int_list(args.spp, "--spp")
    out = _cli.out_dir(args.out)
    from addon.blender.evaluators import open_evaluator

    evaluator, scene = open_evaluator(args.evaluator, spec)
    from addon.core.study.sweep import time_repeats

    records = []
    plan = pairs or [(m, k) for k in spps for m in methods]
    renders = 1 + time_repeats()  # each result: the warm-up render that makes its image, then the timed ones
    bar = _bar(renders * sum(k for _, k in plan), args.quiet, spec.name)  # every pass of every render, with ETA
    done = 0

    def step(state) -> None:
        bar.n = done + state.passes_done
        bar.refresh()

    with evaluator, bar:
        reference = make_reference(spec, evaluator, out, args.reference_spp)
        for result in run_comparison(spec.source or spec.name, methods, spps, out, evaluator, reference, mode=args.mode,
                                     filter_name=args.filter, seed=args.seed, width=spec.width, height=spec.height,
                                     pairs=pairs, progress=None if args.quiet else step):
            records.append(result)
            done += renders * result.spec["spp"]
            bar.n = done
            bar.refresh()
            if not args.quiet:
                bar.write(f"  {spec.name}: {result.line()}", file=sys.stderr)
    export(args, out)
    return records


def add_arguments(p, methods="jitter,halton,poisson", spp="1,16", scene="checkerboard"):
    from addon.core.render import filters
    from addon.core.samplers import decorrelation

    p.add_argument("--scene", default=scene, help="a scene, or several (a,b,c) for a board with scenes as rows")
    p.add_argument("--methods", default=methods, help="comma-separated registry names, cycles_native[:PATTERN] or "
                                                      "points:FILE (a .npy/.csv point set)")
    p.add_argument("--spp", default=spp, help="comma-separated sample counts")
    p.add_argument("--pairs", default=None, help="METHOD:SPP,... exactly these results in reading order "
                                                 "(instead of methods x spp)")
    p.add_argument("--mode", default=None, choices=decorrelation.MODES,
                   help="decorrelation mode of every column (default: each method's own, else shift)")
    p.add_argument("--filter", default="box", type=filters.filter_name,
                   help=f"{', '.join(filters.FILTERS)} or mitchell:B,C (default box)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--resolution", default=None, help="WxH")
    p.add_argument("--evaluator", default="cycles", choices=("cycles", "twin"))
    p.add_argument("--reference-spp", type=int, default=4096)
    p.add_argument("--magnify", type=int, default=None, help="board magnification (default: fit 1920x1080)")
    p.add_argument("--error-scale", default="shared", choices=("shared", "per_tile"),
                   help="board error maps: one colour scale for all tiles (its range printed) or one per tile")
    p.add_argument("--no-board", action="store_true")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--summary", action="store_true", help="one line on the board as drawn (size, scale, "
                                                          "largest empty region)")
    p.add_argument("--out", required=True)


def main(args) -> int:
    run(args)
    if args.summary and not args.no_board:
        from addon.core.figures.board_layout import board_summary

        print(board_summary(Path(args.out)))
    return 0


if __name__ == "__main__":
    parser = _cli.parser(__doc__)
    add_arguments(parser)
    _cli.run(main, parser)
