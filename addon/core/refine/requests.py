"""Refinement rows of a run request (--method adaptive / whitted): their specs from the request's options, checked
at the door, and the one run that renders them and writes their figures into a run folder.

pixel_centres(evaluator, w, h, frame) is the one '1 spp at pixel centres' image (the lecture's first panel), used
by the adaptive figure and the classroom."""

from __future__ import annotations

from pathlib import Path

import numpy as np

MAX_BUDGET = 1 << 34
MAX_SEED = (1 << 63) - 1


def parse_criteria(text: str | None) -> dict[str, float]:
    """'contrast,gradient:0.5' -> {'contrast': 1.0, 'gradient': 0.5}; weights finite and in (0, 1e6]."""
    from ..common.lists import parse_list

    weights = {}
    for item in parse_list(text or "contrast", "criterion"):
        name, colon, weight = item.partition(":")
        try:
            value = float(weight) if colon else 1.0
        except ValueError:
            value = float("nan")
        if not (0.0 < value <= 1e6):
            raise ValueError(f"criterion: the weight of {name.strip()!r} must be a number in (0, 1e6], got {weight!r}")
        weights[name.strip()] = value
    return weights


def refinement_spec(method: str, width: int, height: int, *, threshold: float, depth: int = 2, base: str = "sobol",
                    initial: int = 2, max_spp: int = 64, budget: int = 0, criterion: str | None = None, seed: int = 0,
                    filter: str = "box"):
    """The adaptive or Whitted spec, validated before any work (ValueError naming the option)."""
    import math

    from ..samplers.registry import method as registry_method
    from .adaptive import AdaptiveSpec
    from .whitted import WhittedSpec

    if isinstance(threshold, bool) or not isinstance(threshold, (int, float)) or not math.isfinite(threshold) \
            or not 0.0 <= threshold <= 1e6:
        raise ValueError(f"threshold: must be a number in [0, 1e+06], got {threshold!r}")
    if method == "whitted":
        return WhittedSpec(depth, threshold).validate()
    for name, value, hi in (("budget", budget, MAX_BUDGET), ("seed", seed, MAX_SEED)):
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= hi:
            raise ValueError(f"{name}: must be an integer in [0, {hi}], got {value!r}")
    try:
        registry_method(base)
    except ValueError as exc:
        raise ValueError(f"base: {str(exc).partition(': ')[2]}") from None
    spec = AdaptiveSpec(base=base, initial=initial, max_spp=max_spp, budget=budget, threshold=threshold,
                        criteria=parse_criteria(criterion), seed=seed, filter=filter)
    spec.validate(width, height)
    return spec


def pixel_centres(evaluator, width: int, height: int, frame=None) -> np.ndarray:
    """One sample at the centre of every pixel: (H, W, 3)."""
    rows, cols = np.indices((height, width))
    pix = np.stack([cols.ravel(), rows.ravel()], axis=1)
    values = evaluator.render_points(pix, np.full((len(pix), 2), 0.5), frame)
    return np.asarray(values)[:, :3].reshape(height, width, 3)


def run_refinement(method: str, spec, evaluator, width: int, height: int, frame, out: Path) -> dict:
    """--method adaptive / whitted into out: only the requested samples are rendered; spp_map.png and, for
    adaptive, the lecture's four panels (figure.png). Returns {'image', 'stats'}."""
    from ..render.exr_io import write_png
    from ..render.render_job import finish
    from . import refinement_outputs
    from .adaptive import adaptive_render, half_spp_image
    from .whitted import whitted_render

    if method == "whitted":
        final = finish(whitted_render(spec, evaluator, width, height, frame))
        spp_map = final.sample_map
    else:
        final = finish(adaptive_render(spec, evaluator, width, height, frame))
        spp_map = final.spp_map
        one = pixel_centres(evaluator, width, height, frame)
        half = half_spp_image(evaluator, width, height, frame)
        write_png(Path(out) / "figure.png", srgb8=refinement_outputs.four_panels(one, half, final.image, spp_map,
                                                                                 stats=final.stats()))
    write_png(Path(out) / "spp_map.png", srgb8=refinement_outputs.resampling_map(spp_map))
    return {"image": final.image, "stats": final.stats()}
