"""A comparison run: several methods x spp counts of one scene into a results folder.

Layout of a results folder (what boards and the study read):
  DIR/reference.exr               the reference image (exact box integral or a cached render)
  DIR/reference.json              how the reference was made
  DIR/<method>_<spp>/image.exr    float32 linear, image.png sRGB, run.json (spec, errors, timings)
A result whose run.json holds the same identity (spec, scene content hash, evaluator, Blender
version) is reused, not rendered again; its checkpoint is resumed only if it has that identity.
Times belong to the method: each result's first render (the one that makes the image) is a discarded
warm-up, so Cycles' start-up, a shader compile or a first call lands there, and its seconds are the
median of time_repeats() further renders (study.timed, the study's rule), split into generation /
render / accumulate.
One run at a time writes into a results folder (run_folder.out_lock).
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..measures.metrics import error_summary
from ..render.contracts import Progress, RenderResult
from ..render.exr_io import atomic_write_text, read_exr, write_exr, write_png
from ..render.render_job import Interrupted, RenderSpec, run_identity, run_render
from ..render.run_folder import out_lock, read_run, write_run
from ..runs.request import CYCLES_ROWS, IDENTITY
from ..runs.run_request import RunRequest
from ..samplers.decorrelation import is_points
from ..samplers.registry import METHODS
from .sweep import NATIVE, Timing, parse_row, time_repeats, timed


def native_pattern(name: str) -> tuple[bool, str | None]:
    """(True, PATTERN or None) for a column "cycles_native[:PATTERN]" (Cycles' own sampler), else (False, None)."""
    base, _, pattern = parse_row(name) if name.startswith(NATIVE) else (name, None, None)
    return base == NATIVE, pattern


def result_key(method_name: str, spp: int) -> str:
    """A result's folder name (a column "cycles_native:X" becomes "cycles_native-X": no ':' in paths; a point file
    "points-<its stem>-<8 hex of its sha256>")."""
    if is_points(method_name):
        from ..samplers.point_files import file_sha256

        path = Path(method_name.partition(":")[2])
        return f"points-{path.stem}-{file_sha256(path)[:8]}_{spp}"
    return f"{method_name.replace(':', '-')}_{spp}"


def result_dir(out: Path, method_name: str, spp: int) -> Path:
    return Path(out) / result_key(method_name, spp)


def write_reference(out: Path, image: np.ndarray, how: dict) -> None:
    write_exr(Path(out) / "reference.exr", image, {"sampling_lab_reference": json.dumps(how, default=str)})
    write_png(Path(out) / "reference.png", image)
    atomic_write_text(Path(out) / "reference.json", json.dumps(how, indent=2, default=str))


def load_reference(out: Path) -> np.ndarray:
    path = Path(out) / "reference.exr"
    if not path.is_file():
        raise ValueError(f"results: {out} has no reference.exr; it is not a results folder")
    return read_exr(path)[0][..., :3].astype(np.float64)


def comparison_requests(scene: str, plan: list[tuple[str, int]], evaluator: str = "cycles", *, mode: str | None = None,
                        filter_name: str | None = None, seed: int | None = None, width: int = 1,
                        height: int = 1) -> list[RunRequest]:
    """One run request per (row, spp) of a comparison, through the one door: compare's options are every column's,
    so an option a column does not use (--mode or a filter other than box for Cycles' own sampler) is refused
    naming it and the column; a method@mode column keeps its own mode."""
    requests = []
    for name, spp in plan:
        cycles = name.partition(":")[0] in CYCLES_ROWS
        requests.append(RunRequest.from_options(
            name, scene, evaluator=evaluator, spp=spp, mode=None if "@" in name else mode, seed=seed,
            resolution=(width, height),
            filter=None if cycles and filter_name in (None, "box") else filter_name))
    return requests


def check_plan(methods: list[str], spps: list[int], evaluator: str = "cycles", **options) -> list[RunRequest]:
    """Every column x spp through the door (comparison_requests); ValueError naming the option and the row."""
    from ..render.render_job import MAX_SPP

    if not methods or not spps:
        raise ValueError("plan: needs at least one method and one spp value")
    for spp in spps:
        if isinstance(spp, bool) or not isinstance(spp, (int, np.integer)) or not 1 <= spp <= MAX_SPP:
            raise ValueError(f"spp: must be an integer in [1, {MAX_SPP}], got {spp!r}")
    return comparison_requests("", [(m, int(k)) for m in methods for k in spps], evaluator, **options)


MAX_MAGNIFY = 32
MAX_BOARD_SIDE = 16384


def check_comparison(scenes: list[str], plan: list[tuple[str, int]], evaluator: str, *, mode=None, filter_name=None,
                     seed=None, resolution=None, reference_spp: int = 4096, magnify: int | None = None) -> None:
    """A whole compare (several scenes, each with the plan's columns) checked before any work: one line naming the
    bad option (and the row), nothing written."""
    from ..render.render_job import MAX_SPP
    from ..scenes.scene_spec import load_scene
    from .sweep import time_repeats

    spps = sorted({k for _, k in plan})
    if len(scenes) > 1 and len(spps) != 1:
        raise ValueError("spp: with several scenes the rows are scenes; give one spp value")
    check_plan(sorted({m for m, _ in plan}), spps, evaluator, mode=mode, filter_name=filter_name, seed=seed)
    if isinstance(reference_spp, bool) or not isinstance(reference_spp, int) or not 1 <= reference_spp <= MAX_SPP:
        raise ValueError(f"reference-spp: must be an integer in [1, {MAX_SPP}], got {reference_spp!r}")
    time_repeats()  # SAMPLING_LAB_TIME_REPEATS, checked before any render
    for name in scenes:
        w, h = resolution or load_scene(name).resolution
        comparison_requests(name, plan, evaluator, mode=mode, filter_name=filter_name, seed=seed, width=w, height=h)
        if magnify is not None:
            if isinstance(magnify, bool) or not isinstance(magnify, int) or not 1 <= magnify <= MAX_MAGNIFY:
                raise ValueError(f"magnify: must be an integer in [1, {MAX_MAGNIFY}], got {magnify!r}")
            side = max(w, h) * magnify
            if side > MAX_BOARD_SIDE:
                raise ValueError(f"magnify: {magnify}x makes {w}x{h} tiles {side} px wide; the limit is "
                                 f"{MAX_BOARD_SIDE} px")


@dataclass
class ComparisonResult:
    """One result of a comparison: what DIR/<method>_<spp>/run.json holds (run_folder.write_run writes it,
    with the timing as ``timing_s``: the medians of generation / render / accumulate, their total, the
    repeats, the discarded warm-up's seconds and the kept runs)."""

    spec: dict[str, Any]
    evaluator: str
    label: str
    samples: int
    stats: dict[str, Any]
    errors: dict[str, float]
    timing: Timing
    identity: dict[str, Any]
    folder: Path

    @classmethod
    def from_record(cls, record: dict[str, Any], folder) -> ComparisonResult:
        return cls(record["spec"], record["evaluator"], record["label"], record["samples"], record["stats"],
                   record["errors"], Timing.from_json(record.get("timing_s", {})), record["identity"], Path(folder))

    def write(self, image: np.ndarray) -> ComparisonResult:
        """image.exr, image.png and run.json into the result's folder."""
        body = {k: getattr(self, k) for k in ("spec", "evaluator", "label", "samples", "stats", "errors")}
        write_run(self.folder, image, self.identity, body, self.timing.as_json())
        return self

    def line(self) -> str:
        """One printed line: method, spp, errors, seconds and their split."""
        t = self.timing
        return (f"{self.spec['method']:>15} {self.spec['spp']:>5} spp  RMSE {self.errors['rmse']:.4f} "
                f"(one draw, seed {self.spec.get('seed', 0)})  "
                f"dE {self.errors['delta_e_mean']:.2f}  {t.total:.2f} s = gen {t.generation:.2f} + "
                f"render {t.render:.2f} + acc {t.accumulate:.2f} s (median of {t.repeats}"
                + ("" if t.warmup is None else f"; warm-up {t.warmup:.2f} s") + ")")


def _reusable(folder: Path, identity: dict) -> ComparisonResult | None:
    """The folder's result where it describes the same run (identity), its image exists and its time is a
    median after a warm-up (results timed before warm-ups were discarded are rendered again)."""
    record = read_run(folder)
    if record is not None and record.get("identity") == json.loads(json.dumps(identity, default=str)) \
            and (folder / "image.exr").is_file() and "repeats" in record.get("timing_s", {}):
        return ComparisonResult.from_record(record, folder)
    return None


def render_once(spec: RenderSpec, evaluator, progress=None, job=None) -> tuple[RenderResult, dict[str, float]]:
    """One render (job: a run_render generator; default a fresh one without checkpoint): its RenderResult
    and seconds per part, with the evaluator's finer split (Cycles: cycles, read, write_positions)."""
    before = dict(getattr(evaluator, "timing", {}))
    final: Any = None
    for final in job or run_render(spec, evaluator):
        if progress and not final.done:
            progress(final)
    parts = dict(final.timing)
    parts.update({k: v - before.get(k, 0.0) for k, v in getattr(evaluator, "timing", {}).items()})
    return final, parts


def native_render(evaluator, spp: int, seed: int, camera: str | None = None) -> tuple[np.ndarray, dict[str, float]]:
    """One render of Cycles' own sampler (BOX, the scene's sampling pattern): (image, seconds per part);
    camera "identity": through the identity OSL camera (the route our own positions take)."""
    t = time.perf_counter()
    image = np.asarray(evaluator.render_native(spp, "BOX", 1.0, seed=seed, camera=camera))[..., :3].astype(np.float64)
    return image, {"generation": 0.0, "render": time.perf_counter() - t, "accumulate": 0.0}


def run_job(spec: RenderSpec, evaluator, folder: Path, reference: np.ndarray, progress=None,
            identity: dict | None = None, route: str | None = None) -> ComparisonResult:
    """Render one result (or reuse it), write its files, return it. The first render makes the image
    (checkpointed, resumable) and is the warm-up; then time_repeats() renders give the median times.
    identity: its run request's (RunRequest.identity), else the spec's run_identity."""
    folder.mkdir(parents=True, exist_ok=True)
    identity = identity or run_identity(spec, evaluator)
    found = _reusable(folder, identity)
    if found is not None:
        return found
    checkpoint = folder / "checkpoint.npz"
    job = run_render(spec, evaluator, checkpoint=checkpoint, resume=True, identity=identity,
                     restart_hint=f"delete {checkpoint} to start this result over",
                     continue_hint="rerun the same command to continue")
    (folder / "run.json").unlink(missing_ok=True)
    repeats = time_repeats()

    def report(offset: int):  # one progress over the image's render and the timed ones
        return progress and (lambda s: progress(Progress(offset + s.passes_done, (1 + repeats) * spec.spp)))

    def again(i: int):
        try:
            return render_once(spec, evaluator, report((1 + i) * spec.spp))
        except Interrupted:
            raise Interrupted(f"the image is kept in {checkpoint} (cut while timing it); "
                              "rerun the same command to continue") from None

    final, timing = timed(lambda: render_once(spec, evaluator, report(0), job), again, repeats)
    label = Path(spec.method.partition(":")[2]).name if is_points(spec.method) else METHODS[spec.method].label
    stats = dict(final.stats, route=route) if route else final.stats
    result = ComparisonResult(asdict(spec), identity["evaluator"], label,
                              final.stats["samples"], stats, error_summary(final.image, reference), timing,
                              identity, folder).write(final.image)
    checkpoint.unlink(missing_ok=True)
    return result


def run_comparison(scene: str, methods: list[str], spps: list[int], out: Path, evaluator, reference: np.ndarray,
                   *, mode: str | None = None, filter_name: str | None = None, seed: int | None = None, width: int,
                   height: int, pairs: list[tuple[str, int]] | None = None, progress=None):
    """Yield one record per (method, spp) as it finishes; pairs overrides the full product. Each result is a run
    request (comparison_requests) of the evaluator's kind, run or reused by its identity()."""
    from ..render.render_job import evaluator_identity

    plan = pairs or [(m, k) for k in spps for m in methods]
    check_plan(sorted({m for m, _ in plan}), sorted({k for _, k in plan}))
    kind = evaluator_identity(evaluator)["evaluator"]
    requests = [r.resolved(width, height, 1) for r in comparison_requests(
        scene, plan, kind, mode=mode, filter_name=filter_name, seed=seed, width=width, height=height)]
    if any(r.kind in CYCLES_ROWS for r in requests) and not hasattr(evaluator, "render_native"):
        raise ValueError("methods: cycles_native columns are Cycles' own sampler; they need --evaluator cycles")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with out_lock(out):
        yield from _run_plan(scene, plan, requests, out, evaluator, reference, pairs, progress)


def _run_plan(scene, plan, requests, out, evaluator, reference, pairs, progress):
    label = Path(scene).stem if str(scene).endswith(".toml") else scene
    layout = {"scene": label, "columns": list(dict.fromkeys(m for m, _ in plan)),
              "rows": list(dict.fromkeys(k for _, k in plan)), "results": [result_key(m, k) for m, k in plan],
              # A full methods x spp product is a grid; a hand-picked list is laid out in reading order.
              "arrangement": "sequence" if pairs else "grid"}
    atomic_write_text(out / "board.json", json.dumps(layout, indent=2))
    for (name, spp), req in zip(plan, requests):
        folder = result_dir(out, name, spp)
        if req.kind in CYCLES_ROWS:
            yield run_native_job(req, evaluator, folder, reference)
        else:
            yield run_job(req.render_spec().validate(), evaluator, folder, reference, progress,
                          identity=req.identity(), route=req.route)


def run_native_job(req: RunRequest, evaluator, folder: Path, reference: np.ndarray) -> ComparisonResult:
    """One column of Cycles' own sampler (BOX, its sampling pattern; cycles_identity through the identity camera),
    reused when its identity matches."""
    folder.mkdir(parents=True, exist_ok=True)
    identity = req.identity()
    found = _reusable(folder, identity)
    if found is not None:
        return found
    camera = "identity" if req.kind == IDENTITY else None
    spp, seed, (w, h) = int(req.spp or 0), int(req.seed or 0), req.resolution or (1, 1)  # set by from_options
    with evaluator.sampling_pattern(req.pattern):  # one switch: each timed render is the pattern's own
        image, timing = timed(lambda: native_render(evaluator, spp, seed, camera))
    own = f"Cycles {req.pattern.replace('_', ' ').lower()}" if req.pattern else "Cycles' own sampler"
    label = own + (" (identity camera)" if camera else "")
    samples = w * h * spp
    return ComparisonResult(identity["spec"], identity["evaluator"], label, samples,
                            {"samples": samples, "route": req.route}, error_summary(image, reference), timing,
                            identity, folder).write(image)


def write_scenes_layout(out: Path, scenes: list[str], methods: list[str], spp: int) -> None:
    """A board whose rows are scenes (each in DIR/<scene>/) and whose columns are methods."""
    layout = {"scene": ", ".join(scenes), "columns": methods, "rows": scenes, "arrangement": "scenes",
              "results": [f"{s}/{m}_{spp}" for s in scenes for m in methods]}
    atomic_write_text(Path(out) / "board.json", json.dumps(layout, indent=2))


def load_results(out: Path) -> tuple[dict, list[ComparisonResult]]:
    """(layout, results) of a results folder, each result read from its run.json."""
    out = Path(out)
    layout_path = out / "board.json"
    if not layout_path.is_file():
        raise ValueError(f"results: {out} has no board.json; it is not a results folder")
    layout = json.loads(layout_path.read_text())
    records = []
    for name in layout["results"]:
        path = out / name / "run.json"
        if not path.is_file():
            raise ValueError(f"results: {out / name} is missing its run.json (unfinished run?)")
        try:
            records.append(ComparisonResult.from_record(json.loads(path.read_text()), out / name))
        except KeyError as exc:
            raise ValueError(f"results: {path} has no {exc.args[0]!r}; it was not written by a comparison") from None
    return layout, records
