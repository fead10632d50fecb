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
ROUTES = ("twin", "pattern camera", "positions texture", "camera shift", "native", "identity camera")


def resolve_mode(method_name: str, asked: str | None = None) -> str:
    """The decorrelation mode a method renders in: asked, else its registry default_mode, else shift (a point
    file: shift)."""
    from ..samplers.decorrelation import check_mode, is_points
    from ..samplers.registry import method

    if asked is not None:
        return check_mode(asked)
    if is_points(method_name):
        return DEFAULT_MODE
    return method(method_name).default_mode or DEFAULT_MODE


def point_count(row: str) -> int:
    """points:FILE: how many 2-D points the file holds (its spp), the file checked (ValueError naming its first bad
    line)."""
    from ..samplers.point_files import read_point_file

    return len(read_point_file(row.partition(":")[2], max_points=65536, dim=2)[0])


def parse_row(name: str, evaluator: str | None = None) -> tuple[str, str | None, str | None]:
    """A row: "method", "method@mode", "cycles_native[:PATTERN]" or "cycles_identity[:PATTERN]" (Cycles only).
    Returns (method, NATIVE or IDENTITY; mode or None; pattern or None)."""
    from ..samplers.decorrelation import check_mode, is_points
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
    if is_points(name):  # points:FILE (a user's own 2-D point set; its spp is its count)
        point_count(name)
        return points_row(name.partition(":")[2]), None, None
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
    from ..samplers.decorrelation import is_points
    from ..samplers.registry import METHODS

    if method_name in CYCLES_ROWS:
        return True
    if is_points(method_name):
        return mode != "shared"  # one file: only the per-pixel shifts and symmetries differ by seed
    m = METHODS[method_name]
    return not (mode == "shared" and m.deterministic and not (params or {}).get("scramble"))


def route(method_name: str, mode: str, spp: int, evaluator: str, params: dict | None = None, *,
          lens: bool = False) -> str:
    """The route a row's positions take to the evaluator (the evaluator's kind: "twin" or "cycles"); lens: the
    scene's camera has a thin lens (shared passes then go through the film camera, which takes the lens)."""
    from ..samplers.decorrelation import camera_route  # the pattern camera's one rule: one place decides

    if method_name == NATIVE:
        return "native"
    if method_name == IDENTITY:
        return "identity camera"
    if evaluator != "cycles":
        return "twin"
    if mode == "shared":
        return "positions texture" if lens else "camera shift"
    return "pattern camera" if camera_route(method_name, mode, spp, 2, params) else "positions texture"


# -- the run request ----------------------------------------------------------------------------------------------
REFINEMENT = ("adaptive", "whitted")
# The options each kind of row uses (dest names; the CLI's --time-samples is time_samples). An option given to a
# row that does not use it is refused at the door, naming the option, the row and why.
ROW_OPTIONS = {
    "method": ("spp", "mode", "filter", "radius", "seed", "time_samples", "param", "frame", "resolution"),
    "points": ("spp", "mode", "filter", "radius", "seed", "time_samples", "frame", "resolution"),
    "adaptive": ("base", "criterion", "budget", "initial", "max_spp", "threshold", "seed", "filter", "frame",
                 "resolution"),
    "whitted": ("depth", "threshold", "frame", "resolution"),
}
WHY = {
    ("adaptive", "spp"): "adaptive decides each pixel's count; set --initial, --max-spp and --budget",
    ("adaptive", "mode"): "adaptive draws its positions from --base, refined where the criterion says",
    ("adaptive", "radius"): "adaptive's filter keeps its own radius",
    ("adaptive", "time_samples"): "adaptive renders one instant (--frame)",
    ("adaptive", "param"): "adaptive's base pattern takes its default parameters",
    ("whitted", "spp"): "Whitted's samples are pixel corners and centres, subdivided down to --depth",
    ("whitted", "mode"): "Whitted samples corners and centres, no pattern",
    ("whitted", "filter"): "Whitted averages its own subdivision (1/2 centre + 1/8 each corner), no filter",
    ("whitted", "radius"): "Whitted uses no reconstruction filter",
    ("whitted", "seed"): "Whitted is deterministic",
    ("whitted", "time_samples"): "Whitted renders one instant (--frame)",
    ("whitted", "param"): "Whitted has no pattern parameters",
    ("points", "param"): "a point file has no method parameters",
}
ONLY = {"base": "adaptive", "criterion": "adaptive", "budget": "adaptive", "initial": "adaptive",
        "max_spp": "adaptive", "depth": "whitted", "threshold": "adaptive and whitted"}


def row_kind(row: str) -> str:
    """"method", "points", "adaptive" or "whitted" of a --method value."""
    from ..samplers.decorrelation import is_points

    if row in REFINEMENT:
        return row
    if is_points(row):
        return "points"
    return "method"


def check_options(row: str, given: dict) -> None:
    """The door: every option given (not None) must be one the row uses; ValueError naming the first that is not."""
    kind = row_kind(row)
    allowed = ROW_OPTIONS[kind]
    for option, value in given.items():
        if value is None or option in allowed:
            continue
        why = WHY.get((kind, option)) or (f"only {ONLY[option]} uses it" if option in ONLY else "it does not apply")
        shown = "points:FILE" if kind == "points" else row
        raise ValueError(f"{option.replace('_', '-')}: --method {shown} does not use it ({why}); "
                         f"{shown} takes {', '.join('--' + o.replace('_', '-') for o in allowed)}")


def points_row(path: str) -> str:
    """points:FILE with FILE made absolute (a run folder's identity must not depend on the working directory)."""
    import os

    from ..samplers.decorrelation import POINTS

    return POINTS + os.path.abspath(path)



def check_domain(row: str, scene: str, domain: str | None) -> str | None:
    """--domain at the door: the disc is a lens's, so only a scene whose camera has a thin lens (defocus) takes
    --domain disc, and its lens positions are always in the disc (a lens scene implies it); adaptive and Whitted
    sample through a pinhole and take no lens scene. Returns the domain the run's lens uses (None: no lens)."""
    from ..render.render_job import scene_has_lens
    from ..scenes.scene_spec import load_scene

    if domain not in (None, "square", "disc"):
        raise ValueError(f"domain: one of square, disc, got {domain!r}")
    if not str(scene).endswith(".blend"):
        load_scene(scene)  # an unknown or bad scene file is named as such, not as a scene without a lens
    lens = scene_has_lens(scene)
    if domain == "disc" and not lens:
        raise ValueError(f"domain: scene {scene} has no lens (--domain disc puts a pattern's lens positions in the "
                         "disc; only a scene with a thin lens, such as defocus, has them)")
    if domain == "square" and lens:
        raise ValueError(f"domain: scene {scene} has a thin lens, whose positions lie in the disc; use --domain disc "
                         "or leave it out")
    if lens and row_kind(row) in REFINEMENT:
        raise ValueError(f"scene: {scene} has a thin lens, and --method {row} samples through a pinhole (no lens "
                         "positions); use a registry method or points:FILE")
    return "disc" if lens else None
