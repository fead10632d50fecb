"""The headline demo: the lecture's checkerboard at 1 spp regular vs 256 spp jitter, plus other
methods at 16 spp, rendered through Cycles with our sample positions, as one board PNG.

Writes DIR/<method>_<spp>/ (image.exr, image.png, run.json) and DIR/board.png, DIR/board.json.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import _cli
import numpy as np

from addon.core.registry import METHODS

HEADLINE = [("regular", 1), ("jitter", 256), ("random", 16), ("nrooks", 16), ("halton", 16),
            ("poisson", 16), ("best_candidate", 16)]
MAGNIFY = 3


def main(args) -> int:
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene
    from addon.core.exr_io import srgb_bytes, write_exr, write_png
    from addon.core.render_job import RenderSpec, finish, run_render
    from addon.core.scene_spec import load_scene

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = load_scene("checkerboard")
    scene = build_scene(spec)
    rows = []
    with CyclesEvaluator(scene) as ev:
        reference = ev.render_native(args.reference_spp, "BOX")[..., :3].astype(np.float64)
        write_exr(out / "reference.exr", reference, {"sampling_lab_reference": f"native BOX {args.reference_spp} spp"})
        for name, spp in HEADLINE:
            mode = "shared" if name == "regular" else "shift"
            run = RenderSpec(scene="checkerboard", method=name, spp=spp, mode=mode, width=spec.width,
                             height=spec.height)
            t = time.perf_counter()
            result = finish(run_render(run, ev))
            seconds = time.perf_counter() - t
            image = result["image"]
            rmse = float(math.sqrt(np.mean((image - reference) ** 2)))
            folder = out / f"{name}_{spp}"
            write_exr(folder / "image.exr", image, {"sampling_lab_method": name, "sampling_lab_spp": spp})
            write_png(folder / "image.png", image)
            record = {"method": name, "label": METHODS[name].label, "spp": spp, "mode": mode,
                      "rmse_vs_reference": rmse, "seconds": seconds, "timing_s": result["timing"]}
            (folder / "run.json").write_text(json.dumps(record, indent=2))
            rows.append((record, srgb_bytes(image)))
            print(f"  {name:>15} {spp:>4} spp  RMSE {rmse:.4f}  {seconds:.2f} s", flush=True)
    board = montage([tile for _, tile in rows], MAGNIFY)
    write_png(out / "board.png", srgb8=board)
    (out / "board.json").write_text(json.dumps({"scene": "checkerboard", "reference_spp": args.reference_spp,
                                                "magnify": MAGNIFY, "tiles": [r for r, _ in rows]}, indent=2))
    print(f"==> wrote {out / 'board.png'}")
    return 0


def montage(tiles: list[np.ndarray], magnify: int, columns: int = 4, gap: int = 4) -> np.ndarray:
    """Tiles magnified nearest-neighbour (pixel-exact), in a grid on a dark background."""
    h, w = tiles[0].shape[:2]
    th, tw = h * magnify, w * magnify
    n_rows = math.ceil(len(tiles) / columns)
    board = np.full((n_rows * (th + gap) + gap, columns * (tw + gap) + gap, 3), 24, np.uint8)
    for i, tile in enumerate(tiles):
        r, c = divmod(i, columns)
        y, x = gap + r * (th + gap), gap + c * (tw + gap)
        board[y:y + th, x:x + tw] = np.repeat(np.repeat(tile, magnify, axis=0), magnify, axis=1)
    return board


if __name__ == "__main__":
    p = _cli.parser("Render the checkerboard alias comparison board.", prog="demo.py")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--reference-spp", type=int, default=2048)
    _cli.run(main, p)
