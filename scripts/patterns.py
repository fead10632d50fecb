"""Write a pattern's points (.npy or .csv), or list the registry as JSON.

  .venv/bin/python scripts/patterns.py halton --n 1024 --dim 3 --out out/halton.npy
  .venv/bin/python scripts/patterns.py --list
"""

from __future__ import annotations

from pathlib import Path

import _cli
import numpy as np

from addon.core.registry import METHODS, generate


def main(args) -> int:
    if args.list:
        _cli.print_json([m.to_json() for m in METHODS.values()])
        return 0
    if not args.method or not args.out:
        raise _cli.UsageError("METHOD and --out are required unless --list is given")
    out = Path(args.out)
    if out.suffix not in (".npy", ".csv"):
        raise _cli.UsageError(f"--out: must end in .npy or .csv, got {out.name}")
    points = generate(args.method, args.n, dim=args.dim, seed=args.seed, **_cli.parse_params(args.param))
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix == ".npy":
        np.save(out, points)
    else:
        np.savetxt(out, points, delimiter=",", fmt="%.17g")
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
