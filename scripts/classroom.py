"""One preset per figure of the lecture, each written as a PNG.

  .venv/bin/python scripts/classroom.py --list
  .venv/bin/python scripts/classroom.py checkerboard --out out/class
  .venv/bin/python scripts/classroom.py all --out out/class
"""

from __future__ import annotations

import time

import _cli


def main(args) -> int:
    from addon.blender.classroom import PRESETS, run_preset

    if args.list:
        _cli.print_json([{"name": p.name, "title": p.title} for p in PRESETS.values()])
        return 0
    if not args.figure or not args.out:
        raise _cli.UsageError("FIGURE and --out are required unless --list is given")
    names = list(PRESETS) if args.figure == "all" else [args.figure]
    for name in names:
        t = time.perf_counter()
        path = run_preset(name, args.out, small=args.small)
        print(f"{name}: {path} ({time.perf_counter() - t:.1f} s)")
    return 0


if __name__ == "__main__":
    p = _cli.parser("Classroom presets: the lecture's figures.", prog="classroom.py")
    p.add_argument("figure", nargs="?", help="a preset name from --list, or all")
    p.add_argument("--out")
    p.add_argument("--list", action="store_true")
    p.add_argument("--small", action="store_true", help="half-size renders (for tests)")
    _cli.run(main, p)
