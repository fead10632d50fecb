"""The lecture hall, second round: boards that fill a 1920 x 1080 frame, colours a projector keeps, averaged
periodograms, the same-sample-count figure, captions citing their panels' numbers, a handout to present,
videos that loop."""

import json
import subprocess
import sys

import pytest
from conftest import ROOT
from run_helpers import check_board_page

FRAME = (1920, 1080)
LINE2 = {"total": 0.06, "repeats": 1, "generation": 0.0, "render": 0.05, "accumulate": 0.01}


def _scenes_items(scenes, methods, w=96, h=64):
    from addon.core.figures import board_layout as bl

    layout = {"arrangement": "scenes", "columns": methods, "rows": scenes,
              "results": [f"{s}/{m}_16" for s in scenes for m in methods]}
    res = {k: bl.Item(k, "result", w, h, bl.result_lines(k.split("/")[1].rsplit("_")[0].title(),
                                                         {"scene": k.split("/")[0], "spp": 16},
                                                         {"rmse": 0.046, "delta_e_mean": 1.18}, LINE2, "scenes", None))
           for k in layout["results"]}
    refs = {f"{s}/reference": bl.Item(f"{s}/reference", "reference", w, h,
                                      bl.reference_lines({"kind": "exact_box_integral"}, s)) for s in scenes}
    title = (f"{', '.join(scenes)}  {w}x{h}: error = mean |image - reference| (exact box integral), linear; "
             "one draw, seed 0")
    return bl.arrange(layout, res, refs), title


def _grid_items(methods, spps, w=96, h=64, delta_e=1.18):
    from addon.core.figures import board_layout as bl

    layout = {"arrangement": "grid", "columns": methods, "rows": spps,
              "results": [f"{m}_{s}" for s in spps for m in methods]}
    res = {k: bl.Item(k, "result", w, h, bl.result_lines(k.rsplit("_", 1)[0].title(),
                                                         {"scene": "x", "spp": k.rsplit("_", 1)[1]},
                                                         {"rmse": 0.046, "delta_e_mean": delta_e}, LINE2, "grid",
                                                         None))
           for k in layout["results"]}
    ref = bl.Item("reference", "reference", w, h, bl.reference_lines({"kind": "cycles_native_box", "spp": 4096}, None))
    title = f"checkerboard  {w}x{h}: error = mean |image - reference| (Cycles BOX 4096 spp), linear; one draw, seed 0"
    return bl.arrange(layout, res, {"reference": ref}), title


def _check_fills_the_frame(plan, items):
    check_board_page(plan, items)  # run_helpers: the one page check


SHAPES = {
    "readme scenes x methods": lambda: _scenes_items(["edge", "zone_plate", "moire"], ["jitter", "halton"]),
    "four scenes x methods": lambda: _scenes_items(["edge", "zone_plate", "moire", "fence"], ["jitter", "halton"]),
    "methods x spp, 3 rows": lambda: _grid_items(["jitter", "halton", "sobol"], [1, 16, 256]),
    "methods x spp, 3 rows, dE >= 10": lambda: _grid_items(["jitter", "halton", "sobol"], [1, 16, 256], delta_e=10.64),
    "methods x spp, 3 rows, 48x32": lambda: _grid_items(["jitter", "halton", "sobol"], [1, 16, 256], 48, 32),
    "methods x spp, 4 rows": lambda: _grid_items(["jitter", "halton"], [1, 4, 16, 64]),
    "methods x spp, 2 rows": lambda: _grid_items(["regular", "jitter", "halton"], [1, 16]),
    "one row": lambda: _grid_items(["jitter", "halton"], [16]),
    "one tile": lambda: _grid_items(["jitter"], [16]),
}


@pytest.mark.parametrize("shape", SHAPES)
def test_boards_of_every_shape_fill_the_frame(shape):
    from addon.core.figures import board_layout as bl

    items, title = SHAPES[shape]()
    plan = bl.plan_board(items, title, key={"hi": "0.254"})
    _check_fills_the_frame(plan, items)
    boxes = plan.boxes
    for i, a in enumerate(boxes):  # nothing overlaps, all inside the board
        assert 0 <= a.x and a.x + a.width <= plan.width and 0 <= a.y and a.y + a.height <= plan.height
        for b in boxes[i + 1:]:
            assert (a.x + a.width <= b.x or b.x + b.width <= a.x or a.y + a.height <= b.y
                    or b.y + b.height <= a.y), (a, b)
    area, _, _ = bl.largest_empty_area(plan)
    assert area <= plan.tile[0] * plan.tile[1]


@pytest.mark.blender
def test_the_readmes_three_scene_board_fills_the_frame(tmp_path):
    """The README's `compare --scene edge,zone_plate,moire --methods jitter,halton --spp 16`, built for real
    (the twin evaluator): board.png inside 1920 x 1080 and >= 85 % of it one way, pictures 192 px wide, one
    title line, the key's every row drawn in each reference tile."""
    out = tmp_path / "b"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--scene", "edge,zone_plate,moire",
                           "--methods", "jitter,halton", "--spp", "16", "--evaluator", "twin", "--quiet",
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from PIL import Image

    drawn = json.loads((out / "board_layout.json").read_text())
    with Image.open(out / "board.png") as im:
        assert list(im.size) == drawn["size"]
    w, h = drawn["size"]
    assert w <= FRAME[0] and h <= FRAME[1] and max(w / FRAME[0], h / FRAME[1]) >= 0.85
    assert min(p["width"] for p in drawn["placements"]) >= 192
    assert [t["part"] for t in drawn["texts"] if t["part"].startswith("title")] == ["title"]
    for scene in ("edge", "zone_plate", "moire"):
        keys = [t["text"] for t in drawn["texts"] if t["name"].startswith(f"{scene}/reference key")]
        assert len(keys) >= 7 and "dE = mean CIEDE2000" in keys
    from addon.core.figures.board_layout import text_width

    for t in drawn["texts"]:  # the glyphs Blender drew are no wider than the plan allowed them
        assert t["measured_width"] <= text_width(t["text"], t["size"]), t


# -- colours a projector keeps --------------------------------------------------------------------------------

def _relative_luminance(rgb) -> float:
    """WCAG 2.x relative luminance of a linear RGB colour (the scenes' colours are linear): 0.2126 R + 0.7152 G
    + 0.0722 B."""
    r, g, b = (float(c) for c in rgb)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def _contrast(a, b) -> float:
    lo, hi = sorted((_relative_luminance(a), _relative_luminance(b)))
    return (hi + 0.05) / (lo + 0.05)


def _scene_colours(path):
    import tomllib

    params = tomllib.loads(path.read_text())["params"]
    return [(k, v) for k, v in params.items() if isinstance(v, list) and len(v) == 3
            and all(isinstance(c, (int, float)) for c in v) and ("colo" in k or k in (
                "dark", "light", "low", "high", "background"))]


@pytest.mark.parametrize("path", sorted((ROOT / "scenes").glob("*.toml")), ids=lambda p: p.stem)
def test_every_scenes_two_main_colours_contrast_at_least_3_to_1(path):
    """Every scene file in scenes/ (read, not listed here): its two main colours, the first two colours of its
    [params] by the scenes' convention (the pattern and what it lies on), have a WCAG contrast ratio >= 3:1."""
    colours = _scene_colours(path)
    assert len(colours) >= 2, colours
    (na, a), (nb, b) = colours[:2]
    assert _contrast(a, b) >= 3.0, (path.stem, na, nb, round(_contrast(a, b), 2))


def test_contrast_oracle_matches_wcag_examples():
    assert _contrast([1, 1, 1], [0, 0, 0]) == pytest.approx(21.0)
    assert _contrast([0.5, 0.5, 0.5], [0.5, 0.5, 0.5]) == pytest.approx(1.0)
    # The old fence (plank [0.85, 0.62, 0.38] on sky [0.35, 0.55, 0.85]) was 1.2:1.
    assert _contrast([0.85, 0.62, 0.38], [0.35, 0.55, 0.85]) == pytest.approx(1.21, abs=0.01)


@pytest.mark.blender
def test_figures_use_the_one_colour_blind_safe_palette():
    """The palette (addon/core/figures/palette.py, Okabe-Ito) keeps its first six colours apart (CIEDE2000 >= 10
    between every two) for full protanomaly and deuteranomaly (Machado et al. 2009, colour-science); the order
    colours, the spectrum curve and Whitted's phases are palette colours."""
    import itertools

    import colour
    import numpy as np

    from addon.blender.classroom import WHITTED_PHASES
    from addon.core.figures import raster
    from addon.core.figures.palette import PALETTE, hex

    linear = colour.cctf_decoding(np.array(PALETTE[:6]) / 255, function="sRGB")
    for kind in ("Protanomaly", "Deuteranomaly"):
        seen = np.clip(linear @ colour.blindness.matrix_cvd_Machado2009(kind, 1.0).T, 0, 1)
        lab = colour.XYZ_to_Lab(colour.RGB_to_XYZ(seen, "sRGB", apply_cctf_decoding=False))
        worst = min(float(colour.delta_E(lab[i], lab[j], method="CIE 2000"))
                    for i, j in itertools.combinations(range(6), 2))
        assert worst >= 10, (kind, worst)
    for c in (raster.ORDER_FIRST, raster.ORDER_LAST, raster.CURVE, *WHITTED_PHASES.values()):
        assert tuple(c) in PALETTE
    assert hex(0) == "#0072b2"


# -- a handout you can present ---------------------------------------------------------------------------------

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _synthetic_handout(out):
    """A handout of five figures (PNG, one with a GIF) written by the core's page writer: no Blender needed."""
    import numpy as np
    from PIL import Image

    from addon.core.figures.handout import write_handout

    rng = np.random.default_rng(3)
    records = []
    for i in range(5):
        name = f"fig{i}"
        Image.fromarray(rng.integers(0, 255, (90 + 10 * i, 160, 3), dtype=np.uint8)).save(out / f"{name}.png")
        files = []
        if i == 2:
            frames = [Image.fromarray(np.full((40, 40, 3), v, np.uint8)) for v in (0, 120, 240)]
            frames[0].save(out / f"{name}.gif", save_all=True, append_images=frames[1:], duration=100, loop=0)
            files = [f"{name}.gif"]
        records.append({"name": name, "title": f"Figure {i}", "caption": f"Caption {i}.", "figure": f"{name}.png",
                        "files": files, "command": f"./scripts/lab classroom {name} --out DIR", "seconds": 1.0,
                        "errors": {"a": 0.1}})
    return write_handout(out, records, 5.0, True, "5.3"), [r["name"] for r in records]


class _Browser:
    """Headless Chromium driven over the DevTools protocol (tornado's websocket client): real key events."""

    def __init__(self, url, tmp_path):
        import time
        import urllib.request

        self.profile = tmp_path / "profile"
        self.proc = subprocess.Popen([CHROMIUM, *FLAGS, "--remote-debugging-port=0", "--window-size=1920,1080",
                                      f"--user-data-dir={self.profile}", url],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = self.profile / "DevToolsActivePort"
        for _ in range(300):
            if port_file.is_file() and port_file.read_text().strip():
                break
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        for _ in range(100):
            pages = [t for t in json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list").read())
                     if t["type"] == "page"]
            if pages:
                break
            time.sleep(0.1)
        self.ws_url = pages[0]["webSocketDebuggerUrl"]
        import asyncio

        self.loop = asyncio.new_event_loop()
        asyncio.set_event_loop(self.loop)  # tornado's futures look for the current loop
        from tornado.websocket import websocket_connect

        async def connect():
            return await websocket_connect(self.ws_url, max_message_size=1 << 26)

        self.conn = self.loop.run_until_complete(connect())
        self.n = 0
        for _ in range(200):
            if self.eval("document.readyState === 'complete' && !!document.body.dataset.media"):
                break
            time.sleep(0.05)

    def call(self, method, **params):
        self.n += 1
        n = self.n

        async def go():
            await self.conn.write_message(json.dumps({"id": n, "method": method, "params": params}))
            while True:
                msg = json.loads(await self.conn.read_message())
                if msg.get("id") == n:
                    return msg

        msg = self.loop.run_until_complete(go())
        assert "error" not in msg, msg
        return msg["result"]

    def eval(self, expression):
        return self.call("Runtime.evaluate", expression=expression, returnByValue=True)["result"].get("value")

    def key(self, key, code=None, vk=0):
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, key=key, code=code or key, windowsVirtualKeyCode=vk)

    def close(self):
        import asyncio

        self.conn.close()
        self.loop.close()
        asyncio.set_event_loop(None)
        self.proc.terminate()
        self.proc.wait(timeout=30)


SHOWN = """(() => {
  const s = [...document.querySelectorAll('section')].filter(e => getComputedStyle(e).display !== 'none');
  const r = s.length ? s[0].getBoundingClientRect() : null; const img = s.length ? s[0].querySelector('img') : null;
  const i = img ? img.getBoundingClientRect() : null;
  return {ids: s.map(e => e.id), mode: document.body.dataset.mode, slide: document.body.dataset.slide,
          top: r && r.top, bottom: r && r.bottom, vh: innerHeight, vw: innerWidth,
          img: i && [i.left, i.top, i.right, i.bottom]}; })()"""


def _browser_or_skip():
    import os
    from pathlib import Path

    if not Path(CHROMIUM).exists():
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail("/usr/bin/chromium is missing in CI: run scripts/ensure_chromium first")
        pytest.skip("/usr/bin/chromium is missing: scripts/ensure_chromium (as root) installs Debian's package")


def test_handout_contents_link_every_figure(tmp_path):
    from html.parser import HTMLParser

    page, names = _synthetic_handout(tmp_path)

    class Nav(HTMLParser):
        def __init__(self):
            super().__init__()
            self.depth, self.links, self.sections = 0, [], []

        def handle_starttag(self, tag, attrs):
            a = dict(attrs)
            self.depth += tag == "nav"
            if tag == "a" and self.depth:
                self.links.append(a["href"])
            if tag == "section":
                self.sections.append(a["id"])

        def handle_endtag(self, tag):
            self.depth -= tag == "nav"

    nav = Nav()
    nav.feed(page.read_text())
    assert nav.sections == names
    assert [h for h in nav.links if h != "#slides"] == [f"#{n}" for n in names]


def test_handout_slide_mode_one_figure_per_screen_with_arrow_keys(tmp_path):
    """In headless Chromium (real key events over the DevTools protocol): S enters slide mode, one figure on the
    screen, fitted inside the 1920 x 1080 window; the arrow keys, End and Home move; Escape leaves; #slide-N opens
    the page in slide mode at figure N."""
    _browser_or_skip()
    page, names = _synthetic_handout(tmp_path)
    browser = _Browser(page.as_uri(), tmp_path)
    try:
        shown = browser.eval(SHOWN)
        assert shown["mode"] == "page" and shown["ids"] == names
        assert browser.eval("document.body.dataset.media") == "ok 6"  # 5 figures and a GIF decoded
        browser.key("s", "KeyS", 83)
        shown = browser.eval(SHOWN)
        assert (shown["mode"], shown["slide"], shown["ids"]) == ("slides", "1", ["fig0"])
        assert shown["top"] >= 0 and shown["bottom"] <= shown["vh"] + 1  # one figure per screen, no scrolling
        left, top, right, bottom = shown["img"]
        assert left >= 0 and top >= 0 and right <= shown["vw"] + 1 and bottom <= shown["vh"] + 1
        assert right - left >= 0.5 * shown["vw"] or bottom - top >= 0.5 * shown["vh"]  # fitted large
        browser.key("ArrowRight", vk=39)
        browser.key("ArrowRight", vk=39)
        assert browser.eval(SHOWN)["ids"] == ["fig2"]
        browser.key("ArrowLeft", vk=37)
        assert browser.eval(SHOWN)["slide"] == "2"
        browser.key("End", vk=35)
        assert browser.eval(SHOWN)["ids"] == ["fig4"]
        browser.key("ArrowRight", vk=39)  # the last stays the last
        assert browser.eval(SHOWN)["ids"] == ["fig4"]
        browser.key("Home", vk=36)
        assert browser.eval(SHOWN)["ids"] == ["fig0"]
        browser.key("Escape", vk=27)
        shown = browser.eval(SHOWN)
        assert shown["mode"] == "page" and shown["ids"] == names
        import time

        # A fresh document at #slide-4 (a hash-only navigation followed by a reload races: the reload may load the
        # URL from before the hash): leave for about:blank first, then open the page at the hash.
        browser.call("Page.navigate", url="about:blank")
        for _ in range(600):
            if browser.eval("location.href") == "about:blank":
                break
            time.sleep(0.05)
        browser.call("Page.navigate", url=page.as_uri() + "#slide-4")

        for _ in range(600):  # up to 30 s: a loaded CI machine (two suites at once) reloads slowly
            if browser.eval("document.readyState === 'complete' && document.body.dataset.mode === 'slides'"):
                break
            time.sleep(0.05)
        assert browser.eval(SHOWN)["ids"] == ["fig3"]
    finally:
        browser.close()


# -- periodograms averaged over independent draws, one colour scale, videos that loop --------------------------

def test_averaged_periodogram_has_a_quarter_of_one_draws_noise():
    """Uniform random points have a flat expected periodogram (1 away from the origin) and one draw's value at
    each frequency is about exponential (standard deviation 1); the mean of 16 independent draws has about 1/4
    of that, so jitter's dark centre stands well below it."""
    import numpy as np

    from addon.core.figures.raster import mean_periodogram
    from addon.core.samplers.registry import generate_many

    k = 16
    radius = np.hypot(*np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1)))
    ring = (radius > k / 2) & (radius <= k)
    one = mean_periodogram(generate_many("random", 256, 1, seed=5), k)[ring]
    mean = mean_periodogram(generate_many("random", 256, 16, seed=5), k)[ring]
    assert 0.7 < one.std() < 1.3 and 0.15 < mean.std() < 0.35
    assert abs(mean.mean() - 1) < 0.1
    jitter = mean_periodogram(generate_many("jitter", 256, 16, seed=5), k)
    low = (radius > 0) & (radius <= 2)
    assert jitter[low].mean() < 0.3 * mean.mean()


@pytest.fixture(scope="module")
def small_presets(tmp_path_factory):
    """A few presets at --small, in this process (real Cycles): their JSON records by name."""
    from addon.blender.classroom import run_preset

    out = tmp_path_factory.mktemp("presets")
    names = ["points_jitter", "points_halton", "same_spp", "moire", "zone_plate", "whitted", "mitchell_incremental"]
    for name in names:
        run_preset(name, out, small=True)
    return out, {n: json.loads((out / f"{n}.json").read_text()) for n in names}


@pytest.mark.blender
def test_point_set_figures_average_16_draws_and_say_so(small_presets):
    out, records = small_presets
    for name in ("points_jitter", "points_halton"):
        r = records[name]
        assert r["periodogram_draws"] >= 16
        texts = [lab["text"] for lab in r["text"]["figure"]["labels"]]
        assert any(str(r["periodogram_draws"]) in t and "draws" in t for t in texts), texts
        assert f"{r['low_frequency_power']:.2f}" in r["caption"]
    assert records["points_halton"]["periodogram_draws_identical"] is True  # deterministic: said, not hidden
    assert records["points_jitter"]["periodogram_draws_identical"] is False
    assert records["points_jitter"]["low_frequency_power"] < 0.5  # the dark centre the caption names


@pytest.mark.blender
def test_same_sample_count_figure(small_presets):
    """Regular, jitter, random and Poisson disk at one spp on the zone plate and the moire grid, RMSE and alias
    energy under each panel (the figure's labels) and in the caption."""
    from addon.core.figures.classroom import PRESETS

    out, records = small_presets
    r, p = records["same_spp"], PRESETS["same_spp"]
    assert "same sample count" in r["title"].lower()
    assert {v["spp"] for _, v in p.variants} == {p.variants[0][1]["spp"]}
    assert {v["method"] for _, v in p.variants} == {"regular", "jitter", "random", "poisson"}
    assert set(r["measured"]) == {"zone_plate", "moire"}
    texts = [lab["text"] for lab in r["text"]["figure"]["labels"]]
    for scene, by_method in r["measured"].items():
        assert set(by_method) == {label for label, _ in p.variants}
        for m in by_method.values():
            assert f"RMSE {m['rmse']:.4f}" in texts and f"alias energy {m['alias_energy']:.4f}" in texts
            assert f"{m['rmse']:.3f}" in r["caption"] and f"{m['alias_energy']:.4f}" in r["caption"]
        best = min(by_method, key=lambda k: by_method[k]["rmse"])
        assert f"Lowest RMSE: {best}" in r["caption"]


@pytest.mark.blender
def test_captions_cite_their_panels_numbers(small_presets):
    """Each caption holds the numbers measured on its panels; moire and zone plate say what is left past
    Nyquist, that the reference keeps it too, and why (the box filter)."""
    out, records = small_presets
    for name in ("moire", "zone_plate"):
        r = records[name]
        for label, value in r["errors"].items():
            assert f"{label} {value:.3f}" in r["caption"]
        for label, value in r["alias_energy"].items():
            assert f"{label} {value:.4f}" in r["caption"]
        assert f"reference {r['pattern_left']['reference']:.4f}" in r["caption"]
        assert "box filter" in r["caption"] and "reference" in r["caption"]
        assert "removes the bands" not in r["caption"]  # the old claim the picture did not show
        assert r["pattern_left"]["reference"] > 0  # the box-filtered reference does keep some
    w = records["whitted"]
    assert f"{w['on_thin_line']} of them land on a thin line" in w["caption"]
    assert f"{w['samples']} of {w['possible']}" in w["caption"]


@pytest.mark.blender
def test_whitted_overlays_the_true_geometry(small_presets):
    """The figure draws the outline of the true edge and lines (the twin's regions) over the image: where the
    magnified twin changes colour, the figure is black or white (unless a sample disc covers it)."""
    import numpy as np
    from PIL import Image

    from addon.core.figures.raster import draw_outline

    out, records = small_presets
    pixels = np.asarray(Image.open(out / "whitted.png").convert("RGB"))
    assert "outline: the true edge and thin lines" in {lab["text"].split(";")[0]
                                                       for lab in records["whitted"]["text"]["figure"]["labels"]}
    regions = np.zeros((20, 30, 3))
    regions[:, 15:] = 1.0
    canvas = np.full((20, 30, 3), 200, np.uint8)
    drawn = draw_outline(canvas, regions)
    assert (drawn[:, 14] == 0).all() and (drawn[:, 15] == 200).all() and (drawn[:, :14] == 200).all()
    assert pixels.std() > 10


@pytest.mark.blender
def test_mitchell_video_keeps_one_colour_scale_and_every_video_loops(small_presets):
    """Every frame of the reveal colours sample i alike (one scale, first to the last sample of the video); the
    MP4 holds at least 3 loops of loop_frames, the GIF loops forever (loop 0)."""
    import numpy as np
    from PIL import Image

    from addon.core.figures import raster
    from addon.core.samplers.registry import generate

    pts = generate("best_candidate", 160, seed=2)
    frames = raster.reveal_frames(pts, [10, 40, 160], 200, "{n}", hold={})
    first = [f.pixels[6:206, 6:206] for f in frames]  # the panel, inside compose's 6-px gap
    x, y = 1 + pts[0, 0] * 198, 1 + (1 - pts[0, 1]) * 198
    colours = {tuple(int(c) for c in f[int(y), int(x)]) for f in first}
    assert len(colours) == 1 and colours == {tuple(int(c) for c in raster.ORDER_FIRST)}
    last = raster.points_image(pts, 200, radius=raster.marker_radius(160, 200), order_total=160)
    assert np.array_equal(last, first[-1])

    out, records = small_presets
    r = records["mitchell_incremental"]
    from test_figures_classroom import _mp4_frames

    n, _ = _mp4_frames(out / "mitchell_incremental.mp4")
    assert r["loop_frames"] > 1 and n >= 3 * r["loop_frames"] and r["mp4_loops"] >= 3
    with Image.open(out / "mitchell_incremental.gif") as gif:
        assert gif.info.get("loop") == 0
