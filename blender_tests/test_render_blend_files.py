"""Render: a .blend without a camera is refused; the reference cache of a .blend scene."""

import subprocess
import sys

from conftest import ROOT


def test_blend_without_camera_and_reference_cache(tmp_path, fresh_blender):
    bpy = fresh_blender
    empty = tmp_path / "empty.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(empty))
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), "--scene", str(empty), "--out",
                           str(tmp_path / "r")], capture_output=True, text=True)
    assert done.returncode == 2 and "has no camera" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "r" / "run.json").exists()
    import json
    import os

    env = dict(os.environ, SAMPLING_LAB_CACHE=str(tmp_path / "cache"))
    args = [sys.executable, str(ROOT / "scripts" / "reference.py"), "--scene", "edge", "--spp", "64",
            "--resolution", "32x24", "--out", str(tmp_path / "ref.exr")]
    first = json.loads(subprocess.run(args, capture_output=True, text=True, env=env, check=True).stdout)
    second = json.loads(subprocess.run(args, capture_output=True, text=True, env=env, check=True).stdout)
    assert first["cached"] is False and second["cached"] is True and first["key"] == second["key"]
