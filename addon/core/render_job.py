"""One render run as a job: positions -> evaluator -> accumulator -> image, with checkpoints.

run_render(...) is a generator yielding Progress (pass k of K, samples/s, ETA), then a RenderResult; the UI
drives it from a modal timer, scripts and tests with a plain loop. A checkpoint (running
sums, next pass, the run spec) is written atomically every few seconds; resuming from it
gives a bit-identical image because pass positions depend only on the spec's seed.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Iterable, TypeVar

import numpy as np

from .accumulator import Accumulator
from .contracts import Evaluator, InCameraEvaluator, Progress, RenderResult
from .decorrelation import PixelPattern, check_mode
from .filters import check_filter
from .registry import check_n, check_params, check_seed, method

CHECKPOINT_SECONDS = float(os.environ.get("SAMPLING_LAB_CHECKPOINT_SECONDS", "2.0"))
MAX_SIDE = 8192
T = TypeVar("T")


@dataclass
class RenderSpec:
    scene: str
    method: str = "jitter"
    spp: int = 16
    mode: str = "shift"
    filter: str = "box"
    radius: float | None = None
    seed: int = 0
    width: int = 0
    height: int = 0
    frame: int = 1
    time_samples: int = 1
    params: dict | None = None

    def validate(self) -> "RenderSpec":
        m = method(self.method)
        if not isinstance(self.spp, int) or not 1 <= self.spp <= 65536:
            raise ValueError(f"spp: must be an integer in [1, 65536], got {self.spp!r}")
        check_n(m, self.spp, 2)  # e.g. jitter needs a square spp
        check_mode(self.mode)
        check_filter(self.filter, self.radius)
        check_seed(self.seed)
        check_params(m, self.params or {})
        for name in ("width", "height"):
            v = getattr(self, name)
            if not isinstance(v, int) or not 1 <= v <= MAX_SIDE:
                raise ValueError(f"resolution: {name} must be an integer in [1, {MAX_SIDE}], got {v!r}")
        if not isinstance(self.time_samples, int) or not 1 <= self.time_samples <= 1024:
            raise ValueError(f"time-samples: must be an integer in [1, 1024], got {self.time_samples!r}")
        return self

    def key(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)


def pattern_for(spec: RenderSpec) -> PixelPattern:
    """The run's in-pixel positions (x right, y down), produced pass by pass."""
    return PixelPattern(spec.method, spec.spp, spec.height, spec.width, mode=spec.mode, dim=2,
                        seed=spec.seed, **(spec.params or {}))


def pass_time(spec: RenderSpec, k: int) -> tuple[int, float]:
    """(frame, subframe) of pass k: time samples stratified within the frame."""
    if spec.time_samples <= 1:
        return spec.frame, 0.0
    slot = k % spec.time_samples
    u = np.random.default_rng([spec.seed, 7, k]).random()
    return spec.frame, (slot + u) / spec.time_samples


def _save_checkpoint(path: Path, spec: RenderSpec, acc: Accumulator, next_pass: int, timing: dict) -> None:
    tmp = path.with_name(path.name + ".partial.npz")
    state = acc.state()
    np.savez(tmp, spec=spec.key(), next_pass=next_pass, timing=json.dumps(timing), **state)
    os.replace(tmp, path)


def run_render(spec: RenderSpec, evaluator: Evaluator, checkpoint: Path | None = None, resume: bool = False,
               batch: int | None = None):
    """Yield Progress items; the last item is a RenderResult (image, stats, timing)."""
    spec.validate()
    timing = {"generation": 0.0, "render": 0.0, "accumulate": 0.0}
    t = time.perf_counter()
    pattern = pattern_for(spec)
    timing["generation"] = time.perf_counter() - t
    acc = Accumulator(spec.height, spec.width, 3, spec.filter, spec.radius)
    start = 0
    if resume and checkpoint is not None and Path(checkpoint).exists():
        with np.load(checkpoint) as state:
            if str(state["spec"]) != spec.key():
                raise ValueError("resume: the checkpoint belongs to a different run spec; remove it or "
                                 "drop --resume")
            acc.load(state)
            start = int(state["next_pass"])
            timing.update(json.loads(str(state["timing"])))
    per_batch = batch or evaluator.passes_per_batch()
    shared = spec.mode == "shared"
    last_save = time.perf_counter()
    began = time.perf_counter()
    k = start
    while k < spec.spp:
        frame, subframe = pass_time(spec, k)
        # Passes in one batch share a time: stop the batch where the time changes.
        count = 1 if (shared or spec.time_samples > 1) else min(per_batch, spec.spp - k)
        in_camera = isinstance(evaluator, InCameraEvaluator) and not shared  # Cycles computes positions itself
        t = time.perf_counter()
        needed = acc.needs_offsets or not (in_camera or shared)
        offsets = pattern.passes(k, k + count) if needed else None
        timing["generation"] += time.perf_counter() - t
        t = time.perf_counter()
        if shared:
            values = evaluator.render_shared(pattern.table[k], frame, subframe)[None]
        elif in_camera:
            values = evaluator.render_pattern(pattern, k, k + count, frame, subframe)
        else:
            values = evaluator.render_passes(offsets, frame, subframe)
        timing["render"] += time.perf_counter() - t
        t = time.perf_counter()
        acc.add_passes(offsets, values)
        timing["accumulate"] += time.perf_counter() - t
        k += count
        now = time.perf_counter()
        if checkpoint is not None and (now - last_save > CHECKPOINT_SECONDS or k == spec.spp):
            _save_checkpoint(Path(checkpoint), spec, acc, k, timing)
            last_save = now
        rate = (k - start) * spec.width * spec.height / max(now - began, 1e-9)
        eta = (spec.spp - k) * spec.width * spec.height / max(rate, 1e-9)
        yield Progress(k, spec.spp, rate, eta)
    image, stats = acc.image()
    stats["passes"] = spec.spp
    yield RenderResult(image, stats, timing, spec.spp)


def finish(job: Iterable[T]) -> T:
    """Drive a job generator to the end (headless) and return its final record."""
    last: T | None = None
    for last in job:
        pass
    if last is None:
        raise ValueError("job: finished without a result")
    return last
