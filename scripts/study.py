"""Speed against error: scenes x methods x spp x seeds, serial or on Dask workers.

  ./scripts/lab study --out out/study                      # the default study
  ./scripts/lab study --scenes edge,zone_plate --methods random,jitter \\
      --spp 1,4,16,64 --seeds 2 --workers 2 --out out/small              # a LocalCluster of 2 processes
  ./scripts/lab study ... --scheduler tcp://host:8786      # an existing Dask cluster

DIR/points.jsonl grows as points finish; rerunning skips finished points (resume).
Outputs: points.csv, points.json, slopes.json, summary.md, plot_<scene>.png.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import replace

import _cli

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


def run_points(args, todo, finished, sink_file, total) -> None:
    def sink(record):
        finished[record.key] = record
        sink_file.write(json.dumps(record.as_json()) + "\n")
        sink_file.flush()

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


MAX_SEEDS = 100
MAX_POINTS = 100_000


def max_workers() -> int:
    return 4 * (os.cpu_count() or 1)


def check_args(args):
    """Every argument checked before any work: one line naming the bad one."""
    from addon.core.render.render_job import MAX_SPP, RenderSpec
    from addon.core.samplers.decorrelation import check_mode
    from addon.core.samplers.registry import check_n, method
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.study.sweep import NATIVE, parse_row

    resolution = _cli.parse_resolution(args.resolution)
    scenes = _cli.parse_list(args.scenes, "--scenes")
    methods = _cli.parse_list(args.methods, "--methods")
    spps = _cli.parse_int_list(args.spp, "--spp")
    rows = {m: parse_row(m, args.evaluator) for m in methods}  # method, method@mode, cycles_native[:PATTERN]
    ours = [m for m in methods if rows[m][0] != NATIVE]
    for spp in spps:
        _cli.check_int(spp, "--spp", 1, MAX_SPP)
        for m in ours:
            try:
                check_n(method(rows[m][0]), spp, 2)
            except ValueError as exc:
                raise _cli.UsageError(f"--spp: {spp} is not allowed for {m} ({exc}); drop that value or that "
                                      "method") from None
    _cli.check_int(args.seeds, "--seeds", 1, MAX_SEEDS)
    _cli.check_int(args.workers, "--workers", 0, max_workers())
    _cli.check_float(args.target, "--target", 0.0, 1e6, open_low=True)
    check_mode(args.mode)
    for s in scenes:
        spec = load_scene(s)
        w, h = resolution or spec.resolution
        for m in ours:
            RenderSpec(scene=s, method=rows[m][0], spp=max(spps), mode=rows[m][1] or args.mode, width=w,
                       height=h).validate()
    count = len(scenes) * (len(methods) + (args.evaluator == "cycles")) * len(spps) * args.seeds
    if count > MAX_POINTS:
        raise _cli.UsageError(f"study: {count} points asked; the limit is {MAX_POINTS}")
    return scenes, methods, spps, resolution


def run_study(args, out, scenes, methods, spps, resolution) -> int:
    from addon.core.study.study_plots import write_plots
    from addon.core.study.sweep import load_points, plan, point_stream, write_outputs

    points = plan(scenes, methods, spps, args.seeds, args.evaluator, args.mode, resolution)
    store = out / "points.jsonl"
    from addon.core.scenes.scene_spec import content_hash

    hashes = {s: content_hash(s) for s in scenes}
    planned = {p.key: p for p in points}
    # A finished point of the plan is reused only if its scene file and its method's stream are unchanged (older
    # points without a hash are redone; points from before streams were recorded count as stream 1).
    finished = {r.key: r for r in load_points(store) if r.key in planned
                and (r.scene_hash, r.stream) == (hashes[planned[r.key].scene], point_stream(r.method))}
    todo = [p for p in points if p.key not in finished]
    total = len(points)
    print(f"==> study: {total} points, {total - len(todo)} "
          f"already done, {len(todo)} to run", file=sys.stderr)

    try:
        with open(store, "a") as sink_file:
            run_points(args, todo, finished, sink_file, total)
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"{len(finished)} finished points are kept in {store}; rerun to continue") from None
    records = [finished[p.key] for p in points]
    # Outputs name a scene file by its stem (plot_<scene>.png, tables), as they name built-in scenes.
    records = [replace(r, scene=os.path.splitext(os.path.basename(r.scene))[0]) if r.scene.endswith(".toml") else r
               for r in records]
    summary = write_outputs(records, out, args.target)
    write_plots(records, out)
    print(json.dumps({"points": len(records), **summary.as_json()}, indent=1))
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--scenes", default=DEFAULT_SCENES)
    p.add_argument("--methods", default=DEFAULT_METHODS)
    p.add_argument("--spp", default=DEFAULT_SPP)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--evaluator", default="twin", choices=("twin", "cycles"))
    p.add_argument("--mode", default="shift")
    p.add_argument("--resolution", default=None, help="WxH (default: each scene's own)")
    p.add_argument("--target", type=float, default=0.01, help="RMSE for the 'first to reach' table")
    p.add_argument("--workers", type=int, default=0, help="Dask LocalCluster worker processes (0: serial)")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (tcp://...)")
    p.add_argument("--out", required=True)
    _cli.run(main, p)
