"""The house rules: what the core may import, matplotlib off the extension's path, mypy clean on the core,
and a method added to the registry alone reaching the UI, the scripts and the study."""

from __future__ import annotations

import ast
import importlib
import json
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import ADDON_MODULE, ROOT, RecordingLayout

import addon.core

ADDON = ROOT / "addon"


def _imports(path):
    """(module, level) of every import statement in a file, top level and inside functions."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from ((a.name, 0) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.module:
                yield node.module, node.level
            else:  # from . import x, y
                yield from ((a.name, node.level) for a in node.names)


def _core_imports(path, root=ROOT):
    """(absolute dotted name, level) of each import of a core module, relative ones resolved from its package."""
    package = path.relative_to(root).with_suffix("").parts[:-1]  # ('addon', 'core', 'samplers')
    for name, level in _imports(path):
        if level == 0:
            yield name, level
        else:
            base = package[:len(package) - level + 1]
            yield ".".join(base + ((name,) if name else ())), level


def _core_package(dotted):
    """The core package a dotted name lies in ('samplers' for addon.core.samplers.registry), or None."""
    parts = dotted.split(".")
    return parts[2] if parts[:2] == ["addon", "core"] and len(parts) > 2 else None


def _core_offenders(root=ROOT) -> list[str]:
    """Imports of the core under root/addon that break its rules: a third-party package not listed, anything of
    Blender or addon.blender, or a core package importing one after its own in addon.core.PACKAGES."""
    stdlib = set(sys.stdlib_module_names)
    order = {name: i for i, name in enumerate(addon.core.PACKAGES)}
    core = root / "addon" / "core"
    offenders = []
    for path in sorted(core.rglob("*.py")):
        own, where = path.parent.name, path.relative_to(core)
        if own not in order and path.parent != core:
            offenders.append(f"{where}: a folder not in addon.core.PACKAGES")
            continue
        extra = addon.core.SCRIPT_ONLY.get(path.stem, ())
        for name, level in _core_imports(path, root):
            top = name.split(".")[0]
            if top != "addon":
                if top not in stdlib and top not in addon.core.THIRD_PARTY and top not in extra:
                    offenders.append(f"{where}: import {name}")
                continue
            target = _core_package(name)
            if target is None and name != "addon.core":
                offenders.append(f"{where}: out of the core: {name}")
            elif target is not None and own in order and order.get(target, -1) > order[own]:
                offenders.append(f"{where}: {own} imports {target}, which comes after it")
    return offenders


def test_core_imports_only_what_its_init_allows():
    """Third-party packages as listed, nothing of Blender, and inside the core only the packages before one's own
    (the folder tree is the architecture: data flows one way); no module outside the packages."""
    assert _core_offenders() == []
    assert [p.name for p in (ADDON / "core").glob("*.py")] == ["__init__.py"], "a module outside the packages"


def test_the_order_check_can_fail(tmp_path):
    """On a copy of the core where samplers imports study and Blender, the check names both."""
    import shutil

    shutil.copytree(ADDON / "core", tmp_path / "addon" / "core")
    (tmp_path / "addon" / "core" / "samplers" / "bad.py").write_text(
        "import bpy\nfrom ..study import sweep\nfrom ...blender import board\n")
    assert _core_offenders(tmp_path) == ["samplers/bad.py: import bpy", "samplers/bad.py: samplers imports study, "
                                         "which comes after it", "samplers/bad.py: out of the core: addon.blender"]


def test_no_extension_module_imports_matplotlib_or_a_script_only_module():
    script_only = set(addon.core.SCRIPT_ONLY)
    offenders = []
    for path in sorted(ADDON.rglob("*.py")):
        if path.is_relative_to(ADDON / "core") and path.stem in script_only:
            continue
        for name, level in _imports(path):
            parts = name.split(".")
            if parts[0] == "matplotlib" or (level and parts[-1] in script_only):
                offenders.append(f"{path.relative_to(ROOT)}: {'.' * level}{name}")
    assert offenders == []


def test_study_records_are_read_by_attribute_outside_sweep():
    """A study record's fields are StudyRecord attributes: outside sweep.py (its as_json / from_json), nothing in
    addon/ or scripts/ reads one by key (r["time_total"], r.get("error_blueness")). The fields a comparison's run.json
    shares (spec, errors, identity) are left out of the check: those dicts are read by key."""
    from dataclasses import fields

    from addon.core.study.sweep import StudyPoint, StudyRecord

    shared = {f.name for f in fields(StudyPoint)} | {"key", "rmse", "delta_e_mean", "delta_e_p95", "max_error",
                                                     "scene_hash", "stream", "blender"}
    names = {f.name for f in fields(StudyRecord)} - shared
    offenders = []
    for path in sorted([*ADDON.rglob("*.py"), *(ROOT / "scripts").glob("*.py")]):
        for node in ast.walk(ast.parse(path.read_text())) if path.name != "sweep.py" else ():
            if isinstance(node, ast.Subscript):
                key = node.slice
            elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "get":
                key = node.args[0] if node.args else None
            else:
                continue
            if isinstance(key, ast.Constant) and key.value in names:
                offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}: {key.value!r}")
    assert offenders == []


@pytest.mark.blender
def test_extension_modules_and_study_outputs_work_without_matplotlib(tmp_path):
    """Every add-on module imports, and the study writes its tables, with matplotlib made unimportable."""
    code = f"""
import sys
sys.modules["matplotlib"] = None  # any import of it raises ImportError
sys.path.insert(0, {str(ROOT)!r})
import bpy, importlib, pkgutil, addon, addon.core
for info in pkgutil.walk_packages(addon.__path__, "addon."):
    if info.name.rsplit(".", 1)[-1] not in addon.core.SCRIPT_ONLY:
        importlib.import_module(info.name)
from addon.core.study.sweep import StudyPoint, StudyRecord, Timing, write_outputs
rows = [StudyRecord.of(StudyPoint("edge", "jitter", s, 0), Timing(0.0, 0.01 * s, 0.0, repeats=1), rmse=1.0 / s,
                       delta_e_mean=1.0, delta_e_p95=2.0, max_error=1.0, error_low_fraction=0.2,
                       error_low_fraction_white=0.2, error_blueness=1.0, setup_seconds=0.0, scene_hash="")
        for s in (1, 4, 16)]
write_outputs(rows, {str(tmp_path)!r}, 0.5)
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    assert (tmp_path / "summary.md").is_file() and not list(tmp_path.glob("*.png"))


def core_section() -> str:
    """The README's lines for addon/core, made from the tree: one line a package, its __init__'s docstring and its
    modules, in the order of addon.core.PACKAGES."""
    lines = []
    for name in addon.core.PACKAGES:
        doc = " ".join(importlib.import_module(f"addon.core.{name}").__doc__.split())
        modules = ", ".join(f"`{p.name}`" for p in sorted((ADDON / "core" / name).glob("*.py"))
                            if p.name != "__init__.py")
        lines.append(f"- **`{name}/`** {doc} Modules: {modules}.")
    return "\n".join(lines)


def test_readme_architecture_is_the_tree():
    """The core's lines are core_section() exactly (paste the assertion's text when the tree changes), and the
    blender lines name every module of addon/blender."""
    import re

    text = (ROOT / "README.md").read_text()
    section = text.split("## Architecture", 1)[1].split("\n## ", 1)[0]
    assert core_section() in section, "README's core lines are not the tree's; they should read:\n" + core_section()
    blender = section.split("**`addon/blender/`**", 1)[1]
    named = set(re.findall(r"`([a-z_]+\.(?:py|osl))`", blender))
    files = {p.name for p in (ADDON / "blender").iterdir() if p.suffix in (".py", ".osl") and p.name != "__init__.py"}
    assert files - named == set(), "modules the README's architecture section does not name"
    assert named - files == set(), "names in the README's architecture section with no file"


@pytest.mark.slow
def test_mypy_is_clean_on_the_core():
    """Checked against the default line's numpy 2 stubs; numpy 1.26 (Blender 4.5) types some calls differently."""
    pytest.importorskip("mypy")
    if int(np.__version__.split(".")[0]) < 2:
        pytest.skip(f"mypy runs against numpy 2's stubs; this line has numpy {np.__version__}")
    done = subprocess.run([sys.executable, "-m", "mypy", "addon/core"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]


# -- a toy method: one registry entry and its generator, nothing else --------------------------------------------
TOY_CALLS: list[tuple[int, int, dict]] = []


def _toy(n, dim, rng, spread=0.5, wrap=True, reach=None):
    TOY_CALLS.append((n, dim, {"spread": spread, "wrap": wrap, "reach": reach}))
    return 0.5 + spread * (rng.random((n, dim)) - 0.5)


def _toy_method(registry):
    return registry.Method(
        "toy", "Toy", "A test's method: uniform points in a centred box", _toy, progressive=True,
        params=(registry.Param("spread", float, 0.5, 0.0, 1.0, "box size as a fraction of the pixel"),
                registry.Param("reach", float, None, 0.01, 2.0, "unused (derived when not set)", optional=True),
                registry.Param("wrap", bool, True, description="unused flag")))


def _reenable():
    import addon_utils

    addon_utils.disable(ADDON_MODULE)
    addon_utils.enable(ADDON_MODULE)


@pytest.fixture
def toy_method(installed_addon):
    """The toy in both registries the tests see (the source tree's, which scripts use, and the installed
    extension's); the add-on is enabled again so that its registration reads METHODS anew."""
    registries = [importlib.import_module("addon.core.samplers.registry"),
                  importlib.import_module(f"{ADDON_MODULE}.core.samplers.registry")]
    for registry in registries:
        registry.METHODS["toy"] = _toy_method(registry)
    _reenable()
    TOY_CALLS.clear()
    try:
        yield
    finally:
        for registry in registries:
            registry.METHODS.pop("toy", None)
        _reenable()


def test_toy_method_reaches_ui_scripts_cli_and_study(toy_method, fresh_blender, tmp_path, capsys):
    bpy = fresh_blender
    s = bpy.context.scene.sampling_lab
    # UI: the enum, the generated parameter group, the panel's drawing, the operator.
    assert "toy" in s.bl_rna.properties["method"].enum_items.keys()
    s.method, s.count = "toy", 25
    group = s.params.toy
    spread = group.bl_rna.properties["spread"]
    assert (spread.default, spread.soft_min, spread.hard_min, spread.hard_max) == (0.5, 0.0, 0.0, 1.0)
    assert not group.use_reach and group.wrap
    panels = importlib.import_module(f"{ADDON_MODULE}.blender.panels")
    drawn: list = []
    panels.VIEW3D_PT_sampling_pattern.draw(SimpleNamespace(layout=RecordingLayout(drawn)), bpy.context)
    own = drawn[drawn.index("domain") + 1:drawn.index("project")]  # the method's parameters, then the display options
    assert own == ["spread", "use_reach", "reach", "wrap"]
    group.spread = 0.25
    assert bpy.ops.sampling.add_pattern() == {"FINISHED"}
    cloud = next(o for o in bpy.context.scene.objects if o.type == "POINTCLOUD")
    assert len(cloud.data.points) == 25
    properties = importlib.import_module(f"{ADDON_MODULE}.blender.properties")
    assert properties.method_params(s) == {"spread": 0.25, "wrap": True}  # reach unset: derived
    group.use_reach, group.reach = True, 2.0
    assert properties.method_params(s)["reach"] == 2.0  # float32 storage clamped back into range

    # scripts/patterns.py: --list and a point file.
    import patterns

    capsys.readouterr()
    patterns.main(SimpleNamespace(list=True))
    listed = {m["name"]: m for m in json.loads(capsys.readouterr().out)}
    assert [p["name"] for p in listed["toy"]["params"]] == ["spread", "reach", "wrap"]
    out = tmp_path / "toy.npy"
    patterns.main(SimpleNamespace(list=False, method="toy", n=16, dim=2, seed=0, param=["spread=0.5"], out=str(out)))
    assert np.load(out).shape == (16, 2)

    # scripts/render.py --method toy (twin evaluator): the run reaches the toy's generator.
    import render

    TOY_CALLS.clear()
    args = render.build_parser().parse_args(["--scene", "edge", "--method", "toy", "--spp", "4", "--param",
                                             "spread=0.75", "--evaluator", "twin", "--resolution", "8x6",
                                             "--out", str(tmp_path / "render"), "--quiet"])
    assert render.main(args) == 0
    assert (tmp_path / "render" / "image.exr").is_file()
    assert TOY_CALLS and TOY_CALLS[0][2]["spread"] == 0.75

    # The study: in its default method list and its plan, and a point runs.
    from addon.blender.study_point import run_point
    from addon.core.study.sweep import StudyPoint, default_methods, plan

    assert "toy" in default_methods()
    assert {p.method for p in plan(["edge"], default_methods(), [4], 1, "twin")} >= {"toy", "jitter"}
    record = run_point(StudyPoint("edge", "toy", 4, 0, resolution=(8, 6)))
    assert np.isfinite(record.rmse) and record.method == "toy"
