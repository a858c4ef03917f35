from hypothesis import given, settings
import hypothesis.strategies as st
import numpy as np
import pytest

from rtx_sim import Eye, eye


def naive_eye(img, rows, cols, invert=True):
    h, w = img.shape
    bh, bw = h // rows, w // cols
    out = np.zeros((rows, cols))
    for i in range(rows):
        for j in range(cols):
            total = 0
            for a in range(bh):
                for b in range(bw):
                    total += int(img[i * bh + a, j * bw + b])
            mean = total / (bh * bw) / 255.0
            out[i, j] = 1.0 - mean if invert else mean
    return out


@settings(max_examples=6, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([(12, 16), (24, 32)]), st.booleans())
def test_eye_equals_naive_block_average(seed, shape, invert):
    img = np.random.default_rng(seed).integers(0, 256, (192, 256), dtype=np.uint8)
    np.testing.assert_allclose(eye(img, *shape, invert=invert), naive_eye(img, *shape, invert),
                               atol=1e-12)


def test_hand_worked_blocks():
    img = np.full((192, 256), 255, dtype=np.uint8)  # white background
    img[:16, :16] = 0                              # one black block
    img[16:32, 16:24] = 0                          # half of a block black
    e = eye(img)
    assert e[0, 0] == 1.0
    assert e[1, 1] == pytest.approx(0.5)
    assert e.sum() == pytest.approx(1.5)
    # 8 x 8 blocks: the black 16 x 16 block is four eye pixels
    e24 = Eye(24, 32)(img)
    assert e24[:2, :2].tolist() == [[1.0, 1.0], [1.0, 1.0]]
    assert e24[2, 2] == 1.0 and e24[2, 3] == 0.0


def test_soft_light_offset():
    img = np.full((12, 16), 204, dtype=np.uint8)  # light background: 1 - 204/255 = 0.2
    img[0, 0] = 0
    img[0, 1] = 102                               # 1 - 0.4 = 0.6
    e = eye(img, 12, 16, soft_light_offset=0.2)
    assert e[0, 0] == pytest.approx(1.0)
    assert e[0, 1] == pytest.approx((0.6 - 0.2) / 0.8)
    assert e[5, 5] == pytest.approx(0.0)
    assert e.min() >= 0.0 and e.max() <= 1.0


def test_eye_class_equals_function():
    img = np.random.default_rng(3).integers(0, 256, (192, 256), dtype=np.uint8)
    np.testing.assert_array_equal(Eye(soft_light_offset=0.1)(img),
                                  eye(img, soft_light_offset=0.1))


def test_bad_images():
    good = np.zeros((192, 256), dtype=np.uint8)
    with pytest.raises(ValueError, match='image must have dtype uint8 .*got dtype float64'):
        eye(good.astype(float))
    with pytest.raises(ValueError, match=r'image must be a 2-D grey image of shape \(H, W\), '
                                         r'got shape \(192, 256, 3\)'):
        eye(np.zeros((192, 256, 3), dtype=np.uint8))
    with pytest.raises(ValueError, match=r'image shape \(190, 256\) is not divisible into '
                                         r'12 x 16 blocks'):
        eye(np.zeros((190, 256), dtype=np.uint8))
    with pytest.raises(TypeError, match='image must be a numpy.ndarray'):
        eye([[0, 0], [0, 0]], 1, 1)
    with pytest.raises(ValueError, match=r'soft_light_offset must be in \[0, 1\), got 1.0'):
        Eye(soft_light_offset=1.0)
    with pytest.raises(ValueError, match='rows must be >= 1, got 0'):
        Eye(rows=0)
