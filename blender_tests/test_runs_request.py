"""The one typed run request (addon.core.runs.run_request.RunRequest): the CLI and the operator path build the same
request for the same options; a refused combination is one line naming the option and the row, the same by both;
identity() is stable and differs when any identity field differs; a points:FILE request carries the file's sha256.
Fast tier: no Blender (the operator's constructor, addon.blender.runs.ui_request, imports no bpy)."""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import render  # scripts/render.py (conftest puts scripts/ on sys.path): the CLI's request
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from addon.blender.runs import METHOD_MODE, ui_request
from addon.core.render.filters import FILTERS
from addon.core.runs.request import ROW_OPTIONS
from addon.core.runs.run_request import CYCLES_OPTIONS, OPTIONS, RunRequest
from addon.core.samplers.decorrelation import MODES
from addon.core.samplers.registry import METHODS

METHOD_NAMES = sorted(METHODS)
SPPS = (1, 4, 9, 16, 25, 64)
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def cli_request(argv: list[str]) -> RunRequest:
    """What ./scripts/lab render builds from these options (its parser, then render.request_of)."""
    return render.request_of(render.build_parser().parse_args([*argv, "--out", "unused"]))


def refusal(build) -> str:
    with pytest.raises(ValueError) as caught:
        build()
    return str(caught.value)


ui_options = st.fixed_dictionaries({
    "method": st.sampled_from(METHOD_NAMES), "spp": st.sampled_from(SPPS), "mode": st.sampled_from((METHOD_MODE,
                                                                                                    *MODES)),
    "seed": st.integers(0, 2**40), "filter": st.sampled_from(sorted(FILTERS)),
    "radius": st.sampled_from((0.0, 0.75, 2.0)),
    "time_samples": st.integers(1, 8), "frame": st.integers(-5, 300), "width": st.integers(1, 64),
    "height": st.integers(1, 64), "scene": st.sampled_from(("edge", "checkerboard", "zone_plate"))})


def both(o: dict):
    """(the CLI's request or its refusal, the operator path's request or its refusal) for the same options."""
    cli = ["--scene", o["scene"], "--method", o["method"], "--spp", str(o["spp"]), "--seed", str(o["seed"]),
           "--filter", o["filter"], "--time-samples", str(o["time_samples"]), "--frame", str(o["frame"]),
           "--resolution", f"{o['width']}x{o['height']}"]
    cli += [] if o["mode"] == METHOD_MODE else ["--mode", o["mode"]]
    cli += ["--radius", str(o["radius"])] if o["radius"] else []
    s = SimpleNamespace(method=o["method"], spp=o["spp"], mode=o["mode"], seed=o["seed"], filter_radius=o["radius"])
    out = []
    for build in (lambda: cli_request(cli),
                  lambda: ui_request(s, o["scene"], resolution=(o["width"], o["height"]), frame=o["frame"],
                                     time_samples=o["time_samples"], params={}, filter_name=o["filter"])):
        try:
            out.append(build())
        except ValueError as exc:
            out.append(f"refused: {exc}")
    return out


@FAST
@given(ui_options)
def test_the_cli_and_the_operator_build_the_same_request(o):
    cli, ui = both(o)
    assert cli == ui  # the same request, or the same one-line refusal
    if isinstance(cli, RunRequest):
        assert cli.identity() == ui.identity() and cli.route == ui.route
        assert cli.mode in MODES and cli.kind == "method"
    else:
        assert "\n" not in cli


def _not_used(kind: str) -> list[str]:
    # --domain is every row's: it is checked against the scene (a thin lens or not), test_scenes_defocus.py
    allowed = (*CYCLES_OPTIONS, "domain") if kind == "cycles" else (*ROW_OPTIONS[kind], "frame", "resolution", "domain")
    return [o for o in OPTIONS if o not in allowed]


VALUE = {"spp": 16, "mode": "zsobol", "filter": "gaussian", "radius": 2.0, "seed": 3, "time_samples": 4,
         "param": {"scramble": True}, "base": "halton", "criterion": "contrast", "budget": 100, "initial": 2,
         "max_spp": 8, "depth": 3, "threshold": 0.5}
FLAG = {"param": ["--param", "scramble=true"]}


@FAST
@given(st.sampled_from(("jitter", "halton", "adaptive", "whitted", "cycles_native", "cycles_native:TABULATED_SOBOL",
                        "cycles_identity")), st.data())
def test_an_unused_option_is_refused_in_one_line_naming_it_and_the_row_by_both(row, data):
    kind = {"jitter": "method", "halton": "method"}.get(row, row.partition(":")[0])
    kind = "cycles" if kind.startswith("cycles") else kind
    option = data.draw(st.sampled_from(_not_used(kind)))
    core = refusal(lambda: RunRequest.from_options(row, "edge", **{option: VALUE[option]}))
    argv = FLAG.get(option, [f"--{option.replace('_', '-')}", str(VALUE[option])])
    cli = refusal(lambda: cli_request(["--scene", "edge", "--method", row, *argv]))
    assert cli == core and "\n" not in core
    assert core.startswith(f"{option.replace('_', '-')}: ") and row in core.split(";")[0]


@FAST
@given(st.sampled_from(METHOD_NAMES), st.sampled_from((2, 3, 5, 15, 17, 100000)), st.integers(-3, -1))
def test_a_bad_value_is_refused_alike_by_both_naming_the_option(method, spp, seed):
    s = SimpleNamespace(method=method, spp=spp, mode=METHOD_MODE, seed=seed, filter_radius=0.0)
    core = refusal(lambda: RunRequest.from_options(method, "edge", spp=spp, seed=seed, resolution=(8, 8), frame=1))
    ui = refusal(lambda: ui_request(s, "edge", resolution=(8, 8), frame=1, time_samples=1, params={},
                                    filter_name="box"))
    cli = refusal(lambda: cli_request(["--scene", "edge", "--method", method, "--spp", str(spp), "--seed", str(seed),
                                       "--resolution", "8x8", "--frame", "1"]))
    assert core == ui == cli and "\n" not in core and method in core  # the option and the row
    assert core.startswith(("spp: ", "seed: "))
    ok_spp = next(k for k in range(1, 1025) if _takes(method, k))  # a count the method takes
    said = refusal(lambda: RunRequest.from_options(method, "edge", spp=ok_spp, seed=seed))
    assert said.startswith("seed: ") and method in said


def _takes(method: str, spp: int) -> bool:
    try:
        RunRequest.from_options(method, "edge", spp=spp)
    except ValueError:
        return False
    return True


BASE = RunRequest.from_options("halton", "edge", evaluator="twin", spp=16, seed=1, resolution=(16, 12), frame=1)
CHANGES = {"spp": 64, "seed": 2, "mode": "zsobol", "filter": "gaussian", "radius": 2.0, "time_samples": 2,
           "resolution": (12, 16), "frame": 2, "param": {"scramble": True}}


@FAST
@given(st.sampled_from(sorted(CHANGES)))
def test_identity_is_stable_and_differs_when_any_identity_field_differs(field):
    again = RunRequest.from_options("halton", "edge", evaluator="twin", spp=16, seed=1, resolution=(16, 12), frame=1)
    assert again == BASE and again.identity() == BASE.identity()
    assert json.dumps(BASE.identity(), sort_keys=True) == json.dumps(again.identity(), sort_keys=True)
    options = dict(spp=16, seed=1, resolution=(16, 12), frame=1)
    options[field] = CHANGES[field]
    other = RunRequest.from_options("halton", "edge", evaluator="twin", **options)
    assert other.identity() != BASE.identity()
    for evaluator, scene, row in (("cycles", "edge", "halton"), ("twin", "checkerboard", "halton"),
                                  ("twin", "edge", "sobol")):
        moved = RunRequest.from_options(row, scene, evaluator=evaluator, spp=16, seed=1, resolution=(16, 12), frame=1)
        assert moved.identity() != BASE.identity()


def test_identities_of_every_row_kind_are_their_own():
    rows = [RunRequest.from_options(r, "edge", evaluator=e, resolution=(16, 12)) for r, e in (
        ("jitter", "twin"), ("adaptive", "twin"), ("whitted", "twin"), ("cycles_native", "cycles"),
        ("cycles_native:TABULATED_SOBOL", "cycles"), ("cycles_identity", "cycles"))]
    identities = [json.dumps(r.identity(), sort_keys=True) for r in rows]
    assert len(set(identities)) == len(rows)
    assert [r.route for r in rows] == ["twin", "twin", "twin", "native", "native", "identity camera"]
    adaptive = RunRequest.from_options("adaptive", "edge", evaluator="twin", filter="mitchell", budget=500)
    assert adaptive.identity()["spec"]["filter"] == "mitchell" and adaptive.identity()["spec"]["budget"] == 500
    assert adaptive.identity() != rows[1].identity()


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(1, 64), st.integers(0, 2**32 - 1))
def test_a_point_file_request_carries_its_sha256(tmp_path, count, seed):
    path = tmp_path / f"p{count}_{seed}.npy"
    np.save(path, np.random.default_rng(seed).random((count, 2)))
    req = RunRequest.from_options(f"points:{path}", "edge", evaluator="twin", resolution=(8, 8))
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    assert req.kind == "points" and req.spp == count and req.points_sha256 == digest
    assert req.identity()["spec"]["points_sha256"] == digest and req.row == f"points:{path}"
    assert cli_request(["--scene", "edge", "--method", f"points:{path}", "--evaluator", "twin",
                        "--resolution", "8x8"]) == req
    np.save(path, np.random.default_rng(seed + 1).random((count, 2)))  # another file's content: another identity
    changed = RunRequest.from_options(f"points:{path}", "edge", evaluator="twin", resolution=(8, 8))
    assert changed.points_sha256 != digest and changed.identity() != req.identity()
    said = refusal(lambda: RunRequest.from_options(f"points:{path}", "edge", spp=count + 1))
    assert said.startswith("spp: ") and f"holds {count} points" in said


def test_a_resolved_request_is_what_the_render_job_identifies():
    """identity() is render_job.run_identity of its RenderSpec: checkpoints written before this request resume."""
    from addon.core.render.render_job import run_identity
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    req = RunRequest.from_options("sobol_owen", "edge", evaluator="twin", spp=16).resolved(16, 12, 1)
    assert req.mode == "independent"  # the one mode rule: the registry's default_mode
    assert req.identity() == run_identity(req.render_spec().validate(), TwinEvaluator(load_scene("edge")))
    assert replace(req, seed=5).identity() != req.identity()


@FAST
@given(st.sampled_from(("jitter", "halton", "sobol_owen")), st.sampled_from(MODES), st.sampled_from(MODES))
def test_a_rows_own_mode_and_another_mode_asked_is_refused_not_ignored(method, own, asked):
    row = f"{method}@{own}"
    if own == asked:
        assert RunRequest.from_options(row, "edge", mode=asked, spp=16).mode == own
        return
    said = refusal(lambda: RunRequest.from_options(row, "edge", mode=asked, spp=16))
    assert said == refusal(lambda: cli_request(["--scene", "edge", "--method", row, "--mode", asked]))
    assert said.startswith("mode: ") and row in said and "\n" not in said
