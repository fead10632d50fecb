"""Install: the manifest, the zip through Blender's validator and installer, bundled wheels, disable/enable."""

import subprocess
import sys
import sysconfig
import tomllib

from conftest import ADDON_MODULE, ROOT


def test_manifest_fields():
    m = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    assert m["id"] == "sampling_lab" and m["name"] == "Sampling Lab"
    assert m["blender_version_min"] == "4.5.0"  # measured: the suite passes on 4.5.15 (README)
    assert m["license"] == ["SPDX:GPL-3.0-or-later"]
    assert not m["tagline"].endswith((".", "!", "?"))
    assert m["permissions"]["files"] and "linux-x64" in m["platforms"] and m["wheels"]


def test_zip_passes_blenders_validator(extension_zip):
    import bpy  # noqa: F401  (before addon.blender)

    from addon.blender.compat import extension_cli

    cli = extension_cli()
    done = subprocess.run([sys.executable, str(cli), "validate", str(extension_zip)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    import zipfile

    names = zipfile.ZipFile(extension_zip).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names and "core/samplers/registry.py" in names
    assert "scenes/checkerboard.toml" in names
    assert not any("numpy" in n for n in names if n.startswith("wheels/"))


def test_installed_and_bundled_wheels_import(installed_addon):
    import bpy  # noqa: I001
    import addon_utils

    assert ADDON_MODULE in bpy.context.preferences.addons
    assert addon_utils.check(ADDON_MODULE)[1]
    code = "import OpenEXR, colour; print(OpenEXR.__file__); print(colour.__file__)"
    from addon.blender.compat import extensions_site_packages

    site = extensions_site_packages()
    assert site is not None, "the installer put no extensions site-packages on sys.path"
    assert (site / "OpenEXR").exists() or any(site.glob("OpenEXR*")), list(site.iterdir())
    assert (site / "colour").is_dir()
    done = subprocess.run([sys.executable, "-S", "-c", f"import sys; sys.path.insert(0, {str(site)!r}); "
                           f"import numpy; {code}"], capture_output=True, text=True,
                          env={"PYTHONPATH": sysconfig.get_paths()["platlib"]})
    assert done.returncode == 0, done.stderr
    assert str(site) in done.stdout


def test_disable_enable_twice_leaves_no_class(installed_addon):
    import bpy  # noqa: I001
    import addon_utils

    ours = ("SAMPLING_OT_", "VIEW3D_PT_sampling", "SamplingSettings")

    def registered():
        return sorted(n for n in dir(bpy.types) if n.startswith(ours))

    assert registered()
    for _ in range(2):
        addon_utils.disable(ADDON_MODULE)
        assert registered() == [] and not hasattr(bpy.types.Scene, "sampling_lab")
        addon_utils.enable(ADDON_MODULE)
        assert registered() and hasattr(bpy.types.Scene, "sampling_lab")
