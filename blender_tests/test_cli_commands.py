"""Every command the README prints runs as printed from a fresh clone, through the one command line ./scripts/lab:
short ones run whole, long ones (renders, studies, benchmarks) parse their options and stop
(SAMPLING_LAB_PARSE_ONLY)."""

from __future__ import annotations

import os
import re
import shlex
import subprocess

import pytest
from conftest import ROOT

LAB = ROOT / "scripts" / "lab"
RUN_WHOLE = ("patterns", "analyze", "--help")  # seconds; the rest would render for minutes


def readme_commands(text: str) -> list[str]:
    """./scripts/lab commands of a Markdown text: inline code spans and indented code lines (with their backslash
    continuations), trailing comments dropped; the generic `./scripts/lab VERB ARGS` is not a command."""
    found = [m.group(1) for m in re.finditer(r"`(\./scripts/lab [^`]+)`", text)]
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if re.match(r"^ {4,}\./scripts/lab ", line):
            command = line.strip()
            while command.endswith("\\"):
                i += 1
                command = command[:-1].rstrip() + " " + lines[i].strip()
            found.append(command.split("  #", 1)[0].strip())
    return [c.replace("\\|", "|") for c in found if "VERB" not in c]


def _as_run(command: str, out) -> list[str]:
    """The argv of a printed command: DIR and the project's out/ are a fresh folder (concurrent runs never share
    one), optional [parts] dropped, the line is the test's own."""
    command = re.sub(r"\s*\[[^\]]*\]", "", command).replace("DIR", str(out))
    command = re.sub(r"(?<=\s)out/", f"{out}/", command)
    argv = shlex.split(command)
    if "--blender" in argv:
        at = argv.index("--blender")
        del argv[at:at + 2]
    return [str(LAB), *argv[1:]]


def _lab(argv, **env):
    return subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600, env={**os.environ, **env})


def test_readme_commands_are_found():
    commands = readme_commands((ROOT / "README.md").read_text())
    verbs = {c.split()[1] for c in commands}
    assert {"compare", "render", "study", "classroom", "patterns", "analyze", "bench-patterns"} <= verbs, verbs
    assert readme_commands("    ./scripts/lab study --a \\\n        --b  # note\n`./scripts/lab x --y`") == [
        "./scripts/lab x --y", "./scripts/lab study --a --b"]


@pytest.mark.slow
def test_every_readme_command_runs_as_printed(tmp_path):
    commands = readme_commands((ROOT / "README.md").read_text())
    failed = []
    for command in commands:
        argv = _as_run(command, tmp_path)
        if argv[1].startswith("-"):
            continue  # the command line's own options: run whole below
        done = _lab(argv, SAMPLING_LAB_PARSE_ONLY="1")
        if done.returncode != 0 or "options parse" not in done.stdout:
            failed.append(f"{command}: exit {done.returncode}: {done.stderr.strip()[-300:]}")
    assert failed == []
    for command in (c for c in commands if c.split()[1] in RUN_WHOLE):  # in order: patterns writes what analyze reads
        done = _lab(_as_run(command, tmp_path))
        assert done.returncode == 0, f"{command}: {done.stderr[-500:]}"


def test_lab_lists_every_script_and_refuses_an_unknown_verb():
    listed = _lab([str(LAB), "--help"])
    assert listed.returncode == 0
    for script in (ROOT / "scripts").glob("[!_]*.py"):
        if script.stem != "lab":
            assert f"  {script.stem.replace('_', '-')} " in listed.stdout, script.name
    bad = _lab([str(LAB), "frobnicate"])
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "VERB" in bad.stderr and "patterns" in bad.stderr
