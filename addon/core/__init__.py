"""The bpy-free core of Sampling Lab: numpy arrays and dataclasses in, numpy arrays and dataclasses out.

What the core may import (blender_tests/test_architecture.py checks every module against this):
- the standard library;
- numpy, which Blender ships;
- scipy, colour-science (`colour`), OpenEXR and Pillow (`PIL`), whose wheels the extension bundles;
- never Blender (bpy, mathutils, ...) and never addon.blender: the structure is one-way,
  scripts -> blender -> core;
- inside the core, packages by concern in one order (PACKAGES): a package imports only itself and the
  packages before it, so data flows samplers -> measures/scenes -> render -> figures -> refine -> runs -> study;
- matplotlib, which the extension does not bundle, only in the script-only modules below; no module
  of addon/ imports those (scripts do), so the installed extension never imports matplotlib.
"""

PACKAGES = ("common", "samplers", "measures", "scenes", "render", "figures", "refine", "runs", "study")
THIRD_PARTY = ("numpy", "scipy", "colour", "OpenEXR", "PIL")
SCRIPT_ONLY = {"study_plots": ("matplotlib",)}  # module -> the extra packages it alone may import
