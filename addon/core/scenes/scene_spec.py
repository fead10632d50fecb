"""Declarative alias scenes: one TOML file per scene in scenes/ (kind, camera, resolution, colours)."""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

PACKAGE_DIR = Path(__file__).resolve().parents[2]  # the add-on folder (addon/core/scenes/ is two below)


def scenes_dir() -> Path:
    """scenes/ inside the installed extension, else the source checkout's top-level scenes/."""
    for candidate in (PACKAGE_DIR / "scenes", PACKAGE_DIR.parent / "scenes"):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError("scenes: folder not found beside the add-on")


def scene_names() -> list[str]:
    return sorted(p.stem for p in scenes_dir().glob("*.toml"))


@dataclass
class CameraSpec:
    type: str = "PERSP"
    location: tuple = (0.0, -6.0, 1.0)
    rotation_deg: tuple = (90.0, 0.0, 0.0)
    lens: float = 50.0
    sensor_width: float = 36.0
    ortho_scale: float = 2.0
    shift: tuple = (0.0, 0.0)


@dataclass
class SceneSpec:
    name: str
    kind: str
    title: str
    resolution: tuple
    camera: CameraSpec
    params: dict = field(default_factory=dict)
    frame: int = 1
    frame_range: tuple = (1, 1)
    fps: int = 24
    source: str = ""  # what load_scene was given (a name from scenes/ or a .toml path): its identity

    @property
    def width(self) -> int:
        return int(self.resolution[0])

    @property
    def height(self) -> int:
        return int(self.resolution[1])


def scene_path(name_or_path: str) -> Path:
    """The scene file of a name from scenes/ or of a .toml path; ValueError if there is none."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix != ".toml":
        if not text or "/" in text or "\\" in text or text.startswith("."):
            raise ValueError(f"scene: unknown {text!r}; allowed: {', '.join(scene_names())} or a .toml file")
        path = scenes_dir() / f"{text}.toml"
        if not path.is_file():
            raise ValueError(f"scene: unknown {text!r}; allowed: {', '.join(scene_names())} or a .toml file")
    elif not path.exists():
        raise ValueError(f"scene: the file {text} does not exist")
    elif not path.is_file():
        raise ValueError(f"scene: {text} is not a file")
    return path


def content_hash(name_or_path: str) -> str | None:
    """sha256 of the bytes a scene is made from: its .toml (or a .blend); None for a scene that
    lives only in Blender's memory (a UI scene name that is not a scene file)."""
    text = str(name_or_path)
    try:
        path = Path(text) if text.endswith((".blend", ".toml")) else scene_path(text)
        return file_hash(path)
    except (ValueError, OSError):
        return None


def file_hash(path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def load_scene(name_or_path: str) -> SceneSpec:
    """Read and validate a scene file: every error names the file, the key and what is allowed."""
    path = scene_path(name_or_path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ValueError(f"scene: {path} is not a UTF-8 text file") from None
    except OSError as exc:
        raise ValueError(f"scene: cannot read {path} ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"scene: {path} is not valid TOML ({exc})") from None
    data = validate_scene(data, str(path))
    cam = CameraSpec(**data.get("camera", {}))
    frame = data.get("frame", 1)
    frame_range = tuple(data.get("frame_range", (frame, frame)))
    return SceneSpec(name=path.stem, kind=data["kind"], title=data.get("title", path.stem),
                     resolution=tuple(data["resolution"]), camera=cam, params=data.get("params", {}),
                     frame=frame, frame_range=frame_range, fps=data.get("fps", 24),
                     source=str(name_or_path))


# --- The one schema of scene files -----------------------------------------------------------
# A field is (type, shape, minimum, maximum): type "int", "float", "str" or "rgb"; shape None for a
# scalar, an int for a fixed-length list, "list" for any non-empty list, ("list", n) for a non-empty
# list of n-lists. Bounds apply to every number.

MAX_FRAME = 1048574  # Blender's MAXFRAME
MAX_SIDE = 8192


@dataclass(frozen=True)
class Field:
    type: str
    shape: int | str | tuple | None = None
    minimum: float | None = None
    maximum: float | None = None
    required: bool = True
    choices: tuple = ()

    def allowed(self) -> str:
        what = {"int": "an integer", "float": "a number", "str": "a string", "rgb": "an RGB colour"}[self.type]
        if self.type == "rgb":
            what = "3 numbers in [0, 1000] (an RGB colour)"
        elif isinstance(self.shape, int):
            what = f"{self.shape} {'integers' if self.type == 'int' else 'numbers'}"
        elif self.shape == "list":
            what = f"a non-empty list of {'integers' if self.type == 'int' else 'numbers'}"
        elif isinstance(self.shape, tuple):
            what = f"a non-empty list of {self.shape[1]}-number lists"
        if self.choices:
            return f"one of {', '.join(map(repr, self.choices))}"
        if self.type != "rgb" and (self.minimum is not None or self.maximum is not None):
            lo = "-inf" if self.minimum is None else _num(self.minimum)
            hi = "inf" if self.maximum is None else _num(self.maximum)
            what += f" in [{lo}, {hi}]"
        return what


def _num(v) -> str:
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e7 else f"{v:g}"


def _number_ok(value, f: Field) -> bool:
    if isinstance(value, bool):
        return False
    if f.type == "int" and not isinstance(value, int):
        return False
    if f.type in ("float", "rgb") and not isinstance(value, (int, float)):
        return False
    if not math.isfinite(value):
        return False
    lo, hi = (0.0, 1000.0) if f.type == "rgb" else (f.minimum, f.maximum)
    return (lo is None or value >= lo) and (hi is None or value <= hi)


def _value_ok(value, f: Field) -> bool:
    if f.type == "str":
        return isinstance(value, str) and (not f.choices or value in f.choices)
    shape = 3 if f.type == "rgb" else f.shape
    if shape is None:
        return _number_ok(value, f)
    if not isinstance(value, list):
        return False
    if isinstance(shape, int):
        return len(value) == shape and all(_number_ok(v, f) for v in value)
    if shape == "list":
        return len(value) > 0 and all(_number_ok(v, f) for v in value)
    n = shape[1]
    return len(value) > 0 and all(isinstance(row, list) and len(row) == n and all(_number_ok(v, f) for v in row)
                                  for row in value)


def _f(lo=None, hi=None, **kw):
    return Field("float", None, lo, hi, **kw)


def _rgb(**kw):
    return Field("rgb", **kw)


def _pair(lo=None, hi=None, **kw):
    return Field("float", 2, lo, hi, **kw)


TOP_SCHEMA = {
    "kind": Field("str"),  # one of kinds.SCENE_KINDS (checked in validate_scene: kinds may be added)
    "title": Field("str", required=False),
    "resolution": Field("int", 2, 1, MAX_SIDE),
    "frame": Field("int", None, -MAX_FRAME, MAX_FRAME, required=False),
    "frame_range": Field("int", 2, -MAX_FRAME, MAX_FRAME, required=False),
    "fps": Field("int", None, 1, 1000, required=False),
}

CAMERA_SCHEMA = {
    "type": Field("str", choices=("PERSP", "ORTHO"), required=False),
    "location": Field("float", 3, -1e6, 1e6, required=False),
    "rotation_deg": Field("float", 3, -3600, 3600, required=False),
    "lens": _f(0.01, 1e5, required=False),
    "sensor_width": _f(0.01, 1e4, required=False),
    "ortho_scale": _f(1e-6, 1e6, required=False),
    "shift": _pair(-10, 10, required=False),
}

PARAMS_SCHEMA = {  # the built-in kinds' schemas (kinds.py registers each with its twin)
    "checkerboard": {"square": _f(1e-6, 1e6, required=False), "extent": _f(1e-3, 1e7, required=False),
                     "color_a": _rgb(), "color_b": _rgb(), "background": _rgb(required=False)},
    "defocus": {"square": _f(1e-6, 1e6, required=False), "extent": _f(1e-3, 1e7, required=False),
                "color_a": _rgb(), "color_b": _rgb(), "background": _rgb(required=False),
                "aperture": _f(0.0, 1e3), "focus_distance": _f(1e-6, 1e7)},
    "fence": {"period": _f(1e-6, 1e6), "plank": _f(0.0, 1.0), "height": _f(1e-6, 1e6), "length": _f(1e-6, 1e7),
              "plank_color": _rgb(), "background": _rgb(required=False)},
    "moire": {"period": _f(1e-6, 1e6), "width": _f(0.0, 1e6), "angle_deg": _f(-3600, 3600), "line_color": _rgb(),
              "background": _rgb(required=False)},
    "edge": {"edge_point": _pair(-1e6, 1e6), "edge_angle_deg": _f(-3600, 3600), "line_angle_deg": _f(-3600, 3600),
             "line_offsets": Field("float", "list", -1e6, 1e6), "line_width": _f(0.0, 1e6), "dark": _rgb(),
             "light": _rgb(), "line_color": _rgb(), "background": _rgb(required=False)},
    "zone_plate": {"k": _f(0.0, 1e6), "centre": _pair(-1e6, 1e6), "low": _rgb(), "high": _rgb(),
                   "background": _rgb(required=False)},
    "wagon_wheel": {"spokes": Field("int", None, 1, 4096), "spoke_fraction": _f(0.0, 1.0), "radius": _f(1e-6, 1e6),
                    "hub": _f(0.0, 1e6), "radians_per_frame": _f(-1e3, 1e3), "spoke_color": _rgb(),
                    "background": _rgb(required=False)},
    "small_objects": {"rectangles": Field("float", ("list", 6), -1e6, 1e6), "object_color": _rgb(),
                      "background": _rgb(required=False)},
}


def _check_table(table, schema: dict, where: str, file: str) -> None:
    if not isinstance(table, dict):
        raise ValueError(f"scene: {file}: [{where}] must be a table")
    prefix = f"{where}." if where else ""
    unknown = sorted(set(table) - set(schema))
    if unknown:
        raise ValueError(f"scene: {file}: unknown key {prefix}{unknown[0]}; allowed: {', '.join(schema)}")
    for key, f in schema.items():
        if key not in table:
            if f.required:
                raise ValueError(f"scene: {file}: missing key {prefix}{key} ({f.allowed()})")
            continue
        if not _value_ok(table[key], f):
            raise ValueError(f"scene: {file}: {prefix}{key} must be {f.allowed()}, got {table[key]!r}"[:300])


def validate_scene(data: dict, file: str = "<scene>") -> dict:
    """Check a parsed scene file against the schema; returns it unchanged or raises ValueError."""
    tables = {"camera": CAMERA_SCHEMA, "params": None}
    top = {k: v for k, v in data.items() if k not in tables}
    _check_table(top, TOP_SCHEMA, "", file)
    from .kinds import SCENE_KINDS

    if data["kind"] not in SCENE_KINDS:
        raise ValueError(f"scene: {file}: kind must be one of {', '.join(SCENE_KINDS)}, got {data['kind']!r}")
    for key in ("camera", "params"):
        if key not in data:
            raise ValueError(f"scene: {file}: missing table [{key}]")
    _check_table(data["camera"], CAMERA_SCHEMA, "camera", file)
    _check_table(data["params"], SCENE_KINDS[data["kind"]].params, "params", file)
    if "frame_range" in data and data["frame_range"][0] > data["frame_range"][1]:
        raise ValueError(f"scene: {file}: frame_range must be [first, last] with first <= last, "
                         f"got {data['frame_range']}")
    return data


def euler_xyz_matrix(deg) -> np.ndarray:
    """Blender's XYZ Euler rotation (R = Rz Ry Rx) from degrees."""
    x, y, z = np.radians(np.asarray(deg, dtype=np.float64))
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
    return rz @ ry @ rx


def camera_rays(spec: SceneSpec, x: np.ndarray, y: np.ndarray):
    """World-space ray origins and directions for film positions (pixels; x right, y down),
    each a tuple of three arrays (x, y, z components; no stacking keeps it fast).

    Sensor fit AUTO and square pixels, as every scene file uses (the Cycles path handles any).
    """
    cam = spec.camera
    w, h = spec.width, spec.height
    m = max(w, h)
    rot = euler_xyz_matrix(cam.rotation_deg)
    loc = np.asarray(cam.location, dtype=np.float64)
    half = cam.ortho_scale / 2.0 if cam.type == "ORTHO" else cam.sensor_width / (2.0 * cam.lens)
    # Film position -> camera-space (u, v), linear in x and y.
    u = (2.0 * half / m) * x + (2 * cam.shift[0] - w / m) * half
    v = (-2.0 * half / m) * y + (h / m + 2 * cam.shift[1]) * half
    if cam.type == "ORTHO":
        origin = tuple(loc[i] + rot[i, 0] * u + rot[i, 1] * v for i in range(3))
        direction = tuple(np.broadcast_to(-rot[i, 2], np.shape(u)) for i in range(3))
    else:
        origin = tuple(np.broadcast_to(loc[i], np.shape(u)) for i in range(3))
        direction = tuple(rot[i, 0] * u + rot[i, 1] * v - rot[i, 2] for i in range(3))
    return origin, direction
