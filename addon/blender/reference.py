"""References made by Cycles' own sampler, cached by scene and settings.

Cycles forces the BOX filter width to 1: at many samples its render estimates the
box-filtered pixel integral independently of our code.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import bpy
import numpy as np

from ..core.cache import cache_dir as shared_cache_dir
from ..core.exr_io import read_exr, write_exr

REFERENCE_SEED = 7919


def cache_dir() -> Path:
    return shared_cache_dir("reference")


def reference_key(scene_key: str, width: int, height: int, spp: int, frame: int) -> str:
    text = json.dumps({"scene": scene_key, "width": width, "height": height, "spp": spp, "frame": frame,
                       "seed": REFERENCE_SEED,
                       "blender": bpy.app.version_string}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def native_reference(evaluator, scene_key: str, spp: int = 4096, frame: int | None = None) -> tuple[np.ndarray, dict]:
    """(image, how): a cached native BOX render at spp samples, rendered on a cache miss."""
    frame = evaluator.scene.frame_current if frame is None else frame
    key = reference_key(scene_key, evaluator.width, evaluator.height, spp, frame)
    path = cache_dir() / f"{key}.exr"
    how = {"kind": "cycles_native_box", "spp": spp, "frame": frame, "key": key}
    if path.is_file():
        return read_exr(path)[0][..., :3].astype(np.float64), dict(how, cached=True)
    # Its own seed: a native K-spp render at seed 0 must not share its samples with the reference.
    image = evaluator.render_native(spp, "BOX", 1.0, seed=REFERENCE_SEED, frame=frame)[..., :3].astype(np.float64)
    write_exr(path, image, {"sampling_lab_reference": json.dumps(how)})
    return image, dict(how, cached=False)
