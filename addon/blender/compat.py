"""Every difference between the supported Blender lines (4.5 LTS to 5.3) that the add-on papers over.

Each function names the difference it hides. Nothing here (or anywhere else) writes a Blender or
Python version into a path: bundled folders are found through ``bpy.utils`` and the running interpreter.

1. ``node_tree(id)``: in 4.5 a new material or world has no node tree until ``use_nodes = True``;
   5.0 deprecates ``use_nodes`` (a warning) and always has a tree.
2. ``set_multilayer_exr(settings, keep)``: 5.0 writes multilayer EXR through
   ``image_settings.media_type = 'MULTI_LAYER_IMAGE'``; 4.5 has no ``media_type`` and uses
   ``file_format = 'OPEN_EXR_MULTILAYER'``.
3. ``ensure_oslquery()``: the module build (``pip install bpy``) keeps oslquery in its bundled
   ``python/lib/python3.X/site-packages``, off ``sys.path``; a real Blender has it on ``sys.path``.
4. ``osl_texture_rows_bottom_up(...)``: OSL ``texture(name, s, t)`` in a camera shader has t = 0 at
   the file's top row and honours ``"interp", "closest"`` on 4.5, 5.0 and 5.1; on 5.2 and 5.3 t = 0
   is the bottom row and neighbouring texels are blended (measured: 28 % of the fence's samples
   read other pixels' positions, then up to 1e-4 px off where neighbouring texels hold unrelated
   points). The orientation is probed once per process; where rows are bottom-up the film camera
   flips t and reads each position from a 2x2 block of equal texels at the block's centre, where any
   blend of the four is the position itself. (A probe of the blending itself, 0.3 texel off a
   centre, reads a blend on every line, so it cannot tell the lines apart; the film camera only
   ever looks up texel centres, where 4.5-5.1 are exact: the twin tests.)
5. ``index_pass_names``: multilayer EXR channels of the object and material index passes are
   ``ViewLayer.Object Index.X`` / ``Material Index`` from 5.0 on and ``IndexOB`` / ``IndexMA`` in 4.5.
6. ``leave_process(code)``: the bpy 4.5 module can deadlock in its C exit handlers (a GlobalState
   destructor waiting on a condition variable) after renders through the sequencer's FFmpeg output;
   measured with gdb on classroom.py. Headless scripts that imported bpy leave with ``os._exit``
   after flushing, skipping exit handlers that have nothing left to write.
7. ``extension_cli()`` / ``extensions_site_packages()``: Blender's extension builder and the folder
   the installer unpacks wheels into, found through ``bpy.utils`` and ``sys.path``.
"""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

import bpy


def node_tree(idblock):
    """The node tree of a material or world, created where the line needs ``use_nodes`` for it (4.5)."""
    if getattr(idblock, "node_tree", None) is None:
        idblock.use_nodes = True
    return idblock.node_tree


def has_media_type(image_settings) -> bool:
    return "media_type" in image_settings.bl_rna.properties


def set_multilayer_exr(image_settings, keep) -> None:
    """Switch output to multilayer EXR; ``keep(owner, attr, value)`` sets and remembers for restore.

    The attributes that switching resets (file_format with media_type) are remembered first."""
    keep(image_settings, "file_format", image_settings.file_format)
    keep(image_settings, "color_mode", image_settings.color_mode)
    keep(image_settings, "color_depth", image_settings.color_depth)
    keep(image_settings, "exr_codec", image_settings.exr_codec)
    if has_media_type(image_settings):  # 5.0 and later
        keep(image_settings, "media_type", "MULTI_LAYER_IMAGE")
    else:  # 4.5
        keep(image_settings, "file_format", "OPEN_EXR_MULTILAYER")


# Difference 5: the index passes' names in a multilayer EXR, newest first.
INDEX_PASS_NAMES = {"object": ("Object Index", "IndexOB"), "material": ("Material Index", "IndexMA")}


def find_pass(planes: dict, names: tuple[str, ...]):
    """The plane ``<layer>.<name>.X`` of the first name present, else None."""
    for name in names:
        for key, value in planes.items():
            if key.endswith(f".{name}.X"):
                return value
    return None


def bundled_site_packages() -> list[Path]:
    """The module build's bundled site-packages folders for the running interpreter, where they exist."""
    base = Path(bpy.utils.resource_path("LOCAL")) / "python"
    ver = f"python{sys.version_info.major}.{sys.version_info.minor}"
    return [p for p in (base / "lib" / ver / "site-packages", base / "lib" / "site-packages") if p.is_dir()]


def ensure_oslquery() -> None:
    """Make ``import oslquery`` work (Cycles needs it to compile a custom camera's OSL source)."""
    try:
        import oslquery  # noqa: F401
        return
    except ImportError:
        pass
    for site in bundled_site_packages():
        if str(site) not in sys.path:
            sys.path.append(str(site))


def extension_cli() -> Path:
    """Blender's own extension builder/validator, shipped in the bpy module's scripts folder."""
    cli = Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
    if not cli.is_file():
        raise FileNotFoundError(f"Blender's extension CLI not found at {cli}")
    return cli


def extensions_site_packages() -> Path | None:
    """Where Blender's installer unpacked the extensions' bundled wheels (on sys.path once installed)."""
    local = os.path.realpath(os.path.join(bpy.utils.user_resource("EXTENSIONS"), ".local"))
    for entry in sys.path:
        if os.path.realpath(entry).startswith(local + os.sep) and entry.rstrip("/\\").endswith("site-packages"):
            return Path(entry)
    return None




_TEXTURE_PROBE_SHADER = """shader texture_probe(string tex = "",
    output point position = point(0, 0, 0), output vector direction = vector(0, 0, 1),
    output color throughput = color(1, 1, 1))
{
    point raster = camera_shader_raster_position();
    float t = raster[0] < 0.5 ? 0.125 : 0.875;  // left: the first row's centre; right: the last row's
    throughput = texture(tex, 0.5, t, "interp", "closest", "wrap", "clamp", "width", 0.0);  // as the film camera
}
"""
ROW_VALUES = (0.8, 0.4, 0.2, 0.1)  # the probe texture's rows, top-down


@functools.cache
def osl_texture_rows_bottom_up(render_still, write_texture) -> bool:
    """Difference 4: True where OSL ``texture(name, s, t)`` puts t = 0 at the file's bottom row (the
    texture path of 5.2 and later, which also blends neighbouring texels despite "closest").

    Probed once per process: a camera shader looks up a 4x4 float EXR whose rows are ROW_VALUES
    at the first and last rows' centres, seen against a white world (compared only: the
    throughput reaches the file through Cycles' colour handling, not as is). ``write_texture(path,
    rgba)`` writes the EXR (rows top-down); ``render_still(scene)`` renders the 4x4 probe scene."""
    import tempfile

    import numpy as np

    scene = bpy.data.scenes.new("sampling_lab_texture_probe")
    world = bpy.data.worlds.new("sampling_lab_texture_probe")
    text = bpy.data.texts.new("sampling_lab_texture_probe.osl")
    data = bpy.data.cameras.new("sampling_lab_texture_probe")
    obj = bpy.data.objects.new("sampling_lab_texture_probe", data)
    folder = Path(tempfile.mkdtemp(prefix="sampling_lab_probe_"))
    try:
        scene.render.engine = "CYCLES"
        scene.cycles.device, scene.cycles.samples, scene.cycles.shading_system = "CPU", 1, False
        scene.cycles.pixel_filter_type, scene.cycles.filter_width = "GAUSSIAN", 0.01  # no mixing of pixels
        scene.render.resolution_x = scene.render.resolution_y = 4
        scene.render.resolution_percentage = 100
        bg = node_tree(world).nodes.get("Background")
        bg.inputs["Color"].default_value, bg.inputs["Strength"].default_value = (1, 1, 1, 1), 1.0
        scene.world = world
        rgba = np.repeat(np.asarray(ROW_VALUES, np.float32)[:, None, None], 4, axis=1).repeat(4, axis=2)
        tex = folder / "probe.exr"
        write_texture(tex, rgba)
        ensure_oslquery()
        text.from_string(_TEXTURE_PROBE_SHADER)
        data.type, data.custom_mode = "CUSTOM", "INTERNAL"
        data.custom_shader = text
        import cycles.osl  # noqa: F401  (Blender's own Cycles add-on)

        if not cycles.osl.update_custom_camera_shader(data, lambda kind, msg: None):
            raise RuntimeError("film camera: the texture-orientation probe did not compile")
        data.cycles_custom["tex"] = str(tex)
        scene.collection.objects.link(obj)
        scene.camera = obj
        pixels = np.asarray(render_still(scene), dtype=np.float64)[..., 0]
        first, last = float(pixels[:, :2].mean()), float(pixels[:, 2:].mean())
        if not (first > 0 and last > 0 and max(first, last) > 2 * min(first, last)):
            raise RuntimeError(f"film camera: the texture probe read rows {first:.4f} and {last:.4f}, "
                               f"not the texture's first and last")
        # The film's values are the throughput after colour handling, so compare, never equate.
        return last > first
    finally:
        bpy.data.objects.remove(obj)
        bpy.data.cameras.remove(data)
        bpy.data.texts.remove(text)
        bpy.data.scenes.remove(scene)
        bpy.data.worlds.remove(world)
        for f in folder.glob("*"):
            f.unlink()
        folder.rmdir()


def leave_process(code: int) -> None:
    """Difference 6: end a headless script that imported bpy without running its exit handlers."""
    import logging

    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
