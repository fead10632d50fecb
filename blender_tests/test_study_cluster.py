"""A study on a real cluster started by hand (issue 27): `./scripts/lab cluster scheduler` and `./scripts/lab
cluster worker ADDRESS` are Dask's own `dask scheduler` / `dask worker` processes on 127.0.0.1, started from a
folder outside the checkout with no PYTHONPATH of their own; a small twin study runs on them and equals the serial
study. A scheduler started without the checkout is refused in one line that says what to do, before --out is made
(it used to end in "internal error: RuntimeError: Error during deserialization of the task graph"). Every process
is started in its own session and killed with its group, whatever the test's outcome."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
from conftest import ROOT

pytestmark = pytest.mark.slow  # processes that start in seconds each; the whole suite runs it, not --fast

LAB = ROOT / "scripts" / "lab"
STUDY = ["study", "--scenes", "edge", "--methods", "random,jitter", "--spp", "1,4", "--seeds", "1",
         "--resolution", "16x12", "--evaluator", "twin"]
START_S = 90  # a cold start on a busy 2-core machine; the scheduler prints its address within seconds


def bare_env(cwd: Path) -> dict:
    """No PYTHONPATH, and PWD the folder the process starts in (Dask's worker processes start where PWD says: an
    inherited PWD of the checkout would let them import it by accident)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return env | {"SAMPLING_LAB_WORKER_WAIT_S": "60", "PWD": str(cwd)}


@contextmanager
def process(argv, cwd: Path, log: Path):
    with open(log, "w") as out:
        proc = subprocess.Popen(argv, cwd=cwd, env=bare_env(cwd), stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    try:
        yield proc
    finally:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(proc.pid, sig)
                proc.wait(timeout=15)
                break
            except ProcessLookupError:
                break
            except subprocess.TimeoutExpired:
                continue


def wait_for(log: Path, pattern: str, proc) -> str:
    deadline = time.monotonic() + START_S
    while time.monotonic() < deadline:
        found = re.search(pattern, log.read_text())
        if found:
            return found.group(0)
        assert proc.poll() is None, log.read_text()[-2000:]
        time.sleep(0.2)
    raise AssertionError(f"no {pattern!r} in {START_S} s: {log.read_text()[-2000:]}")


def lab(*argv, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(LAB), *argv], cwd=cwd, env=bare_env(cwd), capture_output=True, text=True,
                          timeout=300)


def records(folder: Path) -> dict:
    rows = [json.loads(line) for line in (folder / "points.jsonl").read_text().splitlines()]
    return {(r["method"], r["spp"], r["seed"]): r["rmse"] for r in rows}


def test_a_study_runs_on_a_scheduler_and_worker_started_by_hand(tmp_path):
    scheduler = ["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
    with process([str(LAB), "cluster", *scheduler], tmp_path, tmp_path / "scheduler.log") as sched:
        address = wait_for(tmp_path / "scheduler.log", r"tcp://127\.0\.0\.1:\d+", sched)
        with process([str(LAB), "cluster", "worker", address, "--no-dashboard"], tmp_path,
                     tmp_path / "worker.log") as worker:
            wait_for(tmp_path / "scheduler.log", r"Register worker", worker)
            done = lab(*STUDY, "--scheduler", address, "--out", str(tmp_path / "cluster"), cwd=tmp_path)
            assert done.returncode == 0, done.stderr[-2000:]
            assert json.loads(done.stdout)["points"] == 4
    serial = lab(*STUDY, "--out", str(tmp_path / "serial"), cwd=tmp_path)
    assert serial.returncode == 0, serial.stderr[-2000:]
    assert records(tmp_path / "cluster") == records(tmp_path / "serial")  # same seeds, same bits, wherever run


def test_a_scheduler_without_the_checkout_is_one_line_saying_what_to_do(tmp_path):
    plain = [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard"]  # Dask's own scheduler, started outside the checkout: it cannot import addon
    with process(plain, tmp_path, tmp_path / "scheduler.log") as sched:
        address = wait_for(tmp_path / "scheduler.log", r"tcp://127\.0\.0\.1:\d+", sched)
        done = lab(*STUDY, "--scheduler", address, "--out", str(tmp_path / "out"), cwd=tmp_path)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and "Traceback" not in done.stderr and "internal error" not in done.stderr, lines
    assert len(lines) == 1, lines
    assert f"--scheduler: the scheduler at {address} cannot import this checkout" in lines[0]
    assert "No module named 'addon'" in lines[0] and "./scripts/lab cluster scheduler" in lines[0]
    assert not (tmp_path / "out").exists()  # refused before --out is made


def test_a_worker_without_the_checkout_is_one_line_naming_it(tmp_path):
    with process([str(LAB), "cluster", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"],
                 tmp_path, tmp_path / "scheduler.log") as sched:
        address = wait_for(tmp_path / "scheduler.log", r"tcp://127\.0\.0\.1:\d+", sched)
        plain = [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-dashboard"]
        with process(plain, tmp_path, tmp_path / "worker.log") as worker:
            wait_for(tmp_path / "scheduler.log", r"Register worker", worker)
            done = lab(*STUDY, "--scheduler", address, "--out", str(tmp_path / "out"), cwd=tmp_path)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and "Traceback" not in done.stderr, lines
    assert re.search(rf"--scheduler: worker tcp://127\.0\.0\.1:\d+ of {re.escape(address)} cannot import this "
                     "checkout \\(ModuleNotFoundError: No module named 'addon'\\)", lines[0]), lines
    assert f"./scripts/lab cluster worker {address}" in lines[0] and not (tmp_path / "out").exists()


def test_a_scheduler_nobody_answers_at_is_one_line(tmp_path):
    done = lab(*STUDY, "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "out"), cwd=tmp_path)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, lines
    assert "--scheduler: no Dask scheduler answers at tcp://127.0.0.1:9" in lines[0]
    assert "./scripts/lab cluster scheduler" in lines[0] and not (tmp_path / "out").exists()


def test_cluster_verb_refusals(tmp_path):
    for argv, needle in ((["worker"], "ADDRESS: a worker needs the scheduler's address"),
                         (["worker", "--port"], "ADDRESS: a worker needs"),
                         (["scheduler", "tcp://127.0.0.1:8786"], "ADDRESS: only a worker takes"),
                         (["bogus"], "invalid choice")):
        done = lab("cluster", *argv, cwd=tmp_path)
        lines = done.stderr.strip().splitlines()
        assert done.returncode == 2 and len(lines) == 1 and needle in lines[0], (argv, lines)
