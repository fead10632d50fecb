"""The one evaluator factory: a run request's evaluator kind ("twin" or "cycles") into an evaluator.

open_evaluator(kind, spec) is the one place that decides twin or Cycles (render, compare, the reference
command, study points and classroom figures ask here); capabilities(kind) is what that kind declares
(render.contracts.CAPABILITIES), read before any evaluator is made, so a request that needs what the kind lacks
is refused at the door (contracts.require). The twin needs no Blender: bpy is imported only for Cycles."""

from __future__ import annotations

KINDS = ("cycles", "twin")


def evaluator_class(kind: str):
    if kind == "twin":
        from ..core.scenes.twins import TwinEvaluator

        return TwinEvaluator
    if kind == "cycles":
        from .evaluator import CyclesEvaluator

        return CyclesEvaluator
    raise ValueError(f"evaluator: unknown {kind!r}; allowed: {', '.join(KINDS)}")


def capabilities(kind: str) -> frozenset[str]:
    return evaluator_class(kind).capabilities


def require(kind: str, needed: set[str], what: str) -> None:
    """Refuse at the door (ValueError naming what is missing) a request needing what evaluator `kind` lacks."""
    from ..core.render.contracts import require as check

    check(kind, capabilities(kind), needed, what)


def open_evaluator(kind: str, spec, scene=None):
    """(evaluator, the Blender scene it built or None): the twin of spec (a SceneSpec), or Cycles on scene (built
    from spec when None). The caller enters the evaluator as a context and removes a scene it got back."""
    cls = evaluator_class(kind)
    if kind == "twin":
        return cls(spec), None
    built = None
    if scene is None:
        from .scene_builder import build_scene

        scene = built = build_scene(spec)
    return cls(scene), built
