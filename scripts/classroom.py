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

import json
import time
from pathlib import Path

import _cli


def quiet() -> bool:
    return _cli.progress_quiet()


def _follow(bar, before: int = 0):
    """A run_preset progress callback moving bar to before + the preset's steps done."""
    def progress(done: int, total: int) -> None:
        bar.n = before + done
        bar.refresh()
    return progress


def write_live(name: str, out: Path) -> Path:
    """DIR/<name>_live.blend: the preset as a live scene in an otherwise empty file."""
    import bpy

    from addon.blender.classroom_live import open_live

    bpy.ops.wm.read_homefile(use_empty=True)
    _register_settings()
    scene = open_live(name)
    for other in [s for s in bpy.data.scenes if s != scene]:
        bpy.data.scenes.remove(other)
    path = (out / f"{name}_live.blend").resolve()
    from addon.blender.evaluator import quiet_stdout

    with quiet_stdout():
        bpy.ops.wm.save_as_mainfile(filepath=str(path), check_existing=False, copy=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    return path


def _register_settings() -> None:
    """Register the add-on from the checkout (once) so scene.sampling_lab holds the preset's settings;
    the installed extension reads the same property group back from the .blend."""
    import bpy

    if hasattr(bpy.types.Scene, "sampling_lab"):
        return
    import addon

    addon.register()


def run_all(out: Path, small: bool, live: bool = True) -> list[dict]:
    """Every preset (one progress bar over all their steps, with ETA), its live scene, then DIR/index.html."""
    from addon.blender.classroom import run_preset
    from addon.core.figures.classroom import PRESETS

    records = []
    t_all = time.perf_counter()
    with _cli.progress_bar(sum(p.steps(small) for p in PRESETS.values()), "classroom", "step") as bar:
        for name, preset in PRESETS.items():
            bar.set_postfix_str(name)
            before = bar.n
            run_preset(name, out, small=small, progress=_follow(bar, before))
            record = json.loads((out / f"{name}.json").read_text())
            if live:
                record["live"] = write_live(name, out).name
                (out / f"{name}.json").write_text(json.dumps(record, indent=2))
            records.append(record)
            _follow(bar, before)(preset.steps(small), preset.steps(small))
            if quiet():
                print(f"{name}: {out / record['figure']} ({record['seconds']:.1f} s)", flush=True)
    write_handout(out, records, time.perf_counter() - t_all, small)
    return records


def write_handout(out: Path, records: list[dict], seconds: float, small: bool) -> Path:
    """DIR/index.html (addon.core.figures.handout): every figure with its caption, the contents, slide mode."""
    import bpy

    from addon.core.figures.handout import write_handout as write

    return write(out, records, seconds, small, bpy.app.version_string)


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
    with claim_folder(args.out) as out:  # a refused run leaves no --out folder and no lock file
        if every:
            run_all(out, args.small, live=not args.no_live)
            print(f"==> wrote {out / 'index.html'}")
        elif args.live:
            print(f"{args.figure}: {write_live(args.figure, out)}")
        else:
            from addon.blender.classroom import run_preset

            t = time.perf_counter()
            with _cli.progress_bar(PRESETS[args.figure].steps(args.small), args.figure, "step") as bar:
                path = run_preset(args.figure, out, small=args.small, progress=_follow(bar))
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
