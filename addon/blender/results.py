"""Results in view: a rendered or written image as an Image datablock carrying what made it (method, spp, RMSE
as custom properties), shown in an Image Editor where one is open."""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np


def show_in_image_editor(image) -> bool:
    """Show an image in an open Image Editor: one showing nothing or a Sampling Lab image first, else the first
    one. Returns whether one was open (never headless)."""
    wm = bpy.context.window_manager
    spaces = [area.spaces.active for window in (wm.windows if wm else ()) for area in window.screen.areas
              if area.type == "IMAGE_EDITOR"]
    if not spaces:
        return False
    ours = [sp for sp in spaces if sp.image is None or "method" in sp.image or sp.image.name.startswith("Sampling Lab")]
    (ours or spaces)[0].image = image
    return True


def result_image(path: Path, name: str, props: dict):
    """The image file as the datablock `name` (the same datablock again for the next result: reloaded), with
    props as custom properties, shown in an Image Editor where one is open. Returns (image, shown)."""
    image = bpy.data.images.get(name)
    if image is not None and image.source == "FILE":
        image.filepath = str(path)
        image.reload()
    else:
        image = bpy.data.images.load(str(path), check_existing=False)
        image.name = name
    for key in [k for k in image.keys() if k not in props]:
        del image[key]  # nothing of the previous result stays
    for key, value in props.items():
        image[key] = value
    return image, show_in_image_editor(image)


EXACT_RMSE_UP_TO = 16384  # pixels: the twin's exact box integral, ~1 s here (0.45 s for the 96 x 64 edge)


def render_properties(scene, spec, image: np.ndarray) -> dict:
    """What a Render with Pattern image carries: method, spp, mode, seed, filter, time samples, and its RMSE
    against the twin's exact box integral where the scene is an alias scene that has one (a still frame, one
    time sample)."""
    props = {"method": spec.method, "spp": int(spec.spp), "mode": spec.mode, "seed": int(spec.seed),
             "filter": spec.filter, "time_samples": int(spec.time_samples)}
    if spec.width * spec.height > EXACT_RMSE_UP_TO:
        props["rmse_reference"] = (f"not measured above {EXACT_RMSE_UP_TO} pixels (the exact box integral takes "
                                   "about 70 us a pixel; ./scripts/lab compare measures any size)")
        return props
    reference = _exact_reference(scene, spec)
    if reference is not None and reference.shape[:2] == image.shape[:2]:
        from ..core.measures.metrics import rmse

        props["rmse"] = float(rmse(np.asarray(image)[..., :3], reference))
        props["rmse_reference"] = "exact box integral of the scene file"
    return props


def _exact_reference(scene, spec):
    name = scene.get("sampling_lab_scene")
    if not name or spec.time_samples != 1:
        return None
    from ..core.scenes.scene_spec import load_scene
    from ..core.scenes.twins import TwinEvaluator

    try:
        scene_spec = load_scene(name)
        if spec.frame != scene_spec.frame:
            return None
        scene_spec.resolution = (spec.width, spec.height)
        exact = TwinEvaluator(scene_spec).box_integral()
    except ValueError:  # no scene file of that name any more, or no twin for its kind
        return None
    return None if exact is None else np.asarray(exact, dtype=np.float64)[..., :3]
