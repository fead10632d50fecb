"""Write a pattern's points (.npy or .csv), or list the registry as JSON.

  ./scripts/lab patterns halton --n 1024 --dim 3 --out out/halton.npy
  ./scripts/lab patterns sobol_owen --n 64 --dim 4 --dims 2,3 --overlay intervals:3 --image f.png
  ./scripts/lab patterns poisson --n 256 --domain disc --out out/poisson_disc.npy
  ./scripts/lab patterns --list

--domain disc puts dimensions 0 and 1 in the disc of radius 0.5 centred at (0.5, 0.5): Poisson disk and best
candidate run natively there (distances in the disc), every other method through Shirley & Chiu's concentric map.

--image writes the projection onto --dims (0-based, default 0,1) as a PNG, optionally with the
elementary intervals of a (0,m,2)-net (intervals:A, boxes 2^-A x 2^-(m-A)) or the K x K strata
(strata:K) drawn over it; boxes holding more than one point are tinted red, empty ones blue.
"""

from __future__ import annotations

import _cli
import numpy as np

from addon.core.figures import overlays
from addon.core.render.exr_io import atomic_write, write_png
from addon.core.samplers.registry import METHODS, generate

MAX_CSV_VALUES = 20_000_000


def _save_npy(path, points):
    with open(path, "wb") as f:
        np.save(f, points)


def main(args) -> int:
    if args.list:
        _cli.print_json([m.to_json() for m in METHODS.values()])
        return 0
    if not args.method or not (args.out or args.image):
        raise _cli.UsageError("METHOD and --out or --image are required unless --list is given")
    args.image, args.overlay = getattr(args, "image", None), getattr(args, "overlay", None)  # main() from tests
    if args.overlay and not args.image:
        raise _cli.UsageError("--overlay draws on the --image; give --image F.png")
    dims = tuple(_cli.parse_int_list(getattr(args, "dims", "0,1"), "--dims"))
    if len(dims) != 2:
        raise _cli.UsageError(f"--dims expects two dimensions like 0,1, got {args.dims!r}")
    image = _cli.out_file(args.image, (".png",), "--image") if args.image else None
    out = _cli.out_file(args.out, (".npy", ".csv")) if args.out else None
    if args.n is not None and args.out and args.out.endswith(".csv") and args.n * args.dim > MAX_CSV_VALUES:
        raise _cli.UsageError(f"--n: {args.n} x {args.dim} values is too many for .csv (limit {MAX_CSV_VALUES:.0e}); "
                              "write .npy")
    points = generate(args.method, args.n, dim=args.dim, seed=args.seed, domain=getattr(args, "domain", "square"),
                      **_cli.parse_params(args.param))
    if image is not None:
        flat = overlays.projection(points, dims)
        boxes = overlays.parse_overlay(args.overlay, len(points)) if args.overlay else None
        pixels = overlays.overlay_image(flat, boxes)
        atomic_write(image, lambda tmp: write_png(tmp, srgb8=pixels))
        hits = overlays.counts(flat, boxes) if boxes is not None else None
        note = "" if hits is None else f", {int((hits == 1).sum())} of {len(hits)} boxes hold one point"
        print(f"{len(points)} points, dims {dims[0]},{dims[1]} -> {image}{note}")
    if out is None:
        return 0
    if out.suffix == ".npy":
        atomic_write(out, lambda tmp: _save_npy(tmp, points))
    else:
        atomic_write(out, lambda tmp: np.savetxt(tmp, points, delimiter=",", fmt="%.17g"))
    print(f"{len(points)} points -> {out}")
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("method", nargs="?", help=", ".join(METHODS))
    p.add_argument("--n", type=int, default=None)
    p.add_argument("--dim", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--param", action="append", help="key=value (repeatable)")
    p.add_argument("--out")
    p.add_argument("--image", help="a PNG of the projection onto --dims")
    p.add_argument("--dims", default="0,1", help="two 0-based dimensions for --image (default 0,1)")
    p.add_argument("--overlay", help="intervals[:A] or strata[:K], drawn on --image")
    p.add_argument("--domain", default="square", choices=("square", "disc"),
                   help="square (default) or disc: the disc of radius 0.5 centred at (0.5, 0.5)")
    p.add_argument("--list", action="store_true", help="print the registry as JSON")
    _cli.run(main, p)
