"""Error metrics against hand-computed values, and kernel timing on the real OpenCL device."""

import math
import time

import numpy as np
import pyopencl as cl
import pytest

from clbl.device import get_device
from clbl.metrics import (Timing, count_nonfinite, error_heatmap, psnr, rmse, rmse_per_view,
                          time_kernel, time_kernels)
from clbl.metrics.timing import fastest_round

# ---------------------------------------------------------------------------------------- rmse


def test_rmse_hand_computed_grey():
    image = np.array([[0.0, 0.5], [1.0, 0.25]])
    reference = np.array([[0.0, 0.0], [0.0, 0.25]])
    # squared errors 0, 0.25, 1, 0 -> mean 0.3125
    assert rmse(image, reference) == pytest.approx(math.sqrt(0.3125))


def test_rmse_hand_computed_rgb_over_channels():
    image = np.zeros((1, 2, 3))
    reference = np.zeros((1, 2, 3))
    image[0, 0] = [0.3, 0.0, 0.0]
    image[0, 1] = [0.0, 0.0, 0.6]
    # squared errors 0.09 and 0.36 among 6 values -> mean 0.075
    assert rmse(image, reference) == pytest.approx(math.sqrt(0.075))


def test_rmse_zero_for_identical_and_symmetric():
    a = np.random.default_rng(0).random((4, 5, 3))
    b = np.random.default_rng(1).random((4, 5, 3))
    assert rmse(a, a) == 0.0
    assert rmse(a, b) == pytest.approx(rmse(b, a))


def test_rmse_clamps_both_arguments():
    image = np.array([[2.0, -1.0]])
    reference = np.array([[1.0, 0.0]])
    assert rmse(image, reference) == 0.0
    # 3.0 vs -5.0 clamps to 1 vs 0: error 1 on one of two pixels.
    assert rmse(np.array([[3.0, 0.0]]), np.array([[-5.0, 0.0]])) == pytest.approx(math.sqrt(0.5))


def test_rmse_over_views_pools_all_values():
    image = np.zeros((2, 1, 1, 1))
    reference = np.array([0.0, 0.4]).reshape(2, 1, 1, 1)
    # pooled, not the mean of per-view RMSEs (that would be 0.2)
    assert rmse(image, reference) == pytest.approx(math.sqrt(0.08))


def test_rmse_grey_2d_equals_single_channel():
    a = np.random.default_rng(2).random((3, 4))
    b = np.random.default_rng(3).random((3, 4))
    assert rmse(a, b[..., None]) == pytest.approx(rmse(a, b))


@pytest.mark.parametrize(
    "image_shape, reference_shape",
    [((4, 4), (4, 4, 3)), ((4, 4, 1), (4, 4, 3)), ((2, 4, 4, 3), (2, 4, 4, 1)), ((4, 4), (4, 5))],
)
def test_rmse_rejects_mismatched_shapes(image_shape, reference_shape):
    with pytest.raises(ValueError):
        rmse(np.zeros(image_shape), np.zeros(reference_shape))


def test_rmse_grey_vs_rgb_message_names_channels():
    with pytest.raises(ValueError, match="channel"):
        rmse(np.zeros((4, 4)), np.zeros((4, 4, 3)))


def test_rmse_rejects_bad_dimensions():
    with pytest.raises(ValueError):
        rmse(np.zeros(4), np.zeros(4))


def test_rmse_nan_is_not_hidden():
    # a non-finite value counts as the largest error, 1, in its channel: one of two pixels
    assert rmse(np.array([[np.nan, 0.0]]), np.zeros((1, 2))) == pytest.approx(math.sqrt(0.5))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_rmse_counts_nonfinite_as_error_one_in_either_image(bad):
    image, reference = np.full((1, 4), 0.25), np.full((1, 4), 0.25)
    image[0, 1] = bad  # +inf would clamp to 1 and -inf to 0; neither is a colour
    assert rmse(image, reference) == pytest.approx(math.sqrt(1 / 4))
    assert rmse(reference, image) == pytest.approx(math.sqrt(1 / 4))
    assert rmse_per_view(image[None], reference[None]) == pytest.approx([math.sqrt(1 / 4)])
    assert np.isfinite(psnr(rmse(image, reference)))


def test_count_nonfinite_names_the_first_pixel():
    images = np.zeros((2, 3, 4, 3), np.float32)
    images[1, 2, 1, 0] = np.inf  # view 1, row y=2, column x=1
    images[1, 2, 3] = np.nan
    count = count_nonfinite(images)
    assert (count.pixels, count.nan, count.first) == (2, 1, (1, 1, 2))
    as_dict = count.as_dict(["a", "b"])
    assert as_dict == {"pixels": 2, "nan": 1, "inf": 1, "first": {"view": "b", "x": 1, "y": 2},
                       "channels": [2, 1, 1]}  # (per channel: which one the shader broke)
    assert count_nonfinite(np.zeros((1, 2, 2, 1))).pixels == 0
    from clbl.metrics.nonfinite import describe

    assert "by channel r 2, g 1, b 1" in describe("bl", as_dict)


def test_rmse_per_view_hand_computed():
    images = np.zeros((3, 2, 2))
    references = np.zeros((3, 2, 2))
    references[1, 0, 0] = 0.8  # one of four pixels: sqrt(0.64 / 4) = 0.4
    references[2] = 2.0  # clamps to 1 everywhere: RMSE 1
    assert rmse_per_view(images, references) == pytest.approx([0.0, 0.4, 1.0])


def test_rmse_per_view_rgb_and_consistency_with_pooled():
    rng = np.random.default_rng(4)
    images, references = rng.random((5, 6, 7, 3)), rng.random((5, 6, 7, 3))
    per_view = rmse_per_view(images, references)
    assert len(per_view) == 5 and all(isinstance(v, float) for v in per_view)
    assert per_view[2] == pytest.approx(rmse(images[2], references[2]))
    # equal-sized views: pooled MSE is the mean of per-view MSEs
    assert rmse(images, references) == pytest.approx(math.sqrt(np.mean(np.square(per_view))))


def test_rmse_per_view_rejects_single_image_and_mismatch():
    with pytest.raises(ValueError):
        rmse_per_view(np.zeros((4, 4)), np.zeros((4, 4)))
    with pytest.raises(ValueError):
        rmse_per_view(np.zeros((2, 4, 4)), np.zeros((2, 4, 4, 3)))


# ---------------------------------------------------------------------------------------- psnr


def test_psnr_values():
    assert psnr(0.1) == pytest.approx(20.0)
    assert psnr(0.01) == pytest.approx(40.0)
    assert psnr(1.0) == pytest.approx(0.0)
    assert psnr(25.5, peak=255.0) == pytest.approx(20.0)
    assert psnr(0.0) == math.inf


@pytest.mark.parametrize("value, peak", [(-0.1, 1.0), (float("nan"), 1.0), (0.1, 0.0)])
def test_psnr_rejects_bad_input(value, peak):
    with pytest.raises(ValueError):
        psnr(value, peak)


# ------------------------------------------------------------------------------------- heatmap


def _luminance(rgb):
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    return linear @ np.array([0.2126, 0.7152, 0.0722])


def test_heatmap_shape_dtype_range():
    rng = np.random.default_rng(5)
    for shape in [(6, 8), (6, 8, 3), (6, 8, 4)]:
        heat = error_heatmap(rng.random(shape) * 3 - 1, rng.random(shape))
        assert heat.shape == (6, 8, 3) and heat.dtype == np.float32
        assert heat.min() >= 0.0 and heat.max() <= 1.0


def test_heatmap_brightens_with_error():
    errors = np.linspace(0.0, 0.9, 16).reshape(1, 16)
    reference = np.zeros((1, 16, 3))
    heat = error_heatmap(errors[..., None].repeat(3, axis=-1), reference)
    assert np.all(np.diff(_luminance(heat[0].astype(np.float64))) > 0)


def test_heatmap_extremes_match_inferno_ends():
    import matplotlib

    inferno = matplotlib.colormaps["inferno"]
    image = np.array([[0.0, 0.5]])
    heat = error_heatmap(image, np.zeros_like(image))
    np.testing.assert_allclose(heat[0, 0], inferno(0.0)[:3], atol=1e-6)
    np.testing.assert_allclose(heat[0, 1], inferno(1.0)[:3], atol=1e-6)


def test_heatmap_vmax_sets_scale_and_saturates():
    image = np.array([[0.2, 0.5, 0.9]])
    heat = error_heatmap(image, np.zeros_like(image), vmax=0.5)
    np.testing.assert_allclose(heat[0, 1], heat[0, 2])  # 0.5 and 0.9 both saturate
    assert _luminance(heat[0, 0].astype(np.float64)) < _luminance(heat[0, 1].astype(np.float64))
    with pytest.raises(ValueError):
        error_heatmap(image, image, vmax=0.0)


def test_heatmap_zero_error_is_uniform_black_end():
    image = np.full((3, 3, 3), 0.4)
    heat = error_heatmap(image, image)
    assert np.all(np.isfinite(heat))
    np.testing.assert_allclose(heat, np.broadcast_to(heat[0, 0], heat.shape))
    assert _luminance(heat[0, 0].astype(np.float64)) < 0.01


def test_heatmap_rejects_channel_mismatch():
    with pytest.raises(ValueError):
        error_heatmap(np.zeros((4, 4)), np.zeros((4, 4, 3)))


# -------------------------------------------------------------------------------------- timing

_KERNEL = """
__kernel void scale(__global float *x, const float k) {
    size_t i = get_global_id(0);
    x[i] = x[i] * k + 1.0f;
}
"""


@pytest.fixture(scope="module")
def tiny_kernel():
    # No skip on a missing device: get_device() raising must fail these tests.
    dev = get_device()
    program = cl.Program(dev.context, _KERNEL).build()
    buffer = cl.Buffer(dev.context, cl.mem_flags.READ_WRITE, size=4096 * 4)
    kernel = cl.Kernel(program, "scale")

    def enqueue():
        # Pass the buffer each call so the closure keeps it alive: pyopencl's set_args holds no
        # Python reference, and a freed buffer under a queued kernel aborts PoCL.
        return kernel(dev.queue, (4096,), None, buffer, np.float32(0.5))

    return enqueue


def test_time_kernel_real_opencl(tiny_kernel):
    calls = []

    def launch():
        calls.append(1)
        return tiny_kernel()

    started = time.perf_counter()
    timing = time_kernel(launch, warmup=2, repeats=5)
    host_s = time.perf_counter() - started
    assert isinstance(timing, Timing)
    assert len(calls) == 7
    assert len(timing.samples) == 5
    assert timing.median_s >= timing.min_s > 0.0
    assert timing.min_s == min(timing.samples)
    # in seconds, not nanoseconds: the device's time of the runs is within the host's time of
    # the whole call (a busy machine only lengthens the host's)
    assert sum(timing.samples) <= host_s


def _recorded(kernel, order: list):
    """launch(name): a launch of ``kernel`` that appends ``name`` to ``order`` when it runs."""
    def launch(name):
        def run():
            order.append(name)
            return kernel()
        return run
    return launch


def test_time_kernels_interleaves_rounds(tiny_kernel):
    order: list = []
    launch = _recorded(tiny_kernel, order)
    timings = time_kernels({"a": launch("a"), "b": launch("b")}, warmup=1, rounds=3)
    # warm-up of each, then rounds that alternate: a slow spell hits both alike
    assert order == ["a", "b"] + ["a", "b"] * 3
    for t in timings.values():
        assert len(t.samples) == 3 and t.min_s == min(t.samples) > 0.0
    with pytest.raises(ValueError):
        time_kernels({"a": launch("a")}, rounds=0)


def test_fastest_round_keeps_each_launch_s_fastest_median_over_interleaved_rounds(tiny_kernel):
    order: list = []
    launch = _recorded(tiny_kernel, order)
    best = fastest_round({"a": launch("a"), "b": launch("b")}, rounds=2, warmup=1, repeats=3)
    # per round, each launch's warm-up and repeats, then the next launch's
    assert order == (["a"] * 4 + ["b"] * 4) * 2
    for t in best.values():
        assert len(t.samples) == 3 and t.median_s >= t.min_s > 0.0
    with pytest.raises(ValueError):
        fastest_round({"a": launch("a")}, rounds=0)


def test_time_kernel_sums_list_of_events(tiny_kernel):
    events_seen = []

    def launch():
        events = [tiny_kernel() for _ in range(3)]
        events_seen.append(events)
        return events

    timing = time_kernel(launch, warmup=0, repeats=1)
    (events,) = events_seen
    expected = sum((e.profile.end - e.profile.start) * 1e-9 for e in events)
    assert timing.samples == pytest.approx((expected,), rel=1e-12)
    assert timing.median_s == timing.min_s == timing.samples[0]


@pytest.mark.parametrize("warmup, repeats", [(-1, 3), (0, 0), (1.5, 3), (0, True)])
def test_time_kernel_validates_counts(warmup, repeats):
    with pytest.raises(ValueError):
        time_kernel(lambda: pytest.fail("must not launch"), warmup=warmup, repeats=repeats)


@pytest.mark.parametrize("result", [None, 3, ["not an event"]])
def test_time_kernel_rejects_non_events(result):
    with pytest.raises(TypeError):
        time_kernel(lambda: result, warmup=0, repeats=1)


def test_time_kernel_rejects_empty_event_list():
    with pytest.raises(ValueError):
        time_kernel(lambda: [], warmup=0, repeats=1)


def test_timing_median_and_ratio():
    fast = Timing(median_s=0.002, min_s=0.001, samples=(0.001, 0.002, 0.003))
    slow = Timing(median_s=0.006, min_s=0.005, samples=(0.005, 0.006, 0.007))
    assert slow.ratio_to(fast) == pytest.approx(3.0)
    assert fast.ratio_to(slow) == pytest.approx(1.0 / 3.0)
    with pytest.raises(ValueError):
        fast.ratio_to(Timing(0.0, 0.0, (0.0,)))
    with pytest.raises(AttributeError):
        fast.median_s = 1.0  # frozen
