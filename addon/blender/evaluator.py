"""Cycles evaluator: renders a scene's image function at exactly the film positions we ask for.

Per-pixel positions go through the film camera (an OSL camera reading a texture of film
positions), many passes batched into one render as tiles of one large image. Shared offsets
go through a camera shift on the scene's own camera. Every render is 1 spp with the
GAUSSIAN 0.01 filter (exact to ~3e-5 px). Settings are restored on exit.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np

from ..core.render.exr_io import read_exr, read_exr_planes, write_positions_exr
from . import compat

SHADER_PATH = Path(__file__).with_name("film_camera.osl")
MAX_BATCH_PIXELS = 1 << 22  # 4 Mpx per batched render
MAX_SIDE = 16384
MIN_SIDE = 4  # smaller renders come out 4 px wide anyway


@functools.lru_cache(maxsize=1)
def _film_camera_source() -> str:
    return SHADER_PATH.read_text()


def scratch_dir() -> Path:
    base = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else tempfile.gettempdir()
    path = Path(tempfile.mkdtemp(prefix="sampling_lab_", dir=base))
    return path


@contextlib.contextmanager
def quiet_stdout():
    """Silence Blender's per-render log lines (written to file descriptor 1 by C code)."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


class _Settings:
    """Sets attributes and remembers the originals, restored in reverse order."""

    def __init__(self):
        self.saved = []

    def set(self, owner, attr, value):
        self.saved.append((owner, attr, getattr(owner, attr)))
        setattr(owner, attr, value)

    def restore(self):
        for owner, attr, value in reversed(self.saved):
            try:
                setattr(owner, attr, value)
            except (AttributeError, TypeError, ReferenceError):
                pass
        self.saved.clear()


def film_frame(scene, cam_obj, w: int, h: int) -> dict:
    """Film pixel (x right, y down from the top-left corner) -> camera-space point (z forward, y up).

    The scene's resolution must have the aspect of w x h (it may be an integer multiple)."""
    corners = [np.array(v, dtype=np.float64) for v in cam_obj.data.view_frame(scene=scene)]
    top_right, _bottom_right, bottom_left, top_left = corners
    for v in corners:
        v[2] = -v[2]  # Blender's camera looks down -z; Cycles' camera space looks down +z
    ortho = cam_obj.data.type == "ORTHO"
    if not ortho:
        scale = 1.0 / top_left[2]  # put the frame on the z = 1 plane
        top_right, bottom_left, top_left = top_right * scale, bottom_left * scale, top_left * scale
    return {"orthographic": ortho, "origin": top_left, "step_x": (top_right - top_left) / w,
            "step_y": (bottom_left - top_left) / h}


def effective_resolution(scene) -> tuple[int, int]:
    """The image size in pixels; scene files below Blender's 4 px minimum keep theirs in a property."""
    if "sampling_lab_resolution" in scene:
        return tuple(int(v) for v in scene["sampling_lab_resolution"])
    r = scene.render
    return (max(1, r.resolution_x * r.resolution_percentage // 100),
            max(1, r.resolution_y * r.resolution_percentage // 100))


def _render_probe(scene) -> np.ndarray:
    """Render a small probe scene (compat.osl_texture_rows_bottom_up) and read its pixels."""
    img = scene.render.image_settings
    img.file_format, img.color_depth, img.exr_codec = "OPEN_EXR", "32", "NONE"
    folder = scratch_dir()
    path = folder / "probe.exr"
    scene.render.filepath = str(path)
    try:
        with quiet_stdout(), bpy.context.temp_override(scene=scene):
            bpy.ops.render.render(write_still=True)
        return read_exr(path)[0]
    finally:
        path.unlink(missing_ok=True)
        folder.rmdir()


class CyclesEvaluator:
    """Use as a context manager around renders of one scene; the scene is restored afterwards."""

    kind = "cycles"
    capabilities = frozenset({"passes", "points", "ids", "native", "in_camera", "lens"})  # contracts.CAPABILITIES

    def __init__(self, scene=None, *, threads: int = 0):
        self.scene = scene or bpy.context.scene
        if self.scene.camera is None:
            raise ValueError("scene: has no camera; add one or pick a scene with a camera")
        if self.scene.camera.data.type not in ("PERSP", "ORTHO"):
            raise ValueError("camera: type must be perspective or orthographic, "
                             f"got {self.scene.camera.data.type}")
        self.width, self.height = effective_resolution(self.scene)
        self.threads = threads
        self.settings = _Settings()
        self.scratch = None
        self.counter = 0
        self.timing = {"cycles": 0.0, "read": 0.0, "write_positions": 0.0}
        self._cameras = {}
        self._sources = {}
        self._pattern_source = (None, "", None)
        self._native_spp: int | None = None  # the sample count of the last native render (persistent data)
        # A thin lens (aperture radius, focus distance), as the scene builder stores a lens scene's (defocus)
        self.thin_lens = tuple(float(v) for v in self.scene.get("sampling_lab_lens", ()))

    # -- set-up --------------------------------------------------------------------------
    def __enter__(self):
        s, sc = self.settings, self.scene
        self.scratch = scratch_dir()
        for layer in sc.view_layers:
            layer.update()  # matrices of freshly built objects are evaluated only now
        scale = math.ceil(MIN_SIDE / min(self.width, self.height)) if self.tiny else 1
        s.set(sc.render, "resolution_percentage", 100)
        s.set(sc.render, "resolution_x", self.width * scale)  # same aspect, at least 4 px a side
        s.set(sc.render, "resolution_y", self.height * scale)
        self.frame = film_frame(sc, sc.camera, self.width, self.height)
        self._source_camera = sc.camera
        s.set(sc, "camera", sc.camera)  # restored after the film cameras took its place
        cy, r = sc.cycles, sc.render
        s.set(r, "engine", "CYCLES")
        for attr, value in (("device", "CPU"), ("samples", 1), ("use_denoising", False),
                            ("use_adaptive_sampling", False), ("pixel_filter_type", "GAUSSIAN"),
                            ("filter_width", 0.01), ("seed", 0), ("use_animated_seed", False),
                            ("shading_system", False)):
            s.set(cy, attr, value)
        s.set(r, "use_persistent_data", True)
        s.set(r, "film_transparent", False)
        s.set(r, "use_compositing", False)
        s.set(r, "use_sequencer", False)
        s.set(r, "threads_mode", "FIXED" if self.threads else "AUTO")
        if self.threads:
            s.set(r, "threads", self.threads)
        img = r.image_settings
        s.set(img, "file_format", "OPEN_EXR")
        s.set(img, "color_depth", "32")
        s.set(img, "exr_codec", "NONE")
        s.set(img, "color_mode", "RGB")  # alpha is always 1 here: a quarter less to write and read
        s.set(r, "filepath", str(self.scratch / "pass.exr"))
        return self

    def __exit__(self, *exc):
        self.settings.restore()
        for cam_obj, cam_data, text in self._cameras.values():
            bpy.data.objects.remove(cam_obj)
            bpy.data.cameras.remove(cam_data)
            bpy.data.texts.remove(text)
        self._cameras.clear()
        if self.scratch is not None:
            for f in self.scratch.glob("*"):
                f.unlink(missing_ok=True)
            self.scratch.rmdir()
        return False

    def _render(self, frame=None, subframe: float = 0.0, with_ids: bool = False):
        """Render one still to the scratch EXR and read it back: (H, W, 3) values, or with ids a
        multilayer EXR giving (values, (H, W, 3) object index, material index, cell signature)."""
        sc = self.scene
        if frame is not None:
            sc.frame_set(int(frame), subframe=float(subframe))
        passes = _Settings()
        if with_ids:
            layer = sc.view_layers[0]
            passes.set(layer, "use_pass_object_index", True)
            passes.set(layer, "use_pass_material_index", True)
            compat.set_multilayer_exr(sc.render.image_settings, passes.set)
        self.counter += 1
        path = self.scratch / f"pass_{self.counter}.exr"
        sc.render.filepath = str(path)
        try:
            t = time.perf_counter()
            # render(scene=...) would copy the context scene's frame onto ours: make ours the context.
            with quiet_stdout(), bpy.context.temp_override(scene=sc):
                bpy.ops.render.render(write_still=True)
            self.timing["cycles"] += time.perf_counter() - t
        finally:
            passes.restore()
        t = time.perf_counter()
        if with_ids:
            planes = read_exr_planes(path)
            pixels = next(v for k, v in planes.items() if k.endswith("Combined"))[..., :3]
            shape = pixels.shape[:2]
            names = (compat.INDEX_PASS_NAMES["object"], compat.INDEX_PASS_NAMES["material"],
                     ("sampling_lab_signature",))
            found = [compat.find_pass(planes, n) for n in names]
            ids = np.stack([np.zeros(shape) if v is None else v for v in found], axis=-1)
        else:
            pixels, _ = read_exr(path)
        path.unlink(missing_ok=True)
        self.timing["read"] += time.perf_counter() - t
        return (pixels, ids) if with_ids else pixels

    # -- custom cameras ------------------------------------------------------------------
    def _custom_camera(self, slot: str, source: str, params: dict):
        """The camera object of a slot ("positions" or "pattern") running the OSL source; it is
        compiled again only when the source changes, so one object per slot ever exists."""
        cam = self._cameras.get(slot)
        if cam is None:
            compat.ensure_oslquery()  # before custom_shader: assigning it runs Cycles' OSL update
            text = bpy.data.texts.new("sampling_lab_camera.osl")
            text.from_string(source)  # assigning an empty text makes Cycles print "No shader function defined"
            data = bpy.data.cameras.new("SamplingLabFilmCamera")
            data.type = "CUSTOM"
            data.custom_mode = "INTERNAL"
            data.custom_shader = text
            data.clip_start, data.clip_end = self._source_camera.data.clip_start, self._source_camera.data.clip_end
            data.shift_x = data.shift_y = 0.0  # the raster position must span exactly 0..1
            obj = bpy.data.objects.new("SamplingLabFilmCamera", data)
            self.scene.collection.objects.link(obj)
            cam = self._cameras[slot] = (obj, data, text)
            self._sources[slot] = None
        if self._sources[slot] != source:
            self._compile(cam, source)
            self._sources[slot] = source
        obj, data, _ = cam
        for name, value in params.items():
            data.cycles_custom[name] = value
        data.update_tag()
        self.scene.view_layers[0].update()
        if obj.matrix_world != self._source_camera.matrix_world:
            obj.matrix_world = self._source_camera.matrix_world.copy()
        if self.scene.camera != obj:
            self.scene.camera = obj
        return cam

    def _compile(self, cam, source: str) -> None:
        compat.ensure_oslquery()
        import cycles.osl  # noqa: F401  (Blender's own Cycles add-on module)

        _, data, text = cam
        text.from_string(source)
        messages = []
        ok = cycles.osl.update_custom_camera_shader(data, lambda kind, msg: messages.append(msg))
        if not ok:
            raise RuntimeError(f"film camera: OSL compilation failed: {messages}")
        props = data.cycles_custom
        props["orthographic"] = int(self.frame["orthographic"])
        for name in ("origin", "step_x", "step_y"):
            for axis, value in zip("xyz", self.frame[name]):
                props[f"{name}_{axis}"] = float(value)

    def _render_at(self, width: int, height: int, frame, subframe) -> np.ndarray:
        r = self.scene.render
        saved = (r.resolution_x, r.resolution_y)
        r.resolution_x, r.resolution_y = width, height
        try:
            return self._render(frame, subframe)
        finally:
            r.resolution_x, r.resolution_y = saved

    def _use_scene_camera(self):
        if self.scene.camera != self._source_camera:  # assigning at all costs Cycles a full re-sync
            self.scene.camera = self._source_camera

    # -- public API ----------------------------------------------------------------------
    def _lens(self, lens) -> dict:
        """The cameras' lens parameters for one pass's lens position (None: the pinhole)."""
        from .pattern_camera import lens_parameters

        if lens is not None and len(self.thin_lens) != 2:
            raise ValueError("scene: lens positions were given, but this scene's camera has no thin lens "
                             "(sampling_lab_lens)")
        return lens_parameters(lens, *self.thin_lens)

    def render_points(self, pixel_xy: np.ndarray, offsets: np.ndarray, frame=None, subframe=0.0,
                      layout: tuple[int, int] | None = None, with_ids: bool = False, lens=None):
        """Values at film positions pixel + offset: pixel_xy (N, 2) ints (col, row), offsets (N, 2).

        with_ids also returns (N, 3): object and material pass indices of what each sample hit, and
        the texture-cell signature (AOV) where the material writes one (else 0).

        Renders ceil(N / side) rows of a compact strip; cost grows with N. layout=(w, h) fixes
        the strip so that a batch of whole frames maps tile by tile (see render_passes).
        """
        n = len(pixel_xy)
        if layout is None:  # Blender renders at least 4 x 4 pixels
            side = min(MAX_SIDE, max(MIN_SIDE, int(math.ceil(math.sqrt(n)))))
            layout = (side, max(MIN_SIDE, int(math.ceil(n / side))))
        w, h = layout
        if w * h < n:
            raise ValueError("layout: too small for the points")
        from .pattern_camera import quantized_offsets

        tex = np.zeros((h * w, 4), dtype=np.float32)
        tex[:n, 0:2] = pixel_xy
        tex[:n, 2:4] = quantized_offsets(offsets)
        t = time.perf_counter()
        self.counter += 1
        tex_path = self.scratch / f"positions_{self.counter}.exr"  # unique path: the texture cache is sticky
        flip = compat.osl_texture_rows_bottom_up(_render_probe, write_positions_exr)
        block = 2 if flip else 1  # 2x2 equal texels a position where lookups blend (compat difference 4)
        image = tex.reshape(h, w, 4)
        if block > 1:
            image = image.repeat(block, axis=0).repeat(block, axis=1)
        write_positions_exr(tex_path, image)
        self.timing["write_positions"] += time.perf_counter() - t
        self._custom_camera("positions", _film_camera_source(), {"positions": str(tex_path), "flip_v": int(flip),
                                                                 "texture_width": w, "texture_height": h,
                                                                 **self._lens(lens)})
        r = self.scene.render
        saved = (r.resolution_x, r.resolution_y)
        r.resolution_x, r.resolution_y = w, h
        try:
            if with_ids:
                pixels, ids = self._render(frame, subframe, with_ids=True)
                return pixels.reshape(h * w, -1)[:n], ids.reshape(h * w, 3)[:n]
            pixels = self._render(frame, subframe)
        finally:
            r.resolution_x, r.resolution_y = saved
            tex_path.unlink(missing_ok=True)
        return pixels.reshape(h * w, -1)[:n]

    def passes_per_batch(self) -> int:
        return max(1, min(MAX_BATCH_PIXELS // (self.width * self.height), (MAX_SIDE // self.width)
                          * (MAX_SIDE // self.height)))

    def tile_grid(self, b: int) -> tuple[int, int]:
        """Tile grid for b passes; at least 4 x 4 pixels (Blender's smallest render), extra tiles empty."""
        h, w = self.height, self.width
        tiles_x = max(1, min(b, MAX_SIDE // w, int(math.ceil(math.sqrt(b * h / w)))), math.ceil(MIN_SIDE / w))
        return tiles_x, max(int(math.ceil(b / tiles_x)), math.ceil(MIN_SIDE / h))

    @property
    def tiny(self) -> bool:
        """Below 4 px a side Blender renders 4 px anyway: the scene camera cannot be used directly."""
        return self.width < MIN_SIDE or self.height < MIN_SIDE

    def _untile(self, values: np.ndarray, b: int, tiles_x: int, tiles_y: int) -> np.ndarray:
        """(tiles_y*H, tiles_x*W, C) -> (b, H, W, C), tile k at row k // tiles_x, column k % tiles_x."""
        h, w = self.height, self.width
        tiles = values.reshape(tiles_y, h, tiles_x, w, -1).transpose(0, 2, 1, 3, 4).reshape(tiles_y * tiles_x, h, w, -1)
        return tiles[:b]

    def render_pattern(self, pattern, start: int, stop: int, frame=None, subframe=0.0, lens=None) -> np.ndarray:
        """Passes start..stop-1 of a PixelPattern (shared/shift/rotate_shift) in one render whose
        camera computes every position itself: values (stop - start, H, W, 3)."""
        from ..core.samplers.decorrelation import seed_key
        from .pattern_camera import pattern_camera_source

        if pattern.camera is None:  # decorrelation.camera_route: the one rule of what the camera computes
            return self.render_passes(pattern.passes(start, stop), frame, subframe, lens)
        b = stop - start
        tiles_x, tiles_y = self.tile_grid(b)
        if self._pattern_source[0] is not pattern:  # generate the source (and a kernel's seeds) once per run
            self._pattern_source = (pattern, pattern_camera_source(pattern.table, pattern.mode, pattern.kernel),
                                    self._seed_texture(pattern))
        source, seeds = self._pattern_source[1:]
        key_int = seed_key(pattern.seed)
        params = {"render_width": tiles_x * self.width, "render_height": tiles_y * self.height,
                  "base_width": self.width, "base_height": self.height, "tiles_x": tiles_x, "first_pass": start,
                  "pass_count": b, "seed_key": key_int - (1 << 32) if key_int >= 1 << 31 else key_int,
                  **self._lens(lens)}
        if seeds is not None:
            params.update(seeds=str(seeds[0]), flip_v=int(seeds[1]),
                          shuffle=int(bool(pattern.kernel_params.get("shuffle", True))))
        self._custom_camera("pattern", source, params)
        pixels = self._render_at(tiles_x * self.width, tiles_y * self.height, frame, subframe)
        return self._untile(pixels, b, tiles_x, tiles_y)

    def _seed_texture(self, pattern):
        """A kernel pattern's per-pixel seeds as an EXR (16-bit halves in R and G, rows top-down, a 2 x 2 block
        a pixel where lookups blend), written once per run: (path, flip) or None without a kernel."""
        if pattern.kernel is None:
            return None
        flip = compat.osl_texture_rows_bottom_up(_render_probe, write_positions_exr)
        seeds = pattern.pixel_seeds
        image = np.zeros(seeds.shape + (4,), dtype=np.float32)
        image[..., 0], image[..., 1], image[..., 3] = seeds & 0xFFFF, seeds >> 16, 1.0
        if flip:
            image = image.repeat(2, axis=0).repeat(2, axis=1)
        self.counter += 1
        path = self.scratch / f"seeds_{self.counter}.exr"  # unique path: the texture cache is sticky
        write_positions_exr(path, image)
        return path, flip

    def render_passes(self, offsets: np.ndarray, frame=None, subframe=0.0, lens=None) -> np.ndarray:
        """offsets (B, H, W, 2) per-pixel positions (x right, y down) -> values (B, H, W, 3): the B passes as
        tiles of one render through the passes camera, whose texture holds only the offsets, two a texel."""
        from .pattern_camera import passes_camera_source, quantized_offsets

        b, h, w = offsets.shape[:3]
        tiles_x, tiles_y = self.tile_grid(b)
        slots = tiles_x * tiles_y
        grid_off = np.full((slots, h, w, 2), 0.5, dtype=np.float32)
        grid_off[:b] = offsets
        width, height = tiles_x * w, tiles_y * h
        rows = grid_off.reshape(tiles_y, tiles_x, h, w, 2).transpose(0, 2, 1, 3, 4).reshape(height, width, 2)
        t = time.perf_counter()
        texels_x = (width + 1) // 2
        flip = compat.osl_texture_rows_bottom_up(_render_probe, write_positions_exr)
        block = 2 if flip else 1  # 2x2 equal texels a texel where lookups blend (compat difference 4)
        tex = np.zeros((height, texels_x * 2, 2), dtype=np.float32)
        tex[:, :width] = quantized_offsets(rows)
        tex = tex.reshape(height, texels_x, 4)
        if block > 1:
            tex = tex.repeat(block, axis=0).repeat(block, axis=1)
        self.counter += 1
        tex_path = self.scratch / f"passes_{self.counter}.exr"  # unique path: the texture cache is sticky
        write_positions_exr(tex_path, tex)
        self.timing["write_positions"] += time.perf_counter() - t
        self._custom_camera("passes", passes_camera_source(), {
            "positions": str(tex_path), "flip_v": int(flip), "render_width": width,
            "render_height": height, "base_width": w, "base_height": h, **self._lens(lens)})
        try:
            values = self._render_at(width, height, frame, subframe)
        finally:
            tex_path.unlink(missing_ok=True)
        return self._untile(values, b, tiles_x, tiles_y)


    def render_shared(self, offset, frame=None, subframe=0.0, lens=None) -> np.ndarray:
        """One pass with the same offset (x right, y down) in every pixel, via the camera shift (with a lens
        position: through the film camera, which takes the lens)."""
        if self.tiny or lens is not None:
            off = np.broadcast_to(np.asarray(offset, dtype=np.float64), (1, self.height, self.width, 2))
            return self.render_passes(np.ascontiguousarray(off), frame, subframe, lens)[0]
        self._use_scene_camera()
        cam = self.scene.camera.data
        r = self.scene.render
        ax, ay = r.pixel_aspect_x, r.pixel_aspect_y
        fit = cam.sensor_fit
        if fit == "AUTO":
            extent = max(self.width * ax, self.height * ay)
        elif fit == "HORIZONTAL":
            extent = self.width * ax
        else:
            extent = self.height * ay
        base = (cam.shift_x, cam.shift_y)
        cam.shift_x = base[0] + (offset[0] - 0.5) * ax / extent
        cam.shift_y = base[1] - (offset[1] - 0.5) * ay / extent
        try:
            return self._render(frame, subframe)
        finally:
            cam.shift_x, cam.shift_y = base

    def sampling_pattern(self, pattern: str | None):
        """A context: scene.cycles.sampling_pattern = pattern (None: the scene's own) for renders inside it."""
        from .native_patterns import sampling_pattern

        return sampling_pattern(self.scene, pattern)

    def render_camera(self, source: str, width: int, height: int, params: dict | None = None) -> np.ndarray:
        """One width x height render through an OSL camera of our own (its origin_* / step_* parameters get
        the scene camera's frame, as the film cameras'): values (height, width, 3). Benchmarks time the
        camera call with it (scripts/bench_render.py --decompose)."""
        self._custom_camera("custom", source, params or {})
        return self._render_at(width, height, None, 0.0)

    def render_native(self, spp: int, filter_type: str = "BOX", filter_width: float = 1.0, seed: int = 0,
                      frame=None, pattern: str | None = None, size: tuple[int, int] | None = None,
                      camera: str | None = None) -> np.ndarray:
        """Cycles' own sampler at spp samples per pixel (the user's alternative, and the reference);
        pattern: scene.cycles.sampling_pattern for this render (None: the scene's own); size: (w, h)
        pixels of the same frame instead of the scene's (benchmarks: one pass as large as a batch);
        camera "identity": through an OSL camera that passes Cycles' film position through (the pinhole of
        the film cameras), so the render pays the route our own positions take and nothing else."""
        if pattern is not None:
            with self.sampling_pattern(pattern):
                return self.render_native(spp, filter_type, filter_width, seed, frame, size=size, camera=camera)
        if self.tiny:
            raise ValueError(f"resolution: Cycles' own renders need at least {MIN_SIDE}x{MIN_SIDE} pixels, "
                             f"got {self.width}x{self.height}")
        if camera == "identity":
            from .pattern_camera import pinhole_camera_source

            if self.thin_lens:
                raise ValueError("methods: cycles_identity renders through a pinhole OSL camera, and this scene's "
                                 "camera has a thin lens; use cycles_native or a registry method")

            w, h = size or (self.width, self.height)
            self._custom_camera("identity", pinhole_camera_source(), {"base_width": w, "base_height": h})
        elif camera is None:
            self._use_scene_camera()
        else:
            raise ValueError(f"camera: must be None or 'identity', got {camera!r}")
        if size is None and camera == "identity":
            size = (self.width, self.height)
        cy, r = self.scene.cycles, self.scene.render
        saved = (cy.samples, cy.pixel_filter_type, cy.filter_width, cy.seed)
        cy.samples, cy.pixel_filter_type, cy.filter_width, cy.seed = spp, filter_type, filter_width, seed
        # With persistent data Cycles keeps its blue-noise pattern (AUTOMATIC, BLUE_NOISE) sized for the largest
        # sample count rendered so far: a 16-spp render after a 256-spp one samples elsewhere. Where the count
        # changes, that render runs without persistent data (one re-sync), so a seed gives the same bits whatever
        # was rendered before (BLENDER_FACTS correction; test_study_statistics).
        fresh = self._native_spp != spp
        self._native_spp = spp
        if fresh:
            r.use_persistent_data = False
        try:
            return self._render(frame) if size is None else self._render_at(*size, frame, 0.0)
        finally:
            cy.samples, cy.pixel_filter_type, cy.filter_width, cy.seed = saved
            if fresh:
                r.use_persistent_data = True
