"""Render: a method's own kernel in the pattern camera (sobol_owen's independent mode from one seed per pixel).

The oracle of the kernel's arithmetic is owen.shuffled_scrambled_sobol (itself checked against the published
definition in test_samplers_references.py); the shader's shortcut (no loop over index bits) is mirrored here in
numpy, step for step, and must give the same 32-bit fractions. Through Cycles, the kernel's image must equal
the positions texture's for the same positions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from addon.core.runs.request import route
from addon.core.samplers import owen
from addon.core.samplers.decorrelation import IN_SHADER_TABLE, PixelPattern, camera_route
from addon.core.samplers.registry import METHODS, generate_many

U32 = np.uint32


def _rev(x):
    return owen.reverse_bits(x)


def _laine_karras(x, seed):
    return owen.laine_karras_permutation(x, seed)


def _pascal_superset(x):
    """The shader's pascal_superset: five shift-and-xor steps."""
    x = np.array(x, dtype=U32)
    for shift, mask in ((1, 0x55555555), (2, 0x33333333), (4, 0x0F0F0F0F), (8, 0x00FF00FF), (16, 0x0000FFFF)):
        x ^= (x >> U32(shift)) & U32(mask)
    return x


def _kernel(k, seed, shuffle):
    """What the pattern camera's owen_sobol kernel computes, in numpy: (x, y) as 32-bit fractions."""
    k, seed = np.asarray(k, dtype=U32), np.asarray(seed, dtype=U32)
    index = _rev(_laine_karras(_rev(k), seed)) if shuffle else k
    x = _rev(_laine_karras(index, owen.dimension_seed(seed, 0)))
    y = _rev(_laine_karras(_pascal_superset(index), owen.dimension_seed(seed, 1)))
    return x, y


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 2**32 - 1), min_size=1, max_size=40), st.integers(0, 2**32 - 1), st.booleans())
def test_the_kernels_shortcut_is_burleys_shuffled_scrambled_sobol(indices, seed, shuffle):
    x, y = _kernel(indices, seed, shuffle)
    expected = owen.shuffled_scrambled_sobol(np.asarray(indices, dtype=U32), 2, U32(seed), shuffle)
    assert np.array_equal(x.astype(np.float64) * 2.0**-32, expected[:, 0])
    assert np.array_equal(y.astype(np.float64) * 2.0**-32, expected[:, 1])


def test_sobols_second_dimension_is_the_pascal_matrix():
    """Lucas' theorem: DIRECTIONS[1] column j is C(j, i) mod 2 in bit i (from the top), which is what the
    superset transform computes; a wrong table or transform fails here."""
    for j in range(32):
        column = [((int(owen.DIRECTIONS[1][j]) >> (31 - i)) & 1) for i in range(32)]
        assert column == [int((i & j) == i) for i in range(32)]
        assert int(_rev(_pascal_superset(U32(1 << j)))) == int(owen.DIRECTIONS[1][j])


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 6), st.integers(1, 6), st.sampled_from([1, 4, 16, 64]), st.integers(0, 2**40),
       st.booleans(), st.integers(0, 60))
def test_a_kernel_pattern_gives_the_bits_of_the_independent_tables(h, w, spp, seed, shuffle, start):
    """Same seed, same bits: the per-pixel seeds drawn as generate_many draws them, any slice of passes."""
    pattern = PixelPattern("sobol_owen", spp, h, w, mode="independent", seed=seed, shuffle=shuffle)
    assert pattern.camera == "kernel" and pattern.pixel_seeds.shape == (h, w)
    full = np.moveaxis(generate_many("sobol_owen", spp, h * w, dim=2, seed=seed, shuffle=shuffle)
                       .reshape(h, w, spp, 2), 2, 0)
    a = min(start, spp - 1)
    assert np.array_equal(pattern.passes(a, spp), full[a:])


def test_the_one_camera_rule():
    """decorrelation.camera_route decides for the render job, the evaluator and the recorded route alike."""
    assert camera_route("random", "independent", 64) == "hash"
    assert camera_route("random", "independent", 64, params={"x": 1}) is None
    assert camera_route("sobol_owen", "independent", 64) == "kernel"
    assert camera_route("sobol_owen", "independent", 64, dim=3) is None
    assert camera_route("jitter", "independent", 64) is None
    assert camera_route("jitter", "shift", IN_SHADER_TABLE) == "table"
    assert camera_route("jitter", "rotate_shift", 64) == "table"
    assert camera_route("halton", "shift", 2 * IN_SHADER_TABLE) is None
    assert camera_route("sobol_owen", "zsobol", 64) is None
    assert route("sobol_owen", "independent", 64, "cycles") == "pattern camera"
    assert route("jitter", "independent", 64, "cycles") == "positions texture"
    assert route("jitter", "shared", 64, "cycles") == "camera shift"
    assert route("jitter", "shared", 64, "cycles", lens=True) == "positions texture"  # a lens: the film camera
    assert [m.name for m in METHODS.values() if m.camera_kernel] == ["sobol_owen"]


def test_the_kernel_through_cycles_equals_the_positions_texture(fresh_blender):
    """The same positions through the kernel (seeds texture, positions computed in the shader) and through
    the positions texture: the same image, on the line running; and the run records the pattern camera."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene
    from addon.core.render.render_job import RenderSpec, finish, run_render
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene("edge")
    spec.resolution = (24, 16)
    with CyclesEvaluator(build_scene(spec)) as ev:
        for shuffle in (True, False):
            pattern = PixelPattern("sobol_owen", 16, 16, 24, mode="independent", seed=9, shuffle=shuffle)
            kernel = ev.render_pattern(pattern, 0, 16)
            texture = ev.render_passes(pattern.passes(0, 16))
            # The texture's 2 x 2 blocks (5.2+) can blend equal floats 1 ulp off: a sample on an edge may flip.
            assert np.mean(np.abs(kernel - texture) > 1e-6) < 1e-3
        run = RenderSpec(scene="edge", method="sobol_owen", spp=16, mode="independent", width=24, height=16, seed=2)
        cycles = finish(run_render(run, ev)).image
    with TwinEvaluator(spec) as ev:
        twin = finish(run_render(run, ev)).image
    assert np.abs(cycles - twin).max() < 0.02


@pytest.mark.blender
@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=50), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_texture_offsets_are_integers_that_survive_a_blend(offsets, fx, fy):
    """The positions textures hold offsets as integers below 2^20 (units of 2^-20 px): the nearest unit (below 1),
    and a bilinear blend of four equal float32 texels, lerped in float32, rounds back to the same integer."""
    from addon.blender.pattern_camera import OFFSET_SCALE, quantized_offsets

    x = np.asarray(offsets)
    q = quantized_offsets(x)
    assert np.all(q == np.floor(q)) and q.min() >= 0 and q.max() < OFFSET_SCALE
    assert np.all(np.abs(q / OFFSET_SCALE - np.minimum(x, 1 - 1 / OFFSET_SCALE)) <= 0.5 / OFFSET_SCALE + 1e-12)
    f32 = np.float32
    fx, fy, one = f32(fx), f32(fy), f32(1)
    row = (one - fx) * q + fx * q  # each lerp's products rounded, as a texture unit's arithmetic
    blend = (one - fy) * row + fy * row
    assert np.array_equal(np.floor(blend + f32(0.5)), q)
    with pytest.raises(ValueError, match="offsets"):
        quantized_offsets(np.array([0.5, 1.25]))
