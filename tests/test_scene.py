"""Scene tests: camera geometry, analytic Jacobian, footprints, views, sample patterns,
and agreement of ``clbl/kernels/scene.cl`` with the numpy reference.

OpenCL tests call ``get_device()`` directly so that a missing platform fails them.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pyopencl as cl
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from clbl.device import get_device
from clbl.scene import (
    CAMERA_PARAMS_LEN, SCENE_CL, SEEDS, VIEW_SETS, Camera, View, camera_basis, camera_params, footprint,
    footprint_cross,
    gauss_offset, hash_u32, jacobian, pixel_centers, pixel_sample_offsets, sample_pattern,
    scene_inputs, view_set,
)
from clbl.scene.camera import GRAZING_DEG, QUADRICS, quadric
from clbl.scene.sampling import pcg_u32, pixel_shifts

LANES = 16
PLANE_VIEWS = view_set("paper", 64, 48) + view_set("heldout", 64, 48)
#: every named view on each curved surface too
QUADRIC_VIEWS = tuple(View(replace(v.camera, geometry=g), v.width, v.height, f"{g}:{v.name}")
                      for g in QUADRICS for v in PLANE_VIEWS)
NAMED_VIEWS = PLANE_VIEWS + QUADRIC_VIEWS
VIEW_IDS = [v.name for v in NAMED_VIEWS]


# --- geometry -------------------------------------------------------------------------

def _fd_jacobian(cam, w, h, x, y, step=1e-3):
    def uv(dx, dy):
        return scene_inputs(cam, w, h, x + dx, y + dy, dtype=np.float64)["uv"]
    cols = [(uv(step, 0) - uv(-step, 0)) / (2 * step), (uv(0, step) - uv(0, -step)) / (2 * step)]
    return np.stack(cols, axis=2)


def _check_jacobian(cam, w, h):
    x, y = pixel_centers(w, h, dtype=np.float64)
    # One pixel clear of the horizon, so the finite differences never straddle it.
    ok = scene_inputs(cam, w, h, x, y - 1.0)["hit"]
    if not ok.any():
        return
    x, y = x[ok], y[ok]
    exact = jacobian(cam, w, h, x, y, dtype=np.float64)
    approx = _fd_jacobian(cam, w, h, x, y)
    err = np.linalg.norm(exact - approx, axis=(1, 2)) / np.linalg.norm(exact, axis=(1, 2))
    assert err.max() <= 1e-3, (cam, err.max())


@pytest.mark.parametrize("view", NAMED_VIEWS, ids=VIEW_IDS)
def test_jacobian_matches_finite_differences_named_views(view):
    _check_jacobian(view.camera, view.width, view.height)


cameras = st.builds(
    lambda fov, pitch_frac, **kw: Camera(fov_deg=fov, pitch_deg=-fov / 2 + pitch_frac * (89 + fov / 2), **kw),
    fov=st.floats(20.0, 120.0),
    pitch_frac=st.floats(0.05, 0.99),
    height=st.floats(0.1, 10.0),
    rotation_deg=st.floats(-180.0, 180.0),
    texture_scale=st.floats(0.1, 50.0),
    offset=st.tuples(st.floats(-10.0, 10.0), st.floats(-10.0, 10.0)),
)


@settings(max_examples=40, deadline=None)
@given(cam=cameras, w=st.integers(8, 40), h=st.integers(8, 40))
def test_jacobian_matches_finite_differences_random_cameras(cam, w, h):
    _check_jacobian(cam, w, h)


def test_centre_ray_hits_where_trigonometry_says():
    cam = Camera(height=2.0, pitch_deg=30.0, rotation_deg=90.0, texture_scale=3.0, offset=(1.0, -1.0))
    out = scene_inputs(cam, 64, 64, np.array([32.0]), np.array([32.0]), dtype=np.float64)
    dist = 2.0 / math.tan(math.radians(30.0))
    np.testing.assert_allclose(out["position"][0], [0.0, dist, 0.0], atol=1e-12)
    # Rot(90°) maps (0, d) to (-d, 0).
    np.testing.assert_allclose(out["uv"][0], [1.0 - 3.0 * dist, -1.0], atol=1e-12)
    to_cam = np.array([0.0, 0.0, 2.0]) - out["position"][0]
    np.testing.assert_allclose(out["view_dir"][0], to_cam / np.linalg.norm(to_cam), atol=1e-12)


@pytest.mark.parametrize("view", PLANE_VIEWS, ids=[v.name for v in PLANE_VIEWS])
def test_horizon_in_view_and_misses_are_clean(view):
    x, y = pixel_centers(view.width, view.height)
    out = scene_inputs(view.camera, view.width, view.height, x, y)
    rows = out["hit"].reshape(view.height, view.width)
    assert (rows.all(axis=1) | ~rows.any(axis=1)).all(), "no roll: a row hits entirely or not"
    assert rows[0].sum() == 0 and rows[-1].all(), "sky on top, ground at the bottom"
    miss = ~out["hit"]
    for key in ("uv", "position", "normal", "view_dir"):
        assert np.isfinite(out[key]).all()
        assert not out[key][miss].any(), key
    np.testing.assert_allclose(np.linalg.norm(out["view_dir"][~miss], axis=1), 1.0, rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(out["light_dir"], axis=1), 1.0, rtol=1e-6)


quadric_cameras = st.builds(
    Camera, geometry=st.sampled_from(sorted(QUADRICS)), fov_deg=st.floats(10.0, 100.0),
    pitch_deg=st.floats(-80.0, 80.0), height=st.floats(0.05, 20.0),
    rotation_deg=st.floats(-180.0, 180.0), texture_scale=st.floats(0.1, 50.0),
    offset=st.tuples(st.floats(-10.0, 10.0), st.floats(-10.0, 10.0)),
)


@settings(max_examples=40, deadline=None)
@given(cam=quadric_cameras, w=st.integers(8, 40), h=st.integers(8, 40))
def test_quadric_jacobian_matches_finite_differences_random_cameras(cam, w, h):
    _check_jacobian(cam, w, h)


@pytest.mark.parametrize("view", QUADRIC_VIEWS, ids=[v.name for v in QUADRIC_VIEWS])
def test_quadrics_fill_the_frame_within_the_grazing_angle(view):
    cam, w, h = view.camera, view.width, view.height
    # the frame's corners and edges too, not only pixel centres
    x, y = np.meshgrid(np.linspace(0, w, 17), np.linspace(0, h, 13))
    out = scene_inputs(cam, w, h, x.ravel(), y.ravel(), dtype=np.float64)
    assert out["hit"].all()
    q = quadric(cam, w, h)
    local = out["position"] - q.centre
    np.testing.assert_allclose(np.sum(q.m * local**2, axis=1), q.radius**2, rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(out["normal"], axis=1), 1.0, rtol=1e-9)
    cosine = np.sum(out["normal"] * out["view_dir"], axis=1)
    assert cosine.min() >= math.cos(math.radians(GRAZING_DEG)) - 1e-9, "faces the camera"
    if cam.geometry == "sphere":  # the corner ray is the outermost: it grazes at exactly 80°
        assert cosine.min() == pytest.approx(math.cos(math.radians(GRAZING_DEG)), abs=1e-9)


@pytest.mark.parametrize("geometry", sorted(QUADRICS))
def test_quadric_centre_ray_meets_the_surface_at_the_camera_height(geometry):
    cam = Camera(geometry=geometry, height=0.7, pitch_deg=30.0, rotation_deg=0.0,
                 texture_scale=2.0, offset=(0.5, -1.0))
    out = scene_inputs(cam, 64, 64, np.array([32.0]), np.array([32.0]), dtype=np.float64)
    c, f, _, _ = camera_basis(cam)
    np.testing.assert_allclose(out["position"][0], c + 0.7 * f, atol=1e-12)
    np.testing.assert_allclose(out["normal"][0], -f, atol=1e-12)
    # the chart's origin faces the camera: uv is the offset there, and the chart's axes are
    # the image's (u0 to the right, v0 up)
    np.testing.assert_allclose(out["uv"][0], [0.5, -1.0], atol=1e-12)
    jac = jacobian(cam, 64, 64, np.array([32.0]), np.array([32.0]), dtype=np.float64)[0]
    assert jac[0, 0] > 0 and jac[1, 1] < 0  # (pixel y runs down)
    np.testing.assert_allclose([jac[0, 1], jac[1, 0]], 0.0, atol=1e-12)


def test_quadric_rejects_a_field_of_view_it_cannot_fill():
    with pytest.raises(ValueError, match="too wide"):
        quadric(Camera(geometry="sphere", fov_deg=170.0), 64, 64)
    with pytest.raises(ValueError, match="geometry must be one of"):
        Camera(geometry="torus")


def test_footprint_conventions():
    cam, w, h = Camera(rotation_deg=34.0), 64, 48
    x, y = pixel_centers(w, h, dtype=np.float64)
    jac = jacobian(cam, w, h, x, y, dtype=np.float64)
    diag = footprint(cam, w, h, x, y, sigma_px=0.5, dtype=np.float64)
    np.testing.assert_allclose(diag, 0.5 * np.hypot(jac[:, :, 0], jac[:, :, 1]), rtol=1e-12)
    np.testing.assert_allclose(footprint(cam, w, h, x, y, sigma_px=1.5, dtype=np.float64), 3 * diag, rtol=1e-12)
    l1 = footprint(cam, w, h, x, y, sigma_px=0.5, convention="l1", dtype=np.float64)
    np.testing.assert_allclose(l1, np.abs(jac).sum(axis=2), rtol=1e-12)
    np.testing.assert_array_equal(l1, footprint(cam, w, h, x, y, sigma_px=2.0, convention="l1", dtype=np.float64))
    hit = scene_inputs(cam, w, h, x, y)["hit"]
    for f in (diag, l1):
        assert np.isfinite(f).all() and not f[~hit].any() and (f[hit] > 0).all()
    with pytest.raises(ValueError, match="diagonal"):
        footprint(cam, w, h, x, y, convention="max")


@pytest.mark.parametrize("view", NAMED_VIEWS, ids=VIEW_IDS)
def test_footprint_covariance_is_the_pixel_filter_through_the_jacobian(view):
    """Σ = σ_px² J Jᵀ whole: (σ_s², σ_t²) on the diagonal, Σ_st beside them; it is a covariance
    (|Σ_st| ≤ σ_s σ_t), and on a rotated view the cross term is the rotation's, not 0."""
    cam, w, h = view.camera, view.width, view.height
    x, y = pixel_centers(w, h, dtype=np.float64)
    jac = jacobian(cam, w, h, x, y, dtype=np.float64)
    cov = 0.25 * jac @ jac.transpose(0, 2, 1)
    sig = footprint(cam, w, h, x, y, 0.5, dtype=np.float64)
    cross = footprint_cross(cam, w, h, x, y, 0.5, dtype=np.float64)
    np.testing.assert_allclose(sig ** 2, np.stack([cov[:, 0, 0], cov[:, 1, 1]], axis=1),
                               rtol=1e-9, atol=1e-300)
    np.testing.assert_allclose(cross, cov[:, 0, 1], rtol=1e-9, atol=1e-300)
    assert (np.abs(cross) <= sig[:, 0] * sig[:, 1] * (1 + 1e-9)).all()
    if cam.rotation_deg % 90 and cam.geometry == "plane":
        assert np.abs(cross).max() > 0.1 * (sig[:, 0] * sig[:, 1]).max()
    assert not footprint_cross(cam, w, h, x, y, 0.5, convention="l1").any()


def test_footprint_grows_towards_the_horizon():
    cam, w, h = Camera(), 8, 64
    x, y = pixel_centers(w, h)
    f = footprint(cam, w, h, x, y).reshape(h, w, 2)[:, 0, 1]
    hit = f > 0
    assert (np.diff(f[hit]) < 0).all(), "t-footprint shrinks row by row towards the camera"


# --- camera, params, views ------------------------------------------------------------

@pytest.mark.parametrize("kwargs", [
    dict(height=0.0), dict(height=-1.0), dict(fov_deg=0.0), dict(fov_deg=180.0), dict(pitch_deg=90.0),
    dict(pitch_deg=-40.0), dict(texture_scale=0.0), dict(offset=(1.0,)), dict(light_dir=(0, 0, 0)),
    dict(time=float("nan")), dict(rotation_deg=float("inf")),
])
def test_camera_rejects_bad_arguments(kwargs):
    with pytest.raises(ValueError, match="Camera"):
        Camera(**kwargs)


def test_camera_params_layout():
    cam = Camera(rotation_deg=30.0, offset=(0.25, -0.5), time=2.5, texture_scale=3.0)
    p = camera_params(cam, 128, 64)
    assert p.dtype == np.float32 and p.shape == (CAMERA_PARAMS_LEN,)
    np.testing.assert_allclose(p[:3], [0, 0, 1])
    np.testing.assert_allclose(p[12:18], [2 * math.tan(math.radians(30)) / 64, 128, 64, 3.0,
                                          math.cos(math.radians(30)), 0.5], rtol=1e-6)
    np.testing.assert_allclose(p[18:20], [0.25, -0.5])
    np.testing.assert_allclose(np.linalg.norm(p[20:23]), 1.0, rtol=1e-6)
    assert p[23] == 2.5 and not p[26:].any()


def test_view_sets():
    paper = view_set("paper")
    assert len(paper) == 5 and all(v.width == v.height == 256 for v in paper)
    assert len({v.camera.rotation_deg for v in paper}) == 5
    heldout = VIEW_SETS["heldout"]
    assert len(heldout) >= 3 and not set(heldout) & set(VIEW_SETS["paper"])
    assert all(c.horizon_visible for cams in VIEW_SETS.values() for c in cams)
    assert isinstance(paper[0], View) and paper[0].name == "paper/0"
    with pytest.raises(KeyError, match="heldout.*paper"):
        view_set("training")


# --- sampling -------------------------------------------------------------------------

def _pcg_ref(v):
    state = (v * 747796405 + 2891336453) & 0xFFFFFFFF
    word = (((state >> ((state >> 28) + 4)) ^ state) * 277803737) & 0xFFFFFFFF
    return (word >> 22) ^ word


def test_hash_matches_plain_python_integers():
    rng = np.random.default_rng(1)
    seeds, pix = rng.integers(0, 2**32, 200), rng.integers(0, 2**31, 200)
    expect = [_pcg_ref((int(p) + _pcg_ref(int(s))) & 0xFFFFFFFF) for s, p in zip(seeds, pix)]
    np.testing.assert_array_equal(hash_u32(seeds, pix), np.array(expect, dtype=np.uint32))


@pytest.mark.parametrize("n", [1, 16, 100, 2048])
def test_sample_pattern_deterministic_and_in_unit_square(n):
    a = sample_pattern(n, SEEDS["ground_truth"])
    assert a.shape == (n, 2) and a.dtype == np.float32
    np.testing.assert_array_equal(a, sample_pattern(n, SEEDS["ground_truth"]))
    assert (a >= 0).all() and (a < 1).all()
    # Stratified: one point per 1/n stripe of the first coordinate.
    np.testing.assert_array_equal(np.sort(np.floor(a[:, 0].astype(np.float64) * n)), np.arange(n))
    if n & (n - 1) == 0:  # the scrambled radical inverse stratifies the second axis too
        np.testing.assert_array_equal(np.sort(np.floor(a[:, 1].astype(np.float64) * n)), np.arange(n))


def test_sample_patterns_differ_between_seeds():
    assert len(set(SEEDS.values())) == len(SEEDS)
    pats = [sample_pattern(16, s) for s in SEEDS.values()]
    for i in range(len(pats)):
        for j in range(i):
            assert not np.isin(pats[i], pats[j]).all(axis=1).any()


def test_gaussian_offsets_have_the_pixel_filter_moments():
    sigma = 0.5
    pattern = sample_pattern(2048, SEEDS["ground_truth"])
    off = pixel_sample_offsets(pattern, SEEDS["ground_truth"], np.arange(8), sigma)
    assert off.shape == (8, 2048, 2) and np.isfinite(off).all()
    assert np.abs(off.mean(axis=1)).max() < 0.02 * sigma
    np.testing.assert_allclose(off.std(axis=1), sigma, rtol=0.03)
    # Different pixels draw different samples from the same pattern.
    assert not np.array_equal(off[0], off[1])
    u = np.float32([0.0, 0.25, 1 - 2**-24])
    assert np.isfinite(gauss_offset(u, u, sigma)).all()


# --- OpenCL agreement -----------------------------------------------------------------

TEST_KERNELS = r"""
#define LOAD(p, g) (*(__global const lanef *)((p) + (g) * CLBL_LANES))

__kernel void scene_test(__global const float *cam, __global const float *xs,
                         __global const float *ys, float sigma_px,
                         __global float *out, __global int *hits)
{
    int g = get_global_id(0), ng = get_global_size(0);
    __global lanef *o = (__global lanef *)out;
    lanef s, t, pos[3], nrm[3], view[3], light[3], time, f[6];
    lanei hit;
    clbl_scene(cam, LOAD(xs, g), LOAD(ys, g), &s, &t, pos, nrm, view, light, &time, &hit);
    clbl_footprint(cam, LOAD(xs, g), LOAD(ys, g), sigma_px, 0, &f[0]);
    clbl_footprint(cam, LOAD(xs, g), LOAD(ys, g), sigma_px, 1, &f[3]);
    lanef fields[21] = {s, t, pos[0], pos[1], pos[2], nrm[0], nrm[1], nrm[2], view[0], view[1],
                        view[2], light[0], light[1], light[2], time, f[0], f[1], f[3], f[4],
                        f[2], f[5]};
    for (int k = 0; k < 21; ++k)
        o[k * ng + g] = fields[k];
    ((__global lanei *)hits)[g] = hit;
}

__kernel void hash_test(__global const uint *seeds, __global const uint *pix, __global uint *out)
{
    int i = get_global_id(0);
    out[i] = clbl_hash(seeds[i], pix[i]);
}

__kernel void gauss_test(__global const float *u1, __global const float *u2, float sigma_px,
                         __global float *dx, __global float *dy)
{
    int g = get_global_id(0);
    lanef ox, oy;
    clbl_gauss_offset(LOAD(u1, g), LOAD(u2, g), sigma_px, &ox, &oy);
    ((__global lanef *)dx)[g] = ox;
    ((__global lanef *)dy)[g] = oy;
}

__kernel void samples_test(__global const float *pattern, int n, uint seed, float sigma_px,
                           __global float *out)
{
    int g = get_global_id(0), ng = get_global_size(0);
    lanei pixel = (lanei)(0);
    lanef sx, sy, dx, dy;
    for (int l = 0; l < CLBL_LANES; ++l) ((int *)&pixel)[l] = g * CLBL_LANES + l;
    clbl_pixel_shift(seed, pixel, &sx, &sy);
    __global lanef *o = (__global lanef *)out;
    for (int i = 0; i < n; ++i) {
        clbl_sample_offset(vload2(i, pattern), sx, sy, sigma_px, &dx, &dy);
        o[(2 * i) * ng + g] = dx;
        o[(2 * i + 1) * ng + g] = dy;
    }
}
"""


@pytest.fixture(scope="module")
def program():
    dev = get_device()
    header = (f"#define CLBL_LANES {LANES}\ntypedef float{LANES} lanef;\ntypedef int{LANES} lanei;\n"
              f"#define convert_lanei convert_int{LANES}\n")
    from clbl.scene import header as constants

    src = (header + SCENE_CL.with_name("lanemath.cl").read_text() + constants.opencl() + "\n"
           + SCENE_CL.read_text() + TEST_KERNELS)
    prg = cl.Program(dev.context, src).build()
    return dev, {k.function_name: k for k in prg.all_kernels()}


def _run(dev, kernel, n_items, inputs, outputs, *scalars):
    mf = cl.mem_flags
    bufs = [cl.Buffer(dev.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=a) for a in inputs]
    outs = [cl.Buffer(dev.context, mf.WRITE_ONLY, a.nbytes) for a in outputs]
    kernel(dev.queue, (n_items,), None, *bufs, *scalars, *outs)
    for host, buf in zip(outputs, outs):
        cl.enqueue_copy(dev.queue, host, buf)
    dev.queue.finish()


@pytest.mark.parametrize("view", NAMED_VIEWS, ids=VIEW_IDS)
def test_opencl_scene_matches_numpy(program, view):
    dev, prg = program
    cam, w, h = view.camera, view.width, view.height
    x, y = pixel_centers(w, h)
    jitter = np.random.default_rng(0).uniform(-0.5, 0.5, (2, x.size)).astype(np.float32)
    x, y = x + jitter[0], y + jitter[1]
    n = x.size
    assert n % LANES == 0
    out = np.empty((21, n), np.float32)
    hits = np.empty(n, np.int32)
    sigma = 0.5
    kernel = prg["scene_test"]
    mf = cl.mem_flags
    ins = [cl.Buffer(dev.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=a)
           for a in (camera_params(cam, w, h), x, y)]
    obuf, hbuf = cl.Buffer(dev.context, mf.WRITE_ONLY, out.nbytes), cl.Buffer(dev.context, mf.WRITE_ONLY, hits.nbytes)
    kernel(dev.queue, (n // LANES,), None, *ins, np.float32(sigma), obuf, hbuf)
    cl.enqueue_copy(dev.queue, out, obuf)
    cl.enqueue_copy(dev.queue, hits, hbuf)
    dev.queue.finish()

    ref = scene_inputs(cam, w, h, x, y, dtype=np.float64)
    # uv ~ 1/(y - horizon): float32 pixel coordinates cannot resolve it closer than ~1e-6 px,
    # so points in a thin band at the horizon are only checked for being finite.
    horizon = h / 2 - math.tan(math.radians(cam.pitch_deg)) / camera_params(cam, w, h)[12]
    assert camera_params(cam, w, h)[24] == pytest.approx(horizon, abs=1e-5)
    far = np.abs(y - horizon) if cam.geometry == "plane" else np.full(n, np.inf)
    np.testing.assert_array_equal((hits == -1)[far > 1e-3], ref["hit"][far > 1e-3])
    assert set(np.unique(hits)) <= {0, -1}
    assert np.isfinite(out).all()
    keep = far > 0.01
    got = dict(uv=out[0:2].T, position=out[2:5].T, normal=out[5:8].T, view_dir=out[8:11].T,
               light_dir=out[11:14].T, time=out[14])
    for key, value in got.items():
        scale = 1.0 + np.abs(ref[key])
        assert (np.abs(value - ref[key]) <= 1e-4 * scale)[keep].all(), key
    for conv, rows in (("diagonal", out[15:17]), ("l1", out[17:19])):
        expect = footprint(cam, w, h, x, y, sigma, convention=conv, dtype=np.float64)
        assert (np.abs(rows.T - expect) <= 1e-4 * (np.abs(expect) + 1e-6))[keep].all(), conv
    # the covariance's cross term (none under l1), to the scale of the variances it sits beside
    cross = footprint_cross(cam, w, h, x, y, sigma, dtype=np.float64)
    scale = np.prod(footprint(cam, w, h, x, y, sigma, dtype=np.float64), axis=1) + 1e-12
    # (a product of two rows: near the horizon, where they reach 1e6, twice their rounding)
    bad = ~(np.abs(out[19] - cross) <= 1e-3 * scale) & keep
    assert not bad.any(), (out[19][bad][:4], cross[bad][:4], scale[bad][:4])
    assert not out[20].any()


def test_opencl_hash_is_bit_exact(program):
    dev, prg = program
    rng = np.random.default_rng(2)
    seeds = np.concatenate([list(SEEDS.values()), rng.integers(0, 2**32, 4093)]).astype(np.uint32)
    pix = rng.integers(0, 2**32, seeds.size).astype(np.uint32)
    out = np.empty_like(seeds)
    _run(dev, prg["hash_test"], seeds.size, [seeds, pix], [out])
    np.testing.assert_array_equal(out, hash_u32(seeds, pix))
    np.testing.assert_array_equal(pcg_u32(0)[0], _pcg_ref(0))


def test_opencl_gauss_offsets_match_numpy(program):
    dev, prg = program
    u = sample_pattern(4096, SEEDS["fitting"])
    u1, u2 = np.ascontiguousarray(u[:, 0]), np.ascontiguousarray(u[:, 1])
    u1[:3] = [0.0, 2.0**-30, 1 - 2.0**-24]  # the clamp at the tiny end, and the top
    dx, dy = np.empty_like(u1), np.empty_like(u1)
    _run(dev, prg["gauss_test"], u1.size // LANES, [u1, u2], [dx, dy], np.float32(0.5))
    ref = gauss_offset(u1, u2, 0.5)
    np.testing.assert_allclose(dx, ref[:, 0], atol=1e-5)
    np.testing.assert_allclose(dy, ref[:, 1], atol=1e-5)


def test_opencl_pixel_samples_match_numpy(program):
    dev, prg = program
    n, pixels, seed = 64, 256, SEEDS["baseline"]
    pattern = sample_pattern(n, seed)
    out = np.empty((n, 2, pixels), np.float32)
    _run(dev, prg["samples_test"], pixels // LANES, [pattern.ravel()], [out],
         np.int32(n), np.uint32(seed), np.float32(0.5))
    ref = pixel_sample_offsets(pattern, seed, np.arange(pixels), 0.5)
    np.testing.assert_allclose(out.transpose(2, 0, 1), ref, atol=1e-5)
    assert pixel_shifts(seed, np.arange(pixels)).max() < 1


def test_sampling_modes_keep_the_pattern_radii_and_decorrelate_pixels():
    from clbl.scene.sampling import MODES, host_offsets, pixel_rotations

    n, seed, sigma, pixels = 16, SEEDS["baseline"], 0.5, np.arange(4096)
    pattern = sample_pattern(n, seed)
    base = np.hypot(*host_offsets(pattern, sigma).T)
    for mode in ("rotate", "fixed"):  # a rotation keeps every sample's distance
        off = pixel_sample_offsets(pattern, seed, pixels, sigma, mode)
        np.testing.assert_allclose(np.hypot(off[..., 0], off[..., 1]), base[None].repeat(
            len(pixels), 0), rtol=1e-5, atol=1e-6)
    c, s = pixel_rotations(seed, pixels)
    np.testing.assert_allclose(c * c + s * s, 1.0, atol=1e-12)
    assert np.unique(np.round(np.arctan2(s, c), 3)).size > 1000  # pixels differ
    for mode in MODES:  # every mode draws the Gaussian filter: mean 0, variance sigma^2
        off = pixel_sample_offsets(pattern, seed, pixels, sigma, mode).reshape(-1, 2)
        assert np.abs(off.mean(axis=0)).max() < 0.02, mode
        np.testing.assert_allclose(off.var(axis=0), sigma**2, rtol=0.06)
    with pytest.raises(ValueError, match="unknown sampling mode 'msaa'"):
        pixel_sample_offsets(pattern, seed, pixels, sigma, "msaa")
