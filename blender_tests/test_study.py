"""The study: a small grid inside the suite, resume, and a Dask LocalCluster that loses a worker."""

import json
import os
import signal
import subprocess
import sys

import pytest
from conftest import ROOT
from hypothesis import given
from hypothesis import strategies as st

SMALL = ["--scenes", "edge,zone_plate", "--methods", "random,jitter,halton,poisson,best_candidate",
         "--spp", "1,4,16,64", "--seeds", "2"]


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), *SMALL, "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out, json.loads(done.stdout)


@pytest.mark.slow
def test_small_study_outputs_and_plausible_slopes(small_study):
    out, summary = small_study
    for name in ("points.csv", "points.json", "errors.json", "slopes.json", "summary.md", "plot_edge.png",
                 "plot_zone_plate.png"):
        assert (out / name).is_file(), name
    records = json.loads((out / "points.json").read_text())
    assert len(records) == 2 * 5 * 4 * 2  # 2 scenes x 5 methods x 4 spp x 2 seeds
    for r in records:
        assert r["rmse"] > 0 and r["time_total"] > 0 and r["delta_e_p95"] >= 0 and r["max_error"] >= r["rmse"]
        assert (r["alias_energy"] is not None) == (r["scene"] == "zone_plate")
    slopes = {(s["scene"], s["method"]): s for s in summary["slopes"]}
    for scene in ("edge", "zone_plate"):
        assert -0.7 < slopes[(scene, "random")]["slope"] < -0.3  # Monte Carlo: about -0.5
        assert slopes[(scene, "jitter")]["slope"] < slopes[(scene, "random")]["slope"]  # jitter converges faster
    assert "| scene | row (mode) | slope [95 % CI]" in (out / "summary.md").read_text()
    assert "| edge | 64 | sobol (" not in (out / "summary.md").read_text()  # only the rows studied
    assert "| edge | 64 | jitter (shift, twin) | " in (out / "summary.md").read_text()  # where the time goes
    assert {r["time_repeats"] for r in records} == {3}  # twins too: a discarded warm-up, then 3 timed renders


def test_twin_point_drops_a_warm_up_and_records_the_median(monkeypatch):
    """A twin point times like a Cycles point: the first render is discarded, each time is the median
    of the kept renders (SAMPLING_LAB_TIME_REPEATS of them, 3 by default)."""
    import numpy as np

    from addon.blender.study_point import run_point
    from addon.core.study.sweep import plan

    for repeats, env in ((3, None), (4, "4")):
        if env is None:
            monkeypatch.delenv("SAMPLING_LAB_TIME_REPEATS", raising=False)
        else:
            monkeypatch.setenv("SAMPLING_LAB_TIME_REPEATS", env)
        (point,) = plan(["edge"], ["jitter"], [16], 1, "twin")
        record = run_point(point)
        kept = record.time_runs
        assert record.time_repeats == len(kept) == repeats and record.time_warmup > 0
        for part in ("generation", "render", "accumulate"):
            assert getattr(record, f"time_{part}") == float(np.median([run[part] for run in kept]))
        assert record.time_total == record.time_generation + record.time_render + record.time_accumulate


@given(st.lists(st.tuples(*[st.floats(0.0, 10.0)] * 4), min_size=2, max_size=8))
def test_one_timing_rule_drops_the_first_render_and_keeps_medians(parts):
    """study.timed, the rule of study points and comparison results: the first render is the warm-up
    (its value kept, its seconds apart), each part is the median of the others, total is their sum."""
    import numpy as np

    from addon.core.study.sweep import PARTS, Timing, timed

    runs = [dict(zip((*PARTS, "cycles"), p)) for p in parts]
    calls = iter(runs)
    value, timing = timed(lambda: ("warm-up", next(calls)), lambda i: (i, next(calls)), repeats=len(runs) - 1)
    assert value == "warm-up" and timing.repeats == len(timing.runs) == len(runs) - 1
    assert timing.warmup == sum(runs[0][k] for k in PARTS)
    for key in (*PARTS, "cycles"):
        median = float(np.median([r[key] for r in runs[1:]]))
        assert (getattr(timing, key) if key in PARTS else timing.extra[key]) == median
    assert timing.total == timing.generation + timing.render + timing.accumulate
    assert Timing.from_json(json.loads(json.dumps(timing.as_json()))) == timing  # run.json round trip


def _record(spp=16, seed=0, rmse=0.01, runs=((0.1, 0.2, 0.3),)):
    from addon.core.study.sweep import PARTS, StudyPoint, StudyRecord, Timing

    timing = Timing.of_runs([dict(zip(PARTS, r)) for r in runs])
    return StudyRecord.of(StudyPoint("edge", "jitter", spp, seed, resolution=(8, 6)), timing, rmse=rmse,
                          delta_e_mean=1.0, delta_e_p95=2.0, max_error=0.5, error_low_fraction=0.2,
                          error_low_fraction_white=0.19, error_blueness=1.05, setup_seconds=0.01, scene_hash="ab",
                          stream=1)


@given(st.integers(1, 4096), st.integers(0, 99), st.floats(0.0, 1.0),
       st.lists(st.tuples(*[st.floats(0.0, 10.0)] * 3), min_size=1, max_size=4), st.data())
def test_a_points_jsonl_line_round_trips_and_a_broken_one_is_no_record(spp, seed, rmse, runs, data):
    """StudyRecord.from_json(as_json) is the record again through JSON; a line lacking a required field, with an
    unknown key or a value of the wrong type is no record (None: load_points leaves it out, it is recomputed)."""
    import dataclasses

    from addon.core.study.sweep import StudyRecord

    record = _record(spp, seed, rmse, runs)
    line = json.loads(json.dumps(record.as_json()))
    assert StudyRecord.from_json(line) == record
    required = [f.name for f in dataclasses.fields(StudyRecord) if f.default is dataclasses.MISSING]
    gone = data.draw(st.sampled_from(required))
    assert StudyRecord.from_json({k: v for k, v in line.items() if k != gone}) is None
    assert StudyRecord.from_json(dict(line, **{data.draw(st.text(min_size=1)).upper() + "_x": 1})) is None
    assert StudyRecord.from_json(dict(line, **{data.draw(st.sampled_from(required)): [None]})) is None
    assert StudyRecord.from_json(line["key"]) is None


def test_load_points_keeps_records_and_leaves_out_the_rest(tmp_path):
    from addon.core.study.sweep import StudyRecord, load_points

    a, b = _record(spp=4), _record(spp=16)
    old = {k: v for k, v in b.as_json().items() if k != "stream"}  # a point of a version before streams
    lines = [json.dumps(a.as_json()), "", json.dumps({**b.as_json(), "rmse": None}), json.dumps(old), "[1, 2]",
             json.dumps(b.as_json())[:30]]
    (tmp_path / "points.jsonl").write_text("\n".join(lines))
    assert load_points(tmp_path / "points.jsonl") == [a, b]  # the old one counts as stream 1
    assert StudyRecord.from_json({**old, "method": "cycles_native:SOBOL"}).stream is None  # Cycles' own: none


def test_time_repeats_is_checked_at_the_door(monkeypatch, tmp_path):
    from addon.core.study.sweep import time_repeats

    for bad in ("0", "x", "101", "-1"):
        monkeypatch.setenv("SAMPLING_LAB_TIME_REPEATS", bad)
        with pytest.raises(ValueError, match=r"SAMPLING_LAB_TIME_REPEATS: must be an integer in \[1, 100\]"):
            time_repeats()
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "compare.py"), "--evaluator", "twin", "--out",
                           str(tmp_path / "cmp")], capture_output=True, text=True,
                          env=dict(os.environ, SAMPLING_LAB_TIME_REPEATS="0"))
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "SAMPLING_LAB_TIME_REPEATS" in done.stderr


@pytest.mark.slow
def test_study_resumes_without_recomputing(small_study, tmp_path):
    out, _ = small_study
    lines = (out / "points.jsonl").read_text().splitlines()
    resumed = tmp_path / "resumed"
    resumed.mkdir()
    lacking = {k: v for k, v in json.loads(lines[-6]).items() if k != "rmse"}  # no StudyRecord: recomputed
    (resumed / "points.jsonl").write_text("\n".join([*lines[:-6], json.dumps(lacking), lines[-5][:20]]))  # cut
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), *SMALL, "--out", str(resumed)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert f"{len(lines) - 6} already done, 6 to run" in done.stderr
    a = {r["key"]: r["rmse"] for r in json.loads((out / "points.json").read_text())}
    b = {r["key"]: r["rmse"] for r in json.loads((resumed / "points.json").read_text())}
    assert a == b  # same seed, same bits


@pytest.mark.slow
def test_dask_local_cluster_survives_a_killed_worker():
    from distributed import Client, as_completed

    from addon.blender.study_cluster import local_cluster
    from addon.blender.study_point import run_point
    from addon.core.study.sweep import plan

    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    points = plan(["edge"], ["random", "jitter"], [64, 512], 2, "twin")  # 4 renders a point
    serial = {p.key: run_point(p).rmse for p in points}
    with local_cluster(2) as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)
        futures = [client.submit(run_point, p, pure=False, retries=3) for p in points]
        results, killed = {}, False
        for future in as_completed(futures):
            record = future.result()
            results[record.key] = record.rmse
            if not killed:
                os.kill(next(iter(pids.values())), signal.SIGKILL)  # a lost worker mid-run
                killed = True
    assert killed and results == serial
