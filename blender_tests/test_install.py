"""Install and render as a Blender user would, on any supported line, in a bare environment.

Runs with bpy and pytest only (``./scripts/test --blender LINE --install-only`` makes that
environment): OpenEXR, colour-science and scipy must come from the wheels the zip bundles, and
nothing may import a package the zip does not bundle (matplotlib). Uses only the standard library
and bpy here, so it also runs in the full environments as part of the whole suite.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from conftest import ADDON_MODULE, USER_RESOURCES

ROOT_PACKAGES = ("OpenEXR", "colour", "scipy")
# The same render made on Blender 5.3.0; every line must reproduce it (SAMPLING_LAB_WRITE_GOLDEN=1 rewrites it).
GOLDEN = Path(__file__).with_name("golden") / "install_checkerboard_jitter16_shift.npy"
GOLDEN_TOLERANCE = 1e-5  # float32 noise; measured across 4.5.15, 5.0.1, 5.1.2, 5.2.4, 5.3.0 (README)


def test_install_enable_pattern_render_read_back(installed_addon, tmp_path):
    import bpy  # noqa: I001
    import addon_utils

    bpy.ops.wm.read_homefile(use_empty=True)
    assert ADDON_MODULE in bpy.context.preferences.addons and addon_utils.check(ADDON_MODULE)[1]
    assert os.path.realpath(installed_addon.__file__).startswith(os.path.realpath(USER_RESOURCES))

    scene = bpy.context.scene
    scene.sampling_lab.method, scene.sampling_lab.count = "jitter", 64
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    cloud = next(o for o in scene.objects if o.type == "POINTCLOUD")
    assert len(cloud.data.points) == 64

    assert bpy.ops.sampling.add_alias_scene(scene_name="checkerboard") == {"FINISHED"}
    alias = next(sc for sc in bpy.data.scenes if sc.get("sampling_lab_scene") == "checkerboard")
    alias.render.resolution_x, alias.render.resolution_y = 32, 24
    s = alias.sampling_lab
    s.output_dir, s.method, s.spp, s.mode = str(tmp_path), "jitter", 16, "shift"  # per-pixel positions
    with bpy.context.temp_override(scene=alias):
        assert bpy.ops.sampling.render() == {"FINISHED"}
    exr = tmp_path / "render_jitter_16" / "image.exr"
    assert exr.is_file()

    import OpenEXR

    from addon.blender.compat import extensions_site_packages

    site = extensions_site_packages()
    assert site is not None
    for name in ROOT_PACKAGES:  # in a bare environment these can only be the bundled wheels
        origin = os.path.realpath(sys.modules[name].__file__) if name in sys.modules else ""
        if os.environ.get("SAMPLING_LAB_BARE") == "1":
            assert origin.startswith(os.path.realpath(site)), (name, origin, site)
    with OpenEXR.File(str(exr)) as f:
        rgb = next(iter(f.channels().values())).pixels.copy()
    assert rgb.shape[:2] == (24, 32)
    import numpy as np  # bpy's own dependency

    if os.environ.get("SAMPLING_LAB_WRITE_GOLDEN") == "1":
        GOLDEN.parent.mkdir(exist_ok=True)
        np.save(GOLDEN, rgb[..., :3])
    if os.environ.get("SAMPLING_LAB_DUMP_DIR"):
        import bpy as _bpy

        np.save(Path(os.environ["SAMPLING_LAB_DUMP_DIR"]) / f"install_{_bpy.app.version_string}.npy", rgb[..., :3])
    diff = np.abs(rgb[..., :3].astype(np.float64) - np.load(GOLDEN).astype(np.float64))
    assert diff.max() <= GOLDEN_TOLERANCE, (
        f"this line's render differs from 5.3.0's by {diff.max():.3g} (mean {diff.mean():.3g}) at "
        f"{int((diff > GOLDEN_TOLERANCE).sum())} values")
    light = float(rgb[..., 1].max())
    assert 0.5 < light <= 1.0 and float(rgb[..., 1].min()) < 0.2  # checker squares, both colours
    # colour-science puts a stand-in under this name when matplotlib is missing; a real import has a file
    real = isinstance(getattr(sys.modules.get("matplotlib"), "__file__", None), str)
    assert not real or os.environ.get("SAMPLING_LAB_BARE") != "1", "imported matplotlib, which the zip does not bundle"
