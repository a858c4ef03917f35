"""Tests of the fundamental fuzzy neuron layer: forward values, gradients, learning."""

import math

import numpy as np
import pytest

from fuzzy_core.neurons import LN_S_RANGE, STLayer, STNeuron, STTrainConfig


def _naive_forward(X, W, s_T, s_S):
    """Eqs. 3.9 and 3.10 written literally (the product form), for moderate s and m."""
    p, m = X.shape
    n = W.shape[1]
    Y = np.zeros((p, n))
    for k in range(p):
        for j in range(n):
            t = [np.log(1 + (s_T ** X[k, i] - 1) * (s_T ** W[i, j] - 1) / (s_T - 1))
                 / np.log(s_T) for i in range(m)]
            prod = np.prod([s_S ** (1 - ti) - 1 for ti in t])
            Y[k, j] = 1 - np.log(1 + prod / (s_S - 1) ** (m - 1)) / np.log(s_S)
    return Y


@pytest.mark.parametrize(('s_T', 's_S'), [(0.1, 0.1), (10.0, 10.0), (10.0, 0.1), (2.5, 0.4)])
def test_forward_matches_literal_formula(s_T, s_S):
    rng = np.random.default_rng(0)
    X = rng.uniform(size=(5, 4))
    W = rng.uniform(size=(4, 3))
    layer = STLayer(4, 3, s_T=s_T, s_S=s_S, weights=W)
    np.testing.assert_allclose(layer.forward(X), _naive_forward(X, W, s_T, s_S), atol=1e-10)


def test_product_case_by_hand():
    # s = 1: T = product, S = probabilistic sum; t = (0.5*1, 0.5*0.5) -> 0.5+0.25-0.125
    neuron = STNeuron(2, s_T=1.0, s_S=1.0, weights=[1.0, 0.5])
    assert neuron.output([0.5, 0.5]) == pytest.approx(0.625)


@pytest.mark.parametrize(('s_T', 's_S'), [(1e-3, 1e-3), (0.1, 0.1), (0.5, 3.0), (10.0, 10.0),
                                          (10.0, 0.1), (100.0, 0.01), (1.2, 0.9)])
def test_analytic_gradients_equal_central_differences(s_T, s_S):
    rng = np.random.default_rng(1)
    X = rng.uniform(0.05, 0.95, size=(6, 4))
    B = rng.uniform(0.05, 0.95, size=(6, 2))
    W = rng.uniform(0.1, 0.9, size=(4, 2))
    layer = STLayer(4, 2, s_T=s_T, s_S=s_S, weights=W)
    sse, dW, ds_T, ds_S = layer.gradients(X, B)
    assert sse == pytest.approx(layer.sse(X, B))

    def f(Wv, a, b):
        return STLayer(4, 2, s_T=a, s_S=b, weights=Wv).sse(X, B)

    h = 1e-6
    num = np.zeros_like(W)
    for idx in np.ndindex(*W.shape):
        Wp, Wm = W.copy(), W.copy()
        Wp[idx] += h
        Wm[idx] -= h
        num[idx] = (f(Wp, s_T, s_S) - f(Wm, s_T, s_S)) / (2 * h)
    scale = max(1.0, np.abs(num).max())
    np.testing.assert_allclose(dW, num, atol=1e-6 * scale, rtol=1e-5)
    hs = 1e-6
    num_T = (f(W, s_T * (1 + hs), s_S) - f(W, s_T * (1 - hs), s_S)) / (2 * hs * s_T)
    num_S = (f(W, s_T, s_S * (1 + hs)) - f(W, s_T, s_S * (1 - hs))) / (2 * hs * s_S)
    assert ds_T == pytest.approx(num_T, rel=1e-4, abs=1e-7)
    assert ds_S == pytest.approx(num_S, rel=1e-4, abs=1e-7)


def test_weight_gradient_matches_eq_3_22_literal():
    # eq. 3.22 for corresponding norms (s_S = s_T = s), written out for one weight
    s = 3.0
    rng = np.random.default_rng(2)
    X = rng.uniform(size=(3, 3))
    B = rng.uniform(size=(3, 1))
    W = rng.uniform(size=(3, 1))
    layer = STLayer(3, 1, s_T=s, s_S=s, weights=W)
    _, dW, _, _ = layer.gradients(X, B)
    Y = layer.forward(X)
    i = 1
    total = 0.0
    for k in range(3):
        t = np.log(1 + (s ** X[k] - 1) * (s ** W[:, 0] - 1) / (s - 1)) / np.log(s)
        others = np.prod([s ** (1 - t[g]) - 1 for g in range(3) if g != i])
        full = np.prod([s ** (1 - t[g]) - 1 for g in range(3)])
        dy_dt = s ** (1 - t[i]) * others / ((s - 1) ** 2 + full)
        dt_dw = (s ** W[i, 0] * (s ** X[k, i] - 1)
                 / ((s - 1) + (s ** X[k, i] - 1) * (s ** W[i, 0] - 1)))
        total += 2 * (Y[k, 0] - B[k, 0]) * dy_dt * dt_dw
    assert dW[i, 0] == pytest.approx(total, rel=1e-9)


def test_gd_decreases_error_and_recovers_known_w():
    rng = np.random.default_rng(4)
    X = rng.uniform(size=(30, 3))
    W_true = rng.uniform(0.1, 0.9, size=(3, 2))
    B = STLayer(3, 2, s_T=10.0, s_S=10.0, weights=W_true).forward(X)
    layer = STLayer(3, 2, s_T=10.0, s_S=10.0, weights=np.full((3, 2), 0.5))
    hist = layer.fit(X, B, STTrainConfig(epochs=400, lr=0.05))
    sse = np.array(hist.sse)
    assert sse[-1] < 1e-3 * sse[0]
    np.testing.assert_allclose(layer.weights, W_true, atol=0.05)


def test_one_step_solves_appendix_f_example_1():
    # Appendix F example 1: X = identity, so y_kj = S(w_kj, 0, ..., 0) = w_kj for any s and
    # dSSE/dw = 2 (w - y): one step with rho = 1/2 lands exactly on W = Y (the thesis' rho = 1
    # corresponds to the error 1/2 SSE).
    Y = np.array([[0.6, 0.5, 0.8, 0.3, 0.2], [0.4, 0.1, 0.9, 0.6, 0.4],
                  [0.1, 0.1, 0.9, 0.8, 0.5], [0.9, 0.2, 0.9, 0.1, 0.5],
                  [0.4, 0.5, 0.3, 0.8, 0.9]])
    layer = STLayer(5, 5, s_T=1e-9, s_S=1e-9, seed=3)
    hist = layer.fit(np.eye(5), Y, STTrainConfig(epochs=1, lr=0.5))
    np.testing.assert_allclose(layer.weights, Y, atol=1e-4)
    assert hist.sse[-1] < 1e-8


@pytest.mark.parametrize('mode', ['gradient', 'select'])
def test_adaptive_composition_moves_s_towards_data_logic(mode):
    rng = np.random.default_rng(5)
    X = rng.uniform(size=(20, 3))
    W_true = rng.uniform(0.2, 0.9, size=(3, 2))
    B = STLayer(3, 2, s_T=10.0, s_S=10.0, weights=W_true).forward(X)
    layer = STLayer(3, 2, s_T=1.0, s_S=1.0, weights=W_true)
    cfg = STTrainConfig(epochs=300, lr=0.05, adapt_s=mode, lr_s=0.5)
    hist = layer.fit(X, B, cfg)
    assert hist.sse[-1] < 0.05 * hist.sse[0]
    assert layer.s_T > 3.0 and layer.s_S > 3.0


def _generated(s, seed=7, p=8, m=2, n=1):
    rng = np.random.default_rng(seed)
    X = rng.uniform(size=(p, m))
    W = rng.uniform(0.2, 0.9, size=(m, n))
    return X, W, STLayer(m, n, s_T=s, s_S=s, weights=W).forward(X)


@pytest.mark.parametrize('s0', [0.5, 1000.0])
def test_select_is_continuous_and_recovers_s_off_any_fixed_grid(s0):
    # data generated with s = 10; a fixed factor 1.1 from 0.5 could only reach 9.59 or
    # 10.55 (0.5 * 1.1**31, **32), from 1000 only 10.14 or 9.22: the search must land
    # between the grid points
    X, W, B = _generated(10.0)
    layer = STLayer(2, 1, s_T=s0, s_S=s0, weights=np.full((2, 1), 0.5))
    hist = layer.fit(X, B, STTrainConfig(epochs=5000, lr=0.2, adapt_s='select', window=100))
    assert hist.stopped == 'converged' and hist.steps < 5000
    assert layer.s_T == layer.s_S
    assert layer.s_T == pytest.approx(10.0, rel=1e-3)
    np.testing.assert_allclose(layer.weights, W, atol=1e-3)
    grid = s0 * 1.1 ** np.arange(-120.0, 121.0)
    assert np.min(np.abs(grid - layer.s_T)) > 0.05


def test_convergence_rule_stops_at_the_first_window_that_meets_it():
    X, W, B = _generated(3.0)
    layer = STLayer(2, 1, s_T=3.0, s_S=3.0, weights=np.full((2, 1), 0.5))
    k, rtol = 40, 1e-4
    hist = layer.fit(X, B, STTrainConfig(epochs=20000, lr=0.2, window=k, rtol=rtol))
    assert hist.stopped == 'converged'
    sse = np.array(hist.sse)

    floor = np.finfo(float).eps * np.sum(B ** 2)     # the SSE's round-off

    def met(end):                      # the rule on the window ending at step `end`
        w = sse[end - k:end + 1]
        return w.max() - w.min() <= max(rtol * w.max(), floor)

    assert met(len(sse) - 1)
    assert not any(met(e) for e in range(k, len(sse) - 1))
    # with a cap below that step count the run reports the cap
    capped = STLayer(2, 1, s_T=3.0, s_S=3.0, weights=np.full((2, 1), 0.5))
    h2 = capped.fit(X, B, STTrainConfig(epochs=k + 1, lr=0.2, window=k, rtol=rtol))
    assert h2.stopped == 'epochs' and h2.steps == k + 1


def test_adaptation_is_unbounded_unless_bounds_are_given():
    cfg = STTrainConfig(adapt_s='select')
    assert cfg.ln_s_bounds() == LN_S_RANGE
    # data that call for a larger s than the bound: the bound holds and is reported
    X, W, B = _generated(10.0)
    layer = STLayer(2, 1, s_T=1.0, s_S=1.0, weights=W)
    hist = layer.fit(X, B, STTrainConfig(epochs=200, lr=0.2, adapt_s='select', s_max=4.0))
    assert hist.at_limit and layer.s_T == pytest.approx(4.0, rel=1e-12)
    free = STLayer(2, 1, s_T=1.0, s_S=1.0, weights=W)
    h_free = free.fit(X, B, STTrainConfig(epochs=200, lr=0.2, adapt_s='select'))
    assert not h_free.at_limit and free.s_T > 4.0


def test_gradient_mode_steps_ln_s_by_the_analytic_derivative():
    # one step of the gradient mode, by hand: u <- u - lr_s * s * dSSE/ds per parameter
    rng = np.random.default_rng(8)
    X = rng.uniform(size=(5, 3))
    B = rng.uniform(size=(5, 2))
    W = rng.uniform(size=(3, 2))
    s_T, s_S, lr_s = 2.0, 0.5, 0.3
    _, _, ds_T, ds_S = STLayer(3, 2, s_T=s_T, s_S=s_S, weights=W).gradients(X, B)
    layer = STLayer(3, 2, s_T=s_T, s_S=s_S, weights=W)
    layer.fit(X, B, STTrainConfig(epochs=1, lr=0.1, adapt_s='gradient', lr_s=lr_s,
                                  corresponding=False))
    assert np.log(layer.s_T) == pytest.approx(np.log(s_T) - lr_s * s_T * ds_T, rel=1e-12)
    assert np.log(layer.s_S) == pytest.approx(np.log(s_S) - lr_s * s_S * ds_S, rel=1e-12)
    # corresponding: one parameter, derivative dSSE/ds_T + dSSE/ds_S at s_T = s_S
    _, _, dT, dS = STLayer(3, 2, s_T=2.0, s_S=2.0, weights=W).gradients(X, B)
    tied = STLayer(3, 2, s_T=2.0, s_S=2.0, weights=W)
    tied.fit(X, B, STTrainConfig(epochs=1, lr=0.1, adapt_s='gradient', lr_s=lr_s))
    assert np.log(tied.s_T) == pytest.approx(np.log(2.0) - lr_s * 2.0 * (dT + dS), rel=1e-12)
    assert tied.s_S == tied.s_T


def test_line_search_never_raises_the_sse():
    rng = np.random.default_rng(9)
    X = rng.uniform(size=(10, 4))
    B = rng.uniform(size=(10, 2))
    plain = STLayer(4, 2, s_T=0.05, s_S=0.05, weights=np.full((4, 2), 0.5))
    h_plain = plain.fit(X, B, STTrainConfig(epochs=60, lr=3.0))
    assert np.any(np.diff(h_plain.sse) > 0)           # a step too long for plain GD
    safe = STLayer(4, 2, s_T=0.05, s_S=0.05, weights=np.full((4, 2), 0.5))
    h_safe = safe.fit(X, B, STTrainConfig(epochs=60, lr=3.0, line_search=True))
    assert np.all(np.diff(h_safe.sse) <= 0)
    assert h_safe.sse[-1] < h_safe.sse[0]


def test_fixed_s_is_kept_exactly():
    layer = STLayer(2, 1, s_T=1e-6, s_S=3e-7, seed=0)
    hist = layer.fit(np.eye(2), np.array([[0.2], [0.7]]), STTrainConfig(epochs=3, lr=0.1))
    assert layer.s_T == 1e-6 and layer.s_S == 3e-7
    assert hist.s_T == [1e-6] * 4


def test_weights_stay_in_unit_interval():
    rng = np.random.default_rng(6)
    X = rng.uniform(size=(10, 4))
    B = np.ones((10, 1))
    layer = STLayer(4, 1, s_T=0.5, s_S=0.5, seed=0)
    layer.fit(X, B, STTrainConfig(epochs=20, lr=50.0))
    assert layer.weights.min() >= 0.0 and layer.weights.max() <= 1.0


def test_bad_inputs():
    with pytest.raises(ValueError, match='s_T must be a finite number > 0, got -1.0'):
        STLayer(2, 1, s_T=-1.0)
    with pytest.raises(TypeError, match='n_inputs must be an int, got str'):
        STLayer('2', 1)
    layer = STLayer(2, 1)
    with pytest.raises(ValueError, match=r'X must have 2 columns, got shape \(3, 3\)'):
        layer.forward(np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r'X must contain finite values in \[0, 1\]'):
        layer.forward(np.full((1, 2), 2.0))
    with pytest.raises(ValueError, match="adapt_s must be one of \\['none', 'gradient', "
                                         "'select'\\], got 'magic'"):
        STTrainConfig(adapt_s='magic')
    with pytest.raises(ValueError, match='X and B must have the same number of rows, got 3 '
                                         'and 2'):
        layer.fit(np.zeros((3, 2)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match=r'weights must have shape \(2, 1\), got \(3, 1\)'):
        STLayer(2, 1, weights=np.zeros((3, 1)))
    with pytest.raises(ValueError, match='corresponding=True needs s_T == s_S, got s_T=0.5 '
                                         'and s_S=2.0'):
        STLayer(2, 1, s_T=0.5, s_S=2.0).fit(np.zeros((1, 2)), np.zeros((1, 1)),
                                            STTrainConfig(adapt_s='select'))
    with pytest.raises(ValueError, match='select_shrink must be in \\(0, 1\\), got 1.5'):
        STTrainConfig(select_shrink=1.5)
    with pytest.raises(ValueError, match='s_min must be < s_max, got 5.0 and 2.0'):
        STTrainConfig(s_min=5.0, s_max=2.0)
    with pytest.raises(TypeError, match='window must be an int, got float'):
        STTrainConfig(window=2.0)


def test_convergence_rule_counts_round_off_jitter_as_steady():
    # an SSE at the data's round-off that jitters by 1e-5 of itself is steady once the
    # floor (eps * sum(B**2)) is given; without the floor the relative rule calls it moving
    cfg = STTrainConfig(epochs=10, window=4, rtol=1e-6)
    sse = [8e-23, 8e-23 * (1 + 1e-5), 8e-23, 8e-23 * (1 - 1e-5), 8e-23]
    ln_s = [[math.log(10.0)] * 2] * 5
    assert not STLayer._converged(sse, ln_s, cfg)
    assert STLayer._converged(sse, ln_s, cfg, floor=np.finfo(float).eps * 2.0)
    # a floor never hides a real fall
    falling = [1e-3, 5e-4, 2e-4, 1e-4, 5e-5]
    assert not STLayer._converged(falling, ln_s, cfg, floor=np.finfo(float).eps * 2.0)
