"""One run request: the door refuses an option a row does not use (one line, exit 2, nothing written) or uses and
records it; points:FILE is a row wherever a method is; one mode rule; run folders are never another run's."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
TWIN = ["--evaluator", "twin", "--resolution", "16x12"]


def lab(verb: str, *args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / f"{verb}.py"), *map(str, args)],
                          capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("row, option", [
    ("adaptive", ["--spp", "64"]), ("adaptive", ["--mode", "zsobol"]), ("adaptive", ["--time-samples", "4"]),
    ("adaptive", ["--radius", "2"]), ("whitted", ["--filter", "gaussian"]), ("whitted", ["--time-samples", "4"]),
    ("whitted", ["--seed", "3"]), ("whitted", ["--criterion", "contrast"]), ("jitter", ["--criterion", "contrast"]),
    ("jitter", ["--depth", "3"]), ("jitter", ["--base", "halton"]), ("jitter", ["--max-spp", "8"]),
])
def test_an_option_the_row_does_not_use_is_refused_naming_it_and_the_row(tmp_path, row, option):
    out = tmp_path / "out"
    done = lab("render", "--scene", "edge", "--method", row, *option, *TWIN, "--out", out)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert f"{option[0]}: --method {row} does not use it" in done.stderr
    assert not out.exists()  # refused at the door: nothing written


@pytest.mark.slow  # seconds of subprocesses or quadrature: CI runs it, the fast tier does not
def test_adaptive_uses_and_records_its_filter_and_runs_object_id_on_the_twin(tmp_path):
    done = lab("render", "--scene", "edge", "--method", "adaptive", "--filter", "mitchell", "--criterion",
               "contrast,object_id:2", *TWIN, "--out", tmp_path / "a")
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "a" / "run.json").read_text())["identity"]["spec"]["filter"] == "mitchell"
    done = lab("render", "--scene", "edge", "--method", "adaptive", "--criterion", "signature", *TWIN,
               "--out", tmp_path / "b")
    assert done.returncode == 0, done.stderr


def test_the_twin_knows_the_edge_scenes_objects():
    """Samples either side of the edge and on a thin line hit different objects (adaptive object_id refines there)."""
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene("edge")
    twin = TwinEvaluator(spec)
    rows, cols = np.indices((spec.height, spec.width))
    pix = np.stack([cols.ravel(), rows.ravel()], axis=1)
    values, ids = twin.render_points(pix, np.full((len(pix), 2), 0.5), with_ids=True)
    assert set(np.unique(ids[:, 0])) >= {1, 2, 3}  # dark half-plane, light half-plane, a line
    light = np.asarray(values)[ids[:, 0] == 2].mean(axis=0)
    assert np.allclose(light, spec.params["light"])


@pytest.mark.slow  # seconds of subprocesses or quadrature: CI runs it, the fast tier does not
def test_one_mode_rule_for_render_compare_and_study(tmp_path):
    """sobol_owen's registry default_mode is independent: render renders it so, as compare and the study do; an
    explicit --mode is the mode rendered and recorded."""
    done = lab("render", "--scene", "edge", "--method", "sobol_owen", "--spp", "16", *TWIN, "--out", tmp_path / "r")
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "r" / "run.json").read_text())["identity"]["spec"]["mode"] == "independent"
    done = lab("compare", "--scene", "edge", "--methods", "sobol_owen", "--spp", "16", *TWIN, "--no-board", "--quiet",
               "--out", tmp_path / "c")
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "c" / "sobol_owen_16" / "run.json").read_text())["spec"]["mode"] == "independent"
    done = lab("render", "--scene", "edge", "--method", "sobol_owen", "--mode", "shift", "--spp", "16", *TWIN,
               "--out", tmp_path / "s")
    assert json.loads((tmp_path / "s" / "run.json").read_text())["identity"]["spec"]["mode"] == "shift"


@pytest.mark.slow
def test_a_point_file_is_a_row_wherever_a_method_is(tmp_path):
    points = np.random.default_rng(4).random((16, 2))
    np.save(tmp_path / "mine.npy", points)
    (tmp_path / "mine.csv").write_text("x,y\n" + "\n".join(f"{a},{b}" for a, b in points))
    for name in ("mine.npy", "mine.csv"):  # a relative path, as typed in the folder that holds it
        out = tmp_path / f"r_{name}"
        done = lab("render", "--scene", "edge", "--method", f"points:{name}", *TWIN, "--out", out, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        spec = json.loads((out / "run.json").read_text())["identity"]["spec"]
        assert spec["spp"] == 16 and len(spec["points_sha256"]) == 64
    images = [np.asarray(__import__("addon.core.render.exr_io", fromlist=["read_exr"]).read_exr(
        tmp_path / f"r_{n}" / "image.exr")[0]) for n in ("mine.npy", "mine.csv")]
    assert np.allclose(images[0], images[1], atol=1e-6)  # the same points either way
    done = lab("compare", "--scene", "edge", "--methods", f"jitter,points:{tmp_path / 'mine.npy'}", "--spp", "16",
               *TWIN, "--no-board", "--quiet", "--out", tmp_path / "c")
    assert done.returncode == 0, done.stderr
    assert len(list((tmp_path / "c").glob("points-mine-*_16/run.json"))) == 1
    done = lab("study", "--scenes", "edge", "--methods", f"points:{tmp_path / 'mine.npy'}", "--spp", "16",
               "--seeds", "2", "--resolution", "16x12", "--out", tmp_path / "s")
    assert done.returncode == 0, done.stderr
    (row,) = json.loads((tmp_path / "s" / "errors.json").read_text())
    assert row["spp"] == 16 and row["seeds"] == 2 and row["mode"] == "shift"
    done = lab("integrate", "--methods", f"random,points:{tmp_path / 'mine.npy'}", "--max-log2", "5", "--seeds", "2",
               "--instances", "2", "--quiet")
    assert done.returncode == 0, done.stderr
    mine = json.loads(done.stdout)["methods"][f"points:{tmp_path / 'mine.npy'}"]
    assert mine["n"] == [16] and mine["disc"]["slope"] is None


@pytest.mark.parametrize("text, said", [
    ("x,y\n0.1,0.2\n0.5,oops\n", "line 3: 'oops' is not a number"),
    ("0.1,0.2\n0.5,1.5\n", "line 2: coordinates must lie in [0, 1]"),
    ("0.1,0.2\n0.5,0.2,0.3\n", "line 2 has 3 values, the lines before it 2"),
])
@pytest.mark.slow
def test_a_bad_point_file_is_one_line_naming_its_first_bad_line_and_writes_nothing(tmp_path, text, said):
    (tmp_path / "bad.csv").write_text(text)
    for verb, args in (("render", ["--method", f"points:{tmp_path / 'bad.csv'}", "--scene", "edge", *TWIN]),
                       ("compare", ["--methods", f"points:{tmp_path / 'bad.csv'}", "--scene", "edge", *TWIN]),
                       ("study", ["--methods", f"points:{tmp_path / 'bad.csv'}", "--scenes", "edge"])):
        out = tmp_path / f"out_{verb}"
        done = lab(verb, *args, "--out", out)
        assert done.returncode == 2 and done.stderr.count("\n") == 1 and said in done.stderr, (verb, done.stderr)
        assert not out.exists()
    done = lab("render", "--method", f"points:{tmp_path / 'bad.csv'}", "--spp", "8", "--scene", "edge", *TWIN,
               "--out", tmp_path / "x")
    assert done.returncode == 2


@pytest.mark.slow  # seconds of subprocesses or quadrature: CI runs it, the fast tier does not
def test_a_finished_run_folder_is_never_another_runs_and_a_refused_compare_writes_nothing(tmp_path):
    out = tmp_path / "run"
    assert lab("render", "--scene", "edge", "--method", "jitter", *TWIN, "--out", out, "--quiet").returncode == 0
    before = (out / "run.json").read_text()
    done = lab("render", "--scene", "zone_plate", "--method", "jitter", *TWIN, "--out", out, "--quiet")
    assert done.returncode == 2 and "holds a finished run of another request" in done.stderr
    assert "scene 'edge' then, 'zone_plate' now" in done.stderr and (out / "run.json").read_text() == before
    again = lab("render", "--scene", "edge", "--method", "jitter", *TWIN, "--out", out, "--quiet")
    assert again.returncode == 0  # the same run may be made again in place
    refused = lab("compare", "--methods", "jitter,cycles_native", *TWIN, "--out", tmp_path / "cmp")
    assert refused.returncode == 2 and "needs Cycles' own sampler" in refused.stderr
    assert not (tmp_path / "cmp").exists()


def test_compare_lines_name_the_scene_and_say_one_draw(tmp_path):
    done = lab("compare", "--scene", "edge", "--methods", "jitter", "--spp", "4", "--seed", "7", *TWIN, "--no-board",
               "--out", tmp_path / "c")
    assert done.returncode == 0, done.stderr
    assert "edge: " in done.stderr and "(one draw, seed 7)" in done.stderr


def test_analyze_writes_the_periodogram_as_a_png(tmp_path):
    np.save(tmp_path / "p.npy", np.random.default_rng(0).random((64, 2)))
    done = lab("analyze", tmp_path / "p.npy", "--periodogram", tmp_path / "p.png")
    assert done.returncode == 0, done.stderr
    from PIL import Image

    with Image.open(tmp_path / "p.png") as im:
        assert im.size[0] >= 256 and im.size[0] == im.size[1]
    json.loads(done.stdout)  # stdout is the JSON alone


def test_the_ui_and_the_cli_accept_and_refuse_the_same_lists():
    import _cli

    from addon.core.common.lists import parse_int_list, parse_list

    for bad in ("jitter,,halton", "jitter,jitter", ",", ""):
        with pytest.raises(ValueError) as core:
            parse_list(bad, "Methods")
        with pytest.raises(_cli.UsageError) as cli:
            _cli.parse_list(bad, "Methods")
        assert str(core.value) == str(cli.value)
    assert parse_list(" jitter , halton", "x") == ["jitter", "halton"]
    with pytest.raises(ValueError, match="expects comma-separated integers"):
        parse_int_list("1,x", "SPP list")
