"""clbl.api, the Python API: a shader file to a band-limited shader, its exports and its
evaluation, as objects (no files written)."""

from __future__ import annotations

import pytest

from clbl import api
from clbl.ir.mapper import input_names
from clbl.source.errors import ShaderError

SHADER = """\
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 p = 8.0 * fragCoord / iResolution.y;
    float c = step(0.5, fract(p.x)) * 0.8 + 0.1;
    fragColor = vec4(vec3(c), 1.0);
}
"""


@pytest.fixture(scope="module")
def shader(tmp_path_factory):
    path = tmp_path_factory.mktemp("api") / "stripes.glsl"
    path.write_text(SHADER)
    return path


def test_bandlimit_reads_the_footprint_and_prints_in_every_form(shader):
    bl = api.bandlimit(shader)
    assert bl.kernel == api.DEFAULT_KERNEL and bl.replaced
    assert "sigma" in input_names(bl.root) and "sigma" not in input_names(bl.shader.root)
    assert "shade_bl" in bl.glsl() and "__kernel" in bl.opencl()
    assert api.bandlimit(bl.shader, "none").root is bl.shader.root  # a Shader, or a path


def test_export_validates_every_form_in_the_shaders_own_convention_too(shader):
    files = api.export(api.bandlimit(shader, kernel="gauss"))
    assert "void mainImage(" in files["image_bl.glsl"]  # back as a Shadertoy Image tab
    assert {"shade_bl.glsl", "shade_bl.hlsl", "shade_bl.wgsl"} <= set(files)
    assert set(api.export(api.bandlimit(shader), targets=("wgsl",))) == {
        "shade_bl.wgsl", "shade_bl.frag.wgsl"}
    with pytest.raises(ValueError, match="unknown export target"):
        api.export(api.bandlimit(shader), targets=("metal",))


def test_evaluate_scores_the_band_limited_shader_against_supersampling(shader):
    from clbl.protocol import Protocol

    ev = api.evaluate(api.bandlimit(shader), size=32, protocol=Protocol(spp_truth=256))
    assert ev.rmse["bl"] < ev.rmse["1spp"]


def test_render_scores_the_shader_itself_on_a_view_set_or_given_views(shader):
    from clbl.protocol import Protocol
    from clbl.scene import view_set

    protocol = Protocol(spp_truth=256)
    ev = api.render(shader, size=32, protocol=protocol)
    assert "bl" not in ev.rmse and ev.rmse["16spp"] < ev.rmse["1spp"]
    views = list(view_set("paper", 32, 32))[:2]
    again = api.render(shader, views, protocol=protocol)
    assert len(again.views) == 2
    assert again.rmse_per_view["1spp"] == ev.rmse_per_view["1spp"][:2]


def test_search_returns_its_result_and_the_shader_it_makes(shader):
    from clbl.protocol import Protocol

    found = api.search(shader, size=32, protocol=Protocol(spp_truth=256))
    assert found.result.training is not None and found.result.heldout is not None
    assert found.bandlimited.root is found.result.final_root
    assert found.result.training.rmse["bl"] < found.result.training.rmse["1spp"]


def test_errors_are_the_layers_own(shader, tmp_path):
    bad = tmp_path / "bad.glsl"
    bad.write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(nope); }\n")
    with pytest.raises(ShaderError, match="bad.glsl:1:"):
        api.load(bad)
    with pytest.raises(ValueError, match="no candidate"):
        api.bandlimit(shader, [999])


def test_load_result_reads_back_what_the_cli_wrote(shader, tmp_path):
    from click.testing import CliRunner

    from clbl.cli import main

    out = tmp_path / "bl"
    done = CliRunner().invoke(main, ["bandlimit", str(shader), "--kernel", "box", "--size",
                                     "16x16", "-o", str(out)])
    assert done.exit_code == 0, done.output
    loaded = api.load_result(out)
    assert loaded.kernel == "box" and loaded.notes == ()
    assert loaded.root == api.bandlimit(shader, kernel="box").root

