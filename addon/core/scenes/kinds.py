"""The one registry of scene kinds, as METHODS is of sampling methods.

A kind is everything the lab needs to know of one kind of alias scene: its parameter schema (what a scene file's
[params] may hold), its analytic twin (colour at film positions), the ids of what a sample hits (adaptive
object_id / signature on the twin), its exact box integral where one exists (the twin's reference), whether its
image is smooth (no edges: the published rates a study slope is held against) and, for kinds added from outside,
its Cycles builder (a callable the Blender layer runs with bpy: (scene, spec) -> None; the built-in kinds'
builders live in addon/blender/scene_builder.py). register_kind(SceneKind(...)) adds one: load_scene, the CLI,
the UI's scene list, the twin and the Cycles builder then take its scene files with no other code."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from . import twins as _t
from .scene_spec import PARAMS_SCHEMA, Field


@dataclass(frozen=True)
class SceneKind:
    name: str
    params: dict[str, Field]
    twin: Callable[..., Any]  # (spec, x, y, t) -> (..., 3) linear colours
    ids: Callable[..., Any] | None = None  # (spec, x, y, t) -> (..., 3) object, material, cell ids
    box_integral: Callable[..., Any] | None = None  # (spec) -> (H, W, 3) exact box-filtered pixels
    smooth: bool = False
    builder: Callable[..., Any] | None = None  # Blender layer: (scene, spec) -> None (None: a built-in builder)
    description: str = ""
    # A thin lens (depth of field): the twin takes lens= one lens position in the disc of radius 1/2 centred at
    # (1/2, 1/2), and a render draws one per pass from the row's pattern in the disc (render_job.lens_positions).
    lens: bool = False


SCENE_KINDS: dict[str, SceneKind] = {}


def register_kind(kind: SceneKind) -> SceneKind:
    if not kind.name.isidentifier():
        raise ValueError(f"kind: a scene kind's name is an identifier, got {kind.name!r}")
    SCENE_KINDS[kind.name] = kind
    return kind


def scene_kind(name: str) -> SceneKind:
    if name not in SCENE_KINDS:
        raise ValueError(f"kind: unknown scene kind {name!r}; allowed: {', '.join(SCENE_KINDS)}")
    return SCENE_KINDS[name]


for _kind in (
    SceneKind("checkerboard", PARAMS_SCHEMA["checkerboard"], _t.checkerboard, _t.checkerboard_ids,
              description="an infinite checkerboard in perspective"),
    SceneKind("defocus", PARAMS_SCHEMA["defocus"], _t.defocus, lens=True,
              description="the checkerboard through a thin lens: depth of field, lens positions from a disc pattern"),
    SceneKind("fence", PARAMS_SCHEMA["fence"], _t.fence, _t.fence_ids, description="a picket fence in perspective"),
    SceneKind("moire", PARAMS_SCHEMA["moire"], _t.moire, _t.moire_ids, description="a fine line grid (moire)"),
    SceneKind("edge", PARAMS_SCHEMA["edge"], _t.edge, _t.edge_ids, _t.edge_box_integral,
              description="a straight edge and thin lines (jaggies)"),
    SceneKind("zone_plate", PARAMS_SCHEMA["zone_plate"], _t.zone_plate, _t.one_object_ids,
              _t.zone_plate_box_integral, smooth=True, description="cos(k r^2): every frequency at once"),
    SceneKind("wagon_wheel", PARAMS_SCHEMA["wagon_wheel"], _t.wagon_wheel, _t.wagon_wheel_ids,
              description="a turning spoked wheel (temporal aliasing)"),
    SceneKind("small_objects", PARAMS_SCHEMA["small_objects"], _t.small_objects, _t.small_objects_ids,
              description="small moving rectangles (flicker)"),
):
    register_kind(_kind)
