"""The study as one request run in rounds: plan, reuse what is finished, run the rest, add seeds where the
intervals are still wide, write the outputs. scripts/study.py parses and hands over how points run (serial or
Dask); the UI or a notebook can drive the same request with their own runner.

Reuse rule: a finished point of the plan (DIR/points.jsonl) is reused only if its scene file's content and its
method's stream are unchanged (older points without a hash are redone; points from before streams were recorded
count as stream 1)."""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from .statistics import MAX_SEEDS, MIN_SEEDS, PRECISION
from .sweep import StudyPoint, StudyRecord, StudySummary, load_points, next_seeds, plan, point_stream, write_outputs

# (points to run, finished records by key to add to, total of the round) -> None; each finished point is handed to
# sink(record) by the runner as it finishes (written to points.jsonl at once).
Runner = Callable[[list[StudyPoint], Callable[[StudyRecord], None], int], None]


@dataclass(frozen=True)
class StudyRequest:
    scenes: tuple[str, ...]
    methods: tuple[str, ...]
    spps: tuple[int, ...]
    evaluator: str = "twin"
    mode: str | None = None
    resolution: tuple[int, int] | None = None
    seeds: int | None = None  # None: adaptive, MIN_SEEDS first, up to max_seeds until precision
    max_seeds: int = MAX_SEEDS
    precision: float = PRECISION
    fit_spp: tuple[int, int] | None = None
    target: float = 0.01


def reusable(stored: list[StudyRecord], planned: dict[str, StudyPoint], hashes: dict[str, str | None],
             finished: dict[str, StudyRecord]) -> None:
    """Add to finished the stored records of planned points whose scene hash and stream still match."""
    for r in stored:
        if r.key in planned and r.key not in finished and \
                (r.scene_hash, r.stream) == (hashes[planned[r.key].scene], point_stream(r.method)):
            finished[r.key] = r


def run_study(req: StudyRequest, store: Path, runner: Runner, log: Callable[[str], None]) -> list[StudyRecord]:
    """Every point of the request, reused or run (runner), in rounds while seeds are added; the records in plan
    order. A KeyboardInterrupt says how many finished points are kept."""
    import json

    from ..scenes.scene_spec import content_hash

    hashes = {s: content_hash(s) for s in req.scenes}
    stored = load_points(store)
    finished: dict[str, StudyRecord] = {}

    def run_round(points: list[StudyPoint], label: str) -> None:
        reusable(stored, {p.key: p for p in points}, hashes, finished)
        todo = [p for p in points if p.key not in finished]
        log(f"==> study{label}: {len(points)} points, {len(points) - len(todo)} already done, {len(todo)} to run")
        try:
            with open(store, "a") as sink_file:
                def sink(record: StudyRecord) -> None:
                    finished[record.key] = record
                    sink_file.write(json.dumps(record.as_json()) + "\n")
                    sink_file.flush()

                runner(todo, sink, len(points))
        except KeyboardInterrupt:
            raise KeyboardInterrupt(f"{len(finished)} finished points are kept in {store}; rerun to continue") from None

    args = (list(req.scenes), list(req.methods), list(req.spps))
    first = req.seeds if req.seeds is not None else min(MIN_SEEDS, req.max_seeds)
    points = plan(*args, first, req.evaluator, req.mode, req.resolution)
    run_round(points, "")
    round_no = 1
    while req.seeds is None:
        want = next_seeds([finished[p.key] for p in points], req.precision, req.max_seeds)
        if not want:
            break
        round_no += 1
        known = {p.key for p in points}
        new = [p for p in plan(*args, want, req.evaluator, req.mode, req.resolution) if p.key not in known]
        points += new
        log(f"==> {len(want)} cells wider than {req.precision:.0%}: {len(new)} more seeds")
        run_round(new, f" round {round_no}")
    return [finished[p.key] for p in points]


def study_outputs(req: StudyRequest, records: list[StudyRecord], out: Path) -> tuple[list[StudyRecord], StudySummary]:
    """points/errors/slopes JSON and summary.md (sweep.write_outputs); a scene file is named by its stem, as
    built-in scenes are by their name; the published rate of each scene from its kind (smooth or with edges).
    Returns the renamed records (what the plots draw) and the summary."""
    from ..scenes.kinds import scene_kind
    from ..scenes.scene_spec import load_scene

    stem = {s: os.path.splitext(os.path.basename(s))[0] if s.endswith(".toml") else s for s in req.scenes}
    smooth = {stem[s]: scene_kind(load_scene(s).kind).smooth for s in req.scenes}
    records = [replace(r, scene=stem[r.scene]) for r in records]
    summary = write_outputs(records, Path(out), req.target, precision=req.precision, max_seeds=req.max_seeds,
                            fixed_seeds=req.seeds, fit_spp=req.fit_spp, smooth=smooth)
    return records, summary
