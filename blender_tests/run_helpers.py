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


FRAME = (1920, 1080)


def check_board_page(plan, items) -> None:
    """A board page measured from its plan (test_figures_pages, test_figures_hall): inside 1920 x 1080 and >= 85 % of
    it in one dimension, pictures >= 192 px wide, one title line (by the layout's own text widths, the font's
    advances), every label inside its tile's column, every reference's whole key, labels >= 2 % of the height."""
    from addon.core.figures import board_layout as bl

    assert plan.width <= FRAME[0] and plan.height <= FRAME[1], (plan.width, plan.height)
    assert max(plan.width / FRAME[0], plan.height / FRAME[1]) >= 0.85, (plan.width, plan.height)
    assert min(b.width for b in plan.boxes if b.part in ("image", "error")) >= 192
    titles = [lab for lab in plan.labels if lab.key == "board"]
    assert [lab.part for lab in titles] == ["title"]
    assert bl.text_width(titles[0].text, titles[0].size) <= plan.width - 2 * bl.MARGIN
    for lab in plan.labels:  # every label inside its tile's column (or the board), by measured text width
        right = plan.width if lab.key == "board" else plan.origins[lab.key][0] + plan.column_widths[
            plan.cells[lab.key][0]]
        assert 0 <= lab.left and lab.left + bl.text_width(lab.text, lab.size) <= right, lab
    assert bl.text_overflow(plan) == []
    for it in items:
        if it.kind == "reference":
            texts = [lab.text for lab in plan.labels if lab.key == it.key and lab.part.startswith("key")]
            assert {"order: first", "last sample", "dE = mean CIEDE2000"} <= set(texts)
            assert any(t.startswith("inset: worst") for t in texts) and any(t.startswith("spectrum") for t in texts)
            assert {"scale", "legend"} <= set(plan.parts(it.key))
    assert min(lab.size for lab in plan.labels) >= 0.02 * FRAME[1]
