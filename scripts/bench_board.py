"""Export Board against one full render of the same board, side by side in one run; prints JSON.

Ours: one 1-sample render, then only the boxes around text and point discs at the board's samples;
the reference: one render of the whole board at its samples. Both times (wall and CPU seconds) and
the largest pixel difference (0: the same PNG pixels).

  ./scripts/lab bench-board --out out/bench_board
  ./scripts/lab bench-board --methods regular,jitter,halton,poisson --out out/bench_board4
"""

from __future__ import annotations

import resource
import time
from pathlib import Path

import _cli
import numpy as np


def _clock():
    use = resource.getrusage(resource.RUSAGE_SELF)
    return time.perf_counter(), use.ru_utime + use.ru_stime


def _since(start) -> dict:
    wall, cpu = _clock()
    return {"wall_s": round(wall - start[0], 3), "cpu_s": round(cpu - start[1], 3)}


def main(args) -> int:
    from PIL import Image

    from addon.blender.board import _render_png, build_board, export_board
    from addon.core.render.reference import reference_for
    from addon.core.render.run_folder import claim_folder
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator
    from addon.core.study.comparison import run_comparison, write_reference

    methods = _cli.parse_list(args.methods, "--methods")
    spec = load_scene(args.scene)
    with claim_folder(args.out) as out:
        with TwinEvaluator(spec) as ev:  # the results are cheap; the board is what is measured
            reference, how = reference_for(spec, ev, spp=256)
            write_reference(out, reference, how)
            list(run_comparison(spec.name, methods, [1], out, ev, reference, width=spec.width, height=spec.height))
        board, placements, _ = build_board(out)
        start = _clock()
        full = _render_png(board, out / "board_full.png")
        reference_time = _since(start)
        start = _clock()
        export_board(board, out / "board.png")
        ours = _since(start)
        with Image.open(out / "board.png") as im:
            diff = int(np.abs(np.asarray(im.convert("RGB"), np.int16) - full).max())
    _cli.print_json({"board": [board.render.resolution_x, board.render.resolution_y], "tiles": len(placements),
                     "samples": board.cycles.samples, "ours": ours, "reference_full_render": reference_time,
                     "cpu_ratio": round(reference_time["cpu_s"] / max(ours["cpu_s"], 1e-9), 2),
                     "max_pixel_difference": diff, "out": str(Path(out))})
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--scene", default="zone_plate")
    p.add_argument("--methods", default="regular,jitter", help="comma-separated methods, one tile each (1 spp)")
    p.add_argument("--out", required=True)
    _cli.run(main, p)
