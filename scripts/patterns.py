"""Write a pattern's points (.npy or .csv), or list the registry as JSON.

  .venv/bin/python scripts/patterns.py halton --n 1024 --dim 3 --out out/halton.npy
  .venv/bin/python scripts/patterns.py --list
"""

from __future__ import annotations

import _cli
import numpy as np

from addon.core.exr_io import atomic_write
from addon.core.registry import METHODS, generate

MAX_CSV_VALUES = 20_000_000


def _save_npy(path, points):
    with open(path, "wb") as f:
        np.save(f, points)


def main(args) -> int:
    if args.list:
        _cli.print_json([m.to_json() for m in METHODS.values()])
        return 0
    if not args.method or not args.out:
        raise _cli.UsageError("METHOD and --out are required unless --list is given")
    out = _cli.out_file(args.out, (".npy", ".csv"))
    if args.n is not None and args.out.endswith(".csv") and args.n * args.dim > MAX_CSV_VALUES:
        raise _cli.UsageError(f"--n: {args.n} x {args.dim} values is too many for .csv (limit {MAX_CSV_VALUES:.0e}); "
                              "write .npy")
    points = generate(args.method, args.n, dim=args.dim, seed=args.seed, **_cli.parse_params(args.param))
    if out.suffix == ".npy":
        atomic_write(out, lambda tmp: _save_npy(tmp, points))
    else:
        atomic_write(out, lambda tmp: np.savetxt(tmp, points, delimiter=",", fmt="%.17g"))
    print(f"{len(points)} points -> {out}")
    return 0


if __name__ == "__main__":
    p = _cli.parser("Generate a sampling pattern.", prog="patterns.py")
    p.add_argument("method", nargs="?", help=", ".join(METHODS))
    p.add_argument("--n", type=int, default=None)
    p.add_argument("--dim", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--param", action="append", help="key=value (repeatable)")
    p.add_argument("--out")
    p.add_argument("--list", action="store_true", help="print the registry as JSON")
    _cli.run(main, p)
