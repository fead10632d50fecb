"""Shared entry convention for every script in scripts/.

A script runs as ``./scripts/lab X ARGS`` (``scripts/lab.py`` dispatches to it) and as
``blender --background --python scripts/X.py -- ARGS``; its docstring, examples included, is its
``--help`` (``parser(__doc__)``). ``run(main, parser)`` parses the right argv, turns
``ValueError``/``UsageError`` into one line on stderr with exit status 2 (a core error that names
a parameter is shown with the option the user typed: ``spp: ...`` becomes ``--spp: ...``), and
puts the repository root on ``sys.path`` so ``import addon.core`` works from a source checkout.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


from addon.core.common.options import check_float, check_int, in_file, json_default, parse_params  # noqa: E402,F401
from addon.core.runs.run_request import parse_resolution  # noqa: E402,F401

LAB_VERB: str | None = None  # "./scripts/lab VERB" when scripts/lab.py runs this script: its messages name that


class UsageError(Exception):
    """A bad argument found after parsing; reported like an argparse error."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse prints usage too)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def parser(doc: str, prog: str | None = None) -> argparse.ArgumentParser:
    """A script's parser: --help shows its docstring as written (what it does, then its ./scripts/lab
    examples); prog is the command that runs it (./scripts/lab render for scripts/render.py)."""
    if prog is None and LAB_VERB is None:
        caller = Path(sys._getframe(1).f_globals.get("__file__", "script")).stem
        prog = f"./scripts/lab {caller.replace('_', '-')}"
    return _Parser(description=doc.strip(), prog=LAB_VERB or prog, formatter_class=argparse.RawDescriptionHelpFormatter)


_NAME = re.compile(r"^([A-Za-z][\w-]*): ")


def as_typed(message: str, arg_parser: argparse.ArgumentParser) -> str:
    """'spp: ...' -> '--spp: ...' where a parameter the core names is one of the script's options."""
    match = _NAME.match(message)
    if match is None:
        return message
    key = match.group(1).replace("_", "-")
    for action in arg_parser._actions:
        longs = [o for o in action.option_strings if o.startswith("--")]
        if longs and action.dest.replace("_", "-") == key:
            return longs[0] + message[len(match.group(1)):]
    return message


def script_argv() -> list[str]:
    """Arguments meant for the script: those after ``--`` inside Blender, else sys.argv[1:]."""
    argv = sys.argv
    if "--" in argv:
        return argv[argv.index("--") + 1:]
    if Path(argv[0]).name.startswith("blender"):
        return []
    return argv[1:]


def one_line(text) -> str:
    return " ".join(str(text).split())


def note(text: str, prog: str) -> None:
    """One line on stderr that a successful run wants the user to see (e.g. what it did not compute)."""
    sys.stderr.write(f"{prog}: note: {one_line(text)}\n")


def _os_error_text(exc: OSError) -> str:
    what = exc.strerror or type(exc).__name__
    if exc.filename is not None:
        return f"{exc.filename}: {what}"
    return str(exc) or what


def run(main, arg_parser: argparse.ArgumentParser) -> None:
    """Run main(args): bad input (ValueError, UsageError, any OSError, MemoryError) is one line on
    stderr and exit 2; Ctrl-C says what was kept and exits 130; nothing prints a traceback
    (an unexpected error is one line and exit 1; SAMPLING_LAB_DEBUG=1 re-raises it)."""
    args = arg_parser.parse_args(script_argv())
    prog = arg_parser.prog
    if os.environ.get("SAMPLING_LAB_PARSE_ONLY"):  # the README test: a long command's options parse, nothing runs
        print(f"{prog}: options parse")
        raise SystemExit(0)
    try:
        code = main(args)
    except UsageError as exc:
        _fail(prog, f"error: {one_line(exc)}", 2)
    except ValueError as exc:
        _fail(prog, f"error: {as_typed(one_line(exc), arg_parser)}", 2)
    except OSError as exc:
        _fail(prog, f"error: {one_line(_os_error_text(exc))}", 2)
    except MemoryError:
        _fail(prog, "error: out of memory; use smaller sizes or counts", 2)
    except KeyboardInterrupt as exc:
        kept = one_line(exc) or "files already written are complete; nothing partial was kept"
        _fail(prog, f"interrupted; {kept}", 130)
    except Exception as exc:  # noqa: BLE001  (never a traceback on the user's screen)
        if os.environ.get("SAMPLING_LAB_DEBUG"):
            raise
        _fail(prog, f"internal error: {type(exc).__name__}: {one_line(exc)[:300]} "
                    "(SAMPLING_LAB_DEBUG=1 shows the traceback)", 1)
    _leave(code or 0)


def _leave(code: int):
    """Exit; where bpy was imported, past its exit handlers (they can deadlock on 4.5: compat, difference 6)."""
    in_tests = "_pytest" in sys.modules  # a test running the script in-process needs its SystemExit
    if not in_tests and "bpy" in sys.modules and not os.environ.get("SAMPLING_LAB_DEBUG"):
        from addon.blender.compat import leave_process

        leave_process(code)
    raise SystemExit(code)


def _fail(prog: str, message: str, code: int):
    sys.stdout.flush()
    sys.stderr.write(f"\n{prog}: {message}\n" if _progress_open() else f"{prog}: {message}\n")
    sys.stderr.flush()
    _leave(code)


_PROGRESS = {"open": False}


def progress_quiet() -> bool:
    """Progress bars stay silent when stderr is not a terminal or CI is set (logs get no bars)."""
    return not sys.stderr.isatty() or os.environ.get("CI", "").lower() in ("1", "true", "yes")


def progress_bar(total: int, desc: str, unit: str, quiet: bool = False, initial: int = 0):
    """The one progress bar of every script: tqdm with ETA on stderr, silent where progress_quiet()."""
    from tqdm import tqdm

    silent = quiet or progress_quiet()
    _PROGRESS["open"] = not silent
    return tqdm(total=total, initial=initial, desc=desc, unit=unit, disable=silent, dynamic_ncols=True,
                leave=False, file=sys.stderr)


def _progress_open() -> bool:
    return _PROGRESS["open"]


def print_json(obj) -> None:
    print(json.dumps(obj, indent=2, sort_keys=False, default=json_default))


def parse_int_list(text: str, name: str) -> list[int]:
    """The core's list rule (addon.core.common.lists.parse_int_list): the UI refuses the same lists."""
    from addon.core.common.lists import parse_int_list as parse

    return _usage(parse, text, name)


def parse_list(text: str, name: str) -> list[str]:
    """Comma-separated names, none empty, no repeats (addon.core.common.lists.parse_list, as the UI)."""
    from addon.core.common.lists import parse_list as parse

    return _usage(parse, text, name)


def _usage(parse, text, name):
    try:
        return parse(text, name)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def out_dir(path, name: str = "--out") -> Path:
    from addon.core.render.run_folder import check_out_dir

    return check_out_dir(Path(path), name)


def out_file(path, suffixes: tuple[str, ...], name: str = "--out") -> Path:
    from addon.core.render.run_folder import check_out_file

    return check_out_file(Path(path), suffixes, name)
