"""Run folders: one writer at a time, checked at the door, and one writer of run records.

A run folder holds image.exr (float32 linear, the run's identity in the header), image.png and
run.json, written in that order, each atomically: run.json marks a complete result and describes
the image beside it. out_lock(folder) holds DIR/.sampling_lab.lock (an exclusive fcntl/msvcrt lock,
released by the OS when the process dies, so a SIGKILL leaves no stale lock; the file is removed
when the run ends) for as long as a run writes there; a second run into the same folder is refused
with a ValueError that names it. claim_folder() adds the door: a refused or failed run leaves no
folder it made. render_run() is the one render into a run folder (scripts/render.py and the UI's
Render with Pattern); run_folder_for() names a folder by the run's identity and never hands out
one that holds another run.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import os
import re
import time
from dataclasses import asdict
from pathlib import Path

from .exr_io import atomic_write_text, write_exr, write_png

LOCK_NAME = ".sampling_lab.lock"
_HELD: dict[str, list] = {}  # realpath -> [file object, depth]: re-entrant inside one process


def _check_nearest_parent(path: Path, name: str, what: str) -> None:
    """The nearest existing parent of path must be a folder (else path can never be made)."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"{name}: {parent} is a file, so {path} cannot {what}")
            return


def check_out_dir(path, name: str = "--out") -> Path:
    """Create (if needed) and probe a folder for writing; ValueError naming it and what is wrong."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{name}: {path} is an existing file, not a folder")
    _check_nearest_parent(path, name, "be a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".write_test.{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ValueError(f"{name}: cannot write to {path} ({exc.strerror or exc})") from None
    return path


def check_out_file(path, suffixes: tuple[str, ...], name: str = "--out") -> Path:
    """A file to write: right suffix, not a folder, in a folder that exists or can be made and written."""
    path = Path(path)
    if path.suffix not in suffixes:
        raise ValueError(f"{name}: must end in {' or '.join(suffixes)}, got {path.name}")
    if path.is_dir():
        raise ValueError(f"{name}: {path} is a folder, not a file")
    _check_nearest_parent(path, name, "be written")
    check_out_dir(path.parent if str(path.parent) else Path("."), name)
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{name}: {path} exists and is read-only")
    return path


@contextlib.contextmanager
def out_lock(folder, name: str = "--out"):
    """Hold the folder's writer lock; ValueError naming the folder (as `name`) if another process holds it."""
    folder = Path(folder)
    key = os.path.realpath(folder)
    if key in _HELD:
        _HELD[key][1] += 1
        try:
            yield folder
        finally:
            _HELD[key][1] -= 1
        return
    f = _take_lock(folder / LOCK_NAME, name)
    _HELD[key] = [f, 1]
    try:
        yield folder
    finally:
        _HELD.pop(key, None)
        with contextlib.suppress(OSError):
            os.unlink(folder / LOCK_NAME)  # removed while still held: a waiting opener sees a new file
        _unlock(f)
        f.close()


def _take_lock(lock_path: Path, name: str):
    """Open and lock lock_path; retried when the file was replaced (removed by its last holder) in between."""
    while True:
        try:
            f = open(lock_path, "a+")
        except OSError as exc:
            raise ValueError(f"{name}: cannot create the lock file {lock_path} ({exc.strerror or exc})") from None
        try:
            _lock(f)
        except OSError:
            f.seek(0)
            who = f.read().strip()
            f.close()
            raise ValueError(f"{name}: {lock_path.parent} is in use by another run{f' (pid {who})' if who else ''}; "
                             f"wait for it to finish or choose another {name}") from None
        try:
            same = os.path.samestat(os.fstat(f.fileno()), os.stat(lock_path))
        except OSError:
            same = False
        if same:
            f.seek(0)
            f.truncate()
            f.write(str(os.getpid()))
            f.flush()
            return f
        _unlock(f)
        f.close()


@contextlib.contextmanager
def claim_folder(path, name: str = "--out"):
    """check_out_dir + out_lock for one run: the folders this run had to create are removed again (when
    still empty) if the run is refused or fails, so a refused run leaves nothing behind."""
    path = Path(path)
    made = [p for p in (path, *path.parents) if not p.exists()]  # innermost first
    try:
        check_out_dir(path, name)
        with out_lock(path, name):
            yield path
    except BaseException:
        for p in made:
            with contextlib.suppress(OSError):
                p.rmdir()  # only an empty folder: a kept checkpoint keeps its folder
        raise


def _lock(f) -> None:
    try:
        import fcntl

        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except ImportError:  # Windows
        import msvcrt

        f.seek(0)
        msvcrt.locking(f.fileno(), msvcrt.LK_NBLCK, 1)  # type: ignore[attr-defined]  # Windows only


def _unlock(f) -> None:
    with contextlib.suppress(OSError, ImportError):
        import fcntl

        fcntl.flock(f.fileno(), fcntl.LOCK_UN)
        return
    with contextlib.suppress(OSError, ImportError):
        import msvcrt

        f.seek(0)
        msvcrt.locking(f.fileno(), msvcrt.LK_UNLCK, 1)  # type: ignore[attr-defined]  # Windows only


def image_attributes(identity: dict, timing: dict | None = None) -> dict:
    """EXR header attributes: the identity (as JSON) and, for quick reading, its main fields."""
    spec = identity.get("spec", {})
    attrs = {"sampling_lab_identity": json.dumps(identity, sort_keys=True, default=str)}
    for key in ("method", "spp", "mode", "filter", "seed"):
        if key in spec:
            attrs[f"sampling_lab_{key}"] = spec[key]
    if timing is not None:
        attrs["sampling_lab_times"] = json.dumps(timing)
    return attrs


def write_run(folder, image, identity: dict, record: dict, timing: dict | None = None) -> dict:
    """The one run-record writer: image.exr, image.png, then run.json = record + identity + files."""
    folder = Path(folder)
    write_exr(folder / "image.exr", image, image_attributes(identity, timing))
    write_png(folder / "image.png", image)
    record = dict(record, identity=identity, files=["image.exr", "image.png"])
    if timing is not None:
        record["timing_s"] = timing
    atomic_write_text(folder / "run.json", json.dumps(record, indent=2, default=str))
    return record


def read_run(folder) -> dict | None:
    """A folder's run.json, or None when it is missing or unreadable (the run is redone)."""
    path = Path(folder) / "run.json"
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def run_name(spec: dict) -> str:
    """A run folder's name from its identity: scene, method, mode, spp, seed (edge_jitter_shift_16spp_seed0)."""
    scene = Path(str(spec["scene"])).stem if str(spec["scene"]).endswith((".toml", ".blend")) else str(spec["scene"])
    name = f"{scene}_{spec['method']}_{spec['mode']}_{spec['spp']}spp_seed{spec['seed']}"
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "run"


def _json(value) -> dict:
    return json.loads(json.dumps(value, sort_keys=True, default=str))


def checkpoint_identity(path) -> dict | None:
    """The identity stored in a checkpoint, or None where it cannot be read."""
    import numpy as np

    try:
        with np.load(path, allow_pickle=False) as z:
            return json.loads(str(z["identity"]))
    except Exception:  # noqa: BLE001  (not a checkpoint: treated as another run's file)
        return None


def run_folder_for(parent, identity: dict) -> Path:
    """parent/<run_name>, or -2, -3, ... after it: the first folder that is new, empty, or holds only an
    unfinished checkpoint of this very run (resumed). A folder with a finished run (run.json) or any
    other file is never handed out again, so no earlier result is overwritten."""
    base = run_name(identity["spec"])
    for i in itertools.count(1):
        folder = Path(parent) / (base if i == 1 else f"{base}-{i}")
        if not folder.exists():
            return folder
        if not folder.is_dir():
            continue
        files = {p.name for p in folder.iterdir()} - {LOCK_NAME}
        if not files or (files == {"checkpoint.npz"} and
                         checkpoint_identity(folder / "checkpoint.npz") == _json(identity)):
            return folder
    raise AssertionError("unreachable")


def check_not_another_run(folder, identity: dict, name: str = "--out") -> None:
    """A finished run in folder (its run.json) is never replaced by a different run: ValueError naming the folder
    and what differs. The same run may be made again in place."""
    from .render_job import identity_differences

    record = read_run(folder)
    if record is None or not isinstance(record.get("identity"), dict):
        return
    if record["identity"] != _json(identity):
        differs = identity_differences(record["identity"], _json(identity)) or "another run"
        raise ValueError(f"{name}: {folder} holds a finished run of another request ({differs}); choose another "
                         f"{name} or delete that folder")


def render_run(spec, evaluator, folder, *, resume: bool = True, identity: dict | None = None,
               record: dict | None = None, restart_hint: str | None = None,
               continue_hint: str = "resume to continue"):
    """The one render into a run folder, for scripts/render.py and the UI: checkpoint (resumed where it
    belongs to this run), no run.json while rendering, then image.exr, image.png, run.json (write_run)
    and the checkpoint removed. A generator of Progress whose last item is the RenderResult, its timing
    with the evaluator's stages and the total. The caller holds the folder's lock."""
    from .render_job import run_identity, run_render

    folder = Path(folder)
    identity = identity or run_identity(spec, evaluator)
    check_not_another_run(folder, identity)
    checkpoint = folder / "checkpoint.npz"
    job = run_render(spec, evaluator, checkpoint=checkpoint, resume=resume, identity=identity,
                     restart_hint=restart_hint, continue_hint=continue_hint)
    return _render_run(spec, evaluator, folder, job, identity, record or {})


def _render_run(spec, evaluator, folder, job, identity, record):
    (folder / "run.json").unlink(missing_ok=True)  # run.json marks a complete result
    t0 = time.perf_counter()
    final = None
    for state in job:
        if state.done:
            final = state
        else:
            yield state
    # total: this session's wall time, or where a resumed run's parts (summed over its sessions) exceed it, their
    # sum: the parts never add up to more than the total.
    parts = sum(float(final.timing.get(k, 0.0)) for k in ("generation", "render", "accumulate"))
    final.timing = dict(final.timing, **getattr(evaluator, "timing", {}), total=max(time.perf_counter() - t0, parts))
    write_run(folder, final.image, identity, dict({"spec": asdict(spec), "evaluator": identity["evaluator"],
                                                   "samples": final.stats["samples"], "stats": final.stats},
                                                  **record), final.timing)
    (folder / "checkpoint.npz").unlink(missing_ok=True)
    yield final
