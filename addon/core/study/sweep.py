"""The study: speed against error over scenes x methods x spp x seeds.

Each point is one independent job (addon.blender.study_point.run_point), so a sweep can run serially or on Dask
workers. Points are appended to DIR/points.jsonl as they finish; a restarted study skips
the keys already there (resume). Summaries: convergence slopes with confidence intervals,
CSV/JSON tables and a Markdown table of which method reaches an error first. The plots are in
study_plots.py, which only scripts import (matplotlib is not bundled with the extension).
"""

from __future__ import annotations

import functools
import json
import math
import os
import typing
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..runs.request import CYCLES_ROWS, IDENTITY, NATIVE, draws_differ, parse_row, route, row_mode
from . import statistics as st
from .statistics import MAX_SEEDS, MIN_SEEDS, PRECISION, TIMED_SEEDS, ErrorRow, Interval

PARTS = ("generation", "render", "accumulate")  # a method's seconds: pattern, evaluator, accumulator
TIME_REPEATS = 3  # timed renders after one discarded warm-up (shader compile, scene sync, caches)
MAX_TIME_REPEATS = 100


def time_repeats() -> int:
    """Timed renders per result, study point or comparison alike: TIME_REPEATS, or SAMPLING_LAB_TIME_REPEATS.

    Three is the fewest whose median drops one slow outlier; a twin point costs 4 renders of
    milliseconds to a few seconds, so the default twin study stays a few minutes on 2 workers."""
    text = os.environ.get("SAMPLING_LAB_TIME_REPEATS", str(TIME_REPEATS))
    if not text.strip().isdigit() or not 1 <= int(text) <= MAX_TIME_REPEATS:
        raise ValueError(f"SAMPLING_LAB_TIME_REPEATS: must be an integer in [1, {MAX_TIME_REPEATS}], got {text!r}")
    return int(text)


@dataclass
class Timing:
    """A method's seconds: the median over the kept renders of each part, after one discarded warm-up.

    total = generation + render + accumulate; ``extra`` holds medians of finer splits (the Cycles
    evaluator's cycles / read / write_positions, parts of render); ``warmup`` the discarded render's
    seconds (None in records from before warm-ups were kept)."""

    generation: float
    render: float
    accumulate: float
    repeats: int
    warmup: float | None = None
    runs: list[dict[str, float]] = field(default_factory=list)
    extra: dict[str, float] = field(default_factory=dict)

    @property
    def total(self) -> float:
        return self.generation + self.render + self.accumulate

    @classmethod
    def of_runs(cls, runs: list[dict[str, float]]) -> "Timing":
        """The first of the runs is the warm-up and is dropped; the rest give the medians."""
        timed = runs[1:] if len(runs) > 1 else runs
        keys = [k for k in timed[0] if all(isinstance(r.get(k), (int, float)) for r in timed)]
        med = {k: float(np.median([r[k] for r in timed])) for k in keys}
        gen, ren, acc = (med.pop(k, 0.0) for k in PARTS)
        return cls(gen, ren, acc, repeats=len(timed),
                   warmup=sum(runs[0].get(k, 0.0) for k in PARTS) if len(runs) > 1 else None,
                   runs=[{k: r.get(k, 0.0) for k in PARTS} for r in timed], extra=med)

    def as_json(self) -> dict[str, Any]:
        """Flat, as run.json's timing_s: the parts, total, repeats, warmup, the kept runs and the extras."""
        return {**{k: getattr(self, k) for k in PARTS}, "total": self.total, "repeats": self.repeats,
                "warmup": self.warmup, "runs": self.runs, **self.extra}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> "Timing":
        extra = {k: float(v) for k, v in d.items() if k not in (*PARTS, "total", "repeats", "warmup", "runs")
                 and isinstance(v, (int, float))}
        gen, ren, acc = (float(d.get(k, 0.0)) for k in PARTS)
        return cls(gen, ren, acc, repeats=int(d.get("repeats", 1)),
                   warmup=d.get("warmup"), runs=list(d.get("runs", [])), extra=extra)


def timed(first: Callable[[], tuple[Any, dict]], again: Callable[[int], tuple[Any, dict]] | None = None,
          repeats: int | None = None) -> tuple[Any, Timing]:
    """The one timing rule of the study and the comparison: first() is the warm-up render (its value is
    kept, its seconds are not), then again(i) (default: first()) repeats times; each returns (value,
    seconds per part). Returns (first's value, Timing of the medians)."""
    value, parts = first()
    runs = [parts]
    for i in range(time_repeats() if repeats is None else repeats):
        runs.append((again or (lambda _: first()))(i)[1])
    return value, Timing.of_runs(runs)


@dataclass(frozen=True)
class StudyPoint:
    scene: str
    method: str
    spp: int
    seed: int
    evaluator: str = "twin"
    mode: str = "shift"  # the mode it renders in (request.row_mode: never the mode asked where a method overrides)
    resolution: tuple | None = None
    timed: bool = field(default=True, compare=False)  # False: one render, its error only (seeds past TIMED_SEEDS)

    @property
    def key(self) -> str:
        return f"{self.scene}|{self.method}|{self.spp}|{self.seed}|{self.evaluator}|{self.mode}|{self.resolution}"


@dataclass(frozen=True, kw_only=True)
class StudyRecord:
    """One finished study point: a line of DIR/points.jsonl and a row of points.json / points.csv (the field
    names are the JSON keys and the CSV columns). Optional fields are None in points of older versions."""

    scene: str
    method: str
    spp: int
    seed: int
    evaluator: str  # the evaluator that rendered it (evaluator_identity): "twin" or "cycles"
    mode: str
    resolution: tuple | None = None
    key: str  # StudyPoint.key: what a restarted study matches a planned point by
    rmse: float  # error_summary
    delta_e_mean: float
    delta_e_p95: float
    max_error: float
    alias_energy: float | None = None  # zone plate only
    error_low_fraction: float  # spectrum_fields
    error_low_fraction_white: float
    error_blueness: float
    time_generation: float  # the Timing's medians (seconds)
    time_render: float
    time_accumulate: float
    time_total: float
    setup_seconds: float  # scene build and reference
    time_repeats: int
    time_warmup: float | None = None  # the discarded first render
    time_runs: list | None = None  # the kept renders: their medians above
    scene_hash: str  # what made the point besides its key: a rerun recomputes it when these change
    stream: int | None = None  # the method's stream version (None: Cycles' own sampler)
    blender: str | None = None  # Blender's version (Cycles points)
    pattern_wraparound_l2_discrepancy: float | None = None  # pattern_fields
    pattern_effective_nyquist: float | None = None  # pattern_fields: psa's measures of the spp-point pattern
    pattern_oscillation: float | None = None
    route: str | None = None  # request.route: twin, pattern camera, positions texture, camera shift, native, ...
    timed: bool | None = None  # False: an error-only seed (one render, its time not a median); None: before

    @classmethod
    def of(cls, point: StudyPoint, timing: Timing, **measures) -> StudyRecord:
        """A point's record: its plan and key, the timing's medians and the measures (error_summary,
        spectrum_fields, pattern_fields, evaluator_identity, ... as keyword arguments)."""
        return cls(**{**asdict(point), "key": point.key, "timed": point.timed, "time_generation": timing.generation,
                      "time_render": timing.render, "time_accumulate": timing.accumulate,
                      "time_total": timing.total, "time_repeats": timing.repeats, "time_warmup": timing.warmup,
                      "time_runs": timing.runs, **measures})

    def as_json(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_json(cls, d: Any) -> StudyRecord | None:
        """A record from a points.jsonl line's object, or None (the point is recomputed) where a required field is
        missing, a key is unknown or a value has the wrong type. A point from before streams were recorded
        counts as stream 1 (Cycles' own sampler: none)."""
        if not isinstance(d, dict) or not isinstance(d.get("method"), str):
            return None
        d = {"stream": None if d["method"].partition(":")[0] in CYCLES_ROWS else 1, **d}
        if isinstance(d.get("resolution"), list):
            d["resolution"] = tuple(d["resolution"])
        hints = _record_hints()
        if not set(d) <= set(hints) or not all(_fits(v, hints[k]) for k, v in d.items()):
            return None
        try:
            return cls(**d)
        except TypeError:  # a required field missing
            return None


@functools.cache
def _record_hints() -> dict[str, Any]:
    """StudyRecord's field annotations, resolved once (from_json runs a line of points.jsonl at a time)."""
    return typing.get_type_hints(StudyRecord)


def _fits(value, kind) -> bool:
    """isinstance against a field's annotation (float | None, list | None, ...); an int is a float, a bool no number."""
    kinds = typing.get_args(kind) or (kind,)
    kinds += (int,) if float in kinds else ()
    return isinstance(value, kinds) and not (isinstance(value, bool) and bool not in kinds)


def default_methods() -> list[str]:
    """The study's default methods: every registry entry with in_default_study."""
    from ..samplers.registry import METHODS

    return [name for name, m in METHODS.items() if m.in_default_study]


def point_stream(name: str) -> int | None:
    """The stream version of a study row's method (None for Cycles' own sampler)."""
    from ..samplers.registry import stream_of

    return stream_of(parse_row(name)[0])


Cell = tuple  # (scene, row, spp): one cell of the study, its seeds inside


def plan(scenes, methods, spps, seeds: int | dict, evaluator: str, mode: str | None = None,
         resolution=None) -> list[StudyPoint]:
    """The study's points: every scene x row x spp (rows a method does not take at that spp left out) x seed.
    seeds: a count for every cell, or {(scene, row, spp): count} (the adaptive study's next round). A row's
    mode is request.row_mode's (method@mode, else mode where given, else the registry default_mode, else shift);
    a deterministic pattern in shared mode gets one seed (every seed would give the same bits). The first
    TIMED_SEEDS seeds of a cell are timed; the rest measure error only."""
    from ..runs.request import point_count
    from ..samplers.decorrelation import is_points
    from ..samplers.registry import check_n, method

    points = []
    # A Cycles study has Cycles' own sampler beside our rows, through its own camera and through the identity
    # OSL camera (the route ours take): the route's overhead, and a row to compare patterns at equal route cost.
    rows = list(methods) + ([r for r in CYCLES_ROWS if r not in methods] if evaluator == "cycles" else [])
    for scene in scenes:
        for name in rows:
            base, at_mode, _ = parse_row(name, evaluator)
            run_mode = row_mode(name, mode)
            for spp in spps:
                if is_points(base):
                    if spp != point_count(base):
                        continue  # a point file is one spp: its count
                elif base not in CYCLES_ROWS:
                    try:
                        check_n(method(base), spp, 2)
                    except ValueError:
                        continue  # e.g. jitter at a non-square spp: not part of the grid
                count = seeds if isinstance(seeds, int) else seeds.get((scene, name, spp), 0)
                if not draws_differ(base, run_mode):
                    count = min(count, 1)
                for seed in range(count):
                    points.append(StudyPoint(scene, name, spp, seed, evaluator, run_mode, resolution,
                                             timed=seed < TIMED_SEEDS))
    return points


def alias_energy(image: np.ndarray, reference: np.ndarray, spec) -> float | None:
    """Zone plate only: RMS of the low-passed difference where the rings pass Nyquist, i.e.
    the energy of wrong low-frequency rings that the box-filtered reference does not have."""
    if spec.kind != "zone_plate":
        return None
    from scipy.ndimage import gaussian_filter

    from ..scenes.twins import world_xy

    diff = (np.asarray(image) - reference).mean(axis=2)
    low = gaussian_filter(diff, sigma=2.0)
    pixel = spec.camera.ortho_scale / max(spec.width, spec.height)  # world units per pixel (orthographic)
    rows, cols = np.indices(diff.shape)
    wx, wy = world_xy(spec, cols + 0.5, rows + 0.5)  # the twins' camera model: location, shift, rotation
    x, y = wx - spec.params["centre"][0], wy - spec.params["centre"][1]
    beyond = spec.params["k"] * np.hypot(x, y) / math.pi > 0.5 / pixel  # local frequency > Nyquist
    return float(np.sqrt(np.mean(low[beyond] ** 2))) if beyond.any() else 0.0


PATTERN_MEASURE_MAX_SPP = 4096  # the wrap-around discrepancy is O(spp^2): cheap up to here
PATTERN_SPECTRUM_MAX_SPP = 1024  # psa's spectrum measures: 0.15 s at 1024 points, 0.8 s at 4096


def pattern_fields(name: str, spp: int, seed: int) -> dict:
    """The point-set measures of a study row's pattern (spp points in 2-D, its default parameters): the wrap-around
    L2 discrepancy, the toroidal one that suits a pixel tile (None above PATTERN_MEASURE_MAX_SPP or for Cycles), and
    psa's effective Nyquist frequency and oscillation of its spectrum (measures.frontier; up to 1024 points)."""
    from ..measures.analysis import l2_discrepancy
    from ..samplers.decorrelation import is_points
    from ..samplers.point_files import load_point_file
    from ..samplers.registry import generate

    base = parse_row(name)[0]
    none = {"pattern_wraparound_l2_discrepancy": None, "pattern_effective_nyquist": None, "pattern_oscillation": None}
    if base in CYCLES_ROWS or spp > PATTERN_MEASURE_MAX_SPP:
        return none
    if is_points(base):
        points = load_point_file(base.partition(":")[2], dim=2)
    else:
        points = generate(base, spp, dim=2, seed=seed)
    out = dict(none, pattern_wraparound_l2_discrepancy=l2_discrepancy(points, "wraparound"))
    if spp <= PATTERN_SPECTRUM_MAX_SPP:
        from ..measures.frontier import spectrum_measures

        spectrum = spectrum_measures(points)
        out.update(pattern_effective_nyquist=spectrum["effective_nyquist"], pattern_oscillation=spectrum["oscillation"])
    return out


def spectrum_fields(image: np.ndarray, reference: np.ndarray) -> dict:
    """Error as a picture: the low-frequency fraction of the error image's power spectrum (|f| <= 1/4
    cycle per pixel), its white-noise value for this image size, and their ratio (1 white, < 1 blue)."""
    from ..measures.analysis import error_spectrum

    s = error_spectrum(np.asarray(image, dtype=np.float64)[..., :3] - reference[..., :3])
    return {"error_low_fraction": s["low_fraction"], "error_low_fraction_white": s["white_low_fraction"],
            "error_blueness": s["blueness"]}


def load_points(path: Path) -> list[StudyRecord]:
    """The records of DIR/points.jsonl; a line cut by an interruption, or one that is no StudyRecord (a field
    missing, an unknown one), is left out: its point is recomputed."""
    if not Path(path).is_file():
        return []
    out = []
    for line in Path(path).read_text().splitlines():
        try:
            record = StudyRecord.from_json(json.loads(line)) if line.strip() else None
        except json.JSONDecodeError:
            record = None
        if record is not None:
            out.append(record)
    return out


def cells(records: list[StudyRecord]) -> dict[Cell, list[StudyRecord]]:
    """Records by (scene, row, spp): one cell, its seeds inside (in seed order)."""
    by: dict = {}
    for r in sorted(records, key=lambda r: r.seed):
        by.setdefault((r.scene, r.method, r.spp), []).append(r)
    return by


def cell_interval(rows: list[StudyRecord]) -> Interval:
    """The cell's expected error: the mean of its seeds' MSEs with its 95 % interval (exact where every seed
    would give the same bits)."""
    base = parse_row(rows[0].method)[0]
    return st.mse_interval([r.rmse ** 2 for r in rows], exact=not draws_differ(base, rows[0].mode))


def cell_seconds(rows: list[StudyRecord]) -> tuple[float, int]:
    """(median total seconds, how many seeds) over the cell's timed seeds (all seeds in records without the flag)."""
    timed_rows = [r for r in rows if r.timed is not False] or rows
    return float(np.median([r.time_total for r in timed_rows])), len(timed_rows)


def cell_route(rows: list[StudyRecord]) -> str:
    r = rows[0]
    if r.route is not None:
        return r.route
    base = parse_row(r.method)[0]
    return route(base, r.mode, r.spp, r.evaluator)


def error_rows(records: list[StudyRecord], precision: float = PRECISION, cap: int | None = MAX_SEEDS) -> list[ErrorRow]:
    """errors.json: one row per cell, its expected error over the seeds and whether the adaptive study's cap cut
    it short (cap None: the seeds were fixed, no cap applies)."""
    out = []
    for (scene, name, spp), rows in sorted(cells(records).items()):
        iv = cell_interval(rows)
        secs, timed_count = cell_seconds(rows)
        hw = iv.half_width
        capped = cap is not None and not iv.exact and iv.n >= cap and (hw is None or hw > precision)
        ci = iv.rmse_ci95
        mci = None if iv.mse_low is None or iv.mse_high is None else [iv.mse_low, iv.mse_high]
        out.append(ErrorRow(scene, name, rows[0].mode, cell_route(rows), spp, iv.n, [r.seed for r in rows], iv.rmse,
                            None if ci is None else list(ci), iv.mse, mci, hw,
                            iv.exact, capped, secs, timed_count))
    return out


def next_seeds(records: list[StudyRecord], precision: float, cap: int) -> dict[Cell, int]:
    """The adaptive study's next round: {cell: seeds it should have} for the cells whose interval is still wider
    than precision (and below the cap); empty when every cell is done."""
    out = {}
    for cell, rows in cells(records).items():
        want = st.more_seeds(cell_interval(rows), precision, cap)
        if want > len(rows):
            out[cell] = want
    return out


def _label(row: ErrorRow) -> str:
    return f"{row.method} ({row.mode}, {row.route})"


def time_lines(records: list[StudyRecord]) -> list[str]:
    """Markdown: where each row's time goes at the largest spp of its scene (median over the timed seeds): the
    per-pixel pattern generation, the render and the accumulation, and generation's share of the total."""
    by = cells(records)
    lines = ["", "Where the time goes at the largest spp (median over the timed seeds, seconds per point)", "",
             "| scene | spp | row (mode, route) | generation | render | accumulate | generation / total |",
             "|---|---|---|---|---|---|---|"]
    for (scene, name, spp), rows in sorted(by.items()):
        if spp == max(k[2] for k in by if k[0] == scene):
            timed_rows = [r for r in rows if r.timed is not False] or rows
            gen, ren, acc = (float(np.median([getattr(r, f"time_{part}") for r in timed_rows])) for part in PARTS)
            lines.append(f"| {scene} | {spp} | {name} ({rows[0].mode}, {cell_route(rows)}) | {gen:.3f} | {ren:.3f} | "
                         f"{acc:.3f} | {gen / max(gen + ren + acc, 1e-12):.0%} |")
    return lines


def order_lines(records: list[StudyRecord], spps=(4, 16, 64, 256)) -> list[str]:
    """Markdown: per scene and spp, the rows ordered by expected RMSE with its 95 % interval. A row whose interval
    overlaps the one ranked above it is tied ("="), with about the seeds it would take to separate them; the
    error's blueness (mean over seeds; 1 white, below 1 blue) beside it."""
    by = cells(records)
    lines = []
    for spp in [s for s in spps if any(k[2] == s for k in by)] or sorted({k[2] for k in by})[-1:]:
        scenes = sorted({k[0] for k in by if k[2] == spp})
        lines += ["", f"Order of expected RMSE at {spp} spp (root of the mean MSE over seeds, 95 % interval; "
                      "'=' : the interval overlaps the row above, not separated)", "",
                  "| scene | rank | row (mode, route) | RMSE [95 % CI] | seeds | vs the row above | blueness |",
                  "|---|---|---|---|---|---|---|"]
        for scene in scenes:
            mine = sorted(((cell_interval(v), v) for k, v in by.items() if k[0] == scene and k[2] == spp),
                          key=lambda t: t[0].mse)
            rank = 0
            for i, (iv, rows) in enumerate(mine):
                if i == 0:
                    rel, rank = "", 1
                else:
                    above_iv, above_rows = mine[i - 1]
                    if iv.overlaps(above_iv):
                        need = st.seeds_to_separate([r.rmse ** 2 for r in above_rows], [r.rmse ** 2 for r in rows],
                                                    above_iv.exact, iv.exact)
                        one = (iv.n < 2 and not iv.exact) or (above_iv.n < 2 and not above_iv.exact)
                        rel = "= (one draw)" if need is None and one else (
                            f"= (~{need} seeds would separate)" if need is not None and need <= 1000 else
                            "= (over 1000 seeds would separate)" if need is not None else "=")
                    else:
                        rel, rank = "<", i + 1
                blue = float(np.mean([r.error_blueness for r in rows]))
                lines.append(f"| {scene} | {rank} | {rows[0].method} ({rows[0].mode}, {cell_route(rows)}) | "
                             f"{iv.text()} | {iv.n} | {rel} | {blue:.2f} |")
    return lines


# What the papers report, and the rows of the study that test it: (claim, row a, row b, metric, expected a/b).
CLAIMS = (
    ("Burley 2020: at 16 spp Owen-scrambled Sobol' beats the randomly digit-shifted variant",
     "sobol_owen", "sobol", "rmse", "< 1"),
    ("Christensen et al. 2018: pmj02 is as low in error as Owen-scrambled Sobol'",
     "pmj02", "sobol_owen", "rmse", "~ 1"),
    ("Ahmed & Wonka 2020: zsobol has the RMSE of its base sampler", "sobol_owen@zsobol", "sobol_owen", "rmse", "~ 1"),
    ("Ahmed & Wonka 2020: ... and a blue error spectrum", "sobol_owen@zsobol", "sobol_owen", "error_blueness", "< 1"),
    ("Pilleboue et al. 2015: jittered sampling beats random", "jitter", "random", "rmse", "< 1"),
)


def literature_lines(records: list[StudyRecord], spps=(4, 16, 64, 256)) -> list[str]:
    """Markdown: each claim of CLAIMS measured per scene and spp as a ratio (RMSE: root of the mean MSEs; else the
    ratio of means) with its bootstrap 95 % interval over seeds, and a verdict: holds / fails / not separated
    with N seeds. Rows rendered in different modes or routes say so beside the ratio."""
    by = cells(records)
    lines = ["", "What the papers claim, measured here (ratio row a / row b over seeds, bootstrap 95 % interval)", "",
             "| claim | scene | spp | a / b [95 % CI] | expected | verdict | seeds a, b | modes |",
             "|---|---|---|---|---|---|---|---|"]
    found = False
    for claim, a, b, metric, expected in CLAIMS:
        for scene in sorted({k[0] for k in by}):
            for spp in spps:
                ra, rb = by.get((scene, a, spp)), by.get((scene, b, spp))
                if not ra or not rb or any(getattr(r, metric) is None for r in ra + rb):
                    continue
                get = (lambda r: r.rmse ** 2) if metric == "rmse" else (lambda r: getattr(r, metric))
                ratio, lo, hi = st.bootstrap_ratio([get(r) for r in ra], [get(r) for r in rb], root=metric == "rmse")
                seeds = min(len(ra), len(rb))
                said = st.verdict(expected, lo, hi, seeds)
                if seeds < 2:
                    said = "one draw: no verdict"
                ma, mb = f"{ra[0].mode}, {cell_route(ra)}", f"{rb[0].mode}, {cell_route(rb)}"
                modes = ma if ma == mb else f"different: a {ma}; b {mb}"
                lines.append(f"| {claim} ({a} / {b}, {metric}) | {scene} | {spp} | {ratio:.2f} [{lo:.2f}, {hi:.2f}] | "
                             f"{expected} | {said} | {len(ra)}, {len(rb)} | {modes} |")
                found = True
    return lines if found else []


def published_slope(method_name: str, smooth: bool) -> float | None:
    """The published RMSE rate (Pilleboue et al. 2015: half the variance rate) of a row on a smooth or a
    discontinuous image, where the paper gives one (random -0.5, jitter -0.75 with edges / -1 smooth)."""
    from ..measures.integrands import PUBLISHED

    rates = PUBLISHED.get(parse_row(method_name)[0])
    return None if rates is None else rates[1 if smooth else 0] / 2


@dataclass(frozen=True)
class Slope:
    """Slope of ln RMSE (root of the mean MSE over seeds) against ln spp of one (scene, row) over spp in
    [fit_low, fit_high], with its 95 % bootstrap interval over seeds; the published rate where one exists and
    whether the interval contains it."""
    scene: str
    method: str
    mode: str
    slope: float
    ci95: list[float]
    points: int  # spp values fitted
    seeds: int  # the fewest seeds of a fitted cell
    fit_low: int
    fit_high: int
    published: float | None = None
    contains_published: bool | None = None


@dataclass(frozen=True)
class Winner:
    """Per scene: the row that reaches the target RMSE (expected, over seeds) in the least median time; method
    None where no row reached it by the largest spp."""
    scene: str
    method: str | None
    mode: str | None
    spp: int | None
    rmse: float | None
    rmse_ci95: list[float] | None
    seconds: float | None
    seeds: int | None
    largest_spp: int
    note: str = ""


@dataclass(frozen=True)
class StudySummary:
    slopes: list[Slope]
    winners: list[Winner]
    errors: list[ErrorRow] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        """As the study prints it (slopes.json: the slopes alone; errors.json: the errors alone)."""
        return {"slopes": [asdict(s) for s in self.slopes], "first_to_reach": [asdict(w) for w in self.winners]}


def fit_slopes(records: list[StudyRecord], fit_spp: tuple[int, int] | None = None,
               smooth: dict[str, bool] | None = None) -> list[Slope]:
    """Per (scene, row): the slope of ln RMSE against ln spp over spp in fit_spp (default: all), at least 3 spp
    values, with its bootstrap interval over seeds (statistics.bootstrap_slope); smooth[scene] picks the
    published rate compared against (None: the scene's kind is unknown, no comparison)."""
    lo_spp, hi_spp = fit_spp or (1, 1 << 62)
    groups: dict = {}
    for (scene, name, spp), rows in cells(records).items():
        if lo_spp <= spp <= hi_spp:
            groups.setdefault((scene, name), []).append((spp, rows))
    out = []
    for (scene, name), group in sorted(groups.items()):
        if len(group) < 3:
            continue
        group.sort(key=lambda g: g[0])
        slope, lo, hi = st.bootstrap_slope([(spp, [r.rmse ** 2 for r in rows]) for spp, rows in group])
        is_smooth = (smooth or {}).get(scene)
        ref = None if is_smooth is None else published_slope(name, is_smooth)
        out.append(Slope(scene, name, st.join_modes(r[0].mode for _, r in group), slope, [lo, hi], len(group),
                         min(len(r) for _, r in group), group[0][0], group[-1][0], ref,
                         None if ref is None else bool(lo <= ref <= hi)))
    return out


def first_to_reach(records: list[StudyRecord], target: float) -> list[Winner]:
    """Per scene (every scene of the records): the row whose expected RMSE is <= target in the least median time,
    or a row saying none reached it by the largest spp. The note says where the claim is weak: one draw, or the
    winner's interval reaching above the target."""
    by = cells(records)
    best: dict[str, Winner] = {}
    largest = {s: max(k[2] for k in by if k[0] == s) for s in {k[0] for k in by}}
    for (scene, name, spp), rows in sorted(by.items()):
        iv = cell_interval(rows)
        secs, _ = cell_seconds(rows)
        if iv.rmse <= target and (scene not in best or secs < (best[scene].seconds or 0.0)):
            ci = iv.rmse_ci95
            note = "one draw" if ci is None else (
                "its interval reaches above the target" if ci[1] > target else "")
            best[scene] = Winner(scene, name, rows[0].mode, spp, iv.rmse, None if ci is None else list(ci), secs,
                                 iv.n, largest[scene], note)
    return [best.get(s) or Winner(s, None, None, None, None, None, None, None, largest[s], f"none by {largest[s]} spp")
            for s in sorted(largest)]


def route_overhead_lines(records: list[StudyRecord]) -> list[str]:
    """Markdown, Cycles studies with both rows: what the OSL camera route costs, the identity camera's median time
    over Cycles' own camera's at each spp (the same sampler, only the route differs)."""
    by = cells(records)
    lines = []
    for (scene, name, spp), rows in sorted(by.items()):
        if name != IDENTITY or (scene, NATIVE, spp) not in by:
            continue
        ident, _ = cell_seconds(rows)
        native, _ = cell_seconds(by[(scene, NATIVE, spp)])
        lines.append(f"| {scene} | {spp} | {native:.3f} | {ident:.3f} | {ident / max(native, 1e-12):.2f}x |")
    if not lines:
        return []
    return ["", "The route's cost: Cycles' own sampler through its own camera and through the identity OSL camera "
                "(median seconds; our rows take the OSL route, so compare them with cycles_identity)", "",
            "| scene | spp | native | identity camera | identity / native |", "|---|---|---|---|---|", *lines]


def write_outputs(records: list[StudyRecord], out: Path, target: float, *, precision: float = PRECISION,
                  max_seeds: int | None = MAX_SEEDS, fixed_seeds: int | None = None,
                  fit_spp: tuple[int, int] | None = None, smooth: dict[str, bool] | None = None) -> StudySummary:
    """points.json, points.csv (a column a StudyRecord field), errors.json, slopes.json and summary.md.
    fixed_seeds: the study ran that many seeds a cell (no cap applies); else it was adaptive up to max_seeds."""
    import csv

    out = Path(out)
    records = sorted(records, key=lambda r: (r.scene, r.method, r.spp, r.seed))
    rows = [r.as_json() for r in records]
    (out / "points.json").write_text(json.dumps(rows, indent=1))
    with open(out / "points.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[c.name for c in fields(StudyRecord)])
        writer.writeheader()
        writer.writerows(rows)
    errors = error_rows(records, precision, None if fixed_seeds is not None else max_seeds)
    (out / "errors.json").write_text(json.dumps([e.as_json() for e in errors], indent=1))
    slopes = fit_slopes(records, fit_spp, smooth)
    winners = first_to_reach(records, target)
    summary = StudySummary(slopes, winners, errors)
    (out / "slopes.json").write_text(json.dumps(summary.as_json()["slopes"], indent=1))
    how = (f"{fixed_seeds} seeds a cell (--seeds)" if fixed_seeds is not None else
           f"adaptive: seeds added to a cell until its RMSE interval's half-width is at most {precision:.0%} of its "
           f"RMSE, {MIN_SEEDS} to start, at most {max_seeds} (--max-seeds)")
    lines = ["# Study summary", "",
             "Every error is the expected error over pattern draws: the root of the mean MSE over a cell's seeds, "
             "with a 95 % interval from the seed-to-seed spread (Student t on the MSEs, propagated to RMSE). "
             "A deterministic pattern in shared mode is exact (one seed: every seed gives the same bits).",
             "", f"Seeds: {how}. The first {TIMED_SEEDS} seeds of a cell are timed (a warm-up, then the median of "
                 "the timed renders); the others measure error only.", ""]
    capped = [e for e in errors if e.capped]
    if capped:
        lines += [f"The cap of {max_seeds} seeds was hit in {len(capped)} cells, whose intervals stay wider than "
                  f"{precision:.0%}:", "", "| scene | row (mode, route) | spp | RMSE [95 % CI] | half-width |",
                  "|---|---|---|---|---|"]
        lines += [f"| {e.scene} | {_label(e)} | {e.spp} | {e.rmse:.5f} [{e.rmse_ci95[0]:.5f}, {e.rmse_ci95[1]:.5f}] "
                  f"| {e.half_width:.0%} |" for e in capped if e.rmse_ci95 is not None and e.half_width is not None]
        lines += [""]
    elif fixed_seeds is None:
        lines += [f"Every cell reached the precision within {max_seeds} seeds.", ""]
    lines += [f"Target RMSE: {target}", "",
              "| scene | first row to reach the target (mode) | spp | RMSE [95 % CI] | seconds | seeds | note |",
              "|---|---|---|---|---|---|---|"]
    for w in winners:
        if w.method is None:
            lines.append(f"| {w.scene} | none by {w.largest_spp} spp | | | | | |")
        else:
            ci = "" if w.rmse_ci95 is None else f" [{w.rmse_ci95[0]:.4f}, {w.rmse_ci95[1]:.4f}]"
            lines.append(f"| {w.scene} | {w.method} ({w.mode}) | {w.spp} | {w.rmse:.4f}{ci} | {w.seconds:.3f} | "
                         f"{w.seeds} | {w.note} |")
    fit = "all spp" if fit_spp is None else f"spp {fit_spp[0]}..{fit_spp[1]} (--fit-spp)"
    lines += ["", f"Slopes of ln RMSE against ln spp over {fit} (bootstrap 95 % interval over seeds); published: "
                  "Pilleboue et al. 2015 where it gives a rate", "",
              "| scene | row (mode) | slope [95 % CI] | spp values | seeds | published | contains it |",
              "|---|---|---|---|---|---|---|"]
    for s in slopes:
        pub = "" if s.published is None else f"{s.published:.2f}"
        has = "" if s.contains_published is None else ("yes" if s.contains_published else "no")
        lines.append(f"| {s.scene} | {s.method} ({s.mode}) | {s.slope:.3f} [{s.ci95[0]:.3f}, {s.ci95[1]:.3f}] | "
                     f"{s.points} | {s.seeds} | {pub} | {has} |")
    lines += time_lines(records)
    lines += order_lines(records)
    lines += literature_lines(records)
    lines += route_overhead_lines(records)
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return summary
