"""The headline demo: the lecture's checkerboard, 1 spp regular vs 256 spp jitter, and other
methods at 16 spp, rendered through Cycles with our sample positions, as a comparison board.

Writes DIR/board.png, DIR/board.blend and DIR/<method>_<spp>/ (image.exr, image.png, run.json).
"""

from __future__ import annotations

import _cli
import compare

HEADLINE = [("regular", 1), ("jitter", 256), ("random", 16), ("nrooks", 16), ("halton", 16),
            ("poisson", 16), ("best_candidate", 16)]


def main(args) -> int:
    args.methods = ",".join(dict.fromkeys(m for m, _ in HEADLINE))
    args.spp = ",".join(str(k) for k in dict.fromkeys(k for _, k in HEADLINE))
    compare.run(args, pairs=HEADLINE)
    return 0


if __name__ == "__main__":
    p = _cli.parser("Render the checkerboard alias comparison board.", prog="demo.py")
    compare.add_arguments(p)
    p.set_defaults(out="out/demo", reference_spp=4096)
    for action in p._actions:
        if action.dest == "out":
            action.required = False
    _cli.run(main, p)
