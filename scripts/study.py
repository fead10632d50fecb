"""Speed against error: scenes x methods x spp x seeds, serial or on Dask workers.

  ./scripts/lab study --out out/study                      # the default study
  ./scripts/lab study --scenes edge,zone_plate --methods random,jitter \\
      --spp 1,4,16,64 --seeds 2 --workers 2 --out out/small              # a LocalCluster of 2 processes
  ./scripts/lab study ... --scheduler tcp://host:8786      # an existing Dask cluster

Seeds: without --seeds the study is adaptive: every cell (scene, row, spp) starts with 8 seeds, and seeds are
added where the 95 % interval of its expected RMSE is wider than --precision (10 %) of it, up to --max-seeds (32);
summary.md says where the cap was hit. --seeds N fixes N. Each seed is a new draw of the pattern and of its
per-pixel decorrelation; a deterministic pattern in shared mode (regular) gets one seed: every seed would give the
same bits. The first 2 seeds of a cell are timed; the others measure error only.

DIR/points.jsonl grows as points finish; rerunning skips finished points (resume).
Outputs: points.csv, points.json, errors.json (expected RMSE and its interval per cell), slopes.json,
summary.md, plot_<scene>.png.
"""

from __future__ import annotations

import json
import os
import sys

import _cli

from addon.core.study.statistics import MAX_SEEDS, MIN_SEEDS, PRECISION
from addon.core.study.sweep import default_methods

DEFAULT_SCENES = "checkerboard,edge,zone_plate"
DEFAULT_METHODS = ",".join(default_methods())  # the registry's in_default_study entries
DEFAULT_SPP = "1,4,16,64,256,1024"


def run_serial(points, sink, bar):
    from addon.blender.study_point import run_point

    for point in points:
        sink(run_point(point))
        bar.update(1)



def local_cluster(workers: int):
    """N worker processes of one thread. No dashboard; the scheduler's HTTP endpoints on a free port, so two
    studies (or a Dask of the user's own on 8787) never clash."""
    from distributed import LocalCluster

    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                        scheduler_kwargs={"dashboard_address": ":0"})


CONNECT_S = 10  # seconds to reach a --scheduler
WORKER_WAIT_S = float(os.environ.get("SAMPLING_LAB_WORKER_WAIT_S", "60"))  # seconds for a first worker to join
POINT_MODULE = "addon.blender.study_point"  # what the scheduler (to read the graph) and the workers import


def _cannot_import(who: str, start: str, exc: BaseException) -> _cli.UsageError:
    return _cli.UsageError(f"--scheduler: {who} cannot import this checkout ({type(exc).__name__}: {_cli.one_line(exc)}"
                           f"); start it with {start}, or with {_cli.ROOT} first on its PYTHONPATH")


def connect(scheduler: str):
    """A Client of a running cluster, checked before any point is sent: the scheduler answers, it and every worker
    import this checkout (the scheduler must too: it reads the task graph), and a worker has joined."""
    from distributed import Client

    try:
        client = Client(scheduler, timeout=CONNECT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise _cli.UsageError(f"--scheduler: no Dask scheduler answers at {scheduler} ({_cli.one_line(exc)[:160]}); "
                              "start one with ./scripts/lab cluster scheduler") from None
    try:
        try:
            client.run_on_scheduler(exec, f"import {POINT_MODULE}")
        except ImportError as exc:
            raise _cannot_import(f"the scheduler at {scheduler}", "./scripts/lab cluster scheduler", exc) from None
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except TimeoutError:
            raise _cli.UsageError(f"--scheduler: no worker joined the scheduler at {scheduler} in {WORKER_WAIT_S:g} s; "
                                  f"start one with ./scripts/lab cluster worker {scheduler}") from None
        for worker, answer in client.run(exec, f"import {POINT_MODULE}", on_error="return").items():
            if isinstance(answer, BaseException):
                raise _cannot_import(f"worker {worker} of {scheduler}", f"./scripts/lab cluster worker {scheduler}",
                                     answer)
    except BaseException:
        client.close()
        raise
    return client


def run_dask(points, sink, bar, workers: int, scheduler: str | None):
    from distributed import Client, as_completed

    from addon.blender.study_point import run_point

    # Worker processes start fresh: make the checkout importable there.
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(_cli.ROOT), os.environ.get("PYTHONPATH")]))
    cluster = None
    if scheduler:
        client = connect(scheduler)
    else:
        cluster = local_cluster(workers)
        client = Client(cluster)
    try:
        futures = [client.submit(run_point, p, key=f"point-{i}-{abs(hash(p.key))}", pure=False, retries=3)
                   for i, p in enumerate(points)]
        for future in as_completed(futures):
            try:
                record = future.result()
            except RuntimeError as exc:  # a worker or scheduler that joined after the check, without the checkout
                if "deserializ" not in str(exc):
                    raise
                raise _cli.UsageError(f"--scheduler: the cluster cannot read this study's points ({_cli.one_line(exc)}"
                                      "); start its scheduler and workers with ./scripts/lab cluster") from None
            sink(record)  # a lost worker's point is rescheduled by Dask; only it is recomputed
            bar.update(1)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_points(args, todo, sink, total) -> None:
    with _cli.progress_bar(total, "study", "point", initial=total - len(todo)) as bar:
        if args.workers > 0 or args.scheduler:
            run_dask(todo, sink, bar, args.workers or 2, args.scheduler)
        else:
            run_serial(todo, sink, bar)


def main(args) -> int:
    from addon.core.render.run_folder import claim_folder

    scenes, methods, spps, resolution = check_args(args)
    if args.scheduler:  # a cluster that cannot run the points is refused before --out is made
        connect(args.scheduler).close()
    with claim_folder(args.out) as out:  # a refused run leaves no --out folder and no lock file
        return run_study(args, out, scenes, methods, spps, resolution)


MAX_SEED_COUNT = 100
MAX_POINTS = 100_000


def parse_fit_spp(text: str | None) -> tuple[int, int] | None:
    """--fit-spp LOW:HIGH: the spp range the slopes are fitted over (default: every spp of the study)."""
    if text is None:
        return None
    low, colon, high = text.partition(":")
    if not colon or not low.strip().isdigit() or not high.strip().isdigit() or not 1 <= int(low) < int(high):
        raise _cli.UsageError(f"--fit-spp: expects LOW:HIGH with 1 <= LOW < HIGH, e.g. 4:256, got {text!r}")
    return int(low), int(high)


def max_workers() -> int:
    return 4 * (os.cpu_count() or 1)


def check_args(args):
    """Every argument checked before any work: one line naming the bad one."""
    from addon.core.render.render_job import MAX_SPP, RenderSpec
    from addon.core.runs.request import CYCLES_ROWS, point_count, points_row, row_mode
    from addon.core.samplers.decorrelation import check_mode, is_points
    from addon.core.samplers.registry import check_n, method
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.study.sweep import parse_row

    resolution = _cli.parse_resolution(args.resolution)
    scenes = _cli.parse_list(args.scenes, "--scenes")
    methods = _cli.parse_list(args.methods, "--methods")
    spps = _cli.parse_int_list(args.spp, "--spp")
    methods = [points_row(m.partition(":")[2]) if is_points(m) else m for m in methods]  # absolute paths
    rows = {m: parse_row(m, args.evaluator) for m in methods}  # method, method@mode, cycles_native[:PATTERN]
    ours = [m for m in methods if rows[m][0] not in CYCLES_ROWS and not is_points(m)]
    for m in methods:
        if is_points(m) and point_count(m) not in spps:
            raise _cli.UsageError(f"--spp: {m} holds {point_count(m)} points; add {point_count(m)} to --spp")
    for spp in spps:
        _cli.check_int(spp, "--spp", 1, MAX_SPP)
        for m in ours:
            try:
                check_n(method(rows[m][0]), spp, 2)
            except ValueError as exc:
                raise _cli.UsageError(f"--spp: {spp} is not allowed for {m} ({exc}); drop that value or that "
                                      "method") from None
    if args.seeds is not None:
        _cli.check_int(args.seeds, "--seeds", 1, MAX_SEED_COUNT)
    _cli.check_int(args.max_seeds, "--max-seeds", MIN_SEEDS, MAX_SEED_COUNT)
    _cli.check_float(args.precision, "--precision", 0.0, 1.0, open_low=True)
    args.fit_range = parse_fit_spp(args.fit_spp)
    _cli.check_int(args.workers, "--workers", 0, max_workers())
    _cli.check_float(args.target, "--target", 0.0, 1e6, open_low=True)
    if args.mode is not None:
        check_mode(args.mode)
    for s in scenes:
        spec = load_scene(s)
        w, h = resolution or spec.resolution
        for m in ours:
            RenderSpec(scene=s, method=rows[m][0], spp=max(spps), mode=row_mode(m, args.mode), width=w,
                       height=h).validate()
    seeds = args.seeds if args.seeds is not None else args.max_seeds
    count = len(scenes) * (len(methods) + 2 * (args.evaluator == "cycles")) * len(spps) * seeds
    if args.seeds is None:
        count = min(count, MAX_POINTS)  # adaptive: the cap is an upper bound, not what it runs
    if count > MAX_POINTS:
        raise _cli.UsageError(f"study: {count} points asked; the limit is {MAX_POINTS}")
    return scenes, methods, spps, resolution


def run_study(args, out, scenes, methods, spps, resolution) -> int:
    from addon.core.study.driver import StudyRequest, run_study, study_outputs
    from addon.core.study.study_plots import write_plots

    req = StudyRequest(tuple(scenes), tuple(methods), tuple(spps), args.evaluator, args.mode, resolution, args.seeds,
                       args.max_seeds, args.precision, args.fit_range, args.target)
    records = run_study(req, out / "points.jsonl", lambda todo, sink, total: run_points(args, todo, sink, total),
                        lambda line: print(line, file=sys.stderr))
    records, summary = study_outputs(req, records, out)
    write_plots(records, out, summary)
    print(json.dumps({"points": len(records), **summary.as_json()}, indent=1))
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--scenes", default=DEFAULT_SCENES)
    p.add_argument("--methods", default=DEFAULT_METHODS)
    p.add_argument("--spp", default=DEFAULT_SPP)
    p.add_argument("--seeds", type=int, default=None,
                   help=f"seeds per cell (default: adaptive, {MIN_SEEDS} to --max-seeds until --precision)")
    p.add_argument("--max-seeds", type=int, default=MAX_SEEDS, help=f"adaptive study: at most this many seeds a "
                                                                     f"cell (default {MAX_SEEDS})")
    p.add_argument("--precision", type=float, default=PRECISION,
                   help="adaptive study: the RMSE interval's half-width goal, a fraction of the RMSE (default 0.1)")
    p.add_argument("--fit-spp", default=None, help="LOW:HIGH: the spp range of the slopes (default: all)")
    p.add_argument("--evaluator", default="twin", choices=("twin", "cycles"))
    p.add_argument("--mode", default=None, help="decorrelation mode of every row (default: each method's own, "
                                                "else shift; method@mode picks one row's)")
    p.add_argument("--resolution", default=None, help="WxH (default: each scene's own)")
    p.add_argument("--target", type=float, default=0.01, help="RMSE for the 'first to reach' table")
    p.add_argument("--workers", type=int, default=0, help="Dask LocalCluster worker processes (0: serial)")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (tcp://...)")
    p.add_argument("--out", required=True)
    _cli.run(main, p)
