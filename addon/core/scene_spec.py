"""Declarative alias scenes: one TOML file per scene in scenes/ (kind, camera, resolution, colours)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

PACKAGE_DIR = Path(__file__).resolve().parent.parent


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

    @property
    def width(self) -> int:
        return int(self.resolution[0])

    @property
    def height(self) -> int:
        return int(self.resolution[1])


def load_scene(name_or_path: str) -> SceneSpec:
    path = Path(name_or_path)
    if path.suffix != ".toml":
        path = scenes_dir() / f"{name_or_path}.toml"
    if not path.is_file():
        raise ValueError(f"scene: unknown {name_or_path!r}; allowed: {', '.join(scene_names())} or a .toml file")
    data = tomllib.loads(path.read_text())
    cam = CameraSpec(**data.get("camera", {}))
    frame_range = tuple(data.get("frame_range", (data.get("frame", 1),) * 2))
    return SceneSpec(name=path.stem, kind=data["kind"], title=data.get("title", path.stem),
                     resolution=tuple(data["resolution"]), camera=cam, params=data.get("params", {}),
                     frame=int(data.get("frame", 1)), frame_range=frame_range, fps=int(data.get("fps", 24)))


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
