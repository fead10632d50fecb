"""How a study's points run: serially in this process, on a Dask LocalCluster, or on a running cluster (a
scheduler and workers started by ``./scripts/lab cluster``), as the study's runner (core.study.driver.Runner).
connect() checks a cluster before any point is sent: the scheduler answers, it and every worker import this
checkout (the scheduler reads the task graph), a worker has joined; each refusal is one line saying what to do.
Needs distributed only for a cluster; bpy only where a point renders with Cycles (study_point.py)."""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent  # the checkout (addon/ inside it)
CONNECT_S = 10  # seconds to reach a scheduler
POINT_MODULE = "addon.blender.study_point"  # what the scheduler (to read the graph) and the workers import


ROLES = {"scheduler": "distributed.cli.dask_scheduler", "worker": "distributed.cli.dask_worker"}


def checkout_env(env=None) -> dict:
    """The environment a scheduler or worker needs: this checkout first on PYTHONPATH."""
    env = dict(os.environ if env is None else env)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return env


def dask_command(role: str, address: str | None, extra: list[str]) -> list[str]:
    """The argv of Dask's own scheduler or worker (one thread a worker: one Blender state per process)."""
    import sys

    argv = [sys.executable, "-m", ROLES[role]]
    if role == "worker":
        if not address or "://" not in address or address.startswith("-"):
            raise ValueError("ADDRESS: a worker needs the scheduler's address, e.g. tcp://HOST:8786 (the line "
                             "'Scheduler at:' of ./scripts/lab cluster scheduler)")
        argv += [address, "--nthreads", "1"]
    elif address:
        raise ValueError(f"ADDRESS: only a worker takes the scheduler's address, got {address!r}")
    return argv + extra


def worker_wait_s() -> float:
    """Seconds for a first worker to join (SAMPLING_LAB_WORKER_WAIT_S, default 60)."""
    return float(os.environ.get("SAMPLING_LAB_WORKER_WAIT_S", "60"))


def _one_line(text) -> str:
    return " ".join(str(text).split())


def run_serial(points, sink, bar):
    from .study_point import run_point

    for point in points:
        sink(run_point(point))
        bar.update(1)


def local_cluster(workers: int):
    """N worker processes of one thread. No dashboard; the scheduler's HTTP endpoints on a free port, so two
    studies (or a Dask of the user's own on 8787) never clash."""
    from distributed import LocalCluster

    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                        scheduler_kwargs={"dashboard_address": ":0"})


def _cannot_import(who: str, start: str, exc: BaseException) -> ValueError:
    return ValueError(f"scheduler: {who} cannot import this checkout ({type(exc).__name__}: {_one_line(exc)}); "
                      f"start it with {start}, or with {ROOT} first on its PYTHONPATH")


def connect(scheduler: str):
    """A Client of a running cluster, checked before any point is sent (ValueError naming the scheduler)."""
    from distributed import Client

    try:
        client = Client(scheduler, timeout=CONNECT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ValueError(f"scheduler: no Dask scheduler answers at {scheduler} ({_one_line(exc)[:160]}); "
                         "start one with ./scripts/lab cluster scheduler") from None
    try:
        try:
            client.run_on_scheduler(exec, f"import {POINT_MODULE}")
        except ImportError as exc:
            raise _cannot_import(f"the scheduler at {scheduler}", "./scripts/lab cluster scheduler", exc) from None
        wait = worker_wait_s()
        try:
            client.wait_for_workers(1, timeout=wait)
        except TimeoutError:
            raise ValueError(f"scheduler: no worker joined the scheduler at {scheduler} in {wait:g} s; start one "
                             f"with ./scripts/lab cluster worker {scheduler}") from None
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

    from .study_point import run_point

    # Worker processes start fresh: make the checkout importable there.
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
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
                raise ValueError(f"scheduler: the cluster cannot read this study's points ({_one_line(exc)}); "
                                 "start its scheduler and workers with ./scripts/lab cluster") from None
            sink(record)  # a lost worker's point is rescheduled by Dask; only it is recomputed
            bar.update(1)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def runner(workers: int, scheduler: str | None, bar):
    """The study's runner (core.study.driver.Runner): serial (workers 0, no scheduler) or Dask; bar(total,
    initial) a progress bar context (tqdm-like update)."""
    def run(todo, sink, total) -> None:
        with bar(total, total - len(todo)) as b:
            if workers > 0 or scheduler:
                run_dask(todo, sink, b, workers or 2, scheduler)
            else:
                run_serial(todo, sink, b)
    return run
