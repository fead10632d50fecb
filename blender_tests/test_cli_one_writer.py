"""CLI: one writer per --out: a second render or compare into the same folder is refused in one line."""

from __future__ import annotations

import json
import subprocess
import sys

from run_helpers import COMPARE, RENDER, env_with, one_error_line, wait_for

# --- 14.3 one writer per --out ----------------------------------------------------------------

def test_a_second_writer_into_the_same_out_is_refused(tmp_path):
    from addon.core.render.exr_io import read_exr

    out = tmp_path / "shared"
    env = env_with(tmp_path, SAMPLING_LAB_CHECKPOINT_SECONDS="0.1")
    first = subprocess.Popen([sys.executable, RENDER, "--scene", "edge", "--method", "sobol", "--spp", "512",
                              "--resolution", "96x64", "--filter", "gaussian", "--evaluator", "twin", "--quiet",
                              "--out", str(out)], env=env)
    wait_for(out / "checkpoint.npz", first)
    for script, extra in ((RENDER, ["--scene", "edge", "--method", "halton", "--spp", "4"]),
                          (COMPARE, ["--scene", "edge", "--methods", "halton", "--spp", "4", "--no-board"])):
        second = subprocess.run([sys.executable, script, *extra, "--evaluator", "twin", "--resolution", "16x12",
                                 "--quiet", "--out", str(out)], capture_output=True, text=True, env=env)
        one_error_line(second, "is in use by another run", str(out))
    assert first.wait(timeout=120) == 0
    record = json.loads((out / "run.json").read_text())
    _, header = read_exr(out / "image.exr")
    assert json.loads(header["sampling_lab_identity"]) == record["identity"]
    assert record["identity"]["spec"]["spp"] == 512 and not (out / "board.json").exists()
