"""One render run as a job: positions -> evaluator -> accumulator -> image, with checkpoints.

run_render(...) is a generator yielding Progress (pass k of K, samples/s, ETA), then a RenderResult; the UI
drives it from a modal timer, scripts and tests with a plain loop.

Checkpoints. Every SAMPLING_LAB_CHECKPOINT_SECONDS (default 2) the running sums, the next pass
and the run's identity (run_identity: the spec, the scene file's content hash, the evaluator and
the Blender version) are written atomically with a sha256 checksum. Batches are sized from the
measured time per pass so that a checkpoint falls due at pass granularity whatever the batch
size. Passes are accumulated one at a time in pass order, so the sums do not depend on how the
passes were batched: resuming a checkpoint gives a bit-identical image. A checkpoint that cannot
be read, fails its checksum, holds impossible values or belongs to another run is never used: it
raises CheckpointError naming the file and what differs.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import signal
import sys
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Iterable, TypeVar

import numpy as np

from ..samplers.decorrelation import POINTS, TABLE_MODES, PixelPattern, check_mode, is_points
from ..samplers.registry import check_n, check_params, check_seed, method
from .accumulator import Accumulator
from .contracts import Evaluator, InCameraEvaluator, Progress, RenderResult
from .filters import check_filter

CHECKPOINT_SECONDS = 2.0  # default; SAMPLING_LAB_CHECKPOINT_SECONDS overrides it (checkpoint_seconds())
CHECKPOINT_FORMAT = 2
MAX_SIDE = 8192
T = TypeVar("T")
MAX_SPP = 65536
MAX_FRAME = 1048574  # Blender clamps frames to [-1048574, 1048574]
MAX_RENDER_BYTES = 2 << 30  # accumulator + one pass of positions and values
BYTES_PER_PIXEL = 8 * 8 + 8 * 2 + 4 * 4
MAX_SAMPLES = 1 << 35
QUANTUM_SAMPLES = 1 << 18  # batch size (samples) where batches must be fixed: about 0.2 s through Cycles' texture path


def checkpoint_seconds() -> float:
    text = os.environ.get("SAMPLING_LAB_CHECKPOINT_SECONDS")
    if text is None:
        return CHECKPOINT_SECONDS
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (0.0 <= value <= 86400.0):
        raise ValueError(f"SAMPLING_LAB_CHECKPOINT_SECONDS: must be a number in [0, 86400], got {text!r}")
    return value


def _is_int(v) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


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
    points_sha256: str | None = None  # points:FILE: the file's content, part of the run's identity

    def validate(self) -> "RenderSpec":
        if is_points(self.method):  # points:FILE, its sha256 recorded: the file's points are the table
            points = self.points()
            if self.params:
                raise ValueError(f"param: {self.method} is a point file; it has no method parameters")
            if self.spp != len(points):
                raise ValueError(f"spp: {self.method} holds {len(points)} points; spp is that count, got {self.spp!r}")
        else:
            m = method(self.method)
        if not _is_int(self.spp) or not 1 <= self.spp <= MAX_SPP:
            raise ValueError(f"spp: must be an integer in [1, {MAX_SPP}], got {self.spp!r}")
        if not is_points(self.method):
            check_n(m, self.spp, 2, check_params(m, self.params or {}), name="spp")  # jitter: square; oa_bush: p^t
        check_mode(self.mode)
        if is_points(self.method) and self.mode not in TABLE_MODES:
            raise ValueError(f"mode: {self.method} is one pattern; {self.mode} needs a new pattern per pixel or one "
                             f"screen-wide sequence; allowed: {', '.join(TABLE_MODES)}")
        check_filter(self.filter, self.radius)
        check_seed(self.seed)
        for name in ("width", "height"):
            v = getattr(self, name)
            if not _is_int(v) or not 1 <= v <= MAX_SIDE:
                raise ValueError(f"resolution: {name} must be an integer in [1, {MAX_SIDE}], got {v!r}")
        need = self.width * self.height * BYTES_PER_PIXEL
        if need > MAX_RENDER_BYTES:
            raise ValueError(f"resolution: {self.width}x{self.height} needs about {need / 2**30:.1f} GiB "
                             f"(accumulator and one pass); the limit is {MAX_RENDER_BYTES / 2**30:.1f} GiB")
        total = self.width * self.height * self.spp
        if total > MAX_SAMPLES:
            raise ValueError(f"spp: {self.width}x{self.height} at {self.spp} spp is {total:.2e} samples; "
                             f"the limit is {MAX_SAMPLES:.2e}")
        if not _is_int(self.frame) or not -MAX_FRAME <= self.frame <= MAX_FRAME:
            raise ValueError(f"frame: must be an integer in [{-MAX_FRAME}, {MAX_FRAME}], got {self.frame!r}")
        if not _is_int(self.time_samples) or not 1 <= self.time_samples <= 1024:
            raise ValueError(f"time-samples: must be an integer in [1, 1024], got {self.time_samples!r}")
        return self

    def key(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    def points(self) -> np.ndarray:
        """points:FILE: the file's 2-D points, checked against points_sha256 where it is set (set it on first read:
        the run is identified by the file's content, and a file changed under a run is refused)."""
        from ..samplers.point_files import read_point_file

        path = self.method[len(POINTS):]
        points, digest = read_point_file(path, label="points", max_points=MAX_SPP, dim=2)
        if self.points_sha256 is None:
            self.points_sha256 = digest
        elif digest != self.points_sha256:
            raise ValueError(f"points: {path} changed while the run was set up (sha256 differs); run it again")
        return points


def evaluator_identity(evaluator) -> dict:
    """{'evaluator': 'cycles' | 'twin' | ..., 'blender': version or None} of an evaluator object."""
    name = type(evaluator).__name__
    kind = getattr(evaluator, "kind", None) or {"CyclesEvaluator": "cycles", "TwinEvaluator": "twin"}.get(
        name, name.lower())
    return evaluator_kind_identity(kind)


def evaluator_kind_identity(kind: str) -> dict:
    """{'evaluator': kind, 'blender': Blender's version for Cycles (bpy already imported by the Cycles layer; the
    core never imports it), else None}."""
    blender = None
    if kind == "cycles":
        bpy = sys.modules.get("bpy")
        blender = getattr(getattr(bpy, "app", None), "version_string", None)
    return {"evaluator": kind, "blender": blender}


def identity_of(spec: dict, scene: str, method_name: str, evaluator_kind: str) -> dict:
    """The one run identity (runs.run_request.RunRequest.identity builds every run's through here): the spec, the
    scene's content hash, the method's stream, the evaluator and the Blender version."""
    from ..samplers.registry import stream_of
    from ..scenes.scene_spec import content_hash

    return {"format": CHECKPOINT_FORMAT, "spec": spec, "scene_hash": content_hash(scene),
            "stream": stream_of(method_name), **evaluator_kind_identity(evaluator_kind)}


def run_identity(spec: RenderSpec, evaluator) -> dict:
    """What made a run: its spec (method, parameters, spp, mode, filter and radius, seed, resolution,
    frame, time samples), the scene's content hash, the evaluator and the Blender version (identity_of)."""
    return identity_of(asdict(spec), spec.scene, spec.method, evaluator_identity(evaluator)["evaluator"])


def _flat(identity: dict) -> dict:
    out = {}
    for key, value in identity.items():
        if isinstance(value, dict):
            for k, v in value.items():
                out[k] = v
        else:
            out[key] = value
    return out


def identity_differences(old: dict, new: dict) -> str:
    """'scene file content changed; spp 64 then, 128 now' (empty when they match)."""
    a, b = _flat(old), _flat(new)
    parts = []
    for key in dict.fromkeys([*a, *b]):
        if a.get(key) != b.get(key):
            if key == "scene_hash":
                parts.append("the scene file's content changed")
            else:
                parts.append(f"{key} {a.get(key)!r} then, {b.get(key)!r} now")
    return "; ".join(parts[:4]) + ("; ..." if len(parts) > 4 else "")


class CheckpointError(ValueError):
    """A checkpoint that cannot be used (unreadable, corrupt, edited or of another run)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a render: str() says what was kept and how to continue."""


def _digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def save_checkpoint(path: Path, identity: dict, acc: Accumulator, next_pass: int, timing: dict) -> None:
    from .exr_io import atomic_write

    arrays: dict[str, np.ndarray] = {k: np.asarray(v) for k, v in acc.state().items()}
    arrays.update(next_pass=np.asarray(next_pass, dtype=np.int64),
                  identity=np.asarray(json.dumps(identity, sort_keys=True)), timing=np.asarray(json.dumps(timing)))
    arrays["checksum"] = np.asarray(_digest(arrays))

    def write(tmp):
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)

    atomic_write(Path(path), write)


def load_checkpoint(path: Path, identity: dict, acc: Accumulator, spp: int, restart_hint: str) -> tuple[int, dict]:
    """Load a checkpoint into acc after every check; returns (next_pass, timing)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except Exception:  # noqa: BLE001  (BadZipFile, EOFError, zlib.error, OSError, ValueError, ...)
        raise CheckpointError(f"checkpoint: {path} is unreadable (empty, truncated or not a checkpoint); "
                              f"{restart_hint}") from None
    checksum = str(data.pop("checksum", ""))
    if not checksum or _digest(data) != checksum:
        raise CheckpointError(f"checkpoint: {path} fails its checksum (corrupt or edited); {restart_hint}")
    try:
        stored = json.loads(str(data["identity"]))
        timing = json.loads(str(data["timing"]))
        next_pass = int(data["next_pass"])
    except (KeyError, ValueError):
        raise CheckpointError(f"checkpoint: {path} lacks its identity; {restart_hint}") from None
    want = json.loads(json.dumps(identity, sort_keys=True))
    if stored != want:
        raise CheckpointError(f"checkpoint: {path} was made by a different run ({identity_differences(stored, want)})"
                              f"; {restart_hint}")
    shapes = {k: v.shape for k, v in acc.state().items() if isinstance(v, np.ndarray)}
    ok = 1 <= next_pass <= spp and all(k in data and data[k].shape == s for k, s in shapes.items())
    ok = ok and all(np.isfinite(data[k]).all() for k in shapes) and int(data.get("samples", -1)) >= 0
    if not ok:
        raise CheckpointError(f"checkpoint: {path} holds impossible values; {restart_hint}")
    acc.load(data)
    return next_pass, timing


@contextlib.contextmanager
def _deferred_sigint():
    """Ctrl-C sets a flag checked between passes (the sums are never left half-added); only in the
    main thread and where Python's default handler is installed."""
    flag = {"hit": False}
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield flag
        return

    def handler(signum, frame):
        flag["hit"] = True

    old = signal.signal(signal.SIGINT, handler)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, old)


def pattern_for(spec: RenderSpec) -> PixelPattern:
    """The run's in-pixel positions (x right, y down), produced pass by pass."""
    table = spec.points() if is_points(spec.method) else None
    return PixelPattern(spec.method, spec.spp, spec.height, spec.width, mode=spec.mode, dim=2,
                        seed=spec.seed, table=table, **(spec.params or {}))


def pass_time(spec: RenderSpec, k: int) -> tuple[int, float]:
    """(frame, subframe) of pass k: time samples stratified within the frame."""
    if spec.time_samples <= 1:
        return spec.frame, 0.0
    slot = k % spec.time_samples
    u = np.random.default_rng([spec.seed, 7, k]).random()
    return spec.frame, (slot + u) / spec.time_samples


def scene_has_lens(scene: str) -> bool:
    """Whether a scene's camera has a thin lens (its kind's lens: defocus); a .blend or an unreadable name: no."""
    from ..scenes.kinds import SCENE_KINDS
    from ..scenes.scene_spec import load_scene

    if str(scene).endswith(".blend"):
        return False
    try:
        kind = SCENE_KINDS.get(load_scene(scene).kind)
    except ValueError:
        return False
    return bool(kind is not None and kind.lens)


LENS_RECORD = ("one lens position per pass, shared by every pixel of the pass: the run's pattern (method, spp, "
               "parameters) in the disc (Poisson disk and best candidate natively, every other method through Shirley "
               "& Chiu's concentric map), its order permuted by the seed so lens and film strata are not paired")


def lens_positions(spec: RenderSpec) -> np.ndarray | None:
    """The lens position of every pass of a scene with a thin lens, (spp, 2) in the disc of radius 1/2 centred at
    (1/2, 1/2); None for a pinhole scene. A point file's table goes through the concentric map."""
    if not scene_has_lens(spec.scene):
        return None
    from ..samplers.domain import concentric
    from ..samplers.registry import generate

    rng = np.random.default_rng([spec.seed, 13])
    if is_points(spec.method):
        disc = concentric(spec.points())
    else:
        disc = generate(spec.method, spec.spp, dim=2, seed=int(rng.integers(0, 2**62)), domain="disc",
                        **(spec.params or {}))
    return disc[rng.permutation(len(disc))]


def run_render(spec: RenderSpec, evaluator: Evaluator, checkpoint: Path | None = None, resume: bool = False,
               batch: int | None = None, *, identity: dict | None = None, restart_hint: str | None = None,
               continue_hint: str = "resume to continue"):
    """A generator of progress dicts; the last one has 'image' (H, W, 3 float64), 'stats', 'timing' and
    'identity'. The spec, the environment and any checkpoint are checked here, before the generator
    is returned: a bad spec or an unusable checkpoint raises at the call, before any work."""
    spec.validate()
    identity = identity or run_identity(spec, evaluator)
    interval = checkpoint_seconds()
    timing = {"generation": 0.0, "render": 0.0, "accumulate": 0.0}
    acc = Accumulator(spec.height, spec.width, 3, spec.filter, spec.radius)
    start = 0
    if checkpoint is not None:
        checkpoint = Path(checkpoint)
        hint = restart_hint or f"delete {checkpoint} to start over"
        if resume and checkpoint.exists():
            start, saved = load_checkpoint(checkpoint, identity, acc, spec.spp, hint)
            timing.update({k: float(v) for k, v in saved.items() if k in timing})
        elif not resume:
            checkpoint.unlink(missing_ok=True)
    lens = lens_positions(spec)
    if lens is not None:
        from .contracts import require

        require(evaluator_identity(evaluator)["evaluator"], getattr(evaluator, "capabilities", frozenset()), {"lens"},
                f"scene {spec.scene}")
    t = time.perf_counter()
    pattern = pattern_for(spec)
    timing["generation"] += time.perf_counter() - t
    max_batch = batch or evaluator.passes_per_batch()
    shared = spec.mode == "shared"
    in_camera = isinstance(evaluator, InCameraEvaluator) and not shared  # Cycles computes positions itself
    return _render_loop(spec, evaluator, checkpoint, identity, interval, timing, acc, start, pattern, max_batch,
                        shared, in_camera, continue_hint, lens)


def _render_loop(spec, evaluator, checkpoint, identity, interval, timing, acc, start, pattern, max_batch, shared,
                 in_camera, continue_hint, lens=None):
    # Values of a pass must not depend on the batch it was rendered in, or a resumed run would differ
    # in the last bits: true for the twin, Cycles' pattern camera and shared mode; Cycles' texture path
    # lays a batch out as tiles of one texture, so there batches are a fixed quantum, aligned.
    in_shader = pattern.camera is not None  # decorrelation.camera_route: the one rule
    batch_invariant = shared or (in_camera and in_shader) or getattr(
        evaluator, "batch_invariant", evaluator_identity(evaluator)["evaluator"] == "twin")
    quantum = max(1, min(max_batch, QUANTUM_SAMPLES // (spec.width * spec.height)))
    last_save = began = time.perf_counter()
    per_pass = None  # measured seconds per pass, sizes the batches so checkpoints fall due on time
    k = saved_k = start

    def save():
        nonlocal saved_k, last_save
        if checkpoint is not None and k > saved_k:
            save_checkpoint(checkpoint, identity, acc, k, timing)
            saved_k, last_save = k, time.perf_counter()

    def kept() -> str:
        if checkpoint is None or saved_k == 0:
            return "nothing of this render is kept"
        return f"passes 1-{saved_k} of {spec.spp} are kept in {checkpoint}; {continue_hint}"

    with _deferred_sigint() as sigint:
        try:
            while k < spec.spp:
                frame, subframe = pass_time(spec, k)
                if shared or spec.time_samples > 1 or lens is not None:  # passes in one batch share a time and lens
                    count = 1
                elif not batch_invariant:  # fixed, aligned batches: every run tiles every pass alike
                    count = quantum - k % quantum
                elif checkpoint is None:
                    count = max_batch
                elif per_pass is None:
                    count = 1
                else:
                    room = interval - (time.perf_counter() - last_save)
                    count = int(min(max(room / per_pass, 1), max_batch))
                count = max(1, min(count, spec.spp - k))
                t_batch = time.perf_counter()
                t = t_batch
                needed = acc.needs_offsets or not (in_camera or shared)
                offsets = pattern.passes(k, k + count) if needed else None
                timing["generation"] += time.perf_counter() - t
                t = time.perf_counter()
                at_lens = {} if lens is None else {"lens": lens[k]}  # LensEvaluator: one lens position a pass
                if shared:
                    values = evaluator.render_shared(pattern.table[k], frame, subframe, **at_lens)[None]
                elif in_camera:
                    values = evaluator.render_pattern(pattern, k, k + count, frame, subframe, **at_lens)
                else:
                    values = evaluator.render_passes(offsets, frame, subframe, **at_lens)
                timing["render"] += time.perf_counter() - t
                t = time.perf_counter()
                for i in range(count):  # one pass at a time: the sums do not depend on the batching
                    acc.add_passes(None if offsets is None else offsets[i:i + 1], values[i:i + 1])
                timing["accumulate"] += time.perf_counter() - t
                k += count
                now = time.perf_counter()
                per_pass = (now - t_batch) / count
                if checkpoint is not None and (now - last_save + per_pass > interval or k == spec.spp):
                    save()
                if sigint["hit"]:
                    save()
                    raise Interrupted(kept())
                rate = (k - start) * spec.width * spec.height / max(now - began, 1e-9)
                eta = (spec.spp - k) * spec.width * spec.height / max(rate, 1e-9)
                yield Progress(k, spec.spp, rate, eta)
        except GeneratorExit:  # the UI cancelled between passes: keep what is finished
            save()
            raise
        except KeyboardInterrupt as exc:
            if isinstance(exc, Interrupted):
                raise
            raise Interrupted(kept()) from None  # the sums may be mid-pass: only the last checkpoint is kept
    image, stats = acc.image()
    stats["passes"] = spec.spp
    if lens is not None:
        stats["lens"] = {"domain": "disc", "positions": LENS_RECORD}
    yield RenderResult(image, stats, timing, spec.spp, identity)


def finish(job: Iterable[T]) -> T:
    """Drive a job generator to the end (headless) and return its final record."""
    last: T | None = None
    for last in job:
        pass
    if last is None:
        raise ValueError("job: finished without a result")
    return last
