"""The bad-input corpus: every script on hostile but fair input gives exit 2, exactly one line on
stderr that names the parameter or file, no traceback, no hang and no half-written file (issue 14).

The table runs as subprocesses, a few at a time (one shared fixture), so the whole file stays well
under two minutes on 2 cores; the numeric cases are also driven by hypothesis in-process (bounded
examples). The resume-after-edit and concurrent-writer cases are in test_render_checkpoints.py and
test_cli_one_writer.py.
"""

from __future__ import annotations

import contextlib
import io
import os
import runpy
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SCRIPTS = ROOT / "scripts"
TIMEOUT = 60
UNWRITABLE = "/proc/sampling_lab_no_such_dir/out"  # not creatable, even by root
GOOD_TOML = (ROOT / "scenes" / "checkerboard.toml").read_text()


def toml_variant(old: str, new: str) -> str:
    assert old in GOOD_TOML, old
    return GOOD_TOML.replace(old, new)


SCENE_FILES = {  # name -> content of a broken scene file
    "missing_kind.toml": toml_variant('kind = "checkerboard"\n', ""),
    "unknown_kind.toml": toml_variant('kind = "checkerboard"', 'kind = "teapot"'),
    "wrong_type.toml": toml_variant("resolution = [96, 64]", 'resolution = "big"'),
    "zero_size.toml": toml_variant("resolution = [96, 64]", "resolution = [0, 64]"),
    "huge_size.toml": toml_variant("resolution = [96, 64]", "resolution = [100000, 100000]"),
    "float_size.toml": toml_variant("resolution = [96, 64]", "resolution = [96.5, 64]"),
    "unknown_camera_key.toml": toml_variant("lens = 35.0", "lens = 35.0\nzoom = 2.0"),
    "zero_lens.toml": toml_variant("lens = 35.0", "lens = 0.0"),
    "nan_location.toml": toml_variant("location = [0.0, -6.0, 1.0]", "location = [nan, -6.0, 1.0]"),
    "bad_colour.toml": toml_variant("color_a = [0.9, 0.9, 0.9]", "color_a = [0.9, 0.9]"),
    "negative_colour.toml": toml_variant("color_a = [0.9, 0.9, 0.9]", "color_a = [-1.0, 0.9, 0.9]"),
    "missing_param.toml": toml_variant("color_b = [0.05, 0.05, 0.05]\n", ""),
    "unknown_param.toml": toml_variant("square = 0.5", "square = 0.5\nsquares = 2"),
    "zero_square.toml": toml_variant("square = 0.5", "square = 0.0"),
    "bool_frame.toml": toml_variant("frame = 1", "frame = true"),
    "huge_frame.toml": toml_variant("frame = 1", "frame = 1000000000"),
    "no_camera.toml": GOOD_TOML.split("[camera]")[0] + "[params]\n" + GOOD_TOML.split("[params]")[1],
    "not_toml.toml": "kind = = checkerboard\n[[",
    "empty.toml": "",
}


@pytest.fixture(scope="module")
def place(tmp_path_factory):
    """Files the cases point at."""
    d = tmp_path_factory.mktemp("bad")
    for name, text in SCENE_FILES.items():
        (d / name).write_text(text)
    (d / "latin1.toml").write_bytes("title = 'caf\xe9'\n".encode("latin-1"))
    (d / "garbage.blend").write_bytes(os.urandom(4096))
    (d / "fake_header.blend").write_bytes(b"BLENDER-v300" + os.urandom(2048))
    (d / "empty.blend").write_bytes(b"")
    (d / "folder.blend").mkdir()
    (d / "a_file").write_text("I am a file")
    np.save(d / "three_d.npy", np.zeros((4, 4, 4)))
    np.save(d / "many.npy", np.random.default_rng(0).random((200_000, 2)))
    np.save(d / "outside.npy", np.full((10, 2), 1.5))
    np.save(d / "nan.npy", np.full((10, 2), np.nan))
    np.save(d / "strings.npy", np.array([["a", "b"]]))
    np.save(d / "objects.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    (d / "garbage.npy").write_bytes(os.urandom(256))
    (d / "empty.csv").write_text("")
    (d / "words.csv").write_text("x,y\nhello,world\n")
    np.save(d / "late_nan.npy", np.array([[0.1, 0.2], [0.3, 0.4], [0.5, 0.6], [0.5, np.nan]]))
    (d / "nan.csv").write_text("x,y\n0.1,0.2\n0.3,nan\n")
    (d / "outside.csv").write_text("0.1,0.2\n0.3,1.5\n")
    (d / "ragged.csv").write_text("x,y\n0.1,0.2\n0.3,0.4,0.5\n")
    (d / "two_headers.csv").write_text("x,y\nx,y\n0.1,0.2\n")
    (d / "header_only.csv").write_text("x,y\n")
    (d / "points.txt").write_text("0.1,0.2\n")
    ck = d / "corrupt_ck"
    ck.mkdir()
    (ck / "checkpoint.npz").write_bytes(b"PK\x03\x04" + os.urandom(300))
    return d


S = "{d}"  # the folder of prepared files in the table below
OUT = "{d}/out_{i}"

# (script, arguments, what the one line must contain)
CASES = [
    # render.py: scene files through the one schema
    ("render.py", ["--scene", f"{S}/missing_kind.toml"], "missing key kind"),
    ("render.py", ["--scene", f"{S}/unknown_kind.toml"], "kind must be one of"),
    ("render.py", ["--scene", f"{S}/wrong_type.toml"], "resolution must be 2 integers"),
    ("render.py", ["--scene", f"{S}/zero_size.toml"], "resolution must be 2 integers in [1, 8192]"),
    ("render.py", ["--scene", f"{S}/huge_size.toml"], "resolution must be"),
    ("render.py", ["--scene", f"{S}/float_size.toml"], "resolution must be 2 integers"),
    ("render.py", ["--scene", f"{S}/unknown_camera_key.toml"], "unknown key camera.zoom"),
    ("render.py", ["--scene", f"{S}/zero_lens.toml"], "camera.lens must be"),
    ("render.py", ["--scene", f"{S}/nan_location.toml"], "camera.location must be"),
    ("render.py", ["--scene", f"{S}/bad_colour.toml"], "params.color_a must be 3 numbers"),
    ("render.py", ["--scene", f"{S}/negative_colour.toml"], "params.color_a must be 3 numbers"),
    ("render.py", ["--scene", f"{S}/missing_param.toml"], "missing key params.color_b"),
    ("render.py", ["--scene", f"{S}/unknown_param.toml"], "unknown key params.squares"),
    ("render.py", ["--scene", f"{S}/zero_square.toml"], "params.square must be"),
    ("render.py", ["--scene", f"{S}/bool_frame.toml"], "frame must be an integer"),
    ("render.py", ["--scene", f"{S}/huge_frame.toml"], "frame must be an integer in [-1048574, 1048574]"),
    ("render.py", ["--scene", f"{S}/no_camera.toml"], "missing table [camera]"),
    ("render.py", ["--scene", f"{S}/not_toml.toml"], "is not valid TOML"),
    ("render.py", ["--scene", f"{S}/empty.toml"], "missing key kind"),
    ("render.py", ["--scene", f"{S}/latin1.toml"], "not a UTF-8"),
    ("render.py", ["--scene", f"{S}/no_such.toml"], "--scene: the file"),
    ("render.py", ["--scene", "missing.toml"], "--scene: the file missing.toml does not exist"),
    ("render.py", ["--scene", f"{S}/folder.blend/x.toml"], "does not exist"),
    ("render.py", ["--scene", "../scenes/checkerboard"], "scene: unknown"),
    # render.py: .blend files
    ("render.py", ["--scene", f"{S}/garbage.blend"], "is not a .blend file"),
    ("render.py", ["--scene", f"{S}/empty.blend"], "is not a .blend file"),
    ("render.py", ["--scene", f"{S}/folder.blend"], "is not a file"),
    ("render.py", ["--scene", f"{S}/missing.blend"], "no such file"),
    ("render.py", ["--scene", f"{S}/fake_header.blend"], "cannot be opened by Blender"),
    ("render.py", ["--scene", f"{S}/garbage.blend", "--evaluator", "twin"], "needs a scene name"),
    # render.py: --out
    ("render.py", ["--scene", "edge", "--out", f"{S}/a_file/sub"], "is a file"),
    ("render.py", ["--scene", "edge", "--out", f"{S}/a_file"], "is an existing file"),
    ("render.py", ["--scene", "edge", "--out", UNWRITABLE], "cannot write to"),
    ("render.py", ["--scene", "edge", "--resume", "--evaluator", "twin", "--out", f"{S}/corrupt_ck"],
     "corrupt_ck/checkpoint.npz is unreadable"),
    # render.py: numbers
    ("render.py", ["--scene", "edge", "--spp", "0"], "spp: must be an integer in [1, 65536]"),
    ("render.py", ["--scene", "edge", "--spp", "1000000"], "spp: must be an integer in [1, 65536]"),
    ("render.py", ["--scene", "edge", "--spp", "15"], "--spp: jitter in 2-D needs spp = K^2"),
    ("render.py", ["--scene", "edge", "--spp", "10"], "--spp: jitter in 2-D needs spp = K^2 (e.g. 4, 9, 16), got 10"),
    ("render.py", ["--scene", "edge", "--seed", "-1"], "--seed: must be an integer"),
    ("render.py", ["--scene", "edge", "--method", "poisson", "--param", "radius=-1"], "radius"),
    ("render.py", ["--scene", "edge", "--spp", "abc"], "--spp"),
    ("render.py", ["--scene", "edge", "--seed", "-1"], "seed: must be an integer in [0, 2^63)"),
    ("render.py", ["--scene", "edge", "--resolution", "100000x100000"], "--resolution: each side"),
    ("render.py", ["--scene", "edge", "--resolution", "0x10"], "--resolution: each side"),
    ("render.py", ["--scene", "edge", "--resolution", "axb"], "--resolution expects WxH"),
    ("render.py", ["--scene", "edge", "--resolution", "8192x8192"], "GiB"),
    ("render.py", ["--scene", "edge", "--spp", "65536", "--resolution", "4096x2048"], "samples; the limit"),
    ("render.py", ["--scene", "edge", "--frame", "1000000000"], "--frame: must be an integer in [-1048574"),
    ("render.py", ["--scene", "edge", "--frame", "1e9"], "--frame"),
    ("render.py", ["--scene", "edge", "--time-samples", "0"], "time-samples"),
    ("render.py", ["--scene", "edge", "--filter", "gaussian", "--radius", "nan"], "radius"),
    ("render.py", ["--scene", "edge", "--filter", "gaussian", "--radius", "-1"], "radius"),
    ("render.py", ["--scene", "edge", "--method", "nope"], "method: unknown 'nope'"),
    ("render.py", ["--scene", "edge", "--mode", "bogus"], "--mode"),
    ("render.py", ["--scene", "edge", "--method", "halton", "--param", "bogus=1"], "bogus: not a parameter"),
    ("render.py", ["--scene", "edge", "--method", "halton", "--param", "scramble"], "--param expects key=value"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--threshold", "nan"], "--threshold"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--threshold", "-1"], "--threshold"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--criterion", "contrast:nan"], "--criterion"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--criterion", "contrast:-1"], "--criterion"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--criterion", "contrast,,gradient"], "--criterion"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--criterion", "telepathy", "--evaluator", "twin"],
     "criterion: unknown 'telepathy'"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--budget", "-5", "--evaluator", "twin"], "--budget"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--initial", "0", "--evaluator", "twin"], "initial"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--max-spp", "100000", "--evaluator", "twin"],
     "max-spp"),
    ("render.py", ["--scene", "edge", "--method", "adaptive", "--base", "nope"], "--base: unknown 'nope'"),
    ("render.py", ["--scene", "edge", "--method", "whitted", "--depth", "99", "--evaluator", "twin"], "depth"),
    ("render.py", ["--scene", "edge", "--method", "whitted", "--threshold", "nan"], "--threshold"),
    # compare.py
    ("compare.py", ["--resolution", "100000x100000"], "--resolution: each side"),
    ("compare.py", ["--resolution", "8000x8000"], "GiB"),
    ("compare.py", ["--reference-spp", "0"], "--reference-spp: must be an integer in [1, 65536]"),
    ("compare.py", ["--reference-spp", "10000000"], "--reference-spp"),
    ("compare.py", ["--magnify", "0"], "--magnify: must be an integer in [1, 32]"),
    ("compare.py", ["--magnify", "1000"], "--magnify"),
    ("compare.py", ["--resolution", "4000x100", "--magnify", "16"], "the limit is 16384 px"),
    ("compare.py", ["--spp", "0"], "spp: must be an integer in [1, 65536]"),
    ("compare.py", ["--methods", "jitter", "--spp", "4,15"], "--spp: jitter in 2-D needs spp = K^2"),
    ("compare.py", ["--methods", ""], "--methods"),
    ("compare.py", ["--methods", "jitter,,halton"], "--methods"),
    ("compare.py", ["--methods", "jitter,jitter"], "repeats"),
    ("compare.py", ["--methods", "nope"], "method: unknown 'nope'"),
    ("compare.py", ["--scene", "edge,moire", "--spp", "1,4"], "give one spp value"),
    ("compare.py", ["--scene", "nope"], "scene: unknown 'nope'"),
    ("compare.py", ["--scene", f"{S}/zero_size.toml"], "resolution must be"),
    ("compare.py", ["--seed", "-3"], "seed: must be"),
    ("compare.py", ["--out", f"{S}/a_file"], "is an existing file"),
    ("compare.py", ["--out", UNWRITABLE], "cannot write to"),
    # study.py
    ("study.py", ["--spp", "0"], "--spp: must be an integer in [1, 65536]"),
    ("study.py", ["--methods", "jitter", "--spp", "4,15"], "--spp: 15 is not allowed for jitter"),
    ("study.py", ["--seeds", "0"], "--seeds: must be an integer in [1, 100]"),
    ("study.py", ["--seeds", "100000"], "--seeds"),
    ("study.py", ["--workers", "1000"], "--workers: must be an integer in [0,"),
    ("study.py", ["--workers", "-1"], "--workers"),
    ("study.py", ["--target", "nan"], "--target"),
    ("study.py", ["--target", "0"], "--target"),
    ("study.py", ["--mode", "bogus"], "mode"),
    ("study.py", ["--resolution", "0x1"], "--resolution"),
    ("study.py", ["--scenes", "nope"], "scene: unknown 'nope'"),
    ("study.py", ["--scenes", f"{S}/unknown_camera_key.toml"], "unknown key camera.zoom"),
    ("study.py", ["--methods", "nope"], "method: unknown 'nope'"),
    ("study.py", ["--out", f"{S}/a_file"], "is an existing file"),
    # analyze.py
    ("analyze.py", [f"{S}/missing.npy"], "no such file"),
    ("analyze.py", [f"{S}/points.txt"], "must end in .npy or .csv"),
    ("analyze.py", [f"{S}/garbage.npy"], "garbage.npy is not a readable .npy"),
    ("analyze.py", [f"{S}/objects.npy"], "objects.npy is not a readable .npy"),
    ("analyze.py", [f"{S}/strings.npy"], "must hold a numeric (N, dim) array"),
    ("analyze.py", [f"{S}/three_d.npy"], "must hold a numeric (N, dim) array"),
    ("analyze.py", [f"{S}/many.npy"], "allows N <= 20000"),
    ("analyze.py", [f"{S}/outside.npy"], "coordinates must lie in [0, 1]; row 0 (counting from 0) is [1.5, 1.5]"),
    ("analyze.py", [f"{S}/nan.npy"], "coordinates must lie in [0, 1]; row 0 (counting from 0) is [nan, nan]"),
    ("analyze.py", [f"{S}/late_nan.npy"], "row 3 (counting from 0) is [0.5, nan]"),
    ("analyze.py", [f"{S}/nan.csv"], "nan.csv line 3: coordinates must lie in [0, 1], got 0.3, nan"),
    ("analyze.py", [f"{S}/outside.csv"], "outside.csv line 2: coordinates must lie in [0, 1], got 0.3, 1.5"),
    ("analyze.py", [f"{S}/ragged.csv"], "ragged.csv line 3 has 3 values, the lines before it 2"),
    ("analyze.py", [f"{S}/two_headers.csv"], "two_headers.csv line 2: 'x' is not a number"),
    ("analyze.py", [f"{S}/header_only.csv"], "header_only.csv holds no points"),
    ("analyze.py", [f"{S}/empty.csv"], "empty.csv"),
    ("analyze.py", [f"{S}/words.csv"], "words.csv line 2: 'hello' is not a number"),
    ("analyze.py", [f"{S}/folder.blend/x.npy"], "no such file"),
    # patterns.py
    ("patterns.py", ["halton", "--n", "0", "--out", f"{OUT}.npy"], "n: must be an integer in [1,"),
    ("patterns.py", ["halton", "--n", "-5", "--out", f"{OUT}.npy"], "n: must be"),
    ("patterns.py", ["halton", "--n", "16", "--dim", "0", "--out", f"{OUT}.npy"], "dim: halton allows"),
    ("patterns.py", ["halton", "--n", "16", "--dim", "99", "--out", f"{OUT}.npy"], "dim: halton allows"),
    ("patterns.py", ["halton", "--n", "16", "--seed", "-1", "--out", f"{OUT}.npy"], "seed: must be"),
    ("patterns.py", ["halton", "--n", "16", "--out", f"{OUT}.txt"], "--out: must end in .npy or .csv"),
    ("patterns.py", ["halton", "--n", "16", "--out", f"{S}/a_file/x.npy"], "is a file"),
    ("patterns.py", ["halton", "--n", "16", "--out", f"{S}/folder.blend"], "must end in .npy or .csv"),
    ("patterns.py", ["halton", "--n", "16", "--out", f"{UNWRITABLE}.npy"], "cannot write to"),
    ("patterns.py", ["best_candidate", "--n", "50000000", "--out", f"{OUT}.npy"], "best_candidate allows n in"),
    ("patterns.py", ["best_candidate", "--n", "16", "--param", "quality=0", "--out", f"{OUT}.npy"], "quality"),
    ("patterns.py", ["poisson", "--param", "radius=0.00001", "--out", f"{OUT}.npy"], "GiB"),
    ("patterns.py", ["jitter", "--out", f"{OUT}.npy"], "needs a sample count"),
    ("patterns.py", ["halton", "--n", "50000000", "--dim", "10", "--out", f"{OUT}.csv"], "too many for .csv"),
    ("patterns.py", ["nope", "--n", "4", "--out", f"{OUT}.npy"], "method: unknown 'nope'"),
    # reference.py
    ("reference.py", ["--scene", "edge", "--spp", "0", "--out", f"{OUT}.exr"], "--spp: must be an integer in [1,"),
    ("reference.py", ["--scene", "edge", "--spp", "10000000", "--out", f"{OUT}.exr"], "--spp"),
    ("reference.py", ["--scene", "edge", "--out", f"{OUT}.png"], "--out: must end in .exr"),
    ("reference.py", ["--scene", "edge", "--out", f"{S}/a_file/r.exr"], "is a file"),
    ("reference.py", ["--scene", "edge", "--resolution", "1x99999", "--out", f"{OUT}.exr"], "--resolution"),
    ("reference.py", ["--scene", f"{S}/not_toml.toml", "--out", f"{OUT}.exr"], "is not valid TOML"),
    ("reference.py", ["--scene", "nope", "--out", f"{OUT}.exr"], "scene: unknown 'nope'"),
    # scene.py and bench_adaptive.py
    ("scene.py", ["nope", "--out", f"{OUT}.blend"], "scene: unknown 'nope'"),
    ("scene.py", ["edge", "--out", f"{OUT}.txt"], "--out: must end in .blend"),
    ("scene.py", ["edge", "--out", f"{S}/a_file/x.blend"], "is a file"),
    ("scene.py", [f"{S}/wrong_type.toml", "--out", f"{OUT}.blend"], "resolution must be"),
    ("demo.py", ["--reference-spp", "0", "--out", OUT], "--reference-spp: must be an integer in [1, 65536]"),
    ("demo.py", ["--resolution", "0x0", "--out", OUT], "--resolution: each side"),
    ("demo.py", ["--out", f"{S}/a_file"], "is an existing file"),
    ("classroom.py", ["nope", "--out", OUT], "FIGURE: unknown 'nope'"),
    ("bench_adaptive.py", ["--spp", "0"], "--spp: must be an integer in [1, 1024]"),
    ("bench_adaptive.py", ["--spp", "5000"], "--spp"),
    ("bench_patterns.py", ["--max-m", "21"], "--max-m: must be an integer in [12, 20]"),
]

NEEDS_OUT = {"render.py", "compare.py", "study.py"}
WITH_BOARD_OPTIONS = {"compare.py", "demo.py"}


def command(i: int, script: str, args: list[str], d: Path) -> list[str]:
    argv = [a.replace("{d}", str(d)).replace("{i}", str(i)) for a in args]
    if script in NEEDS_OUT and "--out" not in argv:
        argv += ["--out", str(d / f"out_{i}")]
    if script in WITH_BOARD_OPTIONS:
        argv += ["--no-board", "--quiet"]
    return [sys.executable, str(SCRIPTS / script), *argv]


@pytest.fixture(scope="module")
def results(place):
    """Every case run once, three at a time."""
    env = dict(os.environ, SAMPLING_LAB_CACHE=str(place / "cache"))

    def one(i):
        script, args, _ = CASES[i]
        try:
            return subprocess.run(command(i, script, args, place), capture_output=True, text=True, timeout=TIMEOUT,
                                  env=env, cwd=place)
        except subprocess.TimeoutExpired:
            return None

    with ThreadPoolExecutor(max_workers=3) as pool:
        return dict(zip(range(len(CASES)), pool.map(one, range(len(CASES)))))


def assert_clean_refusal(returncode: int, stderr: str, needle: str, context) -> None:
    lines = stderr.strip().splitlines()
    assert "Traceback" not in stderr, (context, stderr)
    assert returncode == 2, (context, returncode, stderr)
    assert len(lines) == 1, (context, stderr)
    assert needle in lines[0], (context, needle, lines[0])


def no_half_written_files(root: Path) -> list[str]:
    bad = []
    for path in root.rglob("*"):
        name = path.name
        if ".partial" in name or name.endswith(".tmp.npy") or name in ("run.json", "image.exr", "image.png"):
            bad.append(str(path))
    return bad


BLENDER_OPENS = ("fake_header.blend",)  # a case naming one of these has Blender itself open the file


def _case(i: int):
    script, args, _ = CASES[i]
    marks = [pytest.mark.blender] if any(name in a for a in args for name in BLENDER_OPENS) else []
    return pytest.param(i, marks=marks, id=f"{script}:{' '.join(args)[:60]}")


@pytest.mark.parametrize("i", [_case(i) for i in range(len(CASES))])
def test_bad_input_is_one_clean_line(i, results, place):
    script, args, needle = CASES[i]
    done = results[i]
    assert done is not None, f"{script} {args}: no answer in {TIMEOUT} s (a hang)"
    assert_clean_refusal(done.returncode, done.stderr, needle, (script, args))
    out = place / f"out_{i}"
    assert not out.exists(), f"a refused run left {sorted(p.name for p in out.rglob('*'))} in its --out"
    for suffix in (".npy", ".csv", ".exr", ".png", ".blend", ".txt"):
        assert not (place / f"out_{i}{suffix}").exists()


def test_no_temporaries_left_anywhere(results, place):
    assert all(r is not None for r in results.values())
    assert [p for p in place.rglob("*") if ".partial" in p.name or ".tmp." in p.name or ".lock" in p.name] == []


# --- numeric arguments, driven by hypothesis (in-process: bounded examples, no process per case) ----------

def run_in_process(script: str, argv: list[str]) -> tuple[int, str]:
    """(exit code, stderr) of a script run in this process. The tests below look for the option exactly as the
    user typed it, followed by a colon ("--spp: ", or argparse's "argument --spp: "): a line that named only
    "spp" or "resolution" would not tell the user which option to change."""
    err = io.StringIO()
    old_argv = sys.argv
    sys.argv = [str(SCRIPTS / script), *argv]
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            runpy.run_path(str(SCRIPTS / script), run_name="__main__")
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    finally:
        sys.argv = old_argv
    return code, err.getvalue()


out_of_range = st.one_of(st.integers(max_value=0), st.integers(min_value=65537, max_value=10**30))
not_numbers = st.sampled_from(["nan", "inf", "-inf", "1e400", "", "0x10", "½", "1,5"])
hyp = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@hyp
@given(spp=out_of_range)
def test_render_spp_out_of_range(tmp_path, spp):
    code, err = run_in_process("render.py", ["--scene", "edge", "--evaluator", "twin", "--spp", str(spp),
                                             "--out", str(tmp_path / "o")])
    assert_clean_refusal(code, err, "--spp: ", spp)
    assert not (tmp_path / "o").exists()


@hyp
@given(w=st.integers(min_value=-10, max_value=10**9), h=st.integers(min_value=-10, max_value=10**9))
def test_resolution_any_pair(tmp_path, w, h):
    from addon.core.render.render_job import MAX_SIDE

    if 1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE:
        return  # a valid size (large ones meet the memory door, not this one): not a bad-input case
    for script, extra in (("render.py", ["--scene", "edge"]), ("compare.py", ["--no-board"])):
        code, err = run_in_process(script, [*extra, "--evaluator", "twin", "--resolution", f"{w}x{h}",
                                            "--out", str(tmp_path / "o")])
        assert_clean_refusal(code, err, "--resolution: ", (script, w, h))


@hyp
@given(value=not_numbers, option=st.sampled_from(["--threshold", "--radius", "--frame", "--seed", "--spp"]))
def test_render_non_numbers(tmp_path, value, option):
    argv = ["--scene", "edge", "--evaluator", "twin", "--filter", "gaussian", option, value,
            "--out", str(tmp_path / "o")]
    if option == "--threshold":
        argv += ["--method", "adaptive"]
    code, err = run_in_process("render.py", argv)
    assert_clean_refusal(code, err, f"{option}: ", (option, value))


@hyp
@given(weight=st.one_of(st.floats(max_value=0.0), st.floats(min_value=1e7), st.just(float("nan"))))
def test_criterion_weights(tmp_path, weight):
    code, err = run_in_process("render.py", ["--scene", "edge", "--evaluator", "twin", "--method", "adaptive",
                                             "--criterion", f"contrast:{weight!r}", "--out", str(tmp_path / "o")])
    assert_clean_refusal(code, err, "--criterion: ", weight)


@hyp
@given(option=st.sampled_from(["--seeds", "--workers"]), value=st.integers(min_value=-10**6, max_value=10**12))
def test_study_counts(tmp_path, option, value):
    if (option == "--seeds" and 1 <= value <= 100) or (option == "--workers" and 0 <= value <= 4 * os.cpu_count()):
        return
    code, err = run_in_process("study.py", [option, str(value), "--out", str(tmp_path / "o")])
    assert_clean_refusal(code, err, f"{option}: ", value)


@hyp
@given(option=st.sampled_from(["--reference-spp", "--magnify"]), value=st.integers(max_value=0))
def test_compare_numbers(tmp_path, option, value):
    code, err = run_in_process("compare.py", ["--evaluator", "twin", option, str(value), "--no-board",
                                              "--out", str(tmp_path / "o")])
    assert_clean_refusal(code, err, f"{option}: ", value)


@hyp
@given(n=st.one_of(st.integers(max_value=0), st.integers(min_value=50_000_001)),
       count=st.one_of(st.integers(max_value=0), st.integers(min_value=10**9)))
def test_generate_doors(n, count):
    from addon.core.samplers.registry import generate, generate_many

    with pytest.raises(ValueError, match="n: "):
        generate("halton", n)
    with pytest.raises(ValueError, match="count: "):
        generate_many("random", 16, count)


def test_best_candidate_too_many_is_a_value_error_at_once():
    import time

    from addon.core.samplers.registry import generate

    t = time.perf_counter()
    with pytest.raises(ValueError, match=r"n: best_candidate allows n in \[1, 1048576\]"):
        generate("best_candidate", 50_000_000)
    assert time.perf_counter() - t < 1.0


def test_scene_schema_names_file_key_and_what_is_allowed(place):
    from addon.core.scenes.scene_spec import load_scene

    for name in SCENE_FILES:
        with pytest.raises(ValueError) as err:
            load_scene(str(place / name))
        assert name in str(err.value) and "\n" not in str(err.value), str(err.value)
    for name in ("checkerboard", "edge", "fence", "moire", "small_objects", "wagon_wheel", "zone_plate"):
        load_scene(name)  # every shipped scene passes


# --- 14.7: a valid .blend renders with a clean stderr -----------------------------------------

@pytest.mark.blender
def test_valid_blend_renders_with_clean_stderr(tmp_path):
    env = dict(os.environ, SAMPLING_LAB_CACHE=str(tmp_path / "cache"))
    blend = tmp_path / "edge.blend"
    subprocess.run([sys.executable, str(SCRIPTS / "scene.py"), "edge", "--out", str(blend)], check=True,
                   capture_output=True, env=env)
    done = subprocess.run([sys.executable, str(SCRIPTS / "render.py"), "--scene", str(blend), "--method", "halton",
                           "--spp", "4", "--resolution", "24x16", "--quiet", "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stderr == "", done.stderr
    assert (tmp_path / "r" / "run.json").is_file()


# --- messages at the right place (issue 21): what a good run says, what a refused run leaves -----------------

def test_csv_with_one_header_line_is_read_and_3d_points_say_what_needs_2d(tmp_path):
    import json

    rng = np.random.default_rng(1)
    (tmp_path / "two.csv").write_text("x,y\n" + "\n".join(f"{a},{b}" for a, b in rng.random((16, 2))) + "\n")
    np.save(tmp_path / "two.npy", np.loadtxt(tmp_path / "two.csv", delimiter=",", skiprows=1))
    (tmp_path / "three.csv").write_text("\n".join(",".join(map(str, row)) for row in rng.random((16, 3))))
    runs = {}
    for name in ("two.csv", "two.npy", "three.csv"):
        done = subprocess.run([sys.executable, str(SCRIPTS / "analyze.py"), str(tmp_path / name)],
                              capture_output=True, text=True, timeout=TIMEOUT)
        assert done.returncode == 0, done.stderr
        runs[name] = (json.loads(done.stdout), done.stderr)
    assert runs["two.csv"] == runs["two.npy"] and runs["two.csv"][1] == ""  # the header line is not a point
    three, note = runs["three.csv"]
    from addon.core.measures.analysis import TWO_D_MEASURES

    assert list(three["omitted"]) == list(TWO_D_MEASURES) and not set(three["omitted"]) & set(three)
    assert {"rho", "coverage_radius", "star_discrepancy"} <= set(TWO_D_MEASURES)
    assert note.count("\n") == 1 and f"not computed: {', '.join(TWO_D_MEASURES)}" in note and "need" in note, note


def test_a_refused_run_keeps_an_existing_out_and_a_good_one_leaves_no_lock(tmp_path):
    out = tmp_path / "kept"
    out.mkdir()
    (out / "mine.txt").write_text("keep me")
    code, err = run_in_process("render.py", ["--scene", "nope.toml", "--evaluator", "twin", "--out", str(out)])
    assert_clean_refusal(code, err, "--scene: the file nope.toml does not exist", "nope.toml")
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]
    code, err = run_in_process("render.py", ["--scene", "edge", "--evaluator", "twin", "--spp", "4", "--quiet",
                                             "--out", str(out / "deep" / "run")])
    assert code == 0, err
    assert sorted(p.name for p in (out / "deep" / "run").iterdir()) == ["image.exr", "image.png", "run.json"]
