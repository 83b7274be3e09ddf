"""The scene's constants are declared once (clbl.scene.camera.CAMERA_LAYOUT, GEOMETRIES and
clbl.scene.header's strata) and every target reads them by name: the OpenCL and GLSL scenes,
the GL harness and the viewer's JavaScript hold no camera slot, geometry code or stratum
bound of their own."""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import pytest

from clbl.scene import header
from clbl.scene.camera import CAMERA_LAYOUT, CAMERA_PARAMS_LEN, CAMERA_SLOTS, GEOMETRIES
from clbl.scene.sampling import MODES

PACKAGE = Path(__file__).resolve().parents[1] / "clbl"
#: the files that read the camera array: kernels, the GL harness, the viewer
READERS = sorted([*PACKAGE.joinpath("kernels").rglob("*.cl"),
                  *PACKAGE.joinpath("kernels").rglob("*.glsl"),
                  *PACKAGE.joinpath("export").glob("*.py"), PACKAGE / "export" / "viewer.js"])


def test_the_slots_follow_each_other_and_fit():
    ends = [CAMERA_SLOTS[name] + n for name, n in CAMERA_LAYOUT]
    assert [CAMERA_SLOTS[name] for name, _ in CAMERA_LAYOUT] == [0, *ends[:-1]]
    assert ends[-1] <= CAMERA_PARAMS_LEN


@pytest.mark.parametrize("path", READERS, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_file_spells_a_slot_or_a_scene_constant_itself(path):
    text = path.read_text()
    assert not re.findall(r"cam\[\s*\d", text), "a camera slot by number: use CLBL_CAM_*"
    assert not re.findall(r"\bout\[\d+\]|out\.set\([^)]*,\s*\d+\)", text), "a slot by number"
    assert not re.findall(r"#define\s+CLBL_(CAM|GEO|STRAT|BAND|SS)_?", text), \
        "a scene constant defined by hand: clbl/scene/header.py writes it"


def _defines(text: str) -> dict[str, str]:
    return dict(re.findall(r"#define (\w+) (\S+)", text))


@pytest.mark.parametrize("spelled", [header.opencl(), header.glsl()], ids=["opencl", "glsl"])
def test_each_target_gets_every_constant_from_the_declaration(spelled):
    got = _defines(spelled)
    assert {k: int(v) for k, v in got.items() if k.startswith("CLBL_CAM_")} == {
        "CLBL_CAM_STRIDE": CAMERA_PARAMS_LEN} | {f"CLBL_CAM_{k}": v for k, v in
                                                 CAMERA_SLOTS.items()}
    assert {k: int(v) for k, v in got.items() if k.startswith("CLBL_GEO_")} == {
        f"CLBL_GEO_{g.upper()}": i for i, g in enumerate(GEOMETRIES)}
    assert {k: int(v) for k, v in got.items() if k.startswith("CLBL_SS_")} == {
        f"CLBL_SS_{m.upper()}": code for m, code in MODES.items()}
    assert int(got["CLBL_STRATA"]) == len(header.STRATUM_BOUNDS) - 1
    assert float(got["CLBL_BAND_BELOW"].rstrip("f")) == header.BAND_BELOW
    bounds = re.search(r"CLBL_STRATUM_BOUNDS\[[^]]*\] = [^(\{]*[\({]([^)}]*)", spelled).group(1)
    assert [float(b.rstrip("f")) for b in bounds.split(",")] == list(header.STRATUM_BOUNDS)


def test_the_programs_include_the_constants_before_the_scene():
    from clbl.codegen.opencl import program_source
    from clbl.export.gl import fragment_source
    from clbl.ir import nodes as N

    root = N.Construct("vec3", (N.Const(1.0, "float"),) * 3)
    for text, scene in ((program_source(root), "clbl_ray"),
                        (fragment_source(root, "analytic", coverage=True), "clbl_ray")):
        assert text.index("#define CLBL_CAM_POS") < text.index(scene)
    js = resources.files("clbl.export").joinpath("viewer.js").read_text()
    assert "CLBL_VIEWER.scene.slots" in js
