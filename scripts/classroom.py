"""The lecture's figures, videos and live scenes; with --all, a handout.

  ./scripts/lab classroom --list
  ./scripts/lab classroom checkerboard --out out/class          # DIR/checkerboard.png (+ .json)
  ./scripts/lab classroom wagon_wheel --out out/class           # + wagon_wheel.mp4, .gif
  ./scripts/lab classroom wagon_wheel --live --out out/class    # DIR/wagon_wheel_live.blend
  ./scripts/lab classroom --all --out out/handout               # everything + index.html

Videos are MP4 written by Blender's own FFmpeg output (when the bpy build has FFmpeg) and GIFs.
A live .blend is the preset's scene with camera, timeline and sampling settings, to scrub, orbit
and re-render. One progress bar with ETA (tqdm) on a terminal, a step per frame or rendered tile
(--all: one line per finished preset instead when stderr is not a TTY or CI is set).
"""

from __future__ import annotations

import time

import _cli


def main(args) -> int:
    from addon.core.figures.classroom import PRESETS
    from addon.core.render.run_folder import claim_folder

    if args.list:
        _cli.print_json([{"name": p.name, "title": p.title, "caption": p.caption} for p in PRESETS.values()])
        return 0
    every = args.all or args.figure == "all"
    if not (args.figure or every) or not args.out:
        raise _cli.UsageError("FIGURE (or --all) and --out are required unless --list is given")
    if args.figure and args.figure != "all" and args.figure not in PRESETS:
        raise _cli.UsageError(f"FIGURE: unknown {args.figure!r}; allowed: {', '.join(PRESETS)}")
    from addon.blender import classroom

    def bar(total, label):
        return _cli.progress_bar(total, label, "step")

    with claim_folder(args.out) as out:  # a refused run leaves no --out folder and no lock file
        if every:
            say = (lambda line: print(line, flush=True)) if _cli.progress_quiet() else None
            classroom.run_all(out, args.small, bar, say, live=not args.no_live)
            print(f"==> wrote {out / 'index.html'}")
        elif args.live:
            print(f"{args.figure}: {classroom.write_live(args.figure, out)}")
        else:
            t = time.perf_counter()
            path = classroom.run_one(args.figure, out, args.small, bar)
            print(f"{args.figure}: {path} ({time.perf_counter() - t:.1f} s)")
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("figure", nargs="?", help="a preset name from --list (or all, the same as --all)")
    p.add_argument("--out")
    p.add_argument("--list", action="store_true")
    p.add_argument("--all", action="store_true", help="every preset, their live scenes and DIR/index.html")
    p.add_argument("--live", action="store_true", help="write DIR/FIGURE_live.blend instead of the figure")
    p.add_argument("--no-live", action="store_true", help="with --all: skip the live .blend files")
    p.add_argument("--small", action="store_true", help="half-size renders (for tests)")
    _cli.run(main, p)
