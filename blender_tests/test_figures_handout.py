"""The classroom handout: classroom.py --all writes every figure and video plus index.html, checked
file by file and in a real headless browser (Debian's Chromium; scripts/ensure_chromium installs it)."""

import html
import json
import os
import subprocess
import tempfile
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

pytestmark = pytest.mark.blender  # the handout is made by Blender (classroom.py renders with Cycles)

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def lab_env() -> dict:
    """./scripts/lab on the line these tests run on (its venv exists: nothing is built)."""
    import bpy

    line = ".".join(map(str, bpy.app.version[:2]))
    return dict(os.environ, CI="true", SAMPLING_LAB_BLENDER=line)


def run_printed(command: str, cwd: Path, timeout: int = 900) -> subprocess.CompletedProcess:
    """A command line exactly as printed (./scripts/lab VERB ...), run by the shell from the project root."""
    return subprocess.run(command, shell=True, cwd=cwd, capture_output=True, text=True, env=lab_env(),
                          timeout=timeout)


@pytest.fixture(scope="module")
def handout(tmp_path_factory):
    out = tmp_path_factory.mktemp("handout")
    done = run_printed(f"./scripts/lab classroom --all --small --out {out}", ROOT)
    assert done.returncode == 0, done.stderr
    assert "\r" not in done.stderr  # no progress bar in a log
    return out


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sections, self.media, self.links, self.body = [], [], [], {}
        self._in = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.sections.append({"id": a["id"], "text": ""})
        elif tag in ("img", "video"):
            self.media.append((tag, a["src"]))
        elif tag == "a":
            self.links.append(a["href"])
        elif tag == "body":
            self.body = a

    def handle_data(self, data):
        if self.sections:
            self.sections[-1]["text"] += data


def _parse(text: str) -> _Page:
    page = _Page()
    page.feed(text)
    return page


def test_handout_has_every_preset_with_caption_command_time_and_error(handout):
    from addon.core.figures.classroom import PRESETS

    page = _parse((handout / "index.html").read_text())
    assert [s["id"] for s in page.sections] == list(PRESETS)
    for section in page.sections:
        record = json.loads((handout / f"{section['id']}.json").read_text())
        text = " ".join(section["text"].split())
        assert PRESETS[section["id"]].caption in text
        assert f"./scripts/lab classroom {section['id']} --out DIR --small" in text
        assert f"{record['seconds']:.1f} s" in text
        for label, value in record["errors"].items():
            assert f"{label}: RMSE {value:.4f}" in text
    videos = [src for tag, src in page.media if tag == "video"]
    assert sorted(videos) == ["flicker.mp4", "mitchell_incremental.mp4", "wagon_wheel.mp4"]


def test_every_image_and_video_of_the_handout_decodes(handout):
    import bpy
    from PIL import Image

    page = _parse((handout / "index.html").read_text())
    for tag, src in page.media:
        path = handout / src
        assert path.is_file(), src
        if tag == "img":
            with Image.open(path) as im:
                im.load()
                pixels = np.asarray(im.convert("RGB"))
                assert pixels.std() > 5, src  # not blank
                if src.endswith(".gif"):
                    assert im.n_frames > 1, src
        else:
            clip = bpy.data.movieclips.load(str(path))
            assert clip.frame_duration > 1 and clip.size[0] > 0, src
            bpy.data.movieclips.remove(clip)
    for href in page.links:  # files; the contents' links go to the figures' sections (#name)
        if href.startswith("#"):
            assert href == "#slides" or href[1:] in {s["id"] for s in page.sections}, href
        else:
            assert (handout / href).is_file(), href


def _chromium(*args, timeout=120):
    profile = tempfile.mkdtemp(prefix="sampling_lab_chromium_")
    return subprocess.run([str(CHROMIUM), *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True,
                          text=True, timeout=timeout)


def test_handout_in_headless_chromium(handout):
    if not CHROMIUM.exists():
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail("/usr/bin/chromium is missing in CI: run scripts/ensure_chromium first")
        pytest.skip("/usr/bin/chromium is missing: scripts/ensure_chromium (as root) installs Debian's package")
    from PIL import Image

    url = (handout / "index.html").as_uri()
    dom = _chromium("--virtual-time-budget=20000", "--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-2000:]
    page = _parse(dom.stdout)
    assert [s["id"] for s in page.sections]  # the page loaded
    # The page checks its own media once loaded (every image decoded, every video's metadata read).
    assert page.body.get("data-media") == f"ok {len(page.media)}", page.body
    shot = handout / "screenshot.png"
    done = _chromium("--virtual-time-budget=20000", "--window-size=1200,2400", f"--screenshot={shot}", url)
    assert done.returncode == 0 and shot.is_file(), done.stderr[-2000:]
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert pixels.shape[:2] == (2400, 1200) and pixels.std() > 20


def _commands(page_text: str) -> list[str]:
    """The command lines the handout prints (its <code> elements)."""
    class Codes(HTMLParser):
        def __init__(self):
            super().__init__()
            self.codes, self._in = [], False

        def handle_starttag(self, tag, attrs):
            self._in = tag == "code"

        def handle_endtag(self, tag):
            self._in = False

        def handle_data(self, data):
            if self._in:
                self.codes.append(data)

    parser = Codes()
    parser.feed(page_text)
    return parser.codes


def test_every_printed_command_runs_as_printed(handout, tmp_path):
    """Each section's command, pasted into a shell at the project root with DIR replaced, exits 0 and writes
    the figure (of the handout's size) and the files that section shows."""
    from PIL import Image

    page = (handout / "index.html").read_text()
    commands = _commands(page)
    sections = [s["id"] for s in _parse(page).sections]
    assert len(commands) == len(sections) and all(c.startswith("./scripts/lab classroom ") for c in commands)
    for name, command in zip(sections, commands):
        out = tmp_path / name
        done = run_printed(html.unescape(command).replace("DIR", str(out)), ROOT)
        assert done.returncode == 0, (command, done.stderr)
        record = json.loads((out / f"{name}.json").read_text())
        assert record["command"] == html.unescape(command)
        for f in [record["figure"], *record["files"]]:
            assert (out / f).is_file(), (command, f)
        with Image.open(out / record["figure"]) as mine, Image.open(handout / record["figure"]) as theirs:
            assert mine.size == theirs.size, command


def test_every_verb_has_a_help_whose_examples_use_the_lab():
    """./scripts/lab VERB --help works for every verb (every scripts/*.py), exits 0, and each example it prints
    is a ./scripts/lab VERB command line (the only other way shown is Blender's own --python)."""
    import re

    verbs = run_printed("./scripts/lab --help", ROOT, timeout=120)
    assert verbs.returncode == 0, verbs.stderr
    names = re.findall(r"^  ([a-z][a-z-]*)  ", verbs.stdout, flags=re.M)
    assert {"analyze", "classroom", "compare", "demo", "patterns", "render", "study", "bench-board"} <= set(names)
    for verb in names:
        done = run_printed(f"./scripts/lab {verb} --help", ROOT, timeout=120)
        assert done.returncode == 0 and done.stderr == "", (verb, done.stderr)
        shown = done.stdout.splitlines()
        examples = [line.strip() for line in shown if re.match(r"\s*(\./scripts/lab|\S*python|blender) ", line)]
        assert examples, (verb, done.stdout)
        for line in examples:
            assert line.startswith((f"./scripts/lab {verb}", "./scripts/lab patterns")) or \
                line.startswith("blender --background --python scripts/"), (verb, line)
