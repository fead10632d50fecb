"""The one door for a run: what a row is, which decorrelation mode it renders in and by which route.

Rows (what --method / --methods, the UI and the study name):
- a registry method, ``method`` or ``method@mode`` (that method in that decorrelation mode);
- ``cycles_native[:PATTERN]``: Cycles' own sampler (scene.cycles.sampling_pattern = PATTERN), Cycles only;
- ``cycles_identity[:PATTERN]``: Cycles' own sampler through an identity OSL camera (the film position passed
  through), the floor of the route our own positions take: patterns compared at equal route cost.

One rule decides a method's mode everywhere (render, compare, study, the UI): the mode asked where one was
asked (``method@mode`` or an explicit --mode), else the method's registry ``default_mode``, else ``shift``
(resolve_mode). The route is where the positions reach the evaluator (route): ``twin`` (numpy), and through
Cycles the ``pattern camera`` (the OSL camera computes table point + per-pixel shift itself), the
``positions texture`` (an OSL camera reading every position from a texture: independent, zsobol, tables
longer than the shader holds), the ``camera shift`` (shared mode: one camera shift per pass), ``native`` and
``identity camera``. Records, errors.json rows, tables and plot legends carry both.
"""

from __future__ import annotations

DEFAULT_MODE = "shift"
NATIVE = "cycles_native"  # Cycles' own sampler as a row of its own (Cycles evaluator only)
IDENTITY = "cycles_identity"  # Cycles' own sampler through the identity OSL camera (Cycles evaluator only)
CYCLES_ROWS = (NATIVE, IDENTITY)
IN_SHADER_TABLE = 4096  # pattern_camera.MAX_TABLE: longer tables go through the texture path
ROUTES = ("twin", "pattern camera", "positions texture", "camera shift", "native", "identity camera")


def resolve_mode(method_name: str, asked: str | None = None) -> str:
    """The decorrelation mode a method renders in: asked, else its registry default_mode, else shift."""
    from ..samplers.decorrelation import check_mode
    from ..samplers.registry import method

    if asked is not None:
        return check_mode(asked)
    return method(method_name).default_mode or DEFAULT_MODE


def parse_row(name: str, evaluator: str | None = None) -> tuple[str, str | None, str | None]:
    """A row: "method", "method@mode", "cycles_native[:PATTERN]" or "cycles_identity[:PATTERN]" (Cycles only).
    Returns (method, NATIVE or IDENTITY; mode or None; pattern or None)."""
    from ..samplers.decorrelation import check_mode
    from ..samplers.registry import method

    if not isinstance(name, str) or not name:
        raise ValueError(f"methods: a row is a method name, method@mode or {NATIVE}[:PATTERN], got {name!r}")
    for base in CYCLES_ROWS:
        if name == base or name.startswith(base + ":"):
            pattern = name.partition(":")[2] or None
            if pattern is not None and not pattern.replace("_", "").isalnum():
                raise ValueError(f"methods: {name!r}: a Cycles sampling pattern is an identifier such as "
                                 "TABULATED_SOBOL")
            if evaluator is not None and evaluator != "cycles":
                raise ValueError(f"methods: {name} is Cycles' own sampler; it needs --evaluator cycles")
            return base, None, pattern
    base, _, mode = name.partition("@")
    method(base)
    if mode:
        check_mode(mode)
    return base, mode or None, None


def row_mode(name: str, asked: str | None = None) -> str:
    """The mode a row renders in: "native" for Cycles' own sampler rows, else resolve_mode (method@mode first)."""
    base, mode, _ = parse_row(name)
    if base in CYCLES_ROWS:
        return "native"
    return resolve_mode(base, mode or asked)


def draws_differ(method_name: str, mode: str, params: dict | None = None) -> bool:
    """Whether two seeds give two different draws: not for a deterministic pattern in shared mode (the same
    bits in every pixel for every seed), so one seed of it is all there is to render."""
    from ..samplers.registry import METHODS

    if method_name in CYCLES_ROWS:
        return True
    m = METHODS[method_name]
    return not (mode == "shared" and m.deterministic and not (params or {}).get("scramble"))


def route(method_name: str, mode: str, spp: int, evaluator: str, params: dict | None = None) -> str:
    """The route a row's positions take to the evaluator (the evaluator's kind: "twin" or "cycles")."""
    from ..samplers.registry import METHODS

    if method_name == NATIVE:
        return "native"
    if method_name == IDENTITY:
        return "identity camera"
    if evaluator != "cycles":
        return "twin"
    if mode == "shared":
        return "camera shift"
    m = METHODS[method_name]
    hashed = mode == "independent" and m.hashed_in_camera and not params
    if hashed or (mode in ("shift", "rotate_shift") and spp <= IN_SHADER_TABLE):
        return "pattern camera"
    return "positions texture"
