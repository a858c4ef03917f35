"""Tests of the ``rbf`` model: blurred eyes, selection by cross-validation, normalised readout."""

import numpy as np
import pytest

from fuzzy_core.eye_arm import (
    EyeArmModel,
    blur_eyes,
    cross_validate,
    gaussian_blur_matrix,
    make_model,
)


def _naive_blur(image, sigma, truncate=4.0):
    """Direct 2-D sum over the truncated Gaussian's support, zero outside the image."""
    r = int(truncate * sigma + 0.5)
    e = np.arange(-r, r + 1)
    g = np.exp(-e ** 2 / (2 * sigma ** 2))
    g /= g.sum()
    rows, cols = image.shape
    out = np.zeros_like(image)
    for i in range(rows):
        for j in range(cols):
            for a in range(-r, r + 1):
                for b in range(-r, r + 1):
                    if 0 <= i - a < rows and 0 <= j - b < cols:
                        out[i, j] += g[a + r] * g[b + r] * image[i - a, j - b]
    return out


def _naive_rbf(C, Y, X, sigma, ridge):
    """The ridge RBF network written out: Gram matrix by loops, one solve."""
    p = len(C)
    K = np.array([[np.exp(-np.sum((C[i] - C[j]) ** 2) / (2 * sigma ** 2)) for j in range(p)]
                  for i in range(p)])
    mean = Y.mean(axis=0)
    A = np.linalg.solve(K + (ridge + 1e-12) * np.eye(p), Y - mean)
    k = np.array([[np.exp(-np.sum((x - c) ** 2) / (2 * sigma ** 2)) for c in C] for x in X])
    return mean + k @ A


def _median_pairwise(F):
    d = [np.linalg.norm(F[i] - F[j]) for i in range(len(F)) for j in range(i + 1, len(F))]
    return float(np.median([v for v in d if v > 0]))


def _dots(y, n=40):
    """1 x n eyes with a dark dot at position y * (n - 1), split between two pixels."""
    X = np.zeros((len(y), n))
    pos = np.asarray(y) * (n - 1)
    lo = np.floor(pos).astype(int)
    frac = pos - lo
    X[np.arange(len(y)), lo] = 1.0 - frac
    X[np.arange(len(y)), np.minimum(lo + 1, n - 1)] += frac
    return X


@pytest.mark.parametrize('sigma', [0.5, 1.0, 1.7])
def test_blur_agrees_with_a_direct_sum(sigma):
    rng = np.random.default_rng(0)
    images = rng.uniform(0, 1, (3, 5, 7))
    blurred = blur_eyes(images.reshape(3, -1), sigma, (5, 7)).reshape(3, 5, 7)
    for image, b in zip(images, blurred, strict=True):
        np.testing.assert_allclose(b, _naive_blur(image, sigma), atol=1e-12)


def test_blur_agrees_with_scipy_and_blurs_two_views_apart():
    ndimage = pytest.importorskip('scipy.ndimage')
    rng = np.random.default_rng(1)
    two = rng.uniform(0, 1, (2, 2 * 12 * 16))           # two eyes of 12 x 16 per row
    blurred = blur_eyes(two, 1.5, (12, 16)).reshape(2, 2, 12, 16)
    for p in range(2):
        for view in range(2):
            image = two[p].reshape(2, 12, 16)[view]
            np.testing.assert_allclose(blurred[p, view],
                                       ndimage.gaussian_filter(image, 1.5, mode='constant'),
                                       atol=1e-12)
    np.testing.assert_array_equal(blur_eyes(two, 0.0, (12, 16)), two)
    with pytest.raises(ValueError, match='not a whole number of eye images'):
        blur_eyes(two[:, :100], 1.0, (12, 16))


def test_blur_matrix_is_symmetric_and_keeps_mass_inside():
    G = gaussian_blur_matrix(30, 2.0)
    np.testing.assert_allclose(G, G.T, atol=0)
    np.testing.assert_allclose(G[10:20].sum(axis=1), 1.0, atol=1e-12)   # far from the ends
    assert np.all(G.sum(axis=1) <= 1.0 + 1e-12)


def test_blurred_rbf_equals_a_naive_network_on_blurred_eyes():
    rng = np.random.default_rng(2)
    X, Y = rng.uniform(0, 1, (15, 4 * 6)), rng.uniform(0.2, 0.8, (15, 2))
    Xq = rng.uniform(0, 1, (5, 4 * 6))
    model = make_model('rbf', blur=1.2, eye_shape=(4, 6), width=0.8, ridge=1e-2)
    model.fit(X, Y)
    F = np.stack([_naive_blur(x.reshape(4, 6), 1.2).ravel() for x in X])
    Fq = np.stack([_naive_blur(x.reshape(4, 6), 1.2).ravel() for x in Xq])
    sigma = 0.8 * _median_pairwise(F)
    expected = np.clip(_naive_rbf(F, Y, Fq, sigma, 1e-2), 0, 1)
    np.testing.assert_allclose(model.predict(Xq), expected, atol=1e-10)
    assert model.sigma == pytest.approx(sigma)


def test_blurred_rbf_without_ridge_interpolates_the_examples():
    rng = np.random.default_rng(3)
    X, Y = rng.uniform(0, 1, (12, 3 * 4)), rng.uniform(0.1, 0.9, (12, 2))
    model = make_model('rbf', blur=0.7, eye_shape=(3, 4), width=0.5, ridge=0.0)
    model.fit(X, Y)
    np.testing.assert_allclose(model.predict(X), Y, atol=1e-6)


def test_blur_lets_the_network_follow_a_moving_dot():
    """A dot moving along a line: on the raw eye, a query between two taught dots overlaps
    neither, so the network answers about the mean; blurred, it interpolates the position."""
    y_train = np.linspace(0.0, 1.0, 11)[:, None]          # a dot every 3.9 pixels
    y_test = (np.linspace(0.0, 1.0, 11)[:-1] + 0.05)[:, None]
    X, Xq = _dots(y_train[:, 0]), _dots(y_test[:, 0])
    raw = make_model('rbf', width=1.0, ridge=1e-6, eye_shape=(1, 40))
    raw.fit(X, y_train)
    soft = make_model('rbf', blur=2.0, width=1.0, ridge=1e-6, eye_shape=(1, 40))
    soft.fit(X, y_train)
    raw_err = np.sqrt(np.mean((raw.predict(Xq) - y_test) ** 2))
    soft_err = np.sqrt(np.mean((soft.predict(Xq) - y_test) ** 2))
    assert raw_err > 0.1
    assert soft_err < 0.03 and soft_err < raw_err / 4
    # and the selection by CV finds the blur from the training examples alone
    chosen = make_model('rbf', select_by_cv=True, eye_shape=(1, 40), cv_folds=3)
    chosen.fit(X, y_train)
    assert chosen.chosen[0, 0] > 0
    assert np.sqrt(np.mean((chosen.predict(Xq) - y_test) ** 2)) < 0.05


def test_selection_by_cv_equals_a_brute_force_over_the_grid():
    rng = np.random.default_rng(4)
    images = np.zeros((22, 3, 5))
    Y = rng.uniform(0.1, 0.9, (22, 2))
    for k, (a, b) in enumerate(Y):          # two dots whose columns code the two joints
        images[k, 0, int(a * 4.99)] = 1.0
        images[k, 2, int(b * 4.99)] = 0.8
    X = np.clip(images.reshape(22, -1) + rng.uniform(0, 0.05, (22, 15)), 0, 1)
    grids = {'cv_blurs': (0.0, 0.8), 'cv_widths': (0.5, 2.0), 'cv_ridges': (1e-3, 1e-1)}
    model = make_model('rbf', select_by_cv=True, eye_shape=(3, 5), cv_folds=4, **grids)
    model.fit(X, Y)
    cands = [(b, w, r) for b in grids['cv_blurs'] for w in grids['cv_widths']
             for r in grids['cv_ridges']]
    cv = np.array([cross_validate('rbf', X, Y, k=4, blur=b, width=w, ridge=r,
                                  eye_shape=(3, 5)) for b, w, r in cands])
    expected = [cands[int(np.argmin(cv[:, j]))] for j in range(2)]
    np.testing.assert_allclose(model.chosen, expected)
    # each joint's output is that of a fixed-settings model of its own choice
    for j, (b, w, r) in enumerate(expected):
        one = make_model('rbf', blur=b, width=w, ridge=r, eye_shape=(3, 5))
        one.fit(X, Y)
        np.testing.assert_allclose(model.predict(X)[:, j], one.predict(X)[:, j], atol=1e-10)


def test_selection_needs_enough_examples_and_accepts_service_numbers():
    rng = np.random.default_rng(5)
    X, Y = rng.uniform(0, 1, (6, 12)), rng.uniform(0.2, 0.8, (6, 1))
    model = make_model('rbf', select_by_cv=1, eye_shape=(3, 4), width=1.5, cv_folds=5)
    model.fit(X, Y)                           # 6 < 5 + 2: the fixed settings
    np.testing.assert_allclose(model.chosen, [[0.0, 1.5, 1e-3]])
    model.fit(np.vstack([X, X[:1] * 0.5]), np.vstack([Y, Y[:1]]))
    assert model.options.select_by_cv is True


def test_partial_fit_and_saved_arrays_equal_fit_with_selection():
    rng = np.random.default_rng(6)
    X, Y = rng.uniform(0, 1, (14, 12)), rng.uniform(0.2, 0.8, (14, 2))
    opts = {'select_by_cv': True, 'eye_shape': (3, 4), 'cv_folds': 3,
            'cv_blurs': (0.0, 1.0), 'cv_ridges': (1e-3, 1e-1)}
    batch = make_model('rbf', **opts)
    batch.fit(X, Y)
    online = make_model('rbf', **opts)
    for x, y in zip(X, Y, strict=True):
        online.partial_fit(x, y)
    np.testing.assert_allclose(online.chosen, batch.chosen)
    np.testing.assert_allclose(online.predict(X), batch.predict(X), atol=1e-12)
    again = EyeArmModel.from_arrays(batch.to_arrays())
    assert again.options == batch.options
    np.testing.assert_allclose(again.chosen, batch.chosen)
    np.testing.assert_allclose(again.predict(X), batch.predict(X), atol=1e-12)
    arrays = batch.to_arrays()
    arrays['state_chosen'] = np.array([[1.0, -1.0, 0.0]] * 2)
    with pytest.raises(ValueError, match='chosen settings'):
        EyeArmModel.from_arrays(arrays)


def test_normalised_readout_is_the_weighted_mean_of_the_commands():
    X = np.array([[0.0, 0.0], [0.5, 0.0], [0.0, 1.0]])
    Y = np.array([[0.2], [0.6], [0.9]])
    model = make_model('rbf', normalised=True, width=0.5)
    model.fit(X, Y)
    sigma = 0.5 * 1.0                     # the median of the distances 0.5, 1 and 1.118
    x = np.array([0.3, 0.4])
    w = np.exp(-np.sum((X - x) ** 2, axis=1) / (2 * sigma ** 2))
    np.testing.assert_allclose(model.predict(x), [w @ Y[:, 0] / w.sum()], atol=1e-12)
    # a narrow rule base is the nearest neighbour, where every Gaussian underflows too
    narrow = make_model('rbf', normalised=True, width=1e-3)
    narrow.fit(X, Y)
    np.testing.assert_allclose(narrow.predict(np.array([[0.9, 0.9]])), [[0.9]])


@pytest.mark.parametrize('options', [
    {'blur': 1.3, 'eye_shape': (2, 3), 'width': 1.5, 'ridge': 1e-2},
    {'blur': 0.9, 'eye_shape': (2, 3), 'width': 0.7, 'normalised': True}])
def test_weights_are_mean_gradients_with_blur(options):
    rng = np.random.default_rng(7)
    X, Y = rng.uniform(0, 1, (10, 6)), rng.uniform(0.3, 0.7, (10, 2))
    model = make_model('rbf', **options)
    model.fit(X, Y)
    h, grads = 1e-6, np.zeros((6, 2))
    for i in range(10):
        for m in range(6):
            up, down = X[i].copy(), X[i].copy()
            up[m] += h
            down[m] -= h
            grads[m] += (model._predict(up[None])[0] - model._predict(down[None])[0]) / (2 * h)
    np.testing.assert_allclose(model.weights, grads / 10, rtol=1e-5, atol=1e-8)


@pytest.mark.parametrize('options, message', [
    ({'blur': -0.5}, 'blur must be'),
    ({'eye_shape': (12,)}, 'eye_shape must be'),
    ({'eye_shape': (0, 4)}, 'eye_shape must be'),
    ({'select_by_cv': 2}, 'select_by_cv must be'),
    ({'normalised': 0.5}, 'normalised must be'),
    ({'cv_folds': 1}, 'cv_folds must be'),
    ({'cv_blurs': ()}, 'cv_blurs must be'),
    ({'cv_widths': (0.0,)}, 'cv_widths must be'),
    ({'cv_ridges': (-1.0,)}, 'cv_ridges must be')])
def test_rbf_refuses_bad_new_options(options, message):
    with pytest.raises(ValueError, match=message):
        make_model('rbf', **options)


def test_blur_on_an_input_that_is_not_whole_eyes_is_refused():
    model = make_model('rbf', blur=1.0)          # eye_shape (12, 16): 192 pixels
    with pytest.raises(ValueError, match='eye_shape'):
        model.fit(np.zeros((3, 10)), np.zeros((3, 1)))
    assert make_model('rbf').fit(np.zeros((3, 10)), np.zeros((3, 1))).epochs == 1
