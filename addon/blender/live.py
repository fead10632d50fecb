"""Live pattern objects: a point cloud whose own settings (obj.sampling_lab_pattern) regenerate its points,
its overlay and its spectrum in place whenever one of them changes, in the panel or from Python.

Methods that search (dart throwing, candidates, a searched generator) take far longer per point than the
constructions do; LIVE_LIMITS says, by registry property, up to how many points an edit regenerates at
once. Above it the edit is refused with a message in the object's status (the points stay as they
were) and Regenerate Pattern computes it on demand. Galleries are an empty whose count and seed drive
one live pattern object per method (add_gallery).
"""

from __future__ import annotations

import json

import bpy
import numpy as np

from ..core.samplers.registry import MAX_POINTS, METHODS, Method, generate, nearest_n
from .pointcloud import overlay_object, pattern_object, set_points
from .properties import copy_group, method_params
from .results import show_in_image_editor

LIVE_MEASURE_UP_TO = 512  # points: the four L2 discrepancies cost about 25 ms here (O(n^2 d)); beyond, Measure
SPECTRUM_K = 32  # the periodogram's k_max: (2K+1)^2 frequencies, about 35 ms at 4096 points


def _searches_an_integer(m: Method, params: dict) -> bool:
    """An optional integer parameter left unset is searched by the method (Korobov's generator a)."""
    return any(p.optional and p.kind is int and p.name not in params for p in m.params)


def _bounded(m: Method) -> bool:
    """The registry bounds its n because time grows faster than n (Method.max_n below MAX_POINTS)."""
    return m.max_n < MAX_POINTS


# (what in the registry marks a method as slow per point, the most points an edit regenerates live);
# times at those sizes measured on the lab's (shared, 2-core) CPU; scripts/bench_ui.py reports them:
LIVE_LIMITS = (
    # blue noise built one point at a time by a candidate search (best candidate, pmj02bn): ~0.17 s, 27 ms at 1024
    (lambda m, params: m.family == "blue-noise" and _bounded(m) and m.progressive, 1024),
    # blue noise optimised as a whole set (Lloyd, farthest-point optimisation): ~1-2 s at 256 points
    (lambda m, params: m.family == "blue-noise" and _bounded(m) and not m.progressive, 64),
    # blue noise by dart throwing (Poisson disk): 60 ms at 4096, 0.3 s at 16384
    (lambda m, params: m.family == "blue-noise", 8192),
    # a searched integer generator (Korobov's a): 51 ms at 2048, 0.24 s at 4096, ~n^2
    (_searches_an_integer, 2048),
)


def live_limit(m: Method, params: dict) -> int | None:
    """The most points an edit of method m regenerates at once (None: any count the registry allows)."""
    limits = [limit for slow, limit in LIVE_LIMITS if slow(m, params)]
    return min(limits) if limits else None


def pattern_points(g):
    """The points of a group holding the pattern settings (a scene's, an object's or Add's): (shown points,
    the points as generated, overlay boxes or None). ValueError naming the setting at fault."""
    from ..core.figures import overlays

    whole = generate(g.method, g.count, dim=g.dim, seed=g.seed, domain=g.domain, **method_params(g))
    pts = whole
    if g.project:
        pts = overlays.projection(whole, (int(g.projection[0]), int(g.projection[1])))
    boxes = None
    if g.overlay != "NONE":
        if pts.shape[1] != 2:
            raise ValueError(f"overlay: boxes are drawn over a 2-D set; this one is {pts.shape[1]}-D "
                             "(turn on Project to 2-D)")
        arg = "" if g.overlay == "STRATA" or g.overlay_a < 0 else str(g.overlay_a)
        boxes = overlays.parse_overlay(f"{g.overlay.lower()}:{arg}", len(pts))
    return pts, whole, boxes


def pattern_name(g) -> str:
    name = f"{g.method} {g.count}"
    if g.project:
        name += f" dims {int(g.projection[0])},{int(g.projection[1])}"
    return name


def refusal(g) -> str | None:
    """Why an edit of this group is not regenerated live (None: it is)."""
    limit = live_limit(METHODS[g.method], method_params(g))
    if limit is not None and g.count > limit:
        return (f"Points: {g.method} regenerates live up to {limit} points (it searches: slow per point); "
                f"{g.count} asked, points unchanged; press Regenerate Pattern to compute them")
    return None


def regenerate(obj, force: bool = False) -> bool:
    """Regenerate a live pattern object from its settings, in place. A refused edit (too many points for a slow
    method, a count the method does not allow, ...) leaves the points as they were and says why in
    obj.sampling_lab_pattern.status; returns whether the points were regenerated."""
    from .jobs import error_text

    g = obj.sampling_lab_pattern
    why = None if force else refusal(g)
    if why is None:
        try:
            pts, whole, boxes = pattern_points(g)
        except ValueError as exc:
            why = error_text(exc)
    if why is not None:
        g.status = why
        return False
    set_points(obj, pts)
    set_overlay(obj, pts, boxes)
    store_measures(obj, whole, LIVE_MEASURE_UP_TO)
    if g.status:
        g.status = ""
    if g.spectrum:
        schedule_spectrum(obj, pts)
    return True


def make_live(obj, source) -> None:
    """Give a pattern object the settings of source (Add's operator properties, a scene's settings) and make
    it live, without regenerating it once per copied setting."""
    g = obj.sampling_lab_pattern
    g.live = False
    copy_group(source, g)
    g.live = True


def add_pattern_object(source, scene, name: str | None = None):
    """A new live pattern object from the settings of source, in scene (ValueError: the setting at fault)."""
    pts, whole, boxes = pattern_points(source)
    obj = pattern_object(pts, name or pattern_name(source), scene=scene)
    make_live(obj, source)
    set_overlay(obj, pts, boxes)
    return obj, pts, whole, boxes


def set_overlay(obj, pts, boxes) -> None:
    """The pattern's overlay object (a child of the pattern, replaced with it), or none."""
    from ..core.figures import overlays

    g = obj.sampling_lab_pattern
    old = g.overlay_object
    if old is not None:  # the old boxes go with their mesh and material (nothing piles up edit after edit)
        mesh = old.data
        bpy.data.objects.remove(old)
        if mesh is not None and mesh.users == 0:
            materials = [m for m in mesh.materials if m is not None]
            bpy.data.meshes.remove(mesh)
            for mat in materials:
                if mat.users == 0:
                    bpy.data.materials.remove(mat)
        g.overlay_object = None
    if boxes is None:
        return
    hits = overlays.counts(pts, boxes)
    scene = obj.users_scene[0] if obj.users_scene else bpy.context.scene
    box_obj = overlay_object(boxes, hits, f"{obj.name} {g.overlay.lower()}", scene=scene)
    box_obj.parent = obj
    g.overlay_object = box_obj
    obj["sampling_lab_boxes"] = [int((hits == 1).sum()), len(hits)]


def store_measures(obj, whole: np.ndarray, up_to: int) -> bool:
    """The pattern's L2 discrepancies and the frontier measures (effective Nyquist and oscillation of its spectrum,
    its t-value, its diaphony: addon.core.measures.frontier) as obj["sampling_lab_measures"] (shown by the panel)
    when it has at most up_to points; otherwise none are kept (the panel offers Measure)."""
    from ..core.measures.analysis import l2_discrepancies

    if len(whole) > up_to:
        if "sampling_lab_measures" in obj:
            del obj["sampling_lab_measures"]
        return False
    from ..core.measures.frontier import frontier_measures

    g = getattr(obj, "sampling_lab_pattern", None)
    disc = g is not None and getattr(g, "domain", "square") == "disc" and whole.shape[1] >= 2
    if disc:  # a disc set is measured as analyze --domain disc does: the inverse concentric map's preimage
        from ..core.samplers.domain import inverse_concentric

        whole = inverse_concentric(whole)
    frontier = frontier_measures(whole)  # psa's effective Nyquist and oscillation (2-D), t (n = 2^m), diaphony
    extra = {k: frontier[k] for k in FRONTIER_SHOWN if isinstance(frontier.get(k), (int, float))}
    obj["sampling_lab_measures"] = json.dumps({"dim": int(whole.shape[1]), **l2_discrepancies(whole), **extra,
                                               **({"measured_on": "preimage in the square"} if disc else {})})
    return True


FRONTIER_SHOWN = ("effective_nyquist", "oscillation", "t_value", "diaphony")


_PENDING: dict[str, np.ndarray] = {}  # object name -> its newest points, waiting for the spectrum timer
SPECTRUM_DELAY_S = 0.05


def schedule_spectrum(obj, pts: np.ndarray) -> None:
    """The spectrum follows the points: at once headless (no timers run there), else on a short timer, so a
    dragged slider's edits move the points at once and the periodogram (tens of ms at 4096 points) is
    computed once for the newest of them."""
    if bpy.app.background:
        update_spectrum(obj, pts)
        return
    _PENDING[obj.name] = pts
    if not bpy.app.timers.is_registered(_flush_spectra):
        bpy.app.timers.register(_flush_spectra, first_interval=SPECTRUM_DELAY_S)


def _flush_spectra():
    while _PENDING:
        name, pts = _PENDING.popitem()
        obj = bpy.data.objects.get(name)
        g = getattr(obj, "sampling_lab_pattern", None) if obj is not None else None
        if g is not None and g.live and g.spectrum:
            update_spectrum(obj, pts)
    return None  # once


def spectrum_name(obj) -> str:
    return f"{obj.name} periodogram"


def update_spectrum(obj, pts: np.ndarray):
    """The pattern's periodogram (its first two shown dimensions) as the Image datablock '<object> periodogram',
    made or rewritten in place, and shown in an Image Editor where one is open."""
    from ..core.figures.raster import periodogram_image
    from ..core.measures.analysis import periodogram

    g = obj.sampling_lab_pattern
    if pts.shape[1] < 2:
        g.status = "Show Spectrum: the periodogram is of a 2-D set; this one is 1-D"
        return None
    rgb = periodogram_image(periodogram(np.ascontiguousarray(pts[:, :2]), SPECTRUM_K)["image"])
    h, w = rgb.shape[:2]
    name = spectrum_name(obj)
    image = bpy.data.images.get(name)
    if image is not None and tuple(image.size) != (w, h):
        bpy.data.images.remove(image)
        image = None
    if image is None:
        image = bpy.data.images.new(name, w, h, alpha=False)
        image.colorspace_settings.name = "sRGB"
    rgba = np.ones((h, w, 4), np.float32)
    rgba[..., :3] = rgb[::-1] / 255.0  # Blender's rows run bottom-up
    image.pixels.foreach_set(rgba.ravel())
    image.update()
    image["method"], image["count"], image["seed"] = g.method, int(g.count), int(g.seed)
    image["object"] = obj.name
    show_in_image_editor(image)
    return image


# --- galleries -------------------------------------------------------------------------------------------

GALLERY_SPACING = 1.3  # unit squares side by side


def gallery_methods(family: str) -> list[str]:
    """The methods of a family (ALL: every method) that draw in 2-D, in registry order."""
    return [name for name, m in METHODS.items() if (family == "ALL" or m.family == family) and m.min_dim <= 2]


def gallery_count(method: str, count: int) -> int:
    """The gallery's count as the method allows it (K^2, a Fibonacci number, ...: the nearest)."""
    return nearest_n(method, count, 2)


def label_text(g) -> str:
    return f"{METHODS[g.method].label}: {g.count}"


def add_gallery(family: str, count: int, seed: int, scene, columns: int | None = None):
    """An empty holding one live pattern object per method of family, side by side in rows, each labelled;
    the empty's sampling_lab_gallery (count, seed) drives them all. Returns the empty."""
    names = gallery_methods(family)
    if not names:
        raise ValueError(f"family: no method of family {family!r} draws in 2-D")
    columns = columns or max(1, int(np.ceil(np.sqrt(len(names)))))
    root = bpy.data.objects.new(f"Sampling Gallery {family.lower()}", None)
    scene.collection.objects.link(root)
    gallery = root.sampling_lab_gallery
    gallery.family, gallery.count, gallery.seed = family, count, seed
    for i, name in enumerate(names):
        obj = _gallery_member(name, count, seed, scene)
        obj.parent = root
        obj.location = ((i % columns) * GALLERY_SPACING, -(i // columns) * GALLERY_SPACING, 0.0)
        _label(obj, scene)
    gallery.live = True
    return root


def _gallery_member(name: str, count: int, seed: int, scene):
    n = gallery_count(name, count)
    limit = live_limit(METHODS[name], {})
    first = gallery_count(name, min(n, limit)) if limit is not None else n
    pts = generate(name, first, dim=2, seed=seed)  # the registry's default parameters
    obj = pattern_object(pts, f"gallery {name}", scene=scene)
    g = obj.sampling_lab_pattern
    g.method, g.count, g.dim, g.seed = name, first, 2, seed
    g.live = True
    if first != n:
        g.count = n  # refused live: the status says so
    return obj


def _label(obj, scene):
    curve = bpy.data.curves.new(f"{obj.name} label", "FONT")
    curve.body = label_text(obj.sampling_lab_pattern)
    curve.size = 0.07
    text = bpy.data.objects.new(f"{obj.name} label", curve)
    text.parent = obj
    text.location = (0.0, -0.1, 0.0)
    scene.collection.objects.link(text)


def gallery_changed(gallery, context) -> None:
    """The gallery's count or seed changed: every member follows (each regenerates itself), labels too."""
    root = gallery.id_data
    if not gallery.live:
        return
    for obj in root.children:
        g = getattr(obj, "sampling_lab_pattern", None)
        if g is None or not g.live:
            continue
        g.live = False  # one regeneration per member, not one per setting
        g.count, g.seed = gallery_count(g.method, gallery.count), gallery.seed
        g.live = True
        regenerate(obj)
        for text in (child for child in obj.children if child.type == "FONT"):  # its label, whatever its name
            text.data.body = label_text(g) + (" (refused: see status)" if g.status else "")
