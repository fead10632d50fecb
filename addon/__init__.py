"""Sampling Lab: a Blender extension for studying anti-aliasing sampling patterns."""


def register():
    from .blender import registration

    registration.register()


def unregister():
    from .blender import registration

    registration.unregister()
