"""Typed contracts between the chain's stages: what an evaluator offers, what a render job yields.

Evaluator is what run_render needs of every evaluator (TwinEvaluator, CyclesEvaluator);
InCameraEvaluator is one that also computes a PixelPattern's positions itself (Cycles'
pattern camera), so the positions need not be sent. A job yields Progress items and ends
with one RenderResult.

Both are read by attribute only (the dict-style bridge of the last round is gone); `done` tells
a job's last item from its progress.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from ..samplers.decorrelation import PixelPattern
    from ..scenes.twins import TwinEvaluator


@runtime_checkable
class Evaluator(Protocol):
    """Sample values at in-pixel positions: (B, H, W, 2) offsets in [0, 1) -> (B, H, W, C) values."""

    def passes_per_batch(self) -> int: ...

    def render_passes(self, offsets: np.ndarray, frame: int | None = None, subframe: float = 0.0) -> np.ndarray: ...

    def render_shared(self, offset: np.ndarray, frame: int | None = None,
                      subframe: float = 0.0) -> np.ndarray: ...


@runtime_checkable
class InCameraEvaluator(Evaluator, Protocol):
    """An evaluator that renders passes start .. stop-1 of a PixelPattern, computing the positions itself."""

    def render_pattern(self, pattern: PixelPattern, start: int, stop: int, frame: int | None = None,
                       subframe: float = 0.0) -> np.ndarray: ...


@runtime_checkable
class PointEvaluator(Evaluator, Protocol):
    """An evaluator of arbitrary film positions (pixel + offset), with the ids of what each sample hit where asked:
    adaptive refinement and Whitted need it ("points"; the ids: "ids")."""

    def render_points(self, pixel_xy: np.ndarray, offsets: np.ndarray, frame: int | None = None,
                      subframe: float = 0.0, with_ids: bool = False) -> Any: ...


@runtime_checkable
class NativeEvaluator(Evaluator, Protocol):
    """An evaluator with a sampler of its own (Cycles): cycles_native / cycles_identity rows, its references."""

    def render_native(self, spp: int, filter_type: str = "BOX", filter_width: float = 1.0, seed: int = 0,
                      frame: int | None = None, pattern: str | None = None, size: tuple[int, int] | None = None,
                      camera: str | None = None) -> np.ndarray: ...

    def sampling_pattern(self, pattern: str | None) -> Any: ...


@runtime_checkable
class ExactEvaluator(Evaluator, Protocol):
    """An evaluator that knows the exact box-filtered pixels of some scenes (the twin): the exact reference."""

    def box_integral(self) -> np.ndarray | None: ...


@runtime_checkable
class LensEvaluator(Evaluator, Protocol):
    """An evaluator of scenes whose camera has a thin lens ("lens"): each pass takes one lens position, a point of
    the disc of radius 1/2 centred at (1/2, 1/2) (the aperture's disc scaled), shared by every pixel of the pass."""

    def render_passes(self, offsets: np.ndarray, frame: int | None = None, subframe: float = 0.0,
                      lens: np.ndarray | None = None) -> np.ndarray: ...

    def render_shared(self, offset: np.ndarray, frame: int | None = None, subframe: float = 0.0,
                      lens: np.ndarray | None = None) -> np.ndarray: ...


# What a request may need of its evaluator, and the Protocol that provides it. Each evaluator class declares its
# capabilities (a class attribute), so a request is refused at the door before any evaluator is made.
CAPABILITIES = {"passes": Evaluator, "points": PointEvaluator, "ids": PointEvaluator, "native": NativeEvaluator,
                "in_camera": InCameraEvaluator, "box_integral": ExactEvaluator, "lens": LensEvaluator}
NEEDS_TEXT = {"native": "Cycles' own sampler", "ids": "the object and material ids of what each sample hit",
              "points": "arbitrary film positions", "in_camera": "positions computed in the camera",
              "box_integral": "an exact box integral", "passes": "per-pixel positions",
              "lens": "lens positions (a scene with a thin lens)"}


def require(kind: str, capabilities: frozenset[str], needed: set[str], what: str) -> None:
    """The door: ValueError naming what the request needs that evaluator `kind` lacks."""
    missing = sorted(needed - capabilities)
    if missing:
        raise ValueError(f"evaluator: {what} needs {NEEDS_TEXT.get(missing[0], missing[0])}, which --evaluator {kind} "
                         f"does not have (it has: {', '.join(sorted(capabilities))})")


@dataclass
class Progress:
    """One step of a job: passes_done of passes finished; rate and ETA where the job measures them."""

    passes_done: int
    passes: int
    samples_per_s: float | None = None
    eta_s: float | None = None
    label: str = ""
    done: ClassVar[bool] = False


@dataclass
class RenderResult:
    """The last item of a render job: the image (H, W, 3 float64 linear), the accumulator's stats
    (samples, empty_pixels, nonfinite_samples, passes, ...) and the seconds per stage."""

    image: np.ndarray
    stats: dict[str, Any]
    timing: dict[str, float]
    passes: int
    identity: dict[str, Any] | None = None
    done: ClassVar[bool] = True

    @property
    def passes_done(self) -> int:
        return self.passes


def _twin_is_what_it_declares(twin: TwinEvaluator) -> tuple[Evaluator, PointEvaluator, ExactEvaluator]:
    """Never called: mypy checks here that the twin satisfies the Protocols of its declared capabilities (the Cycles
    evaluator lives in the Blender layer, which has no stubs; its capabilities are checked by the tests)."""
    return twin, twin, twin
