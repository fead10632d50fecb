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

    def check(self) -> StudyRequest:
        """Every option checked before any work (one line naming the bad one; nothing written): each scene x row is
        a run request through the one door (runs.run_request), the rows' point files made absolute."""
        return check_study(self)


MAX_SEED_COUNT = 100
MAX_POINTS = 100_000


def parse_fit_spp(text: str | None) -> tuple[int, int] | None:
    """'LOW:HIGH': the spp range the slopes are fitted over (None: every spp of the study)."""
    if text is None:
        return None
    low, colon, high = text.partition(":")
    if not colon or not low.strip().isdigit() or not high.strip().isdigit() or not 1 <= int(low) < int(high):
        raise ValueError(f"fit-spp: expects LOW:HIGH with 1 <= LOW < HIGH, e.g. 4:256, got {text!r}")
    return int(low), int(high)


def _check_int(value, name: str, lo: int, hi: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ValueError(f"{name}: must be an integer in [{lo}, {hi}], got {value!r}")


def _check_positive(value, name: str, hi: float) -> None:
    import math

    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not 0.0 < value <= hi:
        raise ValueError(f"{name}: must be a number in (0, {hi:g}], got {value!r}")


def check_study(req: StudyRequest) -> StudyRequest:
    from ..render.render_job import MAX_SPP
    from ..runs.request import CYCLES_ROWS, point_count, points_row
    from ..runs.run_request import RunRequest
    from ..samplers.decorrelation import check_mode, is_points
    from ..samplers.registry import check_n, method
    from ..scenes.scene_spec import load_scene
    from .sweep import parse_row

    methods = tuple(points_row(m.partition(":")[2]) if is_points(m) else m for m in req.methods)  # absolute
    rows = {m: parse_row(m, req.evaluator) for m in methods}  # method, method@mode, cycles_native[:PATTERN]
    ours = [m for m in methods if rows[m][0] not in CYCLES_ROWS and not is_points(m)]
    for m in methods:
        if is_points(m) and point_count(m) not in req.spps:
            raise ValueError(f"spp: {m} holds {point_count(m)} points; add {point_count(m)} to --spp")
    for spp in req.spps:
        _check_int(spp, "spp", 1, MAX_SPP)
        for m in ours:
            try:
                check_n(method(rows[m][0]), spp, 2)
            except ValueError as exc:
                raise ValueError(f"spp: {spp} is not allowed for {m} ({exc}); drop that value or that method") \
                    from None
    if req.seeds is not None:
        _check_int(req.seeds, "seeds", 1, MAX_SEED_COUNT)
    _check_int(req.max_seeds, "max-seeds", MIN_SEEDS, MAX_SEED_COUNT)
    _check_positive(req.precision, "precision", 1.0)
    _check_positive(req.target, "target", 1e6)
    if req.mode is not None:
        check_mode(req.mode)
    for s in req.scenes:
        w, h = req.resolution or load_scene(s).resolution
        for m in methods:  # each row of each scene a run request (at the largest spp it takes)
            cycles = rows[m][0] in CYCLES_ROWS
            spp = point_count(m) if is_points(m) else max(req.spps)
            own = cycles or "@" in m  # Cycles' own sampler, or method@mode: the row's own mode
            RunRequest.from_options(m, s, evaluator=req.evaluator, spp=spp, mode=None if own else req.mode,
                                    resolution=(w, h))
    seeds = req.seeds if req.seeds is not None else req.max_seeds
    count = len(req.scenes) * (len(methods) + 2 * (req.evaluator == "cycles")) * len(req.spps) * seeds
    if req.seeds is None:
        count = min(count, MAX_POINTS)  # adaptive: the cap is an upper bound, not what it runs
    if count > MAX_POINTS:
        raise ValueError(f"study: {count} points asked; the limit is {MAX_POINTS}")
    return replace(req, methods=methods)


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
