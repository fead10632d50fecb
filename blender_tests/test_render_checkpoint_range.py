"""A checkpoint whose checksum is valid but whose pass counter is out of range (0, or more passes than
the run has: next_pass > spp) is refused by its range check, not trusted. test_render_checkpoints.py damages
next_pass without re-signing the file, which only the checksum catches; here the file is re-signed, so
only the range check in load_checkpoint stands between it and a resumed run."""

from __future__ import annotations

import numpy as np
import pytest

from addon.core.render import render_job as rj
from addon.core.scenes.scene_spec import load_scene
from addon.core.scenes.twins import TwinEvaluator


@pytest.mark.parametrize("next_pass", [0, 9, 10**6])
def test_a_signed_checkpoint_with_next_pass_out_of_range_is_refused(tmp_path, next_pass):
    spec = load_scene("edge")
    spec.resolution = (16, 12)
    ev = TwinEvaluator(spec)
    run = rj.RenderSpec(scene="edge", method="random", spp=8, width=16, height=12)
    path = tmp_path / "checkpoint.npz"
    job = rj.run_render(run, ev, checkpoint=path)
    next(job)
    job.close()
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays.pop("checksum")
    arrays["next_pass"] = np.asarray(next_pass, dtype=np.int64)
    arrays["checksum"] = np.asarray(rj._digest(arrays))  # re-signed: the checksum passes
    with open(path, "wb") as f:
        np.savez(f, **arrays)
    with pytest.raises(rj.CheckpointError, match="holds impossible values") as err:
        rj.finish(rj.run_render(run, ev, checkpoint=path, resume=True))
    assert str(path) in str(err.value) and "\n" not in str(err.value)
