"""Architecture: the core imports no Blender module."""

import ast

from conftest import ROOT

BLENDER_MODULES = {"bpy", "mathutils", "bmesh", "gpu", "blf", "addon_utils", "bpy_extras", "bl_math", "aud"}


def test_core_imports_no_blender_module():
    offenders = []
    for path in (ROOT / "addon" / "core").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else [])
            offenders += [f"{path.name}: {n}" for n in names if n.split(".")[0] in BLENDER_MODULES]
    assert offenders == []
