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
from ..runs.request import point_count, resolve_mode
from ..samplers.decorrelation import is_points
from ..samplers.registry import METHODS, check_n, method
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


def check_plan(methods: list[str], spps: list[int]) -> None:
    from ..render.render_job import MAX_SPP

    if not methods or not spps:
        raise ValueError("plan: needs at least one method and one spp value")
    for spp in spps:
        if isinstance(spp, bool) or not isinstance(spp, (int, np.integer)) or not 1 <= spp <= MAX_SPP:
            raise ValueError(f"spp: must be an integer in [1, {MAX_SPP}], got {spp!r}")
    for name in methods:
        if native_pattern(name)[0]:
            continue  # Cycles' own sampler takes any spp; the pattern is checked by Blender when it renders
        if is_points(name):
            count = point_count(name)
            if any(spp != count for spp in spps):
                raise ValueError(f"spp: {name} holds {count} points; its column takes spp {count} only")
            continue
        m = method(name)
        for spp in spps:
            check_n(m, spp, 2, name="spp")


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


def run_job(spec: RenderSpec, evaluator, folder: Path, reference: np.ndarray, progress=None) -> ComparisonResult:
    """Render one result (or reuse it), write its files, return it. The first render makes the image
    (checkpointed, resumable) and is the warm-up; then time_repeats() renders give the median times."""
    folder.mkdir(parents=True, exist_ok=True)
    identity = run_identity(spec, evaluator)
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
    result = ComparisonResult(asdict(spec), identity["evaluator"], label,
                              final.stats["samples"], final.stats, error_summary(final.image, reference), timing,
                              identity, folder).write(final.image)
    checkpoint.unlink(missing_ok=True)
    return result


def run_comparison(scene: str, methods: list[str], spps: list[int], out: Path, evaluator, reference: np.ndarray,
                   *, mode: str | None = None, filter_name: str = "box", seed: int = 0, width: int, height: int,
                   pairs: list[tuple[str, int]] | None = None, progress=None):
    """Yield one record per (method, spp) as it finishes; pairs overrides the full product."""
    plan = pairs or [(m, k) for k in spps for m in methods]
    check_plan(sorted({m for m, _ in plan}), sorted({k for _, k in plan}))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = [None if native_pattern(name)[0] else
             RenderSpec(scene=scene, method=name, spp=spp, mode=resolve_mode(name, mode), filter=filter_name,
                        seed=seed, width=width, height=height).validate() for name, spp in plan]
    if any(spec is None for spec in specs) and not hasattr(evaluator, "render_native"):
        raise ValueError("methods: cycles_native columns are Cycles' own sampler; they need --evaluator cycles")
    jobs: list[RenderSpec | tuple[str, int, int, int, int]] = [
        spec if spec is not None else (name, spp, seed, width, height) for spec, (name, spp) in zip(specs, plan)]
    with out_lock(out):
        yield from _run_plan(scene, plan, jobs, out, evaluator, reference, pairs, progress)


def _run_plan(scene, plan, specs, out, evaluator, reference, pairs, progress):
    label = Path(scene).stem if str(scene).endswith(".toml") else scene
    layout = {"scene": label, "columns": list(dict.fromkeys(m for m, _ in plan)),
              "rows": list(dict.fromkeys(k for _, k in plan)), "results": [result_key(m, k) for m, k in plan],
              # A full methods x spp product is a grid; a hand-picked list is laid out in reading order.
              "arrangement": "sequence" if pairs else "grid"}
    atomic_write_text(out / "board.json", json.dumps(layout, indent=2))
    for (name, spp), spec in zip(plan, specs):
        folder = result_dir(out, name, spp)
        if isinstance(spec, RenderSpec):
            yield run_job(spec, evaluator, folder, reference, progress)
        else:
            yield run_native_job(scene, *spec, evaluator, folder, reference)


def run_native_job(scene, name: str, spp: int, seed: int, width: int, height: int, evaluator, folder: Path,
                   reference: np.ndarray) -> ComparisonResult:
    """One column of Cycles' own sampler (BOX, its sampling pattern), reused when its identity matches."""
    from ..render.render_job import CHECKPOINT_FORMAT, evaluator_identity
    from ..scenes.scene_spec import content_hash

    _, pattern = native_pattern(name)
    folder.mkdir(parents=True, exist_ok=True)
    spec = {"scene": scene, "method": name, "spp": spp, "seed": seed, "width": width, "height": height,
            "filter": "box", "mode": "native"}
    identity = {"format": CHECKPOINT_FORMAT, "spec": spec, "scene_hash": content_hash(scene),
                **evaluator_identity(evaluator)}
    found = _reusable(folder, identity)
    if found is not None:
        return found
    with evaluator.sampling_pattern(pattern):  # one switch: each timed render is the pattern's own
        image, timing = timed(lambda: native_render(evaluator, spp, seed))
    label = f"Cycles {pattern.replace('_', ' ').lower()}" if pattern else "Cycles' own sampler"
    samples = width * height * spp
    return ComparisonResult(spec, identity["evaluator"], label, samples, {"samples": samples},
                            error_summary(image, reference), timing, identity, folder).write(image)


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
