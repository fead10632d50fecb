"""Print the analysis of a point set (.npy or .csv) as JSON.

  .venv/bin/python scripts/analyze.py out/halton.npy [--toroidal]
"""

from __future__ import annotations

from pathlib import Path

import _cli
import numpy as np

from addon.core.analysis import analyze


def main(args) -> int:
    path = Path(args.file)
    if not path.is_file():
        raise _cli.UsageError(f"FILE: no such file {path}")
    if path.suffix == ".npy":
        points = np.load(path)
    elif path.suffix == ".csv":
        points = np.loadtxt(path, delimiter=",", ndmin=2)
    else:
        raise _cli.UsageError(f"FILE: must end in .npy or .csv, got {path.name}")
    _cli.print_json(analyze(points, toroidal=args.toroidal))
    return 0


if __name__ == "__main__":
    p = _cli.parser("Analyse a point set.", prog="analyze.py")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--toroidal", action="store_true", help="distances wrap around the unit square")
    _cli.run(main, p)
