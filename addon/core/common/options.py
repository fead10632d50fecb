"""The generic option rules of every entry point (the CLI's scripts, the UI's operators): integers and numbers in a
range, key=value parameters, an input file, JSON of numpy values. Each refusal is a ValueError naming the option as
given (``--frame``, ``Points``) and what is allowed."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path


def check_int(value, name: str, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ValueError(f"{name}: must be an integer in [{lo}, {hi}], got {value!r}")
    return value


def check_float(value, name: str, lo: float, hi: float, *, open_low: bool = False) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value <= hi \
        and (value > lo if open_low else value >= lo)
    if not ok:
        raise ValueError(f"{name}: must be a number in {'(' if open_low else '['}{lo:g}, {hi:g}], got {value!r}")
    return float(value)


def parse_params(items: list[str] | None, name: str = "--param") -> dict:
    """``key=value`` pairs; values parsed as JSON where they parse (numbers, true/false), else strings."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"{name} expects key=value, got {item!r}")
        key, value = item.split("=", 1)
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def in_file(path, suffixes: tuple[str, ...], name: str) -> Path:
    """An existing readable file with one of the suffixes."""
    path = Path(path)
    if path.suffix not in suffixes:
        raise ValueError(f"{name}: must end in {' or '.join(suffixes)}, got {path.name}")
    if not path.exists():
        raise ValueError(f"{name}: no such file {path}")
    if not path.is_file():
        raise ValueError(f"{name}: {path} is not a file")
    if not os.access(path, os.R_OK):
        raise ValueError(f"{name}: {path} is not readable")
    return path


def json_default(o):
    """json.dumps' default for numpy numbers and arrays and paths."""
    import numpy as np

    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serializable: {type(o).__name__}")
