"""Render several methods x spp of one scene, build the comparison board, export it.

  ./scripts/lab compare --scene checkerboard --methods jitter,halton,poisson \\
      --spp 1,16,256 --out out/cmp          # DIR/board.png, DIR/board.blend, DIR/<method>_<spp>/

Each result's seconds are the method's: its first render (which makes the image) is a discarded
warm-up, then the median of 3 renders (SAMPLING_LAB_TIME_REPEATS) split into generation / render /
accumulate, printed, in run.json's timing_s, in board_layout.json and on the board.
"""

from __future__ import annotations

from pathlib import Path

import _cli


def options_of(args):
    """The parsed options as one CompareOptions (addon.blender.compare), checked at the door."""
    from addon.blender.compare import CompareOptions

    return CompareOptions.parse(args.scene, args.methods, args.spp, args.pairs, out=Path(args.out),
                                evaluator=args.evaluator, mode=args.mode, filter=args.filter, seed=args.seed,
                                resolution=_cli.parse_resolution(args.resolution), reference_spp=args.reference_spp,
                                magnify=args.magnify, error_scale=args.error_scale, board=not args.no_board,
                                quiet=args.quiet)


def run(args):
    """Renders, reference, board, export (addon.blender.compare.run_compare)."""
    from addon.blender.compare import run_compare
    from addon.core.render.run_folder import claim_folder

    o = options_of(args)

    def bar(total, scene):  # the scripts' one progress bar (tqdm, ETA), over every pass, naming the scene
        return _cli.progress_bar(total, f"  {scene}: renders", "pass", quiet=args.quiet)

    with claim_folder(args.out):  # a refused run leaves no --out folder and no lock file
        return run_compare(o, bar, print)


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
    p.add_argument("--filter", default=None, type=filters.filter_name,
                   help=f"{', '.join(filters.FILTERS)} or mitchell:B,C (default box)")
    p.add_argument("--seed", type=int, default=None, help="default 0")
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
