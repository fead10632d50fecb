"""Scene kinds are one registry (addon.core.scenes.kinds): a toy kind registered here, with its schema, twin, ids
and Cycles builder and nothing else, reaches load_scene, the CLI, the twin, adaptive object_id and the Cycles
builder."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

TOY = """kind = "toy_disc"
title = "A disc"
resolution = [24, 16]

[camera]
type = "ORTHO"
location = [0.0, 0.0, 5.0]
rotation_deg = [0.0, 0.0, 0.0]
ortho_scale = 4.0

[params]
radius = 0.7
inside = [0.9, 0.8, 0.1]
background = [0.05, 0.05, 0.1]
"""


@pytest.fixture
def toy_kind(tmp_path):
    from addon.core.scenes.kinds import SCENE_KINDS, SceneKind, register_kind
    from addon.core.scenes.scene_spec import Field
    from addon.core.scenes.twins import world_xy

    def twin(spec, x, y, t):
        wx, wy = world_xy(spec, x, y)
        inside = np.hypot(wx, wy) < spec.params["radius"]
        return np.where(inside[..., None], spec.params["inside"], spec.params["background"])

    def ids(spec, x, y, t):
        wx, wy = world_xy(spec, x, y)
        obj = (np.hypot(wx, wy) < spec.params["radius"]).astype(np.float64)
        return np.stack([obj, obj, np.zeros_like(obj)], axis=-1)

    def builder(scene, spec):
        import bpy

        from addon.blender.materials import emission_material

        n = 256
        r = spec.params["radius"]
        mesh = bpy.data.meshes.new("toy disc")
        mesh.from_pydata([(r * math.cos(2 * math.pi * i / n), r * math.sin(2 * math.pi * i / n), 0.0)
                          for i in range(n)], [], [list(range(n))])
        mat = emission_material("toy disc", spec.params["inside"])[0]
        mesh.materials.append(mat)
        obj = bpy.data.objects.new("toy disc", mesh)
        obj.pass_index = 1
        scene.collection.objects.link(obj)

    rgb = Field("float", 3, 0.0, 1e6)
    register_kind(SceneKind("toy_disc", {"radius": Field("float", None, 0.0, 10.0), "inside": rgb,
                                         "background": Field("float", 3, 0.0, 1e6, required=False)},
                            twin, ids, builder=builder))
    path = tmp_path / "toy.toml"
    path.write_text(TOY)
    yield path
    SCENE_KINDS.pop("toy_disc", None)


@pytest.mark.blender
def test_a_toy_kind_reaches_the_schema_the_cli_the_twin_and_cycles(toy_kind, tmp_path, capsys):
    import render  # scripts/render.py, in this process (the kind is registered here)

    from addon.blender.evaluators import open_evaluator
    from addon.core.scenes.scene_spec import load_scene

    spec = load_scene(str(toy_kind))
    assert spec.kind == "toy_disc"
    bad = tmp_path / "bad.toml"
    bad.write_text(TOY.replace("radius = 0.7", "radius = 70.0"))
    with pytest.raises(ValueError, match=r"params.radius must be"):
        load_scene(str(bad))  # its own schema checks its files
    out = tmp_path / "run"
    args = render.build_parser().parse_args(["--scene", str(toy_kind), "--method", "jitter", "--spp", "16",
                                             "--evaluator", "twin", "--out", str(out), "--quiet"])
    assert render.main(args) == 0 and json.loads((out / "run.json").read_text())["spec"]["scene"] == str(toy_kind)
    adaptive = tmp_path / "adaptive"
    args = render.build_parser().parse_args(["--scene", str(toy_kind), "--method", "adaptive", "--criterion",
                                             "object_id", "--evaluator", "twin", "--out", str(adaptive), "--quiet"])
    assert render.main(args) == 0  # its ids reach adaptive object_id on the twin
    twin, _ = open_evaluator("twin", spec)
    cycles, scene = open_evaluator("cycles", spec)  # its own builder
    rows, cols = np.indices((spec.height, spec.width))
    pix = np.stack([cols.ravel(), rows.ravel()], axis=1)
    off = np.full((len(pix), 2), 0.5)
    with twin, cycles:
        a = twin.render_points(pix, off)
        b, ids = cycles.render_points(pix, off, with_ids=True)
        _, twin_ids = twin.render_points(pix, off, with_ids=True)
    assert np.abs(np.asarray(a) - np.asarray(b)[:, :3]).max() < 1e-3  # twin and Cycles agree at pixel centres
    assert np.array_equal(np.asarray(ids)[:, 0] > 0, twin_ids[:, 0] > 0)  # and see the same object
    import bpy

    bpy.data.scenes.remove(scene)
