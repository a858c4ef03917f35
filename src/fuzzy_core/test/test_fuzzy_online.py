"""One-pass learning of the fuzzy eye-arm models (issue 18): partial_fit equals the batch solvers.

The independent reference of every kind is computed from scratch on the examples seen so
far by the batch solvers (:func:`fuzzy_core.fre.coat`, :func:`fuzzy_core.fre.
greatest_solution`, :func:`fuzzy_core.compositions.alpha_m` / ``alpha_0`` and a fresh
:class:`fuzzy_core.mbms.MBMS` fed with the compressed targets), never by the model.
"""

import numpy as np
import pytest

from fuzzy_core.compositions import alpha_0, alpha_m
from fuzzy_core.eye_arm import FUZZY_KINDS, EyeArmModel, make_model
from fuzzy_core.fre import coat, greatest_solution
from fuzzy_core.mbms import MBMS, MBMSConfig

FUZZY = list(FUZZY_KINDS)
S = 10.0  # the models' default Frank parameter


def _images(p, m, seed):
    """Random images: a noisy background (its MIN varies) and 3-6 dark 'arm' pixels."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 0.15, size=(p, m))
    for k in range(p):
        idx = rng.choice(m, size=rng.integers(3, 7), replace=False)
        X[k, idx] = rng.uniform(0.5, 1.0, size=len(idx))
    Y = rng.uniform(0.0, 1.0, size=(p, 2))
    return X, Y


def _reference(kind, X, Y, band=None, margin=0.05, threshold=0.04):
    """Weights of ``kind`` on (X, Y) by the batch solvers, and the band (lo, hi)."""
    if band is None:
        Yc, tr = coat(Y, X, margin)
        lo, hi = tr.lo, tr.hi
    else:
        lo, hi = band
        Yc = lo + (hi - lo) * Y
    if kind == 'maxt_frank':
        return greatest_solution(X, Yc, 'maxt', s=S), (lo, hi)
    W = greatest_solution(X, Yc)
    learner = MBMS(X.shape[1], Y.shape[1], MBMSConfig(threshold=threshold))
    w_mbms, filt = learner.fit(X, Yc)
    return {'maxmin_alpha': W, 'maxmin_alpha_m': alpha_m(X, Yc),
            'maxmin_alpha_0': alpha_0(X, Yc), 'maxmin_mbms': W * filt[:, None],
            'mbms': w_mbms}[kind], (lo, hi)


@pytest.mark.parametrize('kind', FUZZY)
@pytest.mark.parametrize('seed', [0, 1, 2])
def test_every_prefix_of_partial_fit_equals_the_batch_solvers(kind, seed):
    X, Y = _images(40, 24, seed)
    model = make_model(kind)
    for k in range(len(X)):
        model.partial_fit(X[k], Y[k])
        W_ref, band = _reference(kind, X[:k + 1], Y[:k + 1])
        assert model.band == band
        np.testing.assert_array_equal(model.weights, W_ref)
        assert model.n_examples == k + 1
    # the sequence moved the band, so the recomputation path was exercised
    assert model.band_moves >= 1
    batch = make_model(kind)
    batch.fit(X, Y)
    np.testing.assert_array_equal(model.weights, batch.weights)
    np.testing.assert_array_equal(model.predict(X), batch.predict(X))


@pytest.mark.parametrize('kind', FUZZY)
def test_partial_fit_with_a_fixed_band_never_recomputes_and_equals_the_batch(kind):
    X, Y = _images(60, 30, seed=5)
    band = (0.2, 0.45)
    model = make_model(kind, band=band)
    for x, y in zip(X, Y, strict=True):
        model.partial_fit(x, y)
    assert model.band_moves == 0
    W_ref, _ = _reference(kind, X, Y, band=band)
    np.testing.assert_array_equal(model.weights, W_ref)


@pytest.mark.parametrize('kind', FUZZY)
def test_fit_then_partial_fit_equals_fit_on_all(kind):
    X, Y = _images(50, 20, seed=7)
    model = make_model(kind, threshold=0.06, coat_margin=0.1)
    model.fit(X[:20], Y[:20])
    for x, y in zip(X[20:], Y[20:], strict=True):
        model.partial_fit(x, y)
    W_ref, band = _reference(kind, X, Y, margin=0.1, threshold=0.06)
    assert model.band == band
    np.testing.assert_array_equal(model.weights, W_ref)


def test_an_example_that_raises_the_noise_level_moves_the_band_and_rebuilds():
    X, Y = _images(10, 12, seed=3)
    model = make_model('maxmin_alpha')
    model.fit(X, Y)
    before = model.band
    x = np.full(12, 0.3)          # MIN_i x = 0.3 > MAX_k MIN_i X (<= 0.15): new noise level
    x[0] = 0.9
    model.partial_fit(x, np.array([0.4, 0.6]))
    assert model.band_moves == 1 and model.band[0] > before[0]
    X2, Y2 = np.vstack([X, x]), np.vstack([Y, [0.4, 0.6]])
    np.testing.assert_array_equal(model.weights, _reference('maxmin_alpha', X2, Y2)[0])
    # an example inside the levels leaves the band where it is
    x = X[0].copy()
    model.partial_fit(x, np.array([0.5, 0.5]))
    assert model.band_moves == 1


def test_the_buffer_keeps_every_example_in_order_with_amortised_growth():
    X, Y = _images(100, 8, seed=4)
    model = make_model('maxmin_alpha')
    reallocations, last = 0, None
    for x, y in zip(X, Y, strict=True):
        model.partial_fit(x, y)
        buf = model._Xbuf
        if buf is not last:
            reallocations, last = reallocations + 1, buf
    # capacity doubles: log2(100 / 8) + 1 allocations, not one copy per example
    assert reallocations <= 5
    d = model.to_arrays()
    np.testing.assert_array_equal(d['state_X'], X)
    np.testing.assert_array_equal(d['state_Y'], Y)


@pytest.mark.parametrize('kind', FUZZY)
def test_saved_arrays_keep_their_meaning_and_learning_resumes_after_restore(kind):
    X, Y = _images(30, 16, seed=8)
    model = make_model(kind)
    for x, y in zip(X[:18], Y[:18], strict=True):
        model.partial_fit(x, y)
    d = model.to_arrays()
    # same arrays as before: the MBMS state is the one of an MBMS fed compressed targets
    Yc, _ = coat(Y[:18], X[:18], 0.05)
    ref = MBMS(16, 2)
    ref.fit(X[:18], Yc)
    np.testing.assert_array_equal(d['state_mbms_raw_weights'], ref.raw_weights)
    np.testing.assert_array_equal(d['state_mbms_counter'], ref.counter)
    np.testing.assert_array_equal(d['state_W_great'],
                                  greatest_solution(X[:18], Yc, 'maxt', s=S)
                                  if kind == 'maxt_frank' else greatest_solution(X[:18], Yc))
    clone = EyeArmModel.from_arrays(d)
    for x, y in zip(X[18:], Y[18:], strict=True):
        model.partial_fit(x, y)
        clone.partial_fit(x, y)
    np.testing.assert_array_equal(clone.weights, model.weights)
    np.testing.assert_array_equal(clone.weights, _reference(kind, X, Y)[0])


def test_an_inconsistent_state_is_refused_with_a_clear_error():
    X, Y = _images(12, 10, seed=9)
    model = make_model('maxmin_mbms')
    model.fit(X, Y)
    d = model.to_arrays()
    bad = dict(d, state_mbms_raw_weights=d['state_mbms_raw_weights'] + 0.1)
    with pytest.raises(ValueError, match='saved MBMS arrays are not those of the saved '
                                         'examples'):
        EyeArmModel.from_arrays(bad)
    bad = dict(d, state_band=np.array([0.3, 0.4]))
    with pytest.raises(ValueError, match='is not the COAT band'):
        EyeArmModel.from_arrays(bad)
    bad = dict(d, state_band=np.array([0.6, 0.4]))
    with pytest.raises(ValueError, match='band must be'):
        EyeArmModel.from_arrays(bad)
