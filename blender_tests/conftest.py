"""Test harness: builds the extension zip, installs it with Blender's own installer into a
temporary user folder, and resets Blender's data between tests."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path
from types import SimpleNamespace

import pytest

try:  # the bare install-and-render environment has no hypothesis (and no property tests)
    from hypothesis import settings
except ImportError:
    settings = None
if settings is not None:
    # Property tests draw the same examples on every run and line (no example database, no run-to-run
    # randomness): a CI failure is reproducible here, and green means the same cases passed.
    settings.register_profile("sampling_lab", derandomize=True, database=None)
    settings.load_profile("sampling_lab")

ROOT = Path(__file__).resolve().parent.parent
USER_RESOURCES = Path(tempfile.mkdtemp(prefix="sampling_lab_user_"))
os.environ["BLENDER_USER_RESOURCES"] = str(USER_RESOURCES)  # read by bpy at import: set first
os.environ.setdefault("SAMPLING_LAB_CACHE", str(USER_RESOURCES / "cache"))
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

ADDON_MODULE = "bl_ext.user_default.sampling_lab"

# --- the fast tier (./scripts/test --fast, i.e. pytest --fast) ------------------------------------------------
# One rule, here: a test is in the fast tier unless it needs Blender or is slow. It needs Blender when it requests
# one of BLENDER_FIXTURES (directly or through another fixture) or carries @pytest.mark.blender (a test that starts
# Blender itself: bpy in this process, or a script that opens a .blend or renders with Cycles); it is slow when it
# carries @pytest.mark.slow (bpy-free but many seconds: whole studies, clusters, kill-and-resume runs). A whole file
# can say it once: pytestmark = pytest.mark.blender. Under --fast, bpy cannot be imported, here or in any process a
# test starts: a test that forgot its mark fails loudly (ImportError naming this rule) and never renders with
# Cycles in the fast tier. Without --fast (CI, ./scripts/test) every test runs, marked or not.
BLENDER_FIXTURES = frozenset({"installed_addon", "fresh_blender", "extension_zip"})
FAST_TIER_REFUSAL = ("fast tier (pytest --fast): this test imports bpy (Blender, Cycles); mark it "
                     "@pytest.mark.blender (see blender_tests/conftest.py) so that only the whole suite runs it")


def pytest_addoption(parser):
    parser.addoption("--fast", action="store_true",
                     help="the fast tier: only tests that need no Blender and are not slow (bpy-free core, CLI "
                          "refusals, small twin runs)")


class _NoBpy:
    """A meta path finder that refuses bpy (and Blender's own modules) in this process."""

    NAMES = ("bpy", "_bpy", "addon_utils", "cycles", "bl_ext")

    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in self.NAMES:
            raise ImportError(FAST_TIER_REFUSAL)
        return None


def pytest_configure(config):
    config.addinivalue_line("markers", "blender: needs Blender (bpy, a .blend or a Cycles render); not in --fast")
    config.addinivalue_line("markers", "slow: bpy-free but many seconds (studies, clusters, kill-and-resume); "
                                       "not in --fast")
    if not config.getoption("--fast"):
        return
    assert "bpy" not in sys.modules, "the fast tier must start before anything imports bpy"
    sys.meta_path.insert(0, _NoBpy())
    shadow = USER_RESOURCES / "no_bpy"  # first on PYTHONPATH: the same refusal in every script a test starts
    for name in ("bpy", "addon_utils"):
        (shadow / name).mkdir(parents=True, exist_ok=True)
        (shadow / name / "__init__.py").write_text(f"raise ImportError({FAST_TIER_REFUSAL!r})\n")
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(shadow), os.environ.get("PYTHONPATH")]))


def in_fast_tier(item) -> bool:
    """The one rule (see above)."""
    if not BLENDER_FIXTURES.isdisjoint(getattr(item, "fixturenames", ())):
        item.add_marker(pytest.mark.blender)
    return item.get_closest_marker("blender") is None and item.get_closest_marker("slow") is None


def pytest_collection_modifyitems(config, items):
    if not config.getoption("--fast"):
        for item in items:
            in_fast_tier(item)  # the marks, for -m "not blender" and the like
        return
    keep = [item for item in items if in_fast_tier(item)]
    kept = set(map(id, keep))
    dropped = [item for item in items if id(item) not in kept]
    if dropped:
        config.hook.pytest_deselected(items=dropped)
        items[:] = keep


@pytest.fixture(scope="session")
def extension_zip(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, str(ROOT / "scripts" / "build_extension.py"), "--out-dir", str(out)],
                   check=True, capture_output=True)
    (zip_path,) = out.glob("sampling_lab-*.zip")
    return zip_path


@pytest.fixture(scope="session")
def installed_addon(extension_zip):
    import bpy  # noqa: I001  (bpy first: it puts addon_utils on sys.path)
    import addon_utils

    result = bpy.ops.extensions.package_install_files(filepath=str(extension_zip), repo="user_default",
                                                      enable_on_install=True)
    assert result == {"FINISHED"}
    assert ADDON_MODULE in {mod.__name__ for mod in addon_utils.modules()}
    import importlib

    return importlib.import_module(ADDON_MODULE)


@pytest.fixture
def fresh_blender():
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    yield bpy
    bpy.ops.wm.read_homefile(use_empty=True)


@pytest.fixture(autouse=True)
def _no_inherited_ocio():
    """bpy 5.3 sets OCIO to its bundled config in this process's C environment (not in os.environ);
    a script started from a test inherits it and Blender then logs "Using config from OCIO" on its
    stdout, in front of the JSON the test reads. An OCIO the user set before the tests is kept."""
    if "OCIO" not in os.environ:
        os.unsetenv("OCIO")
    yield


class RecordingLayout:
    """Stands in for a panel's UILayout headless (nothing draws in background mode): records what is drawn,
    a property by its name, a label by its text."""

    def __init__(self, drawn):
        self.drawn, self.active = drawn, True

    def prop(self, data, name, **kwargs):
        self.drawn.append(name)

    def label(self, text="", **kwargs):
        self.drawn.append(text)

    def row(self, **kwargs):
        return self

    column = box = row

    def operator(self, idname, **kwargs):
        self.drawn.append(idname)
        return SimpleNamespace()
