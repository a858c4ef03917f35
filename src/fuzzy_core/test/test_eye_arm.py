"""Tests of the eye-arm models (the models the robot runs)."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from fuzzy_core.compositions import alpha, alpha_0, alpha_m, maxt
from fuzzy_core.eye_arm import (
    FUZZY_KINDS,
    MODEL_KINDS,
    EyeArmModel,
    NotFittedError,
    cross_validate,
    make_model,
)
from fuzzy_core.mbms import MBMS

FUZZY = list(FUZZY_KINDS)


def _scene(p=24, m=30, n=2, seed=0, arm_lo=0.6, noise=0.03, arm_pixels=None):
    """Images with a clean background (<= noise) and a few dark 'arm' pixels per image.

    Pixels 0..4 are never covered by the arm (outside its envelope).
    """
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, noise, size=(p, m))
    arm = np.zeros((p, m), dtype=bool)
    for k in range(p):
        idx = rng.choice(np.arange(5, m), size=4, replace=False) if arm_pixels is None \
            else arm_pixels[k]
        arm[k, idx] = True
    X[arm] = rng.uniform(arm_lo, 1.0, size=arm.sum())
    W_true = rng.uniform(0.25, 0.5, size=(m, n))
    return X, W_true


def _maxmin_naive(X, W):
    return np.max(np.minimum(X[:, :, None], W[None, :, :]), axis=1)


@pytest.mark.parametrize('kind', ['maxmin_alpha', 'maxmin_alpha_m'])
def test_alpha_models_solve_a_solvable_system_exactly(kind):
    X, W_true = _scene()
    lo, hi = 0.2, 0.55
    Yc = _maxmin_naive(X, W_true)
    Y = (Yc - lo) / (hi - lo)
    model = make_model(kind, band=(lo, hi))
    summary = model.fit(X, Y)
    # substitution: X o W reproduces the compressed targets, predict the raw ones
    np.testing.assert_allclose(_maxmin_naive(X, model.weights), Yc, atol=1e-12)
    np.testing.assert_allclose(model.predict(X), Y, atol=1e-12)
    np.testing.assert_allclose(summary.train_rmse, 0.0, atol=1e-12)
    assert summary.epochs == 1


def test_alpha_model_with_automatic_coat_band():
    # arm pixels above the band, background below it: any affine image of a solvable
    # system is solvable, so the automatically compressed targets are solved exactly
    X, W_true = _scene(seed=1, arm_lo=0.9)
    Y = (_maxmin_naive(X, W_true) - 0.25) / 0.25
    model = make_model('maxmin_alpha')
    model.fit(X, Y)
    lo, hi = model.band
    noise = np.max(np.min(X, axis=1))
    info = np.min(np.max(X, axis=1))
    assert noise < lo < hi < info                          # eq. 6.3
    np.testing.assert_allclose(model.decompress(model.compress(Y)), Y, atol=1e-12)
    np.testing.assert_allclose(_maxmin_naive(X, model.weights), model.compress(Y), atol=1e-12)
    np.testing.assert_allclose(model.predict(X), Y, atol=1e-12)


def test_weights_equal_the_compositions_of_the_compressed_system():
    X, W_true = _scene(seed=2)
    Y = (_maxmin_naive(X, W_true) - 0.2) / 0.35
    for kind, fn in (('maxmin_alpha', alpha), ('maxmin_alpha_m', alpha_m),
                     ('maxmin_alpha_0', alpha_0)):
        model = make_model(kind, band=(0.2, 0.55))
        model.fit(X, Y)
        np.testing.assert_allclose(model.weights, fn(X, model.compress(Y)))
    # alpha_m: the 1's of alpha replaced by max Y (eq. 6.4), outputs unchanged
    a = make_model('maxmin_alpha', band=(0.2, 0.55))
    am = make_model('maxmin_alpha_m', band=(0.2, 0.55))
    a.fit(X, Y)
    am.fit(X, Y)
    Yc = a.compress(Y)
    expect = np.where(a.weights >= 1.0, Yc.max(axis=0)[None, :], a.weights)
    np.testing.assert_allclose(am.weights, expect)
    np.testing.assert_allclose(am.predict(X), a.predict(X))


def test_maxmin_mbms_is_alpha_times_filter_and_ignores_objects_outside_envelope():
    # every posture is shown twice (examples k and k + 12), so each arm pixel changes at
    # least twice (dark, then light again) and MBMS keeps it in the filter
    rng = np.random.default_rng(30)
    postures = [rng.choice(np.arange(5, 30), size=4, replace=False) for _ in range(12)]
    X, W_true = _scene(seed=3, arm_pixels=postures + postures)
    Y = (_maxmin_naive(X, W_true) - 0.2) / 0.35
    a = make_model('maxmin_alpha', band=(0.2, 0.55))
    f = make_model('maxmin_mbms', band=(0.2, 0.55))
    raw = make_model('mbms', band=(0.2, 0.55))
    for model in (a, f, raw):
        model.fit(X, Y)
    learner = MBMS(X.shape[1], 2)
    learner.fit(X, f.compress(Y))
    np.testing.assert_array_equal(f.mbms_filter, learner.filter)
    np.testing.assert_allclose(f.weights, a.weights * learner.filter[:, None])
    np.testing.assert_allclose(raw.weights, learner.weights)
    assert np.all(learner.filter[:5] == 0.0)               # never covered by the arm
    # same outputs as alpha alone on the training images (sec. 6.3.3)
    np.testing.assert_allclose(f.predict(X), a.predict(X), atol=1e-12)
    # a dark object outside the arm's envelope changes alpha's output, not the filtered one
    Xo = X.copy()
    Xo[:, :5] = 0.95
    assert np.max(np.abs(a.predict(Xo) - a.predict(X))) > 0.1
    np.testing.assert_allclose(f.predict(Xo), f.predict(X), atol=1e-12)


def test_maxt_frank_greatest_solution_is_exact_on_a_maxt_system():
    X, W_true = _scene(seed=4, arm_lo=0.7)
    s = 10.0
    Yc = maxt(X, W_true, s)
    lo, hi = float(Yc.min()) - 0.01, float(Yc.max()) + 0.01
    model = make_model('maxt_frank', band=(lo, hi), s=s)
    model.fit(X, (Yc - lo) / (hi - lo))
    np.testing.assert_allclose(maxt(X, model.weights, s), Yc, atol=1e-9)
    # greatest: the true W is below the computed one
    assert np.all(W_true <= model.weights + 1e-9)


def test_maxt_frank_interpolates_grey_levels():
    # one pixel whose grey level encodes the command: MAX-MIN output can only take trained
    # values, MAX-T varies continuously in between
    x_levels = np.array([0.6, 0.8, 1.0])
    X = np.column_stack([x_levels, np.zeros(3)])
    Y = np.array([[0.0], [0.5], [1.0]])
    mt = make_model('maxt_frank', band=(0.1, 0.6), s=10.0)
    mt.fit(X, Y)
    grid = np.column_stack([np.linspace(0.6, 1.0, 9), np.zeros(9)])
    pred = mt.predict(grid)[:, 0]
    assert np.all(np.diff(pred) >= -1e-12)
    assert len(np.unique(np.round(pred, 9))) > 3


def test_maxt_refinement_lowers_training_error_on_an_unsolvable_system():
    rng = np.random.default_rng(5)
    X, W_true = _scene(seed=5, arm_lo=0.7)
    Yc = maxt(X, W_true, 10.0)
    lo, hi = float(Yc.min()) - 0.01, float(Yc.max()) + 0.01
    Y = np.clip((Yc - lo) / (hi - lo) + rng.normal(0, 0.08, size=Yc.shape), 0, 1)
    plain = make_model('maxt_frank', band=(lo, hi))
    refined = make_model('maxt_frank', band=(lo, hi), refine_epochs=40, refine_lr=0.2)
    e0 = plain.fit(X, Y)
    e1 = refined.fit(X, Y)
    assert e1.epochs == 41
    assert np.all(np.diff(e1.history) <= 1e-12)
    assert float(np.mean(e1.train_rmse)) < float(np.mean(e0.train_rmse))
    assert refined.weights.min() >= 0.0 and refined.weights.max() <= 1.0


@pytest.mark.parametrize('kind', FUZZY)
def test_incremental_equals_batch(kind):
    X, W_true = _scene(seed=6)
    Y = np.clip((_maxmin_naive(X, W_true) - 0.2) / 0.35, 0, 1)
    batch = make_model(kind)
    batch.fit(X, Y)
    inc = make_model(kind)
    for x, y in zip(X, Y, strict=True):
        inc.partial_fit(x, y)
    assert inc.band == pytest.approx(batch.band)
    np.testing.assert_allclose(inc.weights, batch.weights, atol=1e-12)
    np.testing.assert_allclose(inc.predict(X), batch.predict(X), atol=1e-12)


def test_incremental_alpha_is_minimum_over_examples_with_fixed_band():
    X, W_true = _scene(seed=7)
    Y = (_maxmin_naive(X, W_true) - 0.2) / 0.35
    model = make_model('maxmin_alpha', band=(0.2, 0.55))
    running = np.ones((X.shape[1], 2))
    for x, y in zip(X, Y, strict=True):
        model.partial_fit(x, y)
        yc = 0.2 + 0.35 * y
        term = np.where(x[:, None] <= yc[None, :], 1.0, yc[None, :])   # eq. 2.9
        running = np.minimum(running, term)
        np.testing.assert_allclose(model.weights, running)


def test_classic_learns_and_refuses_partial_fit():
    rng = np.random.default_rng(8)
    X = rng.uniform(size=(40, 6))
    A = np.random.default_rng(9).uniform(-0.5, 0.5, size=(6, 2)) / 3
    Y = 0.5 + (X - 0.5) @ A
    model = make_model('classic', epochs=2000, seed=1)
    summary = model.fit(X, Y)
    assert summary.epochs == 2000
    assert len(summary.history) == 2000
    assert summary.history[-1] < summary.history[0]
    assert np.all(summary.train_rmse < 0.1 * Y.std(axis=0))
    with pytest.raises(NotImplementedError, match='classic model learns in batch only'):
        model.partial_fit(X[0], Y[0])


@pytest.mark.parametrize('kind', MODEL_KINDS)
def test_predict_shapes_and_range(kind):
    X, W_true = _scene(seed=9, p=10, m=12)
    Y = np.clip((_maxmin_naive(X, W_true) - 0.2) / 0.35, 0, 1)
    model = make_model(kind, epochs=20) if kind == 'classic' else make_model(kind)
    assert model.n_inputs is None
    model.fit(X, Y)
    assert (model.n_inputs, model.n_outputs) == (12, 2)
    P = model.predict(X)
    assert P.shape == (10, 2)
    assert P.min() >= 0.0 and P.max() <= 1.0
    assert model.predict(X[3]).shape == (2,)
    np.testing.assert_allclose(model.predict(X[3]), P[3])
    assert model.weights.shape == (12, 2)


@pytest.mark.parametrize('kind', MODEL_KINDS)
def test_arrays_round_trip(kind):
    X, W_true = _scene(seed=10, p=12, m=15)
    Y = np.clip((_maxmin_naive(X, W_true) - 0.2) / 0.35, 0, 1)
    opts = {'classic': {'epochs': 30}, 'rbf': {'width': 0.7}}.get(kind, {'threshold': 0.05})
    model = make_model(kind, **opts)
    model.fit(X[:8], Y[:8])
    d = model.to_arrays()
    assert all(isinstance(v, np.ndarray) and v.dtype != object for v in d.values())
    clone = EyeArmModel.from_arrays(d)
    assert clone.kind == kind and clone.options == model.options
    np.testing.assert_allclose(clone.predict(X), model.predict(X))
    np.testing.assert_allclose(clone.weights, model.weights)
    if kind != 'classic':
        for x, y in zip(X[8:], Y[8:], strict=True):
            model.partial_fit(x, y)
            clone.partial_fit(x, y)
        np.testing.assert_allclose(clone.weights, model.weights)
    # an unfitted model round-trips too
    empty = EyeArmModel.from_arrays(make_model(kind).to_arrays())
    assert empty.n_inputs is None


def test_bad_inputs_and_states():
    with pytest.raises(ValueError, match=r"unknown model kind 'foo'; accepted: \['classic', "):
        make_model('foo')
    with pytest.raises(TypeError, match=r"unknown option\(s\) \['epochs'\] for kind "
                                        r"'maxmin_alpha'"):
        make_model('maxmin_alpha', epochs=3)
    with pytest.raises(ValueError, match=r'band must be \(lo, hi\) with 0 <= lo < hi <= 1'):
        make_model('mbms', band=(0.5, 0.2))
    with pytest.raises(ValueError, match='s must be a finite number > 0 and != 1, got 1.0'):
        make_model('maxt_frank', s=1.0)
    model = make_model('maxmin_alpha')
    with pytest.raises(NotFittedError, match='maxmin_alpha model is not fitted'):
        model.predict(np.zeros((1, 3)))
    with pytest.raises(NotFittedError):
        _ = model.weights
    with pytest.raises(ValueError, match=r'X must contain finite values in \[0, 1\]'):
        model.fit(np.array([[0.5, 1.5]]), np.array([[0.5]]))
    with pytest.raises(ValueError, match='X and Y must have the same number of rows, got 2 '
                                         'and 1'):
        model.fit(np.zeros((2, 3)), np.zeros((1, 1)))
    X, W_true = _scene(seed=11, p=6, m=10)
    model.fit(X, np.full((6, 2), 0.5))
    with pytest.raises(ValueError, match=r"X must have 10 columns, got shape \(1, 7\)"):
        model.predict(np.zeros(7))
    with pytest.raises(ValueError, match=r'Y must have 2 columns, got shape \(1, 3\)'):
        model.partial_fit(X[0], np.zeros(3))
    with pytest.raises(ValueError, match=r'x and y must be 1-D'):
        model.partial_fit(X[:1], np.zeros(2))


def test_empty_coat_band_is_refused_without_changing_the_model():
    flat = np.full(6, 0.4)                      # MIN = MAX: no band between noise and arm
    model = make_model('maxmin_alpha')
    with pytest.raises(ValueError, match='COAT needs'):
        model.partial_fit(flat, np.array([0.5]))
    assert model.n_inputs is None
    X, W_true = _scene(seed=12, p=6, m=10)
    model.fit(X, np.full((6, 1), 0.5))
    before = model.weights
    with pytest.raises(ValueError, match='COAT needs'):
        model.partial_fit(np.full(10, 0.5), np.array([0.5]))   # its MAX is below the band
    np.testing.assert_array_equal(model.weights, before)
    assert model.predict(X).shape == (6, 1)
    with pytest.raises(ValueError, match='COAT needs'):
        model.fit(np.vstack([X, np.full(10, 0.5)]), np.full((7, 1), 0.5))
    np.testing.assert_array_equal(model.weights, before)
    # a fixed band needs no band estimate
    fixed = make_model('maxmin_alpha', band=(0.2, 0.5))
    fixed.partial_fit(flat, np.array([0.5]))
    assert fixed.n_inputs == 6


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), p=st.integers(2, 8), m=st.integers(2, 9),
       kind=st.sampled_from(['maxmin_alpha', 'maxmin_alpha_m', 'maxt_frank']))
def test_greatest_solution_is_a_subsolution(seed, p, m, kind):
    # law of the greatest (alpha / alpha_T) solution: X o W <= Y_c for any data, so the
    # decompressed predictions never exceed the targets
    rng = np.random.default_rng(seed)
    X = rng.uniform(size=(p, m))
    X[:, 0] = rng.uniform(0.9, 1.0, size=p)     # a band exists
    X[:, 1] = rng.uniform(0.0, 0.05, size=p)
    Y = rng.uniform(size=(p, 2))
    model = make_model(kind)
    model.fit(X, Y)
    Yc = model.compress(Y)
    P = _maxmin_naive(X, model.weights) if kind != 'maxt_frank' else maxt(X, model.weights, 10.0)
    assert np.all(P <= Yc + 1e-9)
    assert np.all(model.predict(X) <= Y + 1e-9)


def test_classic_weight_decay_option_reaches_the_layer_and_round_trips():
    rng = np.random.default_rng(5)
    X = rng.uniform(size=(12, 6))
    Y = rng.uniform(0.2, 0.8, size=(12, 2))
    plain = make_model('classic', epochs=300, seed=1)
    decayed = make_model('classic', epochs=300, seed=1, weight_decay=0.5)
    plain.fit(X, Y)
    decayed.fit(X, Y)
    assert np.sum(decayed.weights ** 2) < np.sum(plain.weights ** 2)
    clone = EyeArmModel.from_arrays(decayed.to_arrays())
    assert clone.options.weight_decay == 0.5
    np.testing.assert_array_equal(clone.predict(X), decayed.predict(X))
    with pytest.raises(ValueError, match='weight_decay must be a finite number >= 0, got -1'):
        make_model('classic', weight_decay=-1)


# -- cross-validation ------------------------------------------------------------------
def test_cross_validate_equals_hand_written_folds():
    """5 examples, 2 folds: {0, 2, 4} and {1, 3}, each predicted by a model of the other."""
    rng = np.random.default_rng(3)
    X, Y = rng.uniform(0.0, 1.0, (5, 6)), rng.uniform(0.2, 0.8, (5, 2))
    pred = np.zeros_like(Y)
    for held, rest in (([0, 2, 4], [1, 3]), ([1, 3], [0, 2, 4])):
        model = make_model('maxmin_alpha_0')
        model.fit(X[rest], Y[rest])
        pred[held] = np.clip(model.predict(X[held]), 0.0, 1.0)
    expected = np.sqrt(((pred - Y) ** 2).mean(axis=0))
    np.testing.assert_allclose(cross_validate('maxmin_alpha_0', X, Y, k=2), expected)


def test_cross_validate_of_repeated_patterns_is_exact():
    """Every held-out eye is seen in the other folds with the same command: no error."""
    X = np.tile(np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5]]), (4, 1))
    Y = np.tile(np.array([[0.3], [0.7]]), (4, 1))
    np.testing.assert_allclose(cross_validate('maxmin_alpha', X, Y, k=4), [0.0], atol=1e-12)


def test_cross_validate_of_an_unseen_pattern_errs():
    """Leave-one-out over two different eyes: each is predicted without its own example."""
    X = np.array([[1.0, 0.0], [0.0, 1.0]])
    Y = np.array([[0.9], [0.1]])
    assert cross_validate('maxmin_alpha', X, Y, k=2)[0] > 0.1


@pytest.mark.parametrize('k', [1, 6, 2.5, True])
def test_cross_validate_refuses_bad_fold_counts(k):
    X, Y = np.full((5, 2), 0.5), np.full((5, 1), 0.5)
    with pytest.raises(ValueError, match=r'k must be an int in \[2, 5\] for 5 examples'):
        cross_validate('maxmin_alpha', X, Y, k=k)


# -- the RBF network (beyond the thesis) -------------------------------------------------
def test_rbf_hand_worked_two_examples():
    """Two images at distance 1: sigma = width * 1, phi(c0, c1) = exp(-1/2)."""
    X = np.array([[0.0, 0.0], [1.0, 0.0]])
    Y = np.array([[0.2], [0.6]])
    model = make_model('rbf', width=1.0, ridge=0.0)
    model.fit(X, Y)
    e = np.exp(-0.5)
    # (Phi) a = Y - 0.4 with Phi = [[1, e], [e, 1]]: a = (-0.2, 0.2) / (1 - e)
    a = np.array([-0.2, 0.2]) / (1.0 - e)
    np.testing.assert_allclose(model.predict(X).ravel(), [0.2, 0.6], atol=1e-9)
    x = np.array([0.5, 0.5])         # at squared distance 0.5 from both centres
    expected = 0.4 + np.exp(-0.25) * a.sum()
    np.testing.assert_allclose(model.predict(x), [expected], atol=1e-12)
    np.testing.assert_allclose(model.predict(np.array([0.5, 0.0])), [0.4], atol=1e-12)


def test_rbf_interpolates_without_ridge_and_smooths_with_it():
    rng = np.random.default_rng(4)
    X, Y = rng.uniform(0, 1, (20, 8)), rng.uniform(0.1, 0.9, (20, 2))
    exact = make_model('rbf', width=0.5, ridge=0.0)
    exact.fit(X, Y)
    np.testing.assert_allclose(exact.predict(X), Y, atol=1e-6)
    smooth = make_model('rbf', width=0.5, ridge=10.0)
    smooth.fit(X, Y)
    assert np.abs(smooth.predict(X) - Y.mean(0)).max() < np.abs(Y - Y.mean(0)).max()


def test_rbf_partial_fit_equals_fit_and_weights_are_mean_gradients():
    rng = np.random.default_rng(5)
    X, Y = rng.uniform(0, 1, (12, 5)), rng.uniform(0.3, 0.7, (12, 2))
    batch = make_model('rbf', width=2.0, ridge=1e-2)
    batch.fit(X, Y)
    online = make_model('rbf', width=2.0, ridge=1e-2)
    for x, y in zip(X, Y, strict=True):
        online.partial_fit(x, y)
    np.testing.assert_allclose(online.predict(X), batch.predict(X), atol=1e-12)
    # weights: mean over the training images of d y / d x, by central differences of the
    # unclipped output (the outputs stay inside (0, 1) here)
    h, grads = 1e-6, np.zeros((5, 2))
    for i in range(12):
        for m in range(5):
            up, down = X[i].copy(), X[i].copy()
            up[m] += h
            down[m] -= h
            grads[m] += (batch._predict(up[None])[0] - batch._predict(down[None])[0]) / (2 * h)
    np.testing.assert_allclose(batch.weights, grads / 12, rtol=1e-5, atol=1e-8)


@pytest.mark.parametrize('options, message', [({'width': 0.0}, 'width must be'),
                                              ({'ridge': -1.0}, 'ridge must be'),
                                              ({'width': float('nan')}, 'width must be')])
def test_rbf_refuses_bad_options(options, message):
    with pytest.raises(ValueError, match=message):
        make_model('rbf', **options)


def test_mbms_model_options_winner_readout_and_listing_rule():
    # two pixels, band (0, 1) so compress/decompress are the identity
    X = np.array([[0.9, 0.0], [0.0, 0.9], [0.9, 0.0], [0.0, 0.9]])
    Y = np.array([[0.6], [0.3], [0.6], [0.3]])
    fig = make_model('mbms', band=(0.0, 1.0))
    win = make_model('mbms', band=(0.0, 1.0), mbms_readout='winner')
    for model in (fig, win):
        model.fit(X, Y)
    # pixel 0: darker (counter 1, w 0.6), lighter (2), same (min 0.6), lighter (3);
    # pixel 1: same as the reference 0 (w min(0, 0.6) = 0), darker (1, w 0.3), lighter (2),
    # same (min 0.3)
    np.testing.assert_allclose(fig.weights[:, 0], [0.6, 0.3])
    probe = np.array([[0.4, 0.1]])
    # MAX-MIN: max(min(0.4, 0.6), min(0.1, 0.3)) = 0.4; winner: pixel 0 wins, weight 0.6
    np.testing.assert_allclose(fig.predict(probe), [[0.4]])
    np.testing.assert_allclose(win.predict(probe), [[0.6]])
    # counters (3, 2) of 4 examples: Fig. 6.18 keeps both pixels (neither counter is 4),
    # the listing's s == max(s) resets pixel 0
    lst = make_model('mbms', band=(0.0, 1.0), mbms_changed_every_example='max_counter')
    lst.fit(X, Y)
    np.testing.assert_allclose(lst.weights[:, 0], [0.0, 0.3])
    clone = EyeArmModel.from_arrays(win.to_arrays())
    assert clone.options.mbms_readout == 'winner'
    np.testing.assert_allclose(clone.predict(probe), [[0.6]])
    with pytest.raises(ValueError, match="mbms_readout must be one of \\['maxmin', 'winner'\\]"):
        make_model('mbms', mbms_readout='first')
    with pytest.raises(ValueError, match='mbms_changed_every_example must be one of'):
        make_model('maxmin_mbms', mbms_changed_every_example='always')


def test_every_kind_is_registered_by_its_family_module():
    # the families the module docstrings name: classic, MAX-MIN (five kinds), MAX-T, RBF
    from fuzzy_core.eye_arm import ClassicModel, MaxMinModel, MaxTFrankModel, RBFModel
    from fuzzy_core.eye_arm.base import _register
    family = {'classic': ClassicModel, 'maxmin_alpha': MaxMinModel,
              'maxmin_alpha_m': MaxMinModel, 'maxmin_alpha_0': MaxMinModel,
              'maxmin_mbms': MaxMinModel, 'mbms': MaxMinModel,
              'maxt_frank': MaxTFrankModel, 'rbf': RBFModel}
    assert sorted(family) == sorted(MODEL_KINDS)
    for kind, cls in family.items():
        model = make_model(kind)
        assert isinstance(model, cls) and model.kind == kind
    assert not isinstance(make_model('maxt_frank'), MaxMinModel)

    class Stray(EyeArmModel):
        kind = 'stray'

    with pytest.raises(ValueError, match="kind 'stray' of Stray is not one of \\['classic'"):
        _register(Stray)
    with pytest.raises(ValueError, match="unknown model kind 'stray'"):
        make_model('stray')
