"""Pattern -> point-cloud object: mesh of loose vertices converted to a PointCloud (5.0.1 has no resize)."""

from __future__ import annotations

import math

import bpy
import numpy as np

from .materials import emission_material


def _point_material():
    mat = bpy.data.materials.get("SamplingLab Points")
    if mat is not None:
        return mat
    mat, nt, emission = emission_material("SamplingLab Points")
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_type = "GEOMETRY"
    attr.attribute_name = "order"  # index / (N - 1): generation order in 0..1
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.1, 0.2, 1.0, 1.0)
    ramp.color_ramp.elements[1].color = (1.0, 0.3, 0.05, 1.0)
    nt.links.new(attr.outputs["Fac"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], emission.inputs["Color"])
    return mat


def update_pattern_object(obj, points: np.ndarray, size: float = 1.0, **attrs):
    """Replace the points of an existing pattern object in place (same object, same material).

    Same count: positions are rewritten; another count: the point-cloud data is rebuilt and
    swapped in (PointCloud has no resize in 5.0.1).
    """
    n, dim = points.shape
    cloud = obj.data
    if len(cloud.points) == n:
        co = np.zeros((n, 3), np.float32)
        co[:, : min(dim, 3)] = points[:, :3] * size
        cloud.attributes["position"].data.foreach_set("vector", co.ravel())
        cloud.update_tag()
        return obj
    scene = obj.users_scene[0] if obj.users_scene else bpy.context.scene
    fresh = pattern_object(points, "__sampling_lab_tmp", size=size, scene=scene, **attrs)
    old = cloud
    obj.data = fresh.data
    fresh_data_name = fresh.data.name
    bpy.data.objects.remove(fresh)
    bpy.data.pointclouds.remove(old)
    obj.data.name = fresh_data_name.replace("__sampling_lab_tmp", obj.name)
    return obj


def _radius(n: int, dim: int, size: float) -> float:
    return size * (min(0.03, 0.25 / math.sqrt(max(n, 1))) if dim == 2 else 0.2 / max(n, 1) ** (1 / 3))


def _set_attribute(cloud, name: str, kind: str, values: np.ndarray) -> None:
    attr = cloud.attributes.get(name) or cloud.attributes.new(name, kind, "POINT")
    attr.data.foreach_set("value", values)


def set_points(obj, points: np.ndarray, size: float = 1.0):
    """The points of a pattern object set in place: positions, index, order, radius (for the new count and
    dimension); level and stratum reset. Another count resizes the point cloud where Blender can (5.1 on),
    else rebuilds its data (update_pattern_object). Same object, same material."""
    n, dim = points.shape
    cloud = obj.data
    if len(cloud.points) != n:
        if not hasattr(cloud, "resize"):  # 4.5 and 5.0: no PointCloud.resize
            update_pattern_object(obj, points, size)
            cloud = obj.data
        else:
            cloud.resize(n)
    co = np.zeros((n, 3), np.float32)
    co[:, : min(dim, 3)] = points[:, :3] * size
    cloud.attributes["position"].data.foreach_set("vector", co.ravel())
    _set_attribute(cloud, "index", "INT", np.arange(n, dtype=np.int32))
    _set_attribute(cloud, "level", "INT", np.zeros(n, np.int32))
    _set_attribute(cloud, "stratum", "INT", np.zeros(n, np.int32))
    _set_attribute(cloud, "order", "FLOAT", np.arange(n, dtype=np.float32) / max(1, n - 1))
    _set_attribute(cloud, "radius", "FLOAT", np.full(n, _radius(n, dim, size), np.float32))
    cloud.update_tag()
    return obj


def pattern_object(points: np.ndarray, name: str = "Pattern", *, level=None, stratum=None, size: float = 1.0,
                   scene=None):
    """A point-cloud object with attributes index, order, level, stratum; points in a unit square/cube."""
    n, dim = points.shape
    co = np.zeros((n, 3))
    co[:, : min(dim, 3)] = points[:, :3] * size
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(n)
    mesh.vertices.foreach_set("co", co.astype(np.float32).ravel())
    attrs = {"index": np.arange(n, dtype=np.int32),
             "level": np.zeros(n, np.int32) if level is None else np.asarray(level, np.int32),
             "stratum": np.zeros(n, np.int32) if stratum is None else np.asarray(stratum, np.int32)}
    for key, values in attrs.items():
        mesh.attributes.new(key, "INT", "POINT").data.foreach_set("value", values)
    order = np.arange(n, dtype=np.float32) / max(1, n - 1)
    mesh.attributes.new("order", "FLOAT", "POINT").data.foreach_set("value", order)
    obj = bpy.data.objects.new(name, mesh)
    scene = scene or bpy.context.scene
    scene.collection.objects.link(obj)
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0], active_object=obj,
                                   selected_objects=[obj], selected_editable_objects=[obj], object=obj):
        bpy.ops.object.convert(target="POINTCLOUD")
    obj = bpy.data.objects[obj.name]
    radius = _radius(n, dim, size)
    cloud = obj.data
    attr = cloud.attributes.get("radius") or cloud.attributes.new("radius", "FLOAT", "POINT")
    attr.data.foreach_set("value", np.full(n, radius, np.float32))
    cloud.materials.append(_point_material())
    return obj


def overlay_object(boxes: np.ndarray, hits: np.ndarray, name: str = "Overlay", *, size: float = 1.0, scene=None):
    """The elementary intervals or strata drawn over a 2-D point cloud: one quad a box (just below the
    points, z = -0.002), a FACE attribute `count` (points in the box: 1 for a net's every box) and a
    Wireframe modifier so the box edges render too."""
    n = len(boxes)
    x0, y0, w, h = (boxes[:, i] * size for i in range(4))
    corners = np.stack([np.stack([x0, y0], 1), np.stack([x0 + w, y0], 1), np.stack([x0 + w, y0 + h], 1),
                        np.stack([x0, y0 + h], 1)], 1).reshape(-1, 2)
    co = np.zeros((4 * n, 3), np.float32)
    co[:, :2] = corners
    co[:, 2] = -0.002 * size
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(4 * n)
    mesh.vertices.foreach_set("co", co.ravel())
    mesh.loops.add(4 * n)
    mesh.loops.foreach_set("vertex_index", np.arange(4 * n, dtype=np.int32))
    mesh.polygons.add(n)
    mesh.polygons.foreach_set("loop_start", np.arange(0, 4 * n, 4, dtype=np.int32))
    mesh.update()
    mesh.attributes.new("count", "INT", "FACE").data.foreach_set("value", np.asarray(hits, np.int32))
    mat, nt, emission = emission_material(f"{name} boxes", (0.55, 0.55, 0.55))
    mesh.materials.append(mat)
    obj = bpy.data.objects.new(name, mesh)
    wire = obj.modifiers.new("Box edges", "WIREFRAME")
    wire.thickness = 0.004 * size
    (scene or bpy.context.scene).collection.objects.link(obj)
    return obj
