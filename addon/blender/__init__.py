"""The thin Blender layer: turns core results into Blender data and back."""
