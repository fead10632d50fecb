"""The headline demo: the lecture's checkerboard, 1 spp regular vs 256 spp jitter, and other
methods at 16 spp, rendered through Cycles with our sample positions, as a comparison board.

Writes DIR/board.png, DIR/board.blend and DIR/<method>_<spp>/ (image.exr, image.png, run.json).
"""

from __future__ import annotations

from pathlib import Path

import _cli
import compare
import numpy as np

HEADLINE = [("regular", 1), ("jitter", 256), ("random", 16), ("nrooks", 16), ("halton", 16),
            ("poisson", 16), ("best_candidate", 16)]


def main(args) -> int:
    args.methods = ",".join(dict.fromkeys(m for m, _ in HEADLINE))
    args.spp = ",".join(str(k) for k in dict.fromkeys(k for _, k in HEADLINE))
    compare.run(args, pairs=HEADLINE)
    if not args.no_board:
        report(Path(args.out))
    return 0


def report(out: Path) -> None:
    """One line on the board as drawn: size, magnification, the shared error scale and the largest
    empty rectangle measured on the PNG (smaller than one tile: the frame is filled)."""
    import json

    from PIL import Image

    from addon.core.board_layout import largest_empty_on_image

    drawn = json.loads((out / "board_layout.json").read_text())
    with Image.open(out / "board.png") as im:
        area, w, h = largest_empty_on_image(np.asarray(im.convert("RGB")))
    tw, th = drawn["tile"]
    scale = drawn["error_scale"]
    rng = f"0 .. {scale['max']:.3g}" if scale["max"] is not None else "per tile"
    print(f"==> board {drawn['size'][0]}x{drawn['size'][1]}, pixels x{drawn['magnify']}, error scale {rng} "
          f"({scale['mode']}), largest empty region {w}x{h} px = {area / (tw * th):.0%} of a {tw}x{th} tile")


if __name__ == "__main__":
    p = _cli.parser("Render the checkerboard alias comparison board.", prog="demo.py")
    compare.add_arguments(p)
    p.set_defaults(out="out/demo", reference_spp=4096)
    for action in p._actions:
        if action.dest == "out":
            action.required = False
    _cli.run(main, p)
