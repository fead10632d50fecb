"""The classroom handout as one HTML page (no bpy): every figure with its caption, command, time and error,
a table of contents (``<nav>``) linking each, and a slide mode for a lecture hall.

Slide mode shows one figure per screen, fitted to the window (the picture as large as the screen allows, its
video beside it, the caption under it): ``S`` or the contents' button enters it, the arrow keys (and Page
Up / Page Down, Space, Home, End) move, ``Escape`` leaves. The page opens in it at ``index.html#slides`` (or
``#slide-N``, the N-th figure). ``body[data-mode]`` says "page" or "slides", ``body[data-slide]`` the figure
shown (1-based) of ``body[data-slides]``; ``body[data-media]`` says whether every image decoded and every video's
metadata was read ("ok N" or "broken: names"), so a headless browser can check the page.
"""

from __future__ import annotations

import html
from pathlib import Path

STYLE = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
section { border-top: 1px solid #ccc; padding: 1em 0; }
nav { border: 1px solid #ccc; padding: 0.5em 1em; margin: 1em 0; }
nav ol { columns: 2; margin: 0.5em 0; }
nav button { font-size: 1em; padding: 0.3em 1em; }
.media img, .media video { max-width: 100%; image-rendering: pixelated; margin: 0 1em 0.5em 0; vertical-align: top; }
.media .gif { max-width: 45%; }
.caption { font-size: 1.1em; }
dl { display: grid; grid-template-columns: 6em 1fr; font-size: 0.9em; }
dt { color: #666; }
#counter { display: none; }
/* Slide mode: one figure per screen, fitted to the window. */
body.slides { max-width: none; margin: 0; overflow: hidden; background: #fff; }
body.slides > :not(section):not(#counter) { display: none; }
body.slides section { display: none; border: 0; padding: 0; }
body.slides section.current { display: grid; grid-template-rows: auto minmax(0, 1fr) auto; height: 100vh;
  box-sizing: border-box; padding: 1vh 2vw 4vh; }
body.slides section h2 { margin: 0 0 1vh; font-size: 3.2vh; }
body.slides .media { display: flex; gap: 1vw; align-items: center; justify-content: center; min-height: 0; }
body.slides .media img, body.slides .media video { flex: 1 1 0; width: 0; height: 100%; margin: 0;
  object-fit: contain; }
body.slides .media .gif, body.slides dl { display: none; }
body.slides .caption { font-size: 2.1vh; margin: 1vh 0 0; max-height: 22vh; overflow: auto; }
body.slides #counter { display: block; position: fixed; right: 1vw; bottom: 1vh; color: #666; font-size: 1.8vh; }
"""

SCRIPT = """
// The page checks its own media once loaded: every image decoded, every video's metadata read.
// body[data-media] says "ok N" or "broken: names" (a headless browser test reads it from the DOM).
window.addEventListener("load", () => {
  const broken = [...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src);
  const videos = [...document.querySelectorAll("video")].map(v => new Promise(done => {
    if (v.readyState >= 1) return done(v.error ? v.src : null);
    v.addEventListener("loadedmetadata", () => done(null), {once: true});
    v.addEventListener("error", () => done(v.src), {once: true});
    setTimeout(() => done(v.readyState >= 1 ? null : v.src), 8000);
  }));
  Promise.all(videos).then(bad => {
    const all = broken.concat(bad.filter(Boolean));
    const n = document.images.length + videos.length;
    document.body.dataset.media = all.length ? "broken: " + all.join(" ") : "ok " + n;
    if (all.length) document.body.insertAdjacentHTML("afterbegin",
                                                     "<p style='color:red'>broken: " + all.join(", ") + "</p>");
  });
});
// Slide mode: one figure per screen; arrows move, Escape leaves, S toggles.
const slides = [...document.querySelectorAll("section")];
let current = 0;
function show(i) {
  current = Math.max(0, Math.min(slides.length - 1, i));
  slides.forEach((s, k) => s.classList.toggle("current", k === current));
  document.body.dataset.slide = String(current + 1);
  document.getElementById("counter").textContent = (current + 1) + " / " + slides.length;
  if (document.body.classList.contains("slides")) history.replaceState(null, "", "#slide-" + (current + 1));
}
function mode(on) {
  document.body.classList.toggle("slides", on);
  document.body.dataset.mode = on ? "slides" : "page";
  if (on) show(current);
  else { history.replaceState(null, "", "#" + slides[current].id); slides[current].scrollIntoView(); }
}
document.body.dataset.slides = String(slides.length);
document.body.dataset.mode = "page";
document.body.dataset.slide = "1";
document.getElementById("slides-toggle").addEventListener("click", () => mode(true));
document.addEventListener("keydown", e => {
  const on = document.body.classList.contains("slides");
  if (e.key === "s" || e.key === "S") { mode(!on); e.preventDefault(); return; }
  if (!on) return;
  const step = {ArrowRight: 1, ArrowDown: 1, PageDown: 1, " ": 1, ArrowLeft: -1, ArrowUp: -1, PageUp: -1}[e.key];
  if (step) show(current + step);
  else if (e.key === "Home") show(0);
  else if (e.key === "End") show(slides.length - 1);
  else if (e.key === "Escape") mode(false);
  else return;
  e.preventDefault();
});
// In slide mode a contents link opens its figure; #slides or #slide-N opens the page in slide mode.
const start = location.hash.match(/^#slides?(?:-(\\d+))?$/);
if (start) { current = start[1] ? Number(start[1]) - 1 : 0; mode(true); }
"""


def _section(r: dict) -> str:
    e = html.escape
    media = [f'<img src="{e(r["figure"])}" alt="{e(r["title"])}">']
    for f in r["files"]:
        if f.endswith(".mp4"):
            media.append(f'<video src="{e(f)}" controls loop muted autoplay playsinline></video>')
        elif f.endswith(".gif"):
            media.append(f'<img src="{e(f)}" alt="{e(r["title"])} (GIF)" class="gif">')
    errors = ", ".join(f"{e(k)}: RMSE {v:.4f}" for k, v in r["errors"].items()) or "—"
    links = [f'<a href="{e(f)}">{e(f)}</a>' for f in r["files"] if not f.endswith(".gif")]
    if r.get("live"):
        links.append(f'<a href="{e(r["live"])}">{e(r["live"])}</a> (live scene)')
    return f"""<section id="{e(r["name"])}">
<h2>{e(r["title"])}</h2>
<div class="media">{"".join(media)}</div>
<p class="caption">{e(r["caption"])}</p>
<dl><dt>command</dt><dd><code>{e(r["command"])}</code></dd>
<dt>time</dt><dd>{r["seconds"]:.1f} s</dd><dt>error</dt><dd>{errors}</dd>
<dt>files</dt><dd>{" · ".join(links) or "—"}</dd></dl>
</section>"""


def handout_html(records: list[dict], seconds: float, small: bool, blender_version: str) -> str:
    """The page: title, what it is, the contents (every figure linked, the slide-mode button), the figures."""
    e = html.escape
    video_note = ("MP4 from Blender's own FFmpeg output" if any(r.get("video") for r in records)
                  else "no MP4: this Blender build has no FFmpeg; GIFs only")
    contents = "\n".join(f'<li><a href="#{e(r["name"])}">{e(r["title"])}</a></li>' for r in records)
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Sampling Lab handout</title>
<style>{STYLE}</style></head><body>
<h1>Sampling Lab: the lecture's figures</h1>
<p>Anti-aliasing and sampling methods, rendered through Cycles with our own sample positions.
Errors are RMSE (linear) against the analytic twin's reference. {len(records)} figures in {seconds:.0f} s
on Blender {e(blender_version)}{" (small test sizes)" if small else ""}; {video_note}.</p>
<nav id="contents" aria-label="Contents"><strong>Contents</strong>
<ol>
{contents}
</ol>
<p><button id="slides-toggle" type="button">Present as slides</button> one figure per screen: arrow keys move,
Escape leaves, S toggles (or open <a href="#slides">index.html#slides</a>).</p></nav>
{"".join(_section(r) for r in records)}
<div id="counter" aria-live="polite"></div>
<script>{SCRIPT}</script>
</body></html>
"""


def write_handout(out, records: list[dict], seconds: float, small: bool, blender_version: str) -> Path:
    """DIR/index.html: every figure and video with its caption, command, time and error (handout_html)."""
    path = Path(out) / "index.html"
    path.write_text(handout_html(records, seconds, small, blender_version))
    return path
