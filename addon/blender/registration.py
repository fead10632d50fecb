"""The registrar: one ordered `classes` tuple, registered in order and unregistered in reverse.

properties.py holds the settings groups (each method's parameters generated from the registry),
operators.py the operators, panels.py the panels and the Add-menu entry. The tuple is assembled
when the add-on registers, so the parameter groups follow METHODS as it is then.
"""

from __future__ import annotations

import bpy

from . import operators, panels, properties

classes: tuple = ()


def register():
    global classes
    groups = properties.classes()
    # Add Sampling Pattern's own properties (F9): the pattern settings' one definition, without live updates
    operators.SAMPLING_OT_add_pattern.__annotations__.update(
        properties.pattern_annotations(method_params_type=properties.METHOD_PARAMS_TYPE))
    classes = (*groups, *operators.classes, *panels.classes)
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.sampling_lab = bpy.props.PointerProperty(type=properties.SamplingSettings)
    bpy.types.Object.sampling_lab_pattern = bpy.props.PointerProperty(type=properties.PatternSettings)
    bpy.types.Object.sampling_lab_gallery = bpy.props.PointerProperty(type=properties.GallerySettings)
    bpy.types.VIEW3D_MT_add.append(panels.add_menu)


def unregister():
    from .live import _flush_spectra

    if bpy.app.timers.is_registered(_flush_spectra):
        bpy.app.timers.unregister(_flush_spectra)
    bpy.types.VIEW3D_MT_add.remove(panels.add_menu)
    del bpy.types.Object.sampling_lab_gallery
    del bpy.types.Object.sampling_lab_pattern
    del bpy.types.Scene.sampling_lab
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
