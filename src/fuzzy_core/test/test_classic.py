"""Tests of the classic sum-product-logsig layer (Appendix G) and its trainbpx-like rule."""

import numpy as np
import pytest

from fuzzy_core.classic import ClassicConfig, ClassicLayer, logsig


def test_logsig_values_and_symmetry():
    assert logsig(0.0) == 0.5
    a = np.linspace(-800, 800, 17)
    y = logsig(a)
    assert np.all(np.isfinite(y))
    np.testing.assert_allclose(y + logsig(-a), 1.0)
    np.testing.assert_allclose(logsig(np.log(3.0)), 0.75)


def test_forward_matches_formula():
    layer = ClassicLayer(3, 2, ClassicConfig(seed=5))
    X = np.array([[0.1, 0.2, 0.3], [1.0, 0.0, 0.5]])
    expected = 1 / (1 + np.exp(-(X @ layer.weights + layer.bias)))
    np.testing.assert_allclose(layer.activate(X), expected)


def central_differences(f, array, h=1e-6):
    """Numerical gradient of the scalar ``f()`` with respect to ``array``, changed in place."""
    num = np.zeros_like(array)
    for idx in np.ndindex(*array.shape):
        array[idx] += h
        up = f()
        array[idx] -= 2 * h
        down = f()
        array[idx] += h
        num[idx] = (up - down) / (2 * h)
    return num


def test_gradient_matches_central_differences():
    rng = np.random.default_rng(0)
    layer = ClassicLayer(4, 2, ClassicConfig(seed=1, init_scale=1.0))
    X = rng.uniform(size=(6, 4))
    T = rng.uniform(size=(6, 2))
    dW, db = layer.gradient(X, T)

    def sse():
        return float(np.sum((layer.activate(X) - T) ** 2))

    np.testing.assert_allclose(dW, central_differences(sse, layer.weights), rtol=1e-6,
                               atol=1e-9)
    np.testing.assert_allclose(db, central_differences(sse, layer.bias), rtol=1e-6, atol=1e-9)


def _linear_task(p=60, m=8, seed=0):
    A = np.random.default_rng(123).uniform(-1, 1, size=(m, 2)) / m * 2
    X = np.random.default_rng(seed).uniform(size=(p, m))
    Y = 0.5 + (X - 0.5) @ A                   # a linear map centred at 0.5
    assert Y.min() > 0.2 and Y.max() < 0.8
    return X, Y


@pytest.mark.parametrize('compressed', [False, True])
def test_learns_a_linear_map(compressed):
    X, Y = _linear_task()
    baseline = float(np.sqrt(np.mean((Y - Y.mean(axis=0)) ** 2)))
    layer = ClassicLayer(X.shape[1], 2, ClassicConfig(epochs=3000, compressed_output=compressed,
                                                      seed=0))
    hist = layer.fit(X, Y)
    rmse = float(np.sqrt(np.mean((layer.predict(X) - Y) ** 2)))
    assert rmse < 0.1 * baseline
    assert hist.sse[-1] < hist.sse[0]
    # test data from the same map generalises
    Xt, Yt = _linear_task(p=20, seed=1)
    assert float(np.sqrt(np.mean((layer.predict(Xt) - Yt) ** 2))) < 0.2 * baseline


def test_adaptive_rate_rules():
    X, Y = _linear_task()
    cfg = ClassicConfig(epochs=300, lr=5.0, seed=0)
    hist = ClassicLayer(X.shape[1], 2, cfg).fit(X, Y)
    sse = np.array(hist.sse)
    lr = np.array(hist.lr)
    acc = np.array(hist.accepted[1:])
    # accepted errors never grow by more than 4 %
    assert np.all(sse[1:] <= sse[:-1] * 1.04 + 1e-15)
    # a discarded step leaves the error unchanged and shrinks the rate by 0.7
    rejected = np.flatnonzero(~acc)
    assert rejected.size > 0           # lr = 5 is too large at the start
    for e in rejected:
        assert sse[e + 1] == sse[e]
        if e + 2 < lr.size:
            assert lr[e + 2] == pytest.approx(lr[e + 1] * 0.7)
    # an accepted step that lowered the error grows the rate by 1.05
    for e in np.flatnonzero(acc & (sse[1:] < sse[:-1])):
        if e + 2 < lr.size:
            assert lr[e + 2] == pytest.approx(lr[e + 1] * 1.05)


def test_fixed_seed_is_reproducible():
    X, Y = _linear_task()
    a = ClassicLayer(8, 2, ClassicConfig(epochs=50, seed=7))
    b = ClassicLayer(8, 2, ClassicConfig(epochs=50, seed=7))
    a.fit(X, Y)
    b.fit(X, Y)
    np.testing.assert_array_equal(a.weights, b.weights)


def test_bad_inputs():
    layer = ClassicLayer(3, 1)
    with pytest.raises(ValueError, match=r'X must have 3 columns, got shape \(2, 2\)'):
        layer.predict(np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r'X must be a 2-D array \(p, m\), got shape \(3,\)'):
        layer.predict(np.zeros(3))
    with pytest.raises(ValueError, match=r'Y must lie in \[0, 1\]'):
        layer.fit(np.zeros((2, 3)), np.array([[0.5], [1.5]]))
    with pytest.raises(ValueError, match='X and Y must have the same number of rows, got 2 '
                                         'and 3'):
        layer.fit(np.zeros((2, 3)), np.zeros((3, 1)))
    with pytest.raises(ValueError, match=r'momentum must be in \[0, 1\), got 1.0'):
        ClassicConfig(momentum=1.0)
    with pytest.raises(ValueError, match='epochs must be >= 0, got -1'):
        ClassicConfig(epochs=-1)
    with pytest.raises(ValueError, match='lr must be a finite number > 0, got 0.0'):
        ClassicConfig(lr=0.0)


def test_weight_decay_gradient_matches_central_differences():
    rng = np.random.default_rng(3)
    wd = 0.7
    layer = ClassicLayer(3, 2, ClassicConfig(seed=2, init_scale=1.0, weight_decay=wd))
    X = rng.uniform(size=(5, 3))
    T = rng.uniform(size=(5, 2))
    dW, db = layer.gradient(X, T)

    def objective():   # written from the definition: SSE + wd * sum(W^2), bias free
        y = 1.0 / (1.0 + np.exp(-(X @ layer.weights + layer.bias)))
        return float(np.sum((y - T) ** 2) + wd * np.sum(layer.weights ** 2))

    np.testing.assert_allclose(dW, central_differences(objective, layer.weights), rtol=1e-6,
                               atol=1e-9)
    np.testing.assert_allclose(db, central_differences(objective, layer.bias), rtol=1e-6,
                               atol=1e-9)


def test_weight_decay_shrinks_the_weights_and_zero_is_the_plain_rule():
    X, Y = _linear_task()
    norms = []
    for wd in (0.0, 0.01, 0.1, 1.0):
        layer = ClassicLayer(8, 2, ClassicConfig(epochs=400, seed=4, weight_decay=wd))
        layer.fit(X, Y)
        norms.append(float(np.sum(layer.weights ** 2)))
    assert norms[0] > norms[1] > norms[2] > norms[3]
    plain = ClassicLayer(8, 2, ClassicConfig(epochs=100, seed=4))
    zero = ClassicLayer(8, 2, ClassicConfig(epochs=100, seed=4, weight_decay=0.0))
    np.testing.assert_array_equal(plain.fit(X, Y).sse, zero.fit(X, Y).sse)
    # a huge penalty drives the weights to ~0: the output is the bias alone, the mean target
    big = ClassicLayer(8, 2, ClassicConfig(epochs=3000, seed=4, weight_decay=1e4))
    big.fit(X, Y)
    assert np.abs(big.weights).max() < 1e-3
    np.testing.assert_allclose(big.predict(X).mean(axis=0), Y.mean(axis=0), atol=0.01)


@pytest.mark.parametrize('bad', [-0.1, float('nan'), float('inf')])
def test_weight_decay_validated(bad):
    with pytest.raises(ValueError, match='weight_decay must be a finite number >= 0, got'):
        ClassicConfig(weight_decay=bad)
