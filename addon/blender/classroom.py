"""Classroom figures: each kind of preset (addon.core.figures.classroom) drawn through Cycles.

``run_preset(name, out_dir, small, progress)`` writes the preset's figure (a PNG); the moving ones
(wagon wheel, flicker, Mitchell's incremental demo) also write a video (video.py: MP4 through
Blender's own FFmpeg output, and an animated GIF). Beside the figure it writes ``<name>.json``: its
files, caption, command, the time it took and the error of each variant against a twin reference,
which the handout (``./scripts/lab classroom --all``) turns into captions. ``progress(done, total)``
is called after each step (a frame, a rendered tile). `small` shrinks everything for tests.
Live scenes are classroom_live.py; figures are composed with addon.core.figures.raster.
"""

from __future__ import annotations

import contextlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.figures import raster as figures
from ..core.figures.classroom import ADAPTIVE_SPP, Preset, preset
from ..core.figures.palette import OKABE_ITO
from ..core.measures.metrics import rmse
from ..core.render.exr_io import srgb_bytes, write_png
from ..core.render.render_job import RenderSpec, finish, run_render
from ..core.samplers.registry import METHODS, generate_many, nearest_n
from ..core.scenes.scene_spec import load_scene
from .classroom_live import mitchell_points, reveal_scene
from .video import MP4_LOOPS, ffmpeg_available, write_videos


@dataclass
class Outcome:
    """What a preset wrote: its figure first, then videos and other files; errors per variant."""

    figure: Path
    files: list[Path] = field(default_factory=list)
    errors: dict[str, float] = field(default_factory=dict)
    text: dict[str, dict] = field(default_factory=dict)  # where the labels went: figures.Figure.text_json()
    record: dict = field(default_factory=dict)  # more fields for <name>.json (periodogram_draws, loop_frames, ...)


def _write_figure(out: Path, name: str, figure: figures.Figure, **more) -> Outcome:
    """DIR/<name>.png from a composed figure; the Outcome keeps its label layout (and more's fields)."""
    path = out / f"{name}.png"
    write_png(path, srgb8=figure.pixels)
    text = dict(more.pop("text", {}), figure=figure.text_json())
    return Outcome(path, text=text, **more)


def _scene_spec(name: str, small: bool, resolution=None):
    spec = load_scene(name)
    if resolution:
        spec.resolution = resolution
    elif small:
        spec.resolution = (max(8, spec.width // 2), max(8, spec.height // 2))
    return spec


def _reference(spec, frame: int, time_samples: int) -> np.ndarray:
    """The twin's answer: the exact box integral where it has one (still scenes), else jittered
    1024 spp (moving scenes: 16 time samples per frame, the motion-blurred truth)."""
    from ..core.scenes.twins import TwinEvaluator

    ev = TwinEvaluator(spec)
    if time_samples == 1 and frame == spec.frame:
        exact = ev.box_integral()
        if exact is not None:
            return exact
    run = RenderSpec(scene=spec.name, method="jitter", spp=256 if time_samples > 1 else 1024, mode="shift",
                     seed=987, width=spec.width, height=spec.height, frame=frame, time_samples=16)
    return finish(run_render(run, ev)).image


@contextlib.contextmanager
def _cycles(spec):
    """The Cycles evaluator of a scene built for one figure and removed afterwards."""
    from .evaluator import CyclesEvaluator
    from .scene_builder import scratch_scene

    with scratch_scene(spec) as scene, CyclesEvaluator(scene) as ev:
        yield ev


def _render(ev, spec, settings: dict) -> np.ndarray:
    """One RenderSpec variant (method, spp, mode, time_samples, frame) of the figure's scene: linear image."""
    settings = dict(settings)
    run = RenderSpec(scene=spec.name, width=spec.width, height=spec.height, frame=settings.pop("frame", spec.frame),
                     **settings)
    return finish(run_render(run, ev)).image


def _comparison(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """The preset's variants of one scene side by side, each with its RMSE against the twin's reference."""
    spec = _scene_spec(p.scene, small)
    images = []
    with _cycles(spec) as ev:
        for _, variant in p.variants:
            images.append(_render(ev, spec, variant))
            tick()
    reference = _reference(spec, spec.frame, 1)
    labels = [label for label, _ in p.variants]
    errors = {label: rmse(image, reference) for label, image in zip(labels, images)}
    figure = figures.labelled_tiles([srgb_bytes(image) for image in images], labels, 2 if small else 4)
    return _write_figure(out, p.name, figure, errors=errors)


def frame_renders(p: Preset, small: bool, labels=None, with_reference: bool = False, resolution=None):
    """(frame, {label: linear image}, reference or None) for each frame of a frames preset, the rows
    (its variants, or those in labels) rendered through Cycles; the reference is the twin's motion-blurred
    truth (16 time samples)."""
    spec = _scene_spec(p.scene, small, resolution)
    rows = [(label, v) for label, v in p.variants if labels is None or label in labels]
    with _cycles(spec) as ev:
        for f in p.frames_for(small):
            images = {label: _render(ev, spec, dict(v, frame=f)) for label, v in rows}
            yield f, images, _reference(spec, f, 16) if with_reference else None


def _frames(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """Consecutive frames per row (temporal alias): a video of every frame (rows stacked; forward and back
    with p.there_and_back) and a PNG strip of the frames in p.strip; the error of a row is its mean RMSE
    over the frames."""
    use = list(p.frames_for(small))
    tiles = {label: [] for label, _ in p.variants}
    errors: dict[str, list[float]] = {label: [] for label in tiles}
    for _, images, reference in frame_renders(p, small, with_reference=True):
        for label, image in images.items():
            tiles[label].append(srgb_bytes(image))
            errors[label].append(rmse(image, reference))
        tick()
    video = [figures.frame_strip([str(f)], [(label, [row[i]]) for label, row in tiles.items()], 2 if small else 4)
             for i, f in enumerate(use)]
    if p.there_and_back:
        video += video[-2:0:-1]
    files = write_videos([v.pixels for v in video], out, p.name, p.fps)
    loop = {"loop_frames": len(video), "mp4_loops": MP4_LOOPS if ffmpeg_available() else 0}
    shown = [f for f in p.strip if f in use] or use[: min(5, len(use))]
    figure = figures.frame_strip([str(f) for f in shown],
                                 [(label, [row[use.index(f)] for f in shown]) for label, row in tiles.items()],
                                 2 if small else 3)
    return _write_figure(out, p.name, figure, files=files, text={"video": video[0].text_json()},
                         errors={label: float(np.mean(e)) for label, e in errors.items()}, record=loop)


PERIODOGRAM_DRAWS = 16  # independent draws averaged in a point-set figure's periodogram


def _point_set(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """One draw of the method's points beside the periodogram averaged over PERIODOGRAM_DRAWS independent draws
    (seeds from the same root; a deterministic method's draws are one set, its periodogram exact)."""
    n = nearest_n(p.method, 64 if small else 256)  # the allowed count nearest (a Fibonacci number, p^2)
    draws = generate_many(p.method, n, PERIODOGRAM_DRAWS, seed=1)  # the registry's default parameters
    k = 16 if small else 32
    power = figures.mean_periodogram(draws, k)
    identical = bool(all(np.array_equal(draws[0], d) for d in draws[1:]))
    figure = figures.point_set_figure(draws[0], f"{METHODS[p.method].label}: {n} points", 160 if small else 320,
                                      k, power=power, draws=PERIODOGRAM_DRAWS, identical=identical)
    return _write_figure(out, p.name, figure, record={"periodogram_draws": PERIODOGRAM_DRAWS, "points": n,
                                                      "periodogram_draws_identical": identical})


def _mitchell_incremental(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """Best candidate (q = 10) at 10, 40, 160, 640, 2560 samples: prefixes of one progressive run,
    as a PNG, as a video in which the points arrive in generation order (holding at each of the
    lecture's counts), and a .blend in which they appear over the timeline (index attribute)."""
    import bpy

    from .evaluator import quiet_stdout
    from .scene_builder import remove_scene

    counts = [10, 40, 160] if small else [10, 40, 160, 640, 2560]
    pts = mitchell_points(counts[-1])
    figure = figures.prefix_panels(pts, counts, 150 if small else 360)
    scene = reveal_scene(pts, frames=48)
    with quiet_stdout():
        bpy.ops.wm.save_as_mainfile(filepath=str((out / f"{p.name}.blend").resolve()), check_existing=False,
                                    copy=True)
    remove_scene(scene)
    steps = sorted(set(np.round(np.geomspace(counts[0], counts[-1], 12 if small else 40)).astype(int)) | set(counts))
    video = figures.reveal_frames(pts, steps, 200 if small else 540, "best candidate: {n} samples",
                                  hold=dict.fromkeys(counts, 8))  # hold at the lecture's counts
    files = write_videos([v.pixels for v in video], out, p.name, 8)
    return _write_figure(out, p.name, figure, files=files + [out / f"{p.name}.blend"],
                         text={"video": video[0].text_json()},
                         record={"loop_frames": len(video), "mp4_loops": MP4_LOOPS if ffmpeg_available() else 0})


def _adaptive(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """The lecture's adaptive example (1 spp | 1/2 spp | adaptive | map) with uniform jitter at the same
    total samples beside the adaptive image, each with its RMSE against the exact box integral."""
    from ..core.refine.adaptive import AdaptiveSpec, adaptive_render, half_spp_image

    spec = _scene_spec(p.scene, small, (48, 32) if small else (96, 64))
    w, h = spec.width, spec.height
    budget = w * h * ADAPTIVE_SPP
    with _cycles(spec) as ev:
        rows, cols = np.indices((h, w))
        centres = np.stack([cols.ravel(), rows.ravel()], axis=1)
        one = ev.render_points(centres, np.full((w * h, 2), 0.5))[:, :3].reshape(h, w, 3)
        half = half_spp_image(ev, w, h)
        uniform = _render(ev, spec, {"method": "jitter", "spp": ADAPTIVE_SPP, "mode": "shift"})
        result = finish(adaptive_render(AdaptiveSpec(base="sobol", initial=2, budget=budget,
                                                     criteria={"contrast": 1.0, "gradient": 0.5}), ev, w, h))
    reference = _reference(spec, spec.frame, 1)
    jitter = f"uniform jitter {ADAPTIVE_SPP} spp"
    images = {"1 spp": one, "1/2 spp": half, jitter: uniform, "adaptive": result.image}
    errors = {k: rmse(v, reference) for k, v in images.items()}
    spp_map = result.spp_map
    panels = [srgb_bytes(v) for v in images.values()] + [figures.false_colour(spp_map, 0.0)]
    notes = [["pixel centres"], ["every other pixel,", "the rest interpolated"], [f"{budget} samples"],
             [f"{result.total_samples} samples"]]
    labels = [[k if k != "adaptive" else f"adaptive {result.mean_spp:.1f} spp", *note,
               f"RMSE {errors[k]:.4f}"] for k, note in zip(images, notes)]
    labels.append(["samples per pixel", f"dark 0 .. yellow {int(spp_map.max())}"])
    return _write_figure(out, p.name, figures.labelled_tiles(panels, labels, 2 if small else 4), errors=errors)


WHITTED_PHASES = {1: OKABE_ITO["blue"], 2: OKABE_ITO["bluish_green"], 3: OKABE_ITO["vermillion"]}


def _whitted(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """Whitted's recursive refinement: the samples of phases I, II, III over the image."""
    from ..core.refine.whitted import WhittedSpec, whitted_render

    spec = _scene_spec(p.scene, small, (12, 8) if small else (24, 16))
    with _cycles(spec) as ev:
        result = finish(whitted_render(WhittedSpec(depth=2, threshold=0.2), ev, spec.width, spec.height))
    counts = " + ".join(str(c) for c in result.counts)
    label = f"phases I (blue), II (green), III (red): {counts} = {result.total} of {result.possible} samples"
    figure = figures.phase_figure(srgb_bytes(result.image), result.samples, 16 if small else 32, 2 ** 3, label,
                                  WHITTED_PHASES)
    return _write_figure(out, p.name, figure)


MAKERS = {"comparison": _comparison, "frames": _frames, "points": _point_set, "mitchell": _mitchell_incremental,
          "adaptive": _adaptive, "whitted": _whitted}  # one figure maker per kind of preset


def run_preset(name: str, out_dir, small: bool = False, progress=None) -> Path:
    """Write the preset's figure (and videos); returns the figure's path. DIR/<name>.json records
    the files, caption, command, seconds and errors (RMSE against the twin reference).
    progress(done, total) is called after each of the preset's steps (Preset.steps)."""
    p = preset(name)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    total, done = p.steps(small), 0

    def tick() -> None:
        nonlocal done
        done = min(done + 1, total)
        if progress is not None:
            progress(done, total)

    t0 = time.perf_counter()
    outcome = MAKERS[p.kind](p, out, small, tick)
    seconds = time.perf_counter() - t0
    if progress is not None and done < total:
        progress(total, total)
    record = {"name": name, "title": p.title, "caption": p.caption, "command": p.command(small),
              "seconds": round(seconds, 2), "errors": {k: round(v, 5) for k, v in outcome.errors.items()},
              "figure": outcome.figure.name, "files": [Path(f).name for f in outcome.files],
              "video": ffmpeg_available() or None, "text": outcome.text, **outcome.record}
    (out / f"{name}.json").write_text(json.dumps(record, indent=2))
    return outcome.figure
