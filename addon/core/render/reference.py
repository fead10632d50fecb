"""The one reference image of a scene: reference_for(scene, evaluator, ...).

Every entry point (compare.py, reference.py, the study, the benchmarks and the UI) asks here, and
every reference is keyed by the same identity: the scene file's content hash, the resolution, spp,
seed, frame, evaluator and Blender version (None for the twin, which does not depend on Blender).
- twin: the exact box integral where the twin has one, else a twin jitter render at spp;
- cycles: Cycles' own BOX render (forced width 1) at spp: it estimates the box-filtered pixel
  integral independently of our code.
Rendered references are cached in the user cache folder under the identity's hash, with the
identity in the EXR header; an entry whose header does not match, or that cannot be read, is
recomputed and replaced. An unwritable cache costs only the recomputation.
bpy is imported only for the Cycles path.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..common.cache import cache_dir as shared_cache_dir
from ..common.cache import identity_key, read_entry, write_entry
from ..scenes.scene_spec import content_hash
from .exr_io import read_exr, write_exr
from .render_job import MAX_SPP, evaluator_identity

REFERENCE_SEED = 7919
REFERENCE_SPP = 4096
IDENTITY_ATTR = "sampling_lab_reference_identity"


def cache_dir() -> Path:
    return shared_cache_dir("reference")


def reference_identity(scene, evaluator, spp: int = REFERENCE_SPP, seed: int = REFERENCE_SEED,
                       frame: int | None = None, time_samples: int = 1) -> dict:
    """What a reference of this scene (a SceneSpec) through this evaluator depends on (time samples where more
    than one: a motion-blurred reference)."""
    ev = evaluator_identity(evaluator)
    if frame is None:
        frame = evaluator.scene.frame_current if ev["evaluator"] == "cycles" else scene.frame
    more = {"time_samples": int(time_samples)} if time_samples != 1 else {}
    return {"scene": scene.name, "scene_hash": content_hash(scene.source or scene.name),
            "width": int(evaluator.width), "height": int(evaluator.height), "spp": int(spp), "seed": int(seed),
            "frame": int(frame), **more, **ev}


def reference_for(scene, evaluator, *, spp: int = REFERENCE_SPP, seed: int = REFERENCE_SEED,
                  frame: int | None = None, time_samples: int = 1) -> tuple[np.ndarray, dict]:
    """(image (H, W, 3) float64, how): the reference of scene (a SceneSpec from load_scene) at the
    evaluator's resolution. how = {'kind', 'spp', 'seed', 'frame', 'key', 'cached', 'identity'}.
    time_samples > 1: the frame's shutter sampled too (a moving scene's motion-blurred truth; twin only)."""
    if isinstance(spp, bool) or not isinstance(spp, int) or not 1 <= spp <= MAX_SPP:
        raise ValueError(f"reference-spp: must be an integer in [1, {MAX_SPP}], got {spp!r}")
    identity = reference_identity(scene, evaluator, spp, seed, frame, time_samples)
    key = identity_key(identity)
    if identity["evaluator"] == "twin":
        # The exact box integral is the scene's own frame, one instant: another frame or a shutter is rendered.
        exact = evaluator.box_integral() if identity["frame"] == scene.frame and time_samples == 1 else None
        if exact is not None:
            identity = dict(identity, spp=None, seed=None)
            return np.asarray(exact, dtype=np.float64), {"kind": "exact_box_integral", "key": identity_key(identity),
                                                         "cached": False, "identity": identity}
        kind = "twin_jitter" if math.isqrt(spp) ** 2 == spp else "twin_random"
    else:
        kind = "cycles_native_box"
    how = {"kind": kind, "spp": spp, "seed": seed, "frame": identity["frame"], "key": key, "identity": identity}
    path = cache_dir() / f"{key}.exr"
    image = read_entry(path, identity, _read)
    if image is not None and image.shape == (evaluator.height, evaluator.width, 3):
        return image, dict(how, cached=True)
    if kind == "cycles_native_box":
        # Its own seed: a native K-spp render at seed 0 must not share its samples with the reference.
        image = evaluator.render_native(spp, "BOX", 1.0, seed=seed, frame=identity["frame"])
    else:
        from .render_job import RenderSpec, finish, run_render

        run = RenderSpec(scene=scene.source or scene.name, method="jitter" if kind == "twin_jitter" else "random",
                         spp=spp, mode="shift", seed=seed, width=evaluator.width, height=evaluator.height,
                         frame=identity["frame"], time_samples=time_samples)
        image = finish(run_render(run, evaluator)).image
    image = np.asarray(image)[..., :3].astype(np.float64)
    header = {IDENTITY_ATTR: json.dumps(identity, sort_keys=True), "sampling_lab_reference": json.dumps(how)}
    stored = write_entry(path, lambda p: write_exr(p, image, header))
    return image, dict(how, cached=False, stored=stored)


def _read(path: Path):
    image, header = read_exr(path)
    stored = json.loads(str(header.get(IDENTITY_ATTR, "null")))
    return image[..., :3].astype(np.float64), stored
