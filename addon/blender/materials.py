"""One emission-material helper for every object the add-on builds (scenes, board, point clouds)."""

from __future__ import annotations

import bpy

from .compat import node_tree


def emission_material(name: str, colour=None):
    """A new material with an emptied node tree, an Emission node wired to the output.

    Returns (material, node_tree, emission); ``colour`` (RGB) sets a flat emission colour."""
    mat = bpy.data.materials.new(name)
    nt = node_tree(mat)
    for node in list(nt.nodes):
        nt.nodes.remove(node)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    emission = nt.nodes.new("ShaderNodeEmission")
    nt.links.new(emission.outputs[0], out.inputs["Surface"])
    if colour is not None:
        emission.inputs["Color"].default_value = (*colour, 1.0)
    return mat, nt, emission
