"""Classroom figures: each kind of preset (addon.core.figures.classroom) drawn through Cycles.

``run_preset(name, out_dir, small, progress)`` writes the preset's figure (a PNG); the moving ones
(wagon wheel, flicker, Mitchell's incremental demo) also write a video (video.py: MP4 through
Blender's own FFmpeg output, and an animated GIF). Beside the figure it writes ``<name>.json``: its
files, caption, command, the time it took and the error of each variant against a twin reference,
which the handout (``./scripts/lab classroom --all``) turns into captions. ``progress(done, total)``
is called after each step (a frame, a rendered tile); ``preset_steps`` is the same as a generator of
those steps (the UI's modal operator: Esc between steps). `small` shrinks everything for tests.
Live scenes are classroom_live.py; figures are composed with addon.core.figures.raster.
"""

from __future__ import annotations

import contextlib
import inspect
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.figures import claims
from ..core.figures import raster as figures
from ..core.figures.board_layout import spectrum_line as board_spectrum_line
from ..core.figures.classroom import ADAPTIVE_SPP, PERIODOGRAM_DRAWS, Preset, preset
from ..core.figures.palette import OKABE_ITO
from ..core.measures.metrics import rmse
from ..core.render.exr_io import srgb_bytes, write_png
from ..core.render.render_job import finish, run_render
from ..core.runs.run_request import RunRequest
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
    measured: str = ""  # what the figure's panels measured, in words: appended to the caption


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
    """The one reference of the add-on (core reference_for) through the twin (the evaluator factory): the exact box
    integral where it has one (still scenes), else jittered 1024 spp (moving scenes: 256 spp of 16 time samples per
    frame, the motion-blurred truth)."""
    from ..core.render.reference import reference_for
    from .evaluators import open_evaluator

    moving = time_samples > 1 or frame != spec.frame
    twin, _ = open_evaluator("twin", spec)
    return reference_for(spec, twin, spp=256 if time_samples > 1 else 1024, frame=frame,
                         time_samples=16 if moving else 1)[0]


@contextlib.contextmanager
def _cycles(spec):
    """The Cycles evaluator (the evaluator factory) of a scene built for one figure and removed afterwards."""
    from .evaluators import open_evaluator
    from .scene_builder import scratch_scene

    with scratch_scene(spec) as scene, open_evaluator("cycles", spec, scene)[0] as ev:
        yield ev


def _render(ev, spec, settings: dict) -> np.ndarray:
    """One variant (method, spp, mode, time_samples, frame: RenderSpec settings) of the figure's scene, as a run
    request through the one door (runs.run_request): linear image."""
    settings = dict(settings)
    settings.setdefault("frame", spec.frame)
    if "params" in settings:
        settings["param"] = settings.pop("params")
    req = RunRequest.from_options(settings.pop("method"), spec.name, evaluator="cycles",
                                  resolution=(spec.width, spec.height), **settings)
    return finish(run_render(req.render_spec().validate(), ev)).image


def _measured_sentence(values: dict[str, float], what: str, digits: int = 3) -> str:
    return f"{what}: " + ", ".join(f"{k} {v:.{digits}f}" for k, v in values.items())


def _comparison(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """The reference (what the box filter gives: the exact box integral where the twin has one), then the preset's
    variants of one scene, each with its RMSE and alias energy against that reference; the caption gets them."""
    spec = _scene_spec(p.scene, small)
    images = []
    with _cycles(spec) as ev:
        for _, variant in p.variants:
            images.append(_render(ev, spec, variant))
            yield  # one step done (preset_steps counts it)
    reference = _reference(spec, spec.frame, 1)
    labels = [label for label, _ in p.variants]
    errors = {label: rmse(image, reference) for label, image in zip(labels, images)}
    alias = {label: alias_energy(image, reference, spec) for label, image in zip(labels, images)}
    tiles = [srgb_bytes(reference)] + [srgb_bytes(image) for image in images]
    lines = [["reference", "(box filter)"]] + [[label, f"RMSE {errors[label]:.4f}", f"alias energy {alias[label]:.4f}"]
                                               for label in labels]
    measured = (f"Measured against the reference: {_measured_sentence(errors, 'RMSE')}; "
                f"{_measured_sentence(alias, 'alias energy', 4)}.")
    record: dict = {"alias_energy": {k: round(v, 5) for k, v in alias.items()}}
    left_ref = residual_alias(reference, spec)
    if left_ref is not None:  # what is left past Nyquist, the reference's own included
        left = {label: residual_alias(image, spec) or 0.0 for label, image in zip(labels, images)}
        lines[0].append(f"pattern left {left_ref:.4f}")
        for line, label in zip(lines[1:], labels):
            line.append(f"pattern left {left[label]:.4f}")
        last = labels[-1]
        measured += (f" Pattern left past Nyquist (the low-passed difference from the flat grey an ideal filter "
                     f"gives): reference {left_ref:.4f}, " + ", ".join(f"{k} {v:.4f}" for k, v in left.items())
                     + f": {last} keeps {left[last] / max(left_ref, 1e-9):.1f} times what the box-filtered "
                     "reference itself keeps, the residual aliasing the box filter passes.")
        record["pattern_left"] = {"reference": round(left_ref, 5), **{k: round(v, 5) for k, v in left.items()}}
    figure = figures.labelled_tiles(tiles, lines, 2 if small else 4)
    return _write_figure(out, p.name, figure, errors=errors, measured=measured, record=record)


def alias_energy(image: np.ndarray, reference: np.ndarray, spec) -> float:
    """The study's alias energy (core.study.sweep.alias_energy: RMS of the Gaussian-low-passed error, sigma 2 px,
    where the zone plate's rings pass Nyquist); on another scene the same RMS over the whole frame (the moire
    grid is past Nyquist everywhere). Low-passed, so it counts false rings and bands, and coarse noise."""
    from scipy.ndimage import gaussian_filter

    from ..core.study.sweep import alias_energy as zone_plate_alias

    measured = zone_plate_alias(image, reference, spec)
    if measured is not None:
        return measured
    low = gaussian_filter((np.asarray(image) - reference).mean(axis=2), sigma=2.0)
    return float(np.sqrt(np.mean(low ** 2)))


RESIDUAL_SCENES = {"zone_plate", "moire"}  # scenes whose ideal low-passed image is flat where they pass Nyquist


def residual_alias(image: np.ndarray, spec) -> float | None:
    """What is left of the pattern past Nyquist: alias_energy of the image against the flat grey an ideal low-pass
    filter gives there (zone plate: 0.5, the mean of its rings; moire: the image's mean, the grid's coverage mix).
    The box-filtered reference has some too: a one-pixel box is a poor low-pass and passes part of what lies past
    Nyquist, so no number of samples removes it. None on other scenes (their low frequencies are real)."""
    if spec.kind not in RESIDUAL_SCENES:
        return None
    image = np.asarray(image, dtype=np.float64)[..., :3]
    flat = np.full_like(image, 0.5 if spec.kind == "zone_plate" else float(image.mean()))
    return alias_energy(image, flat, spec)


def _same_spp(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """The same sample count, several methods, one row per scene: the reference, then each method, with its RMSE
    and alias energy under it; the caption gets the measured numbers and what they rank."""
    rows: list = []
    errors, measured, sentences = {}, {}, []
    factor = 2 if small else 3
    for scene in p.scenes:
        spec = _scene_spec(scene, small)
        with _cycles(spec) as ev:
            images = []
            for _, variant in p.variants:
                images.append(_render(ev, spec, variant))
                yield  # one step done (preset_steps counts it)
        reference = _reference(spec, spec.frame, 1)
        labels = [label for label, _ in p.variants]
        r = {label: rmse(image, reference) for label, image in zip(labels, images)}
        a = {label: alias_energy(image, reference, spec) for label, image in zip(labels, images)}
        title = load_scene(scene).title
        errors.update({f"{scene}: {k}": v for k, v in r.items()})
        measured[scene] = {k: {"rmse": round(r[k], 5), "alias_energy": round(a[k], 5)} for k in labels}
        rows.append(f"{title}: {p.variants[0][1]['spp']} samples per pixel each")
        rows.append([figures.magnify(srgb_bytes(reference), factor),
                     *(figures.magnify(srgb_bytes(im), factor) for im in images)])
        rows.append(["reference", *labels])
        rows.append(["(box filter)", *(f"RMSE {r[k]:.4f}" for k in labels)])
        rows.append([None, *(f"alias energy {a[k]:.4f}" for k in labels)])
        best_r, best_a = min(labels, key=r.get), min(labels, key=a.get)
        sentences.append(f"{title}: RMSE " + ", ".join(f"{k} {r[k]:.3f}" for k in labels)
                         + "; alias energy " + ", ".join(f"{a[k]:.4f}" for k in labels)
                         + f". Lowest RMSE: {best_r}; lowest alias energy: {best_a}.")
    figure = figures.compose(rows)
    return _write_figure(out, p.name, figure, errors=errors, record={"measured": measured},
                         measured=" ".join(sentences))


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
        yield  # one step done (preset_steps counts it)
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
    mean = {label: float(np.mean(e)) for label, e in errors.items()}
    measured = (f"Measured over {len(use)} frames against the motion-blurred truth (16 time samples of the twin): "
                f"mean {_measured_sentence(mean, 'RMSE')}.")
    return _write_figure(out, p.name, figure, files=files, text={"video": video[0].text_json()},
                         errors=mean, record=loop, measured=measured)


def _point_set(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """One draw of the method's points beside the periodogram averaged over PERIODOGRAM_DRAWS independent draws
    (seeds from the same root; a deterministic method's draws are one set, its periodogram exact). The caption's
    periodogram claims (the registry's teaching text) are checked on that periodogram (figures.claims) and cited
    with their numbers, with rho and psa's effective Nyquist and oscillation."""
    n = nearest_n(p.method, 64 if small else 256)  # the allowed count nearest (a Fibonacci number, p^2)
    draws = generate_many(p.method, n, PERIODOGRAM_DRAWS, seed=1, domain=p.domain)  # the registry's defaults
    k = 16 if small else 32
    power = figures.mean_periodogram(draws, k)
    identical = bool(all(np.array_equal(draws[0], d) for d in draws[1:]))
    where = " in the disc" if p.domain == "disc" else ""
    numbers = claims.point_set_numbers(draws, p.domain)
    notes = (f"rho {numbers['rho']:.2f}{where} (mean of {PERIODOGRAM_DRAWS})",
             ("square preimage: " if p.domain == "disc" else "") + board_spectrum_line(numbers))
    figure = figures.point_set_figure(draws[0], f"{METHODS[p.method].label}{where}: {n} points",
                                      160 if small else 320, k, power=power, draws=PERIODOGRAM_DRAWS,
                                      identical=identical, notes=notes)
    radius = np.hypot(*np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1)))
    low = float(power[(radius > 0) & (radius <= k / 8)].mean())  # white noise: 1 at every frequency
    peak = float(power.max() / power[radius > 0].mean())
    what = "the one set's periodogram (deterministic: every draw is this set)" if identical else \
        f"the periodogram averaged over {PERIODOGRAM_DRAWS} independent draws"
    measured = (f"Measured on {what}: mean power at the lowest frequencies (0 < |k| <= {k // 8}) {low:.2f} "
                f"(white noise 1; below 1 is the dark centre of a blue-noise or stratified pattern), strongest peak "
                f"{peak:.1f} times the mean power.")
    checked = claims.check(METHODS[p.method].look_for, power) if p.domain == "square" else []
    if p.domain == "disc":
        outline = claims.disc_outline(power, n)
        numbers.update({key: outline[key] for key in ("ring1", "outline", "inner", "inner_to")})
    measured = " ".join(filter(None, [measured, claims.claims_sentence(checked),
                                      claims.numbers_sentence(numbers, PERIODOGRAM_DRAWS, p.domain)]))
    return _write_figure(out, p.name, figure, measured=measured,
                         record={"periodogram_draws": PERIODOGRAM_DRAWS, "points": n, "domain": p.domain,
                                 "periodogram_draws_identical": identical, "low_frequency_power": round(low, 4),
                                 "peak_over_mean": round(peak, 2), "claims": checked,
                                 **{key: round(v, 4) for key, v in numbers.items()}})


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
    from scipy.spatial import cKDTree

    def closest(q: np.ndarray) -> float:  # the closest pair's distance, in units of the spacing 1/sqrt(n)
        return float(cKDTree(q).query(q, k=2)[0][:, 1].min() * np.sqrt(len(q)))

    spread = {n: closest(pts[:n]) for n in counts}
    randoms = {n: closest(generate_many("random", n, 1, seed=1)[0]) for n in counts}
    measured = ("Measured: the closest two points of each prefix, in units of the spacing 1/sqrt(n): "
                + ", ".join(f"{n}: {d:.2f}" for n, d in spread.items()) + " (uniform random points: "
                + ", ".join(f"{d:.2f}" for d in randoms.values()) + ").")
    return _write_figure(out, p.name, figure, files=files + [out / f"{p.name}.blend"], measured=measured,
                         text={"video": video[0].text_json()},
                         record={"loop_frames": len(video), "mp4_loops": MP4_LOOPS if ffmpeg_available() else 0,
                                 "closest_pair_over_spacing": {str(n): round(d, 3) for n, d in spread.items()}})


def _adaptive(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """The lecture's adaptive example (1 spp | 1/2 spp | adaptive | map) with uniform jitter at the same
    total samples beside the adaptive image, each with its RMSE against the exact box integral."""
    from ..core.refine.adaptive import adaptive_render, half_spp_image
    from ..core.refine.requests import pixel_centres

    spec = _scene_spec(p.scene, small, (48, 32) if small else (96, 64))
    w, h = spec.width, spec.height
    budget = w * h * ADAPTIVE_SPP
    with _cycles(spec) as ev:
        one = pixel_centres(ev, w, h)
        half = half_spp_image(ev, w, h)
        uniform = _render(ev, spec, {"method": "jitter", "spp": ADAPTIVE_SPP, "mode": "shift"})
        req = RunRequest.from_options("adaptive", spec.name, base="sobol", initial=2, budget=budget,
                                      criterion="contrast,gradient:0.5", resolution=(w, h))  # the one door
        result = finish(adaptive_render(req.refinement_spec(w, h), ev, w, h))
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
    measured = (f"Measured against the exact box integral: {_measured_sentence(errors, 'RMSE', 4)}; adaptive used "
                f"{result.total_samples} samples, uniform jitter {budget}.")
    return _write_figure(out, p.name, figures.labelled_tiles(panels, labels, 2 if small else 4), errors=errors,
                         measured=measured)


WHITTED_PHASES = {1: OKABE_ITO["blue"], 2: OKABE_ITO["bluish_green"], 3: OKABE_ITO["vermillion"]}


def _whitted(p: Preset, out: Path, small: bool, tick) -> Outcome:
    """Whitted's recursive refinement: the samples of phases I, II, III over the image, over the outline of the
    true geometry (the scene's analytic twin on the magnified grid), and how many samples land on a thin line."""
    from ..core.refine.whitted import whitted_render
    from .evaluators import open_evaluator

    spec = _scene_spec(p.scene, small, (12, 8) if small else (24, 16))
    with _cycles(spec) as ev:
        rspec = RunRequest.from_options("whitted", spec.name, depth=2, threshold=0.2).refinement_spec(spec.width,
                                                                                                     spec.height)
        result = finish(whitted_render(rspec, ev, spec.width, spec.height))
    factor, unit = (16 if small else 32), 2 ** 3
    twin, _ = open_evaluator("twin", spec)
    rows, cols = np.indices((spec.height * factor, spec.width * factor))
    truth = twin.values((cols + 0.5) / factor, (rows + 0.5) / factor)
    pts = np.asarray(result.samples, dtype=np.float64).reshape(-1, 3)
    at = twin.values(pts[:, 0] / unit, pts[:, 1] / unit)
    line = np.asarray(spec.params.get("line_color", [np.nan] * 3), dtype=np.float64)
    on_line = int(np.all(np.isclose(at[:, :3], line), axis=1).sum())
    line_px = int(np.all(np.isclose(truth[..., :3], line), axis=-1).sum())
    counts = " + ".join(str(c) for c in result.counts)
    lines = [f"phases I (blue), II (green), III (vermillion): {counts} = {result.total} of {result.possible} samples",
             f"outline: the true edge and thin lines; {on_line} of {result.total} samples land on a thin line"]
    figure = figures.phase_figure(srgb_bytes(result.image), result.samples, factor, unit, lines, WHITTED_PHASES,
                                  truth=truth)
    share = line_px / truth[..., 0].size
    measured = (f"Measured: {result.total} of {result.possible} possible samples ({counts} in phases I, II, III); "
                f"{on_line} of them land on a thin line, which covers {share:.1%} of the picture (the outline "
                "shows where the true lines run).")
    return _write_figure(out, p.name, figure, measured=measured,
                         record={"samples": result.total, "possible": result.possible, "on_thin_line": on_line,
                                 "thin_line_share": round(share, 4)})


MAKERS = {"comparison": _comparison, "same_spp": _same_spp,
          "frames": _frames, "points": _point_set, "mitchell": _mitchell_incremental,
          "adaptive": _adaptive, "whitted": _whitted}  # one figure maker per kind of preset


def preset_steps(name: str, out_dir, small: bool = False):
    """run_preset as a generator: yields (done, total) after each of the preset's steps (Preset.steps; a maker
    that is a generator yields once a step), returns the figure's path. Closing it between steps stops the
    preset there (its scratch scenes are removed; what it wrote so far stays in out_dir)."""
    p = preset(name)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    total, done = p.steps(small), 0

    def tick() -> None:  # a maker that is not a generator may still count its steps
        nonlocal done
        done = min(done + 1, total)

    t0 = time.perf_counter()
    made = MAKERS[p.kind](p, out, small, tick)
    if inspect.isgenerator(made):
        while True:
            try:
                next(made)
            except StopIteration as stop:
                outcome = stop.value
                break
            tick()
            yield done, total
    else:
        outcome = made
    seconds = time.perf_counter() - t0
    if done < total:
        yield total, total
    caption = " ".join(filter(None, [p.caption, outcome.measured]))  # the preset's words, then its numbers
    record = {"name": name, "title": p.title, "caption": caption, "command": p.command(small),
              "seconds": round(seconds, 2), "errors": {k: round(v, 5) for k, v in outcome.errors.items()},
              "figure": outcome.figure.name, "files": [Path(f).name for f in outcome.files],
              "video": ffmpeg_available() or None, "text": outcome.text, **outcome.record}
    (out / f"{name}.json").write_text(json.dumps(record, indent=2))
    return outcome.figure


def run_preset(name: str, out_dir, small: bool = False, progress=None) -> Path:
    """Write the preset's figure (and videos); returns the figure's path. DIR/<name>.json records
    the files, caption, command, seconds and errors (RMSE against the twin reference).
    progress(done, total) is called after each of the preset's steps (Preset.steps)."""
    steps = preset_steps(name, out_dir, small)
    while True:
        try:
            done, total = next(steps)
        except StopIteration as stop:
            return stop.value
        if progress is not None:
            progress(done, total)


def write_live(name: str, out: Path) -> Path:
    """DIR/<name>_live.blend: the preset as a live scene in an otherwise empty file."""
    import bpy

    from .classroom_live import open_live
    from .evaluator import quiet_stdout

    bpy.ops.wm.read_homefile(use_empty=True)
    _register_settings()
    scene = open_live(name)
    for other in [s for s in bpy.data.scenes if s != scene]:
        bpy.data.scenes.remove(other)
    path = (Path(out) / f"{name}_live.blend").resolve()
    with quiet_stdout():
        bpy.ops.wm.save_as_mainfile(filepath=str(path), check_existing=False, copy=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    return path


def _register_settings() -> None:
    """Register the add-on from the checkout (once) so scene.sampling_lab holds the preset's settings; the installed
    extension reads the same property group back from the .blend."""
    import bpy

    if hasattr(bpy.types.Scene, "sampling_lab"):
        return
    from .. import register

    register()


def _follow(bar, before: int = 0):
    """A run_preset progress callback moving bar to before + the preset's steps done."""
    def progress(done: int, total: int) -> None:
        bar.n = before + done
        bar.refresh()
    return progress


def run_one(name: str, out: Path, small: bool, bar) -> Path:
    """One preset's figure with bar(total, name) following its steps."""
    with bar(preset(name).steps(small), name) as b:
        return run_preset(name, out, small=small, progress=_follow(b))


def run_all(out: Path, small: bool, bar, say=None, live: bool = True) -> list[dict]:
    """Every preset (one progress bar(total, label) over all their steps, with ETA), its live scene, then
    DIR/index.html (core.figures.handout). say(line): one line per finished preset (where no bar is shown)."""
    import bpy

    from ..core.figures.classroom import PRESETS
    from ..core.figures.handout import write_handout

    out = Path(out)
    records = []
    t_all = time.perf_counter()
    with bar(sum(p.steps(small) for p in PRESETS.values()), "classroom") as b:
        for name, p in PRESETS.items():
            b.set_postfix_str(name)
            before = b.n
            run_preset(name, out, small=small, progress=_follow(b, before))
            record = json.loads((out / f"{name}.json").read_text())
            if live:
                record["live"] = write_live(name, out).name
                (out / f"{name}.json").write_text(json.dumps(record, indent=2))
            records.append(record)
            _follow(b, before)(p.steps(small), p.steps(small))
            if say is not None:
                say(f"{name}: {out / record['figure']} ({record['seconds']:.1f} s)")
    write_handout(out, records, time.perf_counter() - t_all, small, bpy.app.version_string)
    return records
