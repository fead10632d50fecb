"""Helpers shared by the render, study and CLI run tests: script paths, a scene copy and its edit, the environment
with a private cache, the one-error-line check, waiting for a checkpoint."""

from __future__ import annotations

import os
import time
from pathlib import Path

from conftest import ROOT

RENDER = str(ROOT / "scripts" / "render.py")
COMPARE = str(ROOT / "scripts" / "compare.py")


def scene_copy(tmp_path: Path, name: str = "checkerboard") -> Path:
    path = tmp_path / f"{name}_copy.toml"
    path.write_text((ROOT / "scenes" / f"{name}.toml").read_text())
    return path


def edit_colour(path: Path) -> None:
    text = path.read_text()
    assert "color_a = [0.9, 0.9, 0.9]" in text
    path.write_text(text.replace("color_a = [0.9, 0.9, 0.9]", "color_a = [0.9, 0.1, 0.9]"))


def env_with(tmp_path: Path, **extra) -> dict:
    return dict(os.environ, SAMPLING_LAB_CACHE=str(tmp_path / "cache"), **extra)


def one_error_line(done, *needles):
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def wait_for(path: Path, proc, timeout: float = 60.0) -> None:
    deadline = time.time() + timeout
    while not path.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    assert path.exists(), "no checkpoint appeared"
