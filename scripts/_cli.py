"""Shared entry convention for every script in scripts/.

A script runs both as ``.venv/bin/python scripts/X.py ARGS`` and as
``blender --background --python scripts/X.py -- ARGS``. ``run(main, parser)``
parses the right argv, turns ``ValueError``/``UsageError`` into one line on
stderr with exit status 2, and puts the repository root on ``sys.path`` so
``import addon.core`` works from a source checkout.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


class UsageError(Exception):
    """A bad argument found after parsing; reported like an argparse error."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse prints usage too)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def parser(description: str, prog: str | None = None) -> argparse.ArgumentParser:
    return _Parser(description=description, prog=prog)


def script_argv() -> list[str]:
    """Arguments meant for the script: those after ``--`` inside Blender, else sys.argv[1:]."""
    argv = sys.argv
    if "--" in argv:
        return argv[argv.index("--") + 1:]
    if Path(argv[0]).name.startswith("blender"):
        return []
    return argv[1:]


def run(main, arg_parser: argparse.ArgumentParser) -> None:
    args = arg_parser.parse_args(script_argv())
    try:
        code = main(args)
    except (ValueError, UsageError, FileNotFoundError, PermissionError) as exc:
        sys.stderr.write(f"{arg_parser.prog}: error: {exc}\n")
        sys.stdout.flush()
        raise SystemExit(2) from None
    except KeyboardInterrupt:
        sys.stderr.write(f"{arg_parser.prog}: interrupted; finished work is kept\n")
        raise SystemExit(130) from None
    raise SystemExit(code or 0)


def print_json(obj) -> None:
    print(json.dumps(obj, indent=2, sort_keys=False, default=_json_default))


def _json_default(o):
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


def parse_params(items: list[str] | None) -> dict:
    """``key=value`` pairs; values parsed as JSON where they parse (numbers, true/false), else strings."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--param expects key=value, got {item!r}")
        key, value = item.split("=", 1)
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def parse_int_list(text: str, name: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"{name} expects comma-separated integers, got {text!r}") from None
    if not values:
        raise UsageError(f"{name} needs at least one value")
    return values
