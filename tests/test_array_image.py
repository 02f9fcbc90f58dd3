"""ArrayImage serves window reads like the camera: 4-bit within the clips, fresh seeded
noise per read, WindowReadError for illegal windows."""

import numpy as np
import pytest

from planexec.errors import WindowReadError
from planexec.perception import ArrayImage, Clips, ImageSource, Window


def ramp() -> np.ndarray:
    return np.tile(np.linspace(0.0, 1.0, 40), (30, 1))


def test_is_an_image_source_with_the_array_shape():
    img = ArrayImage(ramp())
    assert isinstance(img, ImageSource)
    assert img.frame_shape == (30, 40)


def test_read_is_four_bit_of_the_window_and_counted():
    img = ArrayImage(np.full((30, 40), 0.5))
    out = img.read_window(Window(20, 15, 10, 6), Clips.open())
    assert out.shape == (6, 10) and out.dtype == np.uint8
    assert np.all(out == 8)
    img.read_window(Window(20, 15), Clips.open())
    assert img.reads == 2


def test_closed_clips_spread_a_narrow_interval_over_sixteen_levels():
    v = np.full((20, 20), 0.5)
    v[:, 10:] = 0.55
    img = ArrayImage(v)
    open_read = img.read_window(Window(10, 10, 20, 20), Clips.open())
    narrow = img.read_window(Window(10, 10, 20, 20), Clips(3, 4))  # 0.375 .. 0.625 V
    assert open_read[0, 0] == open_read[0, 19]  # indistinguishable with open clips
    assert narrow[0, 19] - narrow[0, 0] == 3


def test_same_seed_same_reads_and_each_read_has_fresh_noise():
    a, b = ArrayImage(ramp(), noise=0.02, seed=5), ArrayImage(ramp(), noise=0.02, seed=5)
    w = Window(20, 15, 18, 18)
    first_a, first_b = a.read_window(w, Clips.open()), b.read_window(w, Clips.open())
    assert np.array_equal(first_a, first_b)
    assert not np.array_equal(first_a, a.read_window(w, Clips.open()))


@pytest.mark.parametrize("window", [Window(2, 15), Window(39, 15), Window(20, 1),
                                    Window(20, 15, 0, 5)], ids=["left", "right", "top", "empty"])
def test_illegal_window_is_refused_like_the_camera(window):
    with pytest.raises(WindowReadError):
        ArrayImage(ramp()).read_window(window, Clips.open())


def test_illegal_clips_are_refused():
    with pytest.raises(WindowReadError):
        Clips(5, 2)


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((0, 3)), np.full((3, 3), np.nan)],
                         ids=["1d", "empty", "nan"])
def test_bad_volts_are_a_programmer_error(bad):
    with pytest.raises(ValueError):
        ArrayImage(bad)


def test_compiled_kernels_read_the_same_levels_bit_for_bit():
    """With PLANEXEC_KERNELS=numba the noisy read is digitised in one compiled loop: the
    same levels as the numpy reference for the same seed, window and clips."""
    pytest.importorskip("numba")
    from planexec.perception.corner import compiled

    rng = np.random.default_rng(3)
    volts = rng.uniform(0.0, 1.0, (40, 50))
    reads = [(Window(rng.uniform(9, 41), rng.uniform(9, 31), int(rng.integers(6, 19)),
                     int(rng.integers(6, 19))), Clips(*sorted(int(c) for c in
                                                               rng.integers(0, 8, 2))))
             for _ in range(60)]
    got = {}
    try:
        for path in ("numpy", "numba"):
            compiled.use(path)
            img = ArrayImage(volts, noise=0.05, seed=11)
            got[path] = [img.read_window(w, c) for w, c in reads]
    finally:
        compiled.reset()
    for a, b in zip(got["numpy"], got["numba"], strict=True):
        assert b.dtype == np.uint8 and np.array_equal(a, b)
    assert len({int(v) for a in got["numba"] for v in a.ravel()}) == 16
