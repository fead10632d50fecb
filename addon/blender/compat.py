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
4. ``camera_textures_agree(...)``: the film camera's ``texture()`` of the positions EXR reads the
   file on 4.5, 5.0 and 5.1 but reads 0, with no error, on 5.2 and 5.3 in the evaluator's set-up
   (measured; a bare probe scene on 5.3 did read it, so no version test can stand in). Each
   evaluator renders 16 probe points through both routes once and uses the texture route only
   where it agrees with the route that bakes the positions into the shader.
5. ``extension_cli()`` / ``extensions_site_packages()``: Blender's extension builder and the folder
   the installer unpacks wheels into, found through ``bpy.utils`` and ``sys.path``.
"""

from __future__ import annotations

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



def camera_textures_agree(texture_values, baked_values, tolerance: float = 1e-4) -> bool | None:
    """Difference 4: does the texture route give the values the baked route gives? None when the
    probe points all see the same value (a uniform scene cannot tell the routes apart)."""
    import numpy as np

    texture_values, baked_values = np.asarray(texture_values), np.asarray(baked_values)
    if np.ptp(baked_values, axis=0).max() <= tolerance:
        return None
    return bool(np.abs(texture_values - baked_values).max() <= tolerance)
