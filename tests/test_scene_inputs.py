"""The scene-input registry (clbl/scene/inputs.py) is the one declaration: every table keyed by
input name agrees with it."""

from __future__ import annotations

import numpy as np

from clbl.scene import Camera, inputs, scene_inputs


def test_slots_are_disjoint_and_fill_the_harness_array():
    taken = []
    for i in inputs.INPUTS:
        taken += range(i.slot, i.slot + inputs.size(i.name))
    assert sorted(taken) == list(range(inputs.SLOT_COUNT)) == list(range(len(taken)))
    text = "\n".join(inputs.defines())
    assert f"#define CLBL_NIN {inputs.SLOT_COUNT}" in text
    assert all(f"#define CLBL_IN_{i.name.upper()} {i.slot}" in text for i in inputs.INPUTS)


def test_every_table_keyed_by_input_agrees_with_the_registry():
    from clbl.codegen.glsl import INPUT_TYPES
    from clbl.codegen.opencl import INPUT_LAYOUT
    from clbl.export.forms import shadertoy_inputs
    from clbl.export.gl import _INPUTS as GL_INPUTS
    from clbl.codegen.pretty import _INPUT_TYPES
    from clbl.lang.typecheck import SCENE_INPUTS

    names = set(inputs.TYPES)
    assert set(INPUT_LAYOUT) == set(INPUT_TYPES) == set(_INPUT_TYPES) == names
    assert set(GL_INPUTS) == set(shadertoy_inputs(Camera())) == names
    assert SCENE_INPUTS == inputs.ENTRY_TYPES  # (not the footprint, sigma and sigma_st)
    assert set(inputs.TYPES) - set(inputs.ENTRY_TYPES) == {"sigma", "sigma_st"}
    # the numpy scene gives every input an entry function may take (and its hit mask)
    got = scene_inputs(Camera(), 8, 8, np.array([1.5]), np.array([6.5]))
    assert set(got) - {"hit"} == set(SCENE_INPUTS)
    for name, value in got.items():
        if name != "hit":
            assert value.shape[1:] == (() if inputs.size(name) == 1 else (inputs.size(name),))


def test_the_opencl_harness_reads_inputs_from_their_slots():
    """A shader of every input renders through the harness as the interpreter computes it from
    the numpy scene: each input sits in the slot the registry gives it."""
    from clbl.lang.interp import evaluate
    from clbl.render import ShaderProgram
    from clbl.scene import View
    from clbl.shader import from_source

    src = ("vec3 shade(vec2 uv, vec3 position, vec3 normal, vec3 light_dir, vec3 view_dir,"
           " float time) { return vec3(uv.x + 0.1 * position.y, uv.y * normal.z + light_dir.x,"
           " view_dir.z + time); }")
    shader = from_source(src)
    cam = Camera(time=0.25)
    image = ShaderProgram(shader.root).render_1spp([View(cam, 8, 8, "v")])[0]
    ys, xs = np.mgrid[0:8, 0:8] + 0.5
    scene = scene_inputs(cam, 8, 8, xs.ravel(), ys.ravel())
    want = evaluate(shader.checked, {k: v for k, v in scene.items() if k != "hit"})
    hit = scene["hit"].reshape(8, 8)
    np.testing.assert_allclose(image[hit], np.asarray(want).reshape(8, 8, 3)[hit], atol=1e-5)
