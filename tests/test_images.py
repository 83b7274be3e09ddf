"""Round trips and failure modes of clbl.io.images (EXR exact, PNG 8-bit, atomic writes)."""

import os

import numpy as np
import pytest

from clbl.io import ImageError, read_image, write_image


def _random(shape, seed=0):
    return np.random.default_rng(seed).random(shape, dtype=np.float32)


@pytest.mark.parametrize("shape", [(5, 7), (5, 7, 1), (5, 7, 3), (5, 7, 4)])
def test_exr_round_trip_is_exact(tmp_path, shape):
    # Values outside [0, 1] and non-dyadic ones must survive: EXR is the float channel.
    data = (_random(shape) * 10.0 - 3.0).astype(np.float32)
    path = tmp_path / "a.exr"
    write_image(path, data)
    back = read_image(path)
    assert back.dtype == np.float32
    assert back.shape == (shape + (1,) if len(shape) == 2 else shape)
    np.testing.assert_array_equal(back.reshape(shape), data)


@pytest.mark.parametrize("shape", [(6, 9), (6, 9, 3), (6, 9, 4)])
def test_png_round_trip_within_one_step(tmp_path, shape):
    data = _random(shape, seed=1)
    path = tmp_path / "a.png"
    write_image(path, data)
    back = read_image(path).reshape(shape)
    # round(v*255)/255 is at most half a step away; allow the full step the contract states.
    assert np.max(np.abs(back - data)) <= 1.0 / 255.0 + 1e-7
    np.testing.assert_array_equal(np.round(back * 255.0), np.round(data.astype(np.float64) * 255.0))


def test_png_rgba_keeps_colour_under_low_alpha(tmp_path):
    # Premultiplication on write or read would darken colour where alpha is small.
    data = np.zeros((2, 2, 4), np.float32)
    data[..., :3] = 0.8
    data[..., 3] = 0.2
    write_image(tmp_path / "a.png", data)
    np.testing.assert_allclose(read_image(tmp_path / "a.png"), data, atol=0.5 / 255.0)


def test_png_clamps_out_of_range_values(tmp_path):
    data = np.array([[-1.0, 0.5, 2.0, np.nan]], np.float32)
    write_image(tmp_path / "a.png", data)
    back = read_image(tmp_path / "a.png")[..., 0]
    np.testing.assert_array_equal(np.round(back * 255.0), [[0.0, 128.0, 255.0, 0.0]])


@pytest.mark.parametrize("ext", [".exr", ".png"])
def test_2d_gradient_is_not_scrambled(tmp_path, ext):
    height, width = 13, 17  # distinct, odd sizes so a stride mix-up cannot line up by chance
    y, x = np.mgrid[0:height, 0:width]
    gradient = ((x + width * y) / (height * width - 1)).astype(np.float32)
    write_image(tmp_path / f"g{ext}", gradient)
    back = read_image(tmp_path / f"g{ext}")
    assert back.shape == (height, width, 1)
    np.testing.assert_allclose(back[..., 0], gradient, atol=0.5 / 255.0)


def test_creates_parent_folders_and_leaves_no_temp_files(tmp_path):
    path = tmp_path / "deep" / "er" / "a.exr"
    write_image(path, _random((3, 4, 3)))
    assert sorted(os.listdir(path.parent)) == ["a.exr"]


def test_overwrite_replaces_previous_image(tmp_path):
    path = tmp_path / "a.exr"
    write_image(path, np.zeros((3, 4), np.float32))
    write_image(path, np.ones((3, 4), np.float32))
    np.testing.assert_array_equal(read_image(path), 1.0)


@pytest.mark.parametrize("name", ["a.jpgx", "a", "a.tif"])
def test_unknown_extension_lists_supported(tmp_path, name):
    path = tmp_path / name
    for call in (lambda: write_image(path, np.zeros((2, 2), np.float32)), lambda: read_image(path)):
        with pytest.raises(ImageError) as info:
            call()
        assert str(path) in str(info.value)
        assert ".exr" in str(info.value) and ".png" in str(info.value)


def test_unwritable_folder_raises_with_path(tmp_path):
    # A regular file where a folder should be fails even when the tests run as root.
    blocker = tmp_path / "blocker"
    blocker.write_text("not a folder")
    path = blocker / "a.png"
    with pytest.raises(ImageError, match=str(path)):
        write_image(path, np.zeros((2, 2), np.float32))


def test_failed_write_keeps_old_image(tmp_path):
    path = tmp_path / "a.exr"
    write_image(path, np.full((2, 3), 0.25, np.float32))
    with pytest.raises((ValueError, TypeError)):
        write_image(path, np.zeros((2, 3, 2), np.float32))
    np.testing.assert_array_equal(read_image(path), 0.25)
    assert os.listdir(tmp_path) == ["a.exr"]


def test_missing_file_raises_with_path(tmp_path):
    path = tmp_path / "missing.exr"
    with pytest.raises(ImageError, match=str(path)):
        read_image(path)


@pytest.mark.parametrize("ext", [".png", ".exr"])
def test_corrupt_file_raises_with_path(tmp_path, ext):
    path = tmp_path / f"bad{ext}"
    path.write_bytes(b"this is not an image" * 8)
    with pytest.raises(ImageError, match=str(path)):
        read_image(path)


def test_truncated_png_raises_with_path(tmp_path):
    good = tmp_path / "good.png"
    write_image(good, _random((32, 32, 3)))
    path = tmp_path / "cut.png"
    path.write_bytes(good.read_bytes()[:100])
    with pytest.raises(ImageError, match=str(path)):
        read_image(path)


@pytest.mark.parametrize("shape", [(2, 2, 2), (2, 2, 5), (4,), (1, 2, 2, 3), (0, 3)])
def test_bad_shapes_are_rejected(tmp_path, shape):
    with pytest.raises(ValueError):
        write_image(tmp_path / "a.exr", np.zeros(shape, np.float32))


def test_integer_data_is_rejected(tmp_path):
    # uint8 0..255 data would otherwise clamp to an all-white PNG without a word.
    with pytest.raises(TypeError):
        write_image(tmp_path / "a.png", np.full((2, 2), 200, np.uint8))
