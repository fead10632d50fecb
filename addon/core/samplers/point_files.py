"""A user's own point set from a file: a .npy (N, dim) array, or a .csv of one point a line.

A .csv holds comma-separated numbers in [0, 1], as many on every line as on the first; one header line (e.g.
x,y) and blank lines are allowed. The first bad line (not a number, NaN, outside [0, 1], a different count) is
named in the ValueError. Coordinates of 1.0 are clamped below 1 (positions live in [0, 1)). The file's sha256
is what a run that uses it is identified by (a changed file is another run)."""

from __future__ import annotations

import csv
import hashlib
import math
from pathlib import Path

import numpy as np

from ..common.unit_interval import clamp_unit

SUFFIXES = (".npy", ".csv")


def _number(cell: str) -> float | None:
    try:
        return float(cell)
    except ValueError:
        return None


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _load_csv(path: Path, label: str, max_points: int) -> np.ndarray:
    rows: list[list[float]] = []
    width = None
    try:
        with open(path, newline="", encoding="utf-8") as f:
            for line, cells in enumerate(csv.reader(f), start=1):
                if not any(c.strip() for c in cells):
                    continue  # blank lines are skipped
                values = [_number(c) for c in cells]
                if None in values and not rows and line == 1:
                    continue  # the header line (x,y,...)
                bad = next((c for c, v in zip(cells, values) if v is None), None)
                if bad is not None:
                    raise ValueError(f"{label}: {path} line {line}: {bad.strip()!r} is not a number")
                if width is None:
                    width = len(values)
                if len(values) != width:
                    raise ValueError(f"{label}: {path} line {line} has {len(values)} values, the lines before it "
                                     f"{width}")
                numbers = [float(v) for v in values if v is not None]
                if not all(math.isfinite(v) and 0.0 <= v <= 1.0 for v in numbers):
                    raise ValueError(f"{label}: {path} line {line}: coordinates must lie in [0, 1], got "
                                     f"{', '.join(c.strip() for c in cells)}")
                rows.append(numbers)
                if len(rows) > max_points:
                    raise ValueError(f"{label}: {path} has more than {max_points} points; this use allows "
                                     f"N <= {max_points}")
    except (UnicodeDecodeError, csv.Error) as exc:
        reason = " ".join(str(exc).split())[:160]
        raise ValueError(f"{label}: {path} is not a readable .csv point set ({reason})") from None
    if not rows:
        raise ValueError(f"{label}: {path} holds no points")
    return np.asarray(rows, dtype=np.float64)


def load_point_file(path, *, label: str = "points", max_points: int = 1 << 20, dim: int | None = None) -> np.ndarray:
    """(N, d) float64 points of a .npy or .csv file, every coordinate in [0, 1); dim: the dimension required
    (None: any in [1, 64]). ValueError naming the file and, for a .csv, its first bad line."""
    path = Path(path)
    if path.suffix not in SUFFIXES:
        raise ValueError(f"{label}: {path} must be a .npy or .csv point set")
    if not path.is_file():
        raise ValueError(f"{label}: {path} does not exist or is not a file")
    if path.suffix == ".csv":
        points = _load_csv(path, label, max_points)
    else:
        try:
            points = np.load(path, allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            reason = " ".join(str(exc).split())[:160]
            raise ValueError(f"{label}: {path} is not a readable .npy point set ({reason})") from None
        if points.dtype.kind not in "fiu" or points.ndim != 2 or points.shape[0] < 1 or not 1 <= points.shape[1] <= 64:
            raise ValueError(f"{label}: {path} must hold a numeric (N, dim) array with N >= 1 and dim in [1, 64], "
                             f"got {points.dtype} {points.shape}")
        if len(points) > max_points:
            raise ValueError(f"{label}: {path} has {len(points)} points; this use allows N <= {max_points}")
        points = points.astype(np.float64)
        bad = np.flatnonzero(~(np.isfinite(points) & (points >= 0) & (points <= 1)).all(axis=1))
        if bad.size:
            row = "[" + ", ".join(repr(float(v)) for v in points[bad[0]]) + "]"
            raise ValueError(f"{label}: {path}: coordinates must lie in [0, 1]; row {int(bad[0])} (counting from 0) "
                             f"is {row}")
    if dim is not None and points.shape[1] != dim:
        raise ValueError(f"{label}: {path} holds {points.shape[1]}-D points; a render needs {dim}-D")
    return clamp_unit(points)


_READ: dict[tuple, tuple[np.ndarray, str]] = {}  # (path, size, mtime, max_points, dim) -> (points, sha256)


def read_point_file(path, *, label: str = "points", max_points: int = 1 << 20,
                    dim: int | None = None) -> tuple[np.ndarray, str]:
    """(points, sha256) of a point file, read once while its size and modification time stay the same (a run
    validates and renders the same file several times); a copy of the points each call."""
    path = Path(path)
    try:
        stat = path.stat()
        key: tuple | None = (str(path.resolve()), stat.st_size, stat.st_mtime_ns, max_points, dim)
    except OSError:
        key = None  # load_point_file names what is wrong
    if key is None or key not in _READ:
        points = load_point_file(path, label=label, max_points=max_points, dim=dim)
        found = (points, file_sha256(path))
        if key is None:
            return found[0].copy(), found[1]
        _READ[key] = found
    points, digest = _READ[key]
    return points.copy(), digest
