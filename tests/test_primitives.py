"""Band-limited primitives against brute-force convolution, their limits, and their OpenCL twins.

Every test that checks values is parametrized over ``PRIMITIVES`` itself, so a new entry is
tested the moment it is registered, and a separate test pins the registry to the 10 × 3 grid.

Brute force: f̂(x) = ∫ f(x − e) k(e) de by composite 8-point Gauss–Legendre over the kernel's
support (Gaussian: ±10w), 64 panels plus panel edges at the kernel's kinks and at every
breakpoint of f (e = x − b), so jumps and kinks of f never fall inside a panel: the quadrature
is accurate to ~1e-13 for every w, where a dense midpoint rule would need ~1e6 points to resolve
a jump at w = 1e-3 to 1e-6.  f is written here again, not imported.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from clbl.bandlimit.primitives import (
    FNS,
    KERNELS,
    MEANS,
    PRIMITIVES,
    SQRT3,
    SQRT6,
    primitive,
)

ALL = list(PRIMITIVES.values())
IDS = list(PRIMITIVES)
POWERS = range(9)
WIDTHS = [1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0]
# either side of every switch in the implementations (Gaussian fract 0.25, half-width 1, w = 1)
SWITCHES = [0.2499, 0.2501, 1 / SQRT6 - 1e-4, 1 / SQRT6 + 1e-4, 1 / SQRT3 - 1e-4,
            1 / SQRT3 + 1e-4, 0.9999, 1.0001]
X = np.unique(np.concatenate([np.linspace(-3.7, 3.7, 149), np.arange(-3.5, 3.6, 0.5),
                              [-1e-3, -1e-5, 1e-5, 1e-3, 0.999, 1.001]]))

F = {
    "abs": np.abs,
    "sign": np.sign,
    "step0": lambda x: np.where(x >= 0, 1.0, 0.0),
    "sat": lambda x: np.clip(x, 0.0, 1.0),
    "fract": lambda x: x - np.floor(x),
    "sin": np.sin,
    "cos": np.cos,
    "exp": np.exp,
    "pown": lambda x, n: x ** n,
    "smooth": lambda x: np.clip(x, 0, 1) ** 2 * (3 - 2 * np.clip(x, 0, 1)),
}
BREAKS = {"abs": [0.0], "sign": [0.0], "step0": [0.0], "sat": [0.0, 1.0], "smooth": [0.0, 1.0]}
GL_T, GL_W = np.polynomial.legendre.leggauss(8)


def pdf(kernel, e, w):
    if kernel == "gauss":
        return np.exp(-0.5 * (e / w) ** 2) / (w * math.sqrt(2 * math.pi))
    if kernel == "box":
        return np.full_like(e, 1.0 / (2 * SQRT3 * w))
    t = SQRT6 * w
    return np.maximum(1.0 - np.abs(e) / t, 0.0) / t


def brute(fn, kernel, x, w, *extra):
    """∫ f(x − e) k(e) de, panels split at the kinks of k and the breakpoints of f."""
    half_support = {"gauss": 10.0, "box": SQRT3, "tent": SQRT6}[kernel] * w
    base = np.linspace(-half_support, half_support, 65)  # odd count: 0 is an edge (tent kink)
    if fn == "fract":
        breaks = np.arange(math.floor(x.min() - half_support), math.ceil(x.max() + half_support) + 1)
    else:
        breaks = np.array(BREAKS.get(fn, []), dtype=float)
    cuts = np.clip(x[:, None] - breaks[None, :], -half_support, half_support)
    edges = np.sort(np.concatenate([np.broadcast_to(base, (len(x), 65)), cuts], axis=1), axis=1)
    mid, half = (edges[:, 1:] + edges[:, :-1]) / 2, (edges[:, 1:] - edges[:, :-1]) / 2
    e = mid[..., None] + half[..., None] * GL_T
    vals = F[fn](x[:, None, None] - e, *extra) * pdf(kernel, e, w)
    return (vals * half[..., None] * GL_W).sum(axis=(1, 2))


def extras(p):
    return [(n,) for n in POWERS] if p.extra_int_arg else [()]


def error(p, got, ref):
    scale = np.maximum(1.0, np.abs(ref)) if p.relative else 1.0
    return np.max(np.abs(got - ref) / scale)


def test_registry_is_the_full_grid():
    fns = {"abs", "sign", "step0", "sat", "fract", "sin", "cos", "exp", "pown", "smooth"}
    assert set(FNS) == fns and set(KERNELS) == {"gauss", "box", "tent"}
    assert {(p.fn, p.kernel) for p in ALL} == {(f, k) for f in fns for k in KERNELS}
    for name, p in PRIMITIVES.items():
        assert name == p.name == f"{p.fn}_{p.kernel}"
        assert p.device_name(*(3,) * p.extra_int_arg) == (
            f"clbl_bl_pown3_{p.kernel}" if p.extra_int_arg else f"clbl_bl_{name}")
        assert p.extra_int_arg == (p.fn == "pown") and p.tolerance > 0
        assert primitive(p.fn, p.kernel) is p
    with pytest.raises(ValueError, match="fract"):
        primitive("frac", "box")
    with pytest.raises(ValueError, match="tent"):
        primitive("abs", "lanczos")


@pytest.mark.parametrize("p", ALL, ids=IDS)
def test_against_brute_force(p):
    for w in WIDTHS + SWITCHES:
        for extra in extras(p):
            err = error(p, p.numpy(X, w, *extra), brute(p.fn, p.kernel, X, w, *extra))
            assert err <= p.tolerance, (p.name, w, extra, err)


@pytest.mark.parametrize("p", ALL, ids=IDS)
def test_zero_width_is_exact(p):
    for w in (0.0, 1e-30, 1e-7, -1.0):
        for extra in extras(p):
            got = p.numpy(X, w, *extra)
            assert np.array_equal(got, F[p.fn](X, *extra)), (p.name, w)
    for w in (1.01e-7, 1e-6):  # just above the cut: finite and already close to f off the breaks
        for extra in extras(p):
            got = p.numpy(X, w, *extra)
            far = np.abs(X - np.round(X)) > 1e-4
            assert np.all(np.isfinite(got))
            assert error(p, got[far], F[p.fn](X[far], *extra)) < 1e-3
    scalar = p.numpy(0.25, 0.1, *extras(p)[-1])
    assert np.ndim(scalar) == 0 and np.isfinite(scalar)


@pytest.mark.parametrize("p", [p for p in ALL if MEANS[p.fn] is not None], ids=lambda p: p.name)
def test_large_width_tends_to_mean(p):
    for w in (1e3, 1e4):
        got = p.numpy(X, w)
        assert np.max(np.abs(got - MEANS[p.fn])) <= 10.0 / w, (p.name, w)


def _fr(t):
    return t - np.floor(t)


def _method_f1(t):
    return (_fr(t) ** 2 + np.floor(t)) / 2  # method.md's F₁ of fract


def _method_f2(t):
    return (3 * t * t + 2 * _fr(t) ** 3 - 3 * _fr(t) ** 2 + _fr(t) - t) / 12  # and its F₂


_erf = np.vectorize(math.erf)


def _method_abs(v, w):
    return v * _erf(v / (w * math.sqrt(2))) + w * math.sqrt(2 / math.pi) * np.exp(-v * v / (2 * w * w))


def test_method_md_formulas():
    """The formulas as method.md writes them agree with the primitives (float64, moderate w)."""
    x, f1, f2, ab, erf = X, _method_f1, _method_f2, _method_abs, _erf
    for w in (0.01, 0.1, 1.0):
        a, t = SQRT3 * w, SQRT6 * w
        table = {
            "fract_box": (f1(x + a) - f1(x - a)) / (2 * a),
            "fract_tent": (f2(x + t) - 2 * f2(x) + f2(x - t)) / t ** 2,
            "abs_gauss": ab(x, w),
            "sign_gauss": erf(x / (w * math.sqrt(2))),
            "step0_gauss": 0.5 * (1 + erf(x / (w * math.sqrt(2)))),
            "sat_gauss": 0.5 * (x * erf(x / (w * math.sqrt(2)))
                                - (x - 1) * erf((x - 1) / (w * math.sqrt(2)))
                                + w * math.sqrt(2 / math.pi) * (np.exp(-x * x / (2 * w * w))
                                                                - np.exp(-(x - 1) ** 2 / (2 * w * w)))
                                + 1),
            "pown_gauss": x ** 3 + 3 * x * w * w,
        }
        if w >= 0.1:
            n = np.arange(1, 400)[:, None]
            table["fract_gauss"] = 0.5 - (np.exp(-2 * math.pi ** 2 * n ** 2 * w * w)
                                          * np.sin(2 * math.pi * n * x) / (math.pi * n)).sum(0)
        for name, ref in table.items():
            got = PRIMITIVES[name].numpy(x, w, *(3,) * (name == "pown_gauss"))
            assert np.max(np.abs(got - ref)) < 1e-9, (name, w)
        for k in KERNELS:  # sat is exactly (abs(x) − abs(x − 1) + 1)/2 of the abs primitive
            absk = primitive("abs", k).numpy
            sat = primitive("sat", k).numpy(x, w)
            assert np.max(np.abs(sat - 0.5 * (absk(x, w) - absk(x - 1, w) + 1))) < 1e-9


# ---- OpenCL ------------------------------------------------------------------------------

def _call(p) -> str:
    """The device call of ``p`` on (xv, wv); pown's exponent is a constant of its name, so a
    switch over POWERS picks the function of the runtime n."""
    if not p.extra_int_arg:
        return f"r = {p.device_name()}(xv, wv);"
    cases = " ".join(f"case {n}: r = {p.device_name(n)}(xv, wv); break;" for n in POWERS)
    return f"switch (n) {{ {cases} }}"


def _program_source(lanes):
    from clbl.codegen.opencl import lane_header, library_program

    cases = "\n".join(f"    case {i}: {_call(p)} break;" for i, p in enumerate(ALL))
    names = [p.device_name(n) for p in ALL for n in (POWERS if p.extra_int_arg else [None])]
    return lane_header(lanes, 1) + library_program(names) + (
        "__kernel void clbl_bl_eval(int id, int n, __global const float *x,\n"
        "                           __global const float *w, __global float *out)\n{\n"
        "    size_t i = get_global_id(0);\n"
        "    lanef xv = CLBL_VLOAD(i, x), wv = CLBL_VLOAD(i, w), r = (lanef)(0.0f);\n"
        f"    switch (id) {{\n{cases}\n    }}\n    CLBL_VSTORE(r, i, out);\n}}\n")


class Evaluator:
    """One program holding every primitive; ``(p, x, w, n)`` → float32 device results."""

    def __init__(self, lanes):
        import pyopencl as cl

        from clbl.device import DeviceError, get_device

        try:
            self.dev = get_device()
        except DeviceError as exc:
            pytest.skip(str(exc))
        self.cl, self.lanes = cl, lanes
        prg = cl.Program(self.dev.context, _program_source(lanes)).build(["-cl-std=CL1.2"])
        self.kernel = prg.clbl_bl_eval

    def __call__(self, p, x, w, n=0):
        cl, q = self.cl, self.dev.queue
        x, w = (np.ascontiguousarray(a, dtype=np.float32).ravel() for a in np.broadcast_arrays(x, w))
        size = -(-len(x) // self.lanes) * self.lanes
        xs, ws = (np.pad(a, (0, size - len(a))) for a in (x, w))
        mf = cl.mem_flags
        bx = cl.Buffer(self.dev.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=xs)
        bw = cl.Buffer(self.dev.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=ws)
        out = np.empty(size, np.float32)
        bo = cl.Buffer(self.dev.context, mf.WRITE_ONLY, out.nbytes)
        self.kernel(q, (size // self.lanes,), None, np.int32(IDS.index(p.name)), np.int32(n),
                    bx, bw, bo)
        cl.enqueue_copy(q, out, bo)
        return out[: len(x)], x, w


@pytest.fixture(scope="module")
def device16():
    return Evaluator(16)


def _grid(p):
    x = X if p.fn != "fract" else np.concatenate([X, np.linspace(-200, 200, 2001),
                                                  np.arange(-200.0, 201.0, 0.5)])
    ws = np.array([0.0] + WIDTHS + SWITCHES)
    return np.meshgrid(x, ws)


@pytest.mark.parametrize("p", ALL, ids=IDS)
def test_opencl_matches_numpy(device16, p):
    xg, wg = _grid(p)
    for extra in extras(p):
        got, x32, w32 = device16(p, xg, wg, *extra)
        ref = p.numpy(x32.astype(np.float64), w32.astype(np.float64), *extra)
        err = error(p, got, ref)
        assert np.all(np.isfinite(got)) and err <= p.tolerance, (p.name, extra, err)


def test_opencl_scalar_build_matches_numpy():
    scalar = Evaluator(1)
    xg, wg = np.meshgrid(np.linspace(-2.3, 3.1, 37), [0.0, 0.01, 0.2, 1.5])
    for p in ALL:
        got, x32, w32 = scalar(p, xg, wg, *(3,) * p.extra_int_arg)
        ref = p.numpy(x32.astype(np.float64), w32.astype(np.float64), *(3,) * p.extra_int_arg)
        assert error(p, got, ref) <= p.tolerance, p.name


def test_lane_erfc_accuracy(device16):
    """lanemath.cl's erfc (one division, nine multiply-adds, one exp) against math.erfc: the issue's
    bound is 1e-6 absolute; relative accuracy holds into the tails (the pnoise ramps need it),
    up to the rounding of y² in exp(-y²); Phi from the shared exp agrees with it."""
    cl = device16.cl
    src = (_program_source(16) +
           "__kernel void lane_erfc(__global const float *x, __global float *out)\n{\n"
           "    size_t i = get_global_id(0);\n    lanef v = CLBL_VLOAD(i, x);\n"
           "    CLBL_VSTORE(clbl_erfc_lanes(v), i, out);\n"
           "    CLBL_VSTORE(clbl_phi_lanes(v, exp(-0.5f * v * v)), i + get_global_size(0), out);\n}\n")
    kernel = cl.Program(device16.dev.context, src).build(["-cl-std=CL1.2"]).lane_erfc
    x = np.linspace(-9.0, 9.0, 16 * 8192).astype(np.float32)
    out = np.empty(2 * x.size, np.float32)
    mf, ctx, q = cl.mem_flags, device16.dev.context, device16.dev.queue
    bx = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=x)
    bo = cl.Buffer(ctx, mf.WRITE_ONLY, out.nbytes)
    kernel(q, (x.size // 16,), None, bx, bo)
    cl.enqueue_copy(q, out, bo)
    xd = x.astype(np.float64)
    ref = np.array([math.erfc(v) for v in xd])
    got, phi = out[: x.size].astype(np.float64), out[x.size:].astype(np.float64)
    assert np.abs(got - ref).max() <= 1e-6
    pos = (xd >= 0) & (xd <= 4)
    assert np.abs(got[pos] / ref[pos] - 1).max() <= 3e-6
    assert np.abs(got[xd >= 0] / ref[xd >= 0] - 1).max() <= 3e-5  # to erfc(9) = 4e-37
    ref_phi = np.array([0.5 * math.erfc(-v / math.sqrt(2.0)) for v in xd])
    assert np.abs(phi - ref_phi).max() <= 1e-6


def _lane_map(device, call: str, x: np.ndarray) -> np.ndarray:
    """``call`` (an expression in lanef v) on every element of x, on 16 lanes."""
    cl = device.cl
    src = (_program_source(16) +
           "__kernel void lane_map(__global const float *x, __global float *out)\n{\n"
           "    size_t i = get_global_id(0);\n    lanef v = CLBL_VLOAD(i, x);\n"
           f"    CLBL_VSTORE({call}, i, out);\n}}\n")
    kernel = cl.Program(device.dev.context, src).build(["-cl-std=CL1.2"]).lane_map
    x = np.ascontiguousarray(x, np.float32)
    out = np.empty_like(x)
    mf, ctx, q = cl.mem_flags, device.dev.context, device.dev.queue
    bx = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=x)
    bo = cl.Buffer(ctx, mf.WRITE_ONLY, out.nbytes)
    kernel(q, (x.size // 16,), None, bx, bo)
    cl.enqueue_copy(q, out, bo)
    return out.astype(np.float64)


def test_lane_exp_and_cos_accuracy(device16):
    """lanemath.cl's inline exp (x <= 0) and cos, which the Gabor impulse loop uses."""
    x = np.linspace(-90.0, 0.0, 16 * 8192).astype(np.float32)
    got, ref = _lane_map(device16, "clbl_exp_neg(v)", x), np.exp(x.astype(np.float64))
    live = x >= -87.0
    assert np.abs(got[live] / ref[live] - 1).max() <= 3e-7
    assert np.all(got[~live] == got[~live][0]) and 0 < got[~live][0] < 2e-38  # held, finite
    assert _lane_map(device16, "clbl_exp_neg(v)", np.full(16, 3.0))[0] == 1.0  # x > 0 clamps
    a = np.concatenate([np.linspace(-200.0, 200.0, 16 * 8192),
                        np.arange(-64, 64) * (np.pi / 4)]).astype(np.float32)
    a = a[: a.size // 16 * 16]
    got = _lane_map(device16, "clbl_cos_lanes(v)", a)
    assert np.abs(got - np.cos(a.astype(np.float64))).max() <= 4e-7


def test_the_pixel_filter_is_parsed_once_and_knows_its_own_facts():
    """Filter: a name parsed once where it comes in, with the one message; its half-width and
    moments are those of the unit-variance filter the rules sample and integrate."""
    from clbl.bandlimit.local import _inverse_cdf
    from clbl.bandlimit.rules import Options
    from clbl.library.spec import DEFAULT_KERNEL, KERNELS, Filter

    assert Options("tent").kernel is Filter.TENT and Filter.TENT == "tent"
    assert KERNELS == tuple(f.value for f in Filter) and DEFAULT_KERNEL in KERNELS
    with pytest.raises(ValueError, match="unknown kernel 'lanczos'; known: gauss, box, tent"):
        Options("lanczos")
    assert Filter.BOX.half_width ** 2 == pytest.approx(3.0)
    assert Filter.TENT.half_width ** 2 == pytest.approx(6.0)
    u = (np.arange(200_000) + 0.5) / 200_000
    for f in Filter:
        z = np.asarray([_inverse_cdf(f, x) for x in u])
        assert np.abs(z).max() <= f.half_width
        assert np.mean(z ** 2) == pytest.approx(1.0, rel=2e-3)
        assert (np.mean(z ** 4), np.mean(z ** 6)) == pytest.approx(f.moments, rel=2e-2)
