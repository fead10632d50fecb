"""One typed run request: what a run is, built by one constructor that runs the one door (request.py).

RunRequest.from_options(row, scene, evaluator=..., **options) is how render (the CLI and Render with Pattern),
compare (per row), the study (per point) and the classroom say what to run. It refuses, with a ValueError naming the
option and the row, an option the row does not use (request.check_options; Cycles' own sampler rows here), a value
out of range (RenderSpec / the refinement specs) and a row the evaluator cannot run (its capabilities); it fills
the row's defaults and decides the mode that runs (request.resolve_mode: the one mode rule). The request carries
its route and one identity(): what made the run (spec, scene content, stream, evaluator, Blender version), which
checkpoints, run.json, reuse by compare and study records are keyed by.

Row kinds (KINDS): a registry method (``method`` or ``method@mode``), ``points:FILE`` (its spp is its count, its
sha256 part of the identity), ``cycles_native[:PATTERN]``, ``cycles_identity[:PATTERN]``, ``adaptive``, ``whitted``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

from .request import CYCLES_ROWS, IDENTITY, NATIVE, REFINEMENT, check_options, parse_row, points_row, resolve_mode
from .request import route as row_route

KINDS = ("method", "points", NATIVE, IDENTITY, "adaptive", "whitted")
# Every option a request takes (the CLI's dest names; "param" is the method parameters, key=value).
OPTIONS = ("spp", "mode", "filter", "radius", "seed", "time_samples", "param", "base", "criterion", "budget",
           "initial", "max_spp", "depth", "threshold", "frame", "resolution", "domain")
DEFAULTS = {"spp": 16, "filter": "box", "seed": 0, "time_samples": 1, "base": "sobol", "criterion": "contrast",
            "budget": 0, "initial": 2, "max_spp": 64, "depth": 2}
REFINEMENT_OPTIONS = ("base", "criterion", "budget", "initial", "max_spp", "depth", "threshold")
CYCLES_OPTIONS = ("spp", "seed", "frame", "resolution")  # what Cycles' own sampler rows take
CYCLES_WHY = {"mode": "Cycles' own sampler draws its own pattern; cycles_native:PATTERN picks which",
              "filter": "Cycles' own sampler renders with its BOX filter of width 1",
              "radius": "Cycles' own sampler renders with its BOX filter of width 1",
              "time_samples": "Cycles' own sampler renders one instant (--frame)",
              "param": "Cycles' own sampler has no method parameters"}
PROBE = (1, 1)  # the resolution checked at the door where the scene's own is not known yet (a .blend)


def _capabilities(evaluator: str) -> frozenset[str] | None:
    """What an evaluator kind declares, where the core knows it (the twin); Cycles is checked by the Blender
    layer's factory (addon.blender.evaluators) when it is made."""
    if evaluator == "twin":
        from ..scenes.twins import TwinEvaluator

        return TwinEvaluator.capabilities
    return None


def _with_row(exc: ValueError, row: str) -> ValueError:
    """The error naming the row too (compare and the study have several)."""
    text = str(exc)
    shown = "points:FILE" if row.startswith("points:") else row
    return ValueError(text if (row in text or shown in text) else f"{text} (row {shown})")


def _frozen(d: dict | None) -> tuple:
    return tuple(sorted((d or {}).items()))


@dataclass(frozen=True)
class RunRequest:
    """One run: a row of one scene through one evaluator kind, every option the row uses set (defaults filled),
    none it does not use. Frozen and comparable: two paths that build the same request get equal objects."""

    row: str  # the row as it runs: a point file's path made absolute
    kind: str  # KINDS
    method: str  # the registry name, points:ABS, cycles_native / cycles_identity, adaptive or whitted
    scene: str
    evaluator: str = "cycles"
    spp: int | None = None  # None for adaptive and whitted (they decide the counts)
    mode: str | None = None  # the mode that RUNS (resolve_mode); "native" for Cycles' own sampler; None: refinement
    filter: str | None = None
    radius: float | None = None
    seed: int | None = None
    time_samples: int | None = None
    params: tuple = ()  # (key, value) pairs, sorted
    pattern: str | None = None  # cycles_native:PATTERN
    frame: int | None = None  # None: the scene's own frame
    resolution: tuple[int, int] | None = None  # None: the scene's own
    refinement: tuple = ()  # (option, value) pairs of adaptive / whitted, sorted
    points_sha256: str | None = None  # points:FILE: the file's content

    # -- the one constructor -------------------------------------------------------------------------------------
    @classmethod
    def from_options(cls, row: str, scene: str, *, evaluator: str = "cycles", **options: Any) -> RunRequest:
        """The request of a row of a scene; options are OPTIONS (None: not given). Runs the door: ValueError naming
        the option and the row for an option the row does not use, a bad value or a row the evaluator lacks."""
        unknown = sorted(set(options) - set(OPTIONS))
        if unknown:
            raise ValueError(f"{unknown[0]}: not an option of a run; allowed: {', '.join(OPTIONS)}")
        if evaluator not in ("cycles", "twin"):
            raise ValueError(f"evaluator: unknown {evaluator!r}; allowed: cycles, twin")
        if not isinstance(row, str) or not row:
            raise ValueError(f"method: a row is a method name, method@mode, points:FILE, {NATIVE}[:PATTERN], "
                             f"{IDENTITY}[:PATTERN], adaptive or whitted, got {row!r}")
        if row.startswith("points:"):
            row = points_row(row.partition(":")[2])
        given = {k: options.get(k) for k in OPTIONS}
        cls._check_domain(row, scene, evaluator, given.pop("domain"))
        if row.partition(":")[0] in CYCLES_ROWS:
            return cls._cycles_row(row, scene, evaluator, given)
        if row in REFINEMENT:
            check_options(row, {k: v for k, v in given.items() if k not in ("frame", "resolution")})
            return cls._refinement_row(row, scene, evaluator, given)
        check_options(row, {k: v for k, v in given.items() if k not in ("frame", "resolution")})
        try:
            base, at_mode, _ = parse_row(row)
        except ValueError as exc:
            raise _with_row(exc, row) from None
        return cls._pattern_row(row, base, at_mode, scene, evaluator, given)

    @staticmethod
    def _check_domain(row, scene, evaluator, domain) -> None:
        """--domain: the disc is a thin lens's (request.check_domain); a lens scene needs an evaluator with lenses."""
        from ..render.render_job import scene_has_lens

        if domain is None and not scene_has_lens(scene):  # nothing to check: no lens, none asked (a compare plan
            return  # before its scenes, a UI scene's own name, a .blend)
        if str(scene).endswith(".blend"):
            if domain is not None:
                raise ValueError("domain: a .blend scene's camera decides its own lens; leave --domain out")
            return
        from .request import check_domain

        if check_domain(row, scene, domain) == "disc":
            caps = _capabilities(evaluator)
            if caps is not None:
                from ..render.contracts import require

                require(evaluator, caps, {"lens"}, f"scene {scene} (a thin lens)")

    @classmethod
    def _cycles_row(cls, row, scene, evaluator, given):
        for option, value in given.items():
            if value is not None and option not in CYCLES_OPTIONS:
                why = CYCLES_WHY.get(option, "it does not apply")
                raise ValueError(f"{option.replace('_', '-')}: {row} does not use it ({why}); {row} takes "
                                 f"{', '.join('--' + o.replace('_', '-') for o in CYCLES_OPTIONS)}")
        base, _, pattern = parse_row(row)
        caps = _capabilities(evaluator)
        if caps is not None:
            from ..render.contracts import require

            require(evaluator, caps, {"native"}, f"the row {row}")
        spp = DEFAULTS["spp"] if given["spp"] is None else given["spp"]
        seed = DEFAULTS["seed"] if given["seed"] is None else given["seed"]
        req = cls(row=row, kind=base, method=base, scene=scene, evaluator=evaluator, spp=spp, mode="native",
                  filter="box", seed=seed, pattern=pattern, frame=given["frame"], resolution=given["resolution"])
        try:
            from ..render.render_job import MAX_SPP
            from ..samplers.registry import check_seed

            if isinstance(spp, bool) or not isinstance(spp, int) or not 1 <= spp <= MAX_SPP:
                raise ValueError(f"spp: must be an integer in [1, {MAX_SPP}], got {spp!r}")
            check_seed(seed)
            req._check_frame()
        except ValueError as exc:
            raise _with_row(exc, row) from None
        return req

    @classmethod
    def _refinement_row(cls, row, scene, evaluator, given):
        values = {k: (DEFAULTS.get(k) if given[k] is None else given[k]) for k in REFINEMENT_OPTIONS}
        if values["threshold"] is None:
            values["threshold"] = 0.1 if row == "whitted" else 1.0
        if row == "whitted":
            values = {k: values[k] for k in ("depth", "threshold")}
        adaptive = row == "adaptive"
        req = cls(row=row, kind=row, method=row, scene=scene, evaluator=evaluator,
                  filter=(given["filter"] or DEFAULTS["filter"]) if adaptive else None,
                  seed=(DEFAULTS["seed"] if given["seed"] is None else given["seed"]) if adaptive else None,
                  frame=given["frame"], resolution=given["resolution"], refinement=_frozen(values))
        req._check_frame()
        req.refinement_spec(*(req.resolution or PROBE))  # every option checked now (again at the scene's size)
        if adaptive:
            from ..refine.requests import parse_criteria

            criteria = parse_criteria(values["criterion"])
            caps = _capabilities(evaluator)
            if caps is not None and any(c in ("object_id", "material_id", "signature") for c in criteria):
                from ..render.contracts import require

                require(evaluator, caps, {"ids"}, f"--criterion {values['criterion']}")
        return req

    @classmethod
    def _pattern_row(cls, row, base, at_mode, scene, evaluator, given):
        from ..samplers.decorrelation import is_points

        points = is_points(base)
        values = {k: (DEFAULTS.get(k) if given[k] is None else given[k])
                  for k in ("spp", "filter", "radius", "seed", "time_samples")}
        params = dict(given["param"] or {})
        req = cls(row=row, kind="points" if points else "method", method=base, scene=scene, evaluator=evaluator,
                  spp=values["spp"], mode=None, filter=values["filter"], radius=values["radius"], seed=values["seed"],
                  time_samples=values["time_samples"], params=_frozen(params), frame=given["frame"],
                  resolution=given["resolution"])
        if at_mode and given["mode"] is not None and given["mode"] != at_mode:
            raise ValueError(f"mode: {row} renders in {at_mode}; --mode {given['mode']} would be ignored (give one)")
        try:
            mode = resolve_mode(base, at_mode or given["mode"])
            if points:
                from .request import point_count

                count = point_count(base)
                if given["spp"] is not None and given["spp"] != count:
                    raise ValueError(f"spp: {base} holds {count} points; spp is that count, got {given['spp']}")
                req = replace(req, spp=count)
            req._check_frame()
            spec = replace(req, mode=mode).render_spec(*(req.resolution or PROBE)).validate()
        except ValueError as exc:
            raise _with_row(exc, row) from None
        return replace(req, mode=mode, points_sha256=spec.points_sha256)

    def _check_frame(self) -> None:
        from ..render.render_job import MAX_FRAME

        f = self.frame
        if f is not None and (isinstance(f, bool) or not isinstance(f, int) or not -MAX_FRAME <= f <= MAX_FRAME):
            raise ValueError(f"frame: must be an integer in [{-MAX_FRAME}, {MAX_FRAME}], got {f!r}")

    # -- what it runs ------------------------------------------------------------------------------------------
    @property
    def route(self) -> str:
        """Where the positions reach the evaluator (request.route; adaptive and Whitted: their samples' film
        positions, through a positions texture in Cycles)."""
        if self.kind in REFINEMENT:
            return "twin" if self.evaluator != "cycles" else "positions texture"
        from ..render.render_job import scene_has_lens

        return row_route(self.method, self.mode or "shift", self.spp or 1, self.evaluator, dict(self.params) or None,
                         lens=scene_has_lens(self.scene))

    @property
    def options(self) -> dict[str, Any]:
        return dict(self.refinement)

    def resolved(self, width: int, height: int, frame: int) -> RunRequest:
        """The request at the resolution and frame the opened scene gives (what its identity records)."""
        return replace(self, resolution=(int(width), int(height)), frame=int(frame))

    def render_spec(self, width: int | None = None, height: int | None = None, frame: int | None = None):
        """The RenderSpec of a method or points:FILE row (render_job runs it)."""
        from ..render.render_job import RenderSpec

        if self.kind not in ("method", "points"):
            raise ValueError(f"method: {self.row} is not a pattern row; it has no RenderSpec")
        w, h = (width, height) if width is not None and height is not None else (self.resolution or PROBE)
        me: Any = self  # a pattern row has every render option set (from_options filled them)
        return RenderSpec(scene=self.scene, method=self.method, spp=me.spp, mode=self.mode or "shift",
                          filter=me.filter, radius=self.radius, seed=me.seed, width=w, height=h,
                          frame=frame if frame is not None else (self.frame if self.frame is not None else 1),
                          time_samples=me.time_samples, params=dict(self.params) or None,
                          points_sha256=self.points_sha256)

    def refinement_spec(self, width: int, height: int):
        """The AdaptiveSpec or WhittedSpec (refine.requests.refinement_spec), validated for width x height."""
        from ..refine.requests import refinement_spec

        o: dict[str, Any] = dict(self.options, seed=self.seed, filter=self.filter)
        if self.kind == "whitted":
            return refinement_spec("whitted", width, height, threshold=o["threshold"], depth=o["depth"])
        return refinement_spec("adaptive", width, height, threshold=o["threshold"], base=o["base"],
                               initial=o["initial"], max_spp=o["max_spp"], budget=o["budget"],
                               criterion=o["criterion"], seed=o["seed"], filter=o["filter"])

    def spec_fields(self) -> dict[str, Any]:
        """The identity's spec: what the run renders (its RenderSpec; a refinement's spec; a Cycles row's)."""
        w, h = self.resolution or PROBE
        frame = self.frame if self.frame is not None else 1
        if self.kind in ("method", "points"):
            return asdict(self.render_spec(w, h, frame))
        if self.kind in REFINEMENT:
            return dict(asdict(self.refinement_spec(w, h)), method=self.method, scene=self.scene, width=w, height=h,
                        frame=frame)
        return {"scene": self.scene, "method": self.row, "spp": self.spp, "seed": self.seed, "width": w, "height": h,
                "filter": "box", "mode": "native"}

    def identity(self) -> dict[str, Any]:
        """The run's identity, the one of every run (checkpoints, run.json, compare's reuse, study records): its
        spec, the scene file's content hash, the method's stream, the evaluator kind and Blender's version."""
        from ..render.render_job import identity_of

        return identity_of(self.spec_fields(), self.scene, self.method, self.evaluator)



def parse_resolution(text: str | None, name: str = "--resolution") -> tuple[int, int] | None:
    """'WxH' -> (W, H), each side in [1, MAX_SIDE]; None for None or empty (the scene's own)."""
    from ..render.render_job import MAX_SIDE

    if not text:
        return None
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"{name} expects WxH (e.g. 96x64), got {text!r}") from None
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise ValueError(f"{name}: each side must be in [1, {MAX_SIDE}], got {text}")
    return w, h


BLEND_MAGIC = (b"BLENDER", b"\x1f\x8b", b"\x28\xb5\x2f\xfd")  # plain, gzip, zstd


def check_scene(scene: str, evaluator: str):
    """A run's scene at the door: a .blend exists, is readable and starts like one (Cycles only), else a scene
    name or .toml read through the one schema (its SceneSpec returned; None for a .blend)."""

    if not scene.endswith(".blend"):
        from ..scenes.scene_spec import load_scene

        return load_scene(scene)
    if evaluator == "twin":
        raise ValueError("--evaluator twin needs a scene name, not a .blend")
    from ..common.options import in_file

    path = in_file(scene, (".blend",), "scene")
    with open(path, "rb") as f:
        head = f.read(8)
    if not head.startswith(BLEND_MAGIC):
        raise ValueError(f"scene: {path} is not a .blend file (it does not start with a Blender header)")
    return None
