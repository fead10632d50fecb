"""CLI: scripts refuse bad arguments with exit 2 and one line."""

import subprocess
import sys

from conftest import ROOT


def test_script_bad_arguments_exit_2(tmp_path):
    for args in (["--scene", "no_such_scene", "--out", str(tmp_path)],
                 ["--scene", "checkerboard", "--spp", "0", "--out", str(tmp_path)],
                 ["--scene", "checkerboard", "--method", "nope", "--out", str(tmp_path)],
                 ["--scene", "checkerboard", "--resolution", "0x10", "--out", str(tmp_path)],
                 ["--scene", "checkerboard", "--resolution", "100000x64", "--out", str(tmp_path)],
                 ["--scene", "checkerboard", "--mode", "bogus", "--out", str(tmp_path)],
                 ["--scene", "checkerboard", "--filter", "lanczos", "--radius", "-1", "--out", str(tmp_path)],
                 ["--scene", str(tmp_path / "missing.blend"), "--out", str(tmp_path)],
                 ["--scene", "checkerboard", "--out", "/proc/not_writable"]):
        done = subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), *args],
                              capture_output=True, text=True)
        assert done.returncode == 2, (args, done.stderr)
        assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr, done.stderr
    assert not (tmp_path / "run.json").exists()
