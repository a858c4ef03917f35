"""Tests of the progress callback of the eye-arm fits and of the cross-validation.

The callback reports the epochs of a fit and can stop it (how the neuron's train action is
cancelled); without it, and with it, a fit computes the same model.
"""

import numpy as np
import pytest

from fuzzy_core.eye_arm import FitProgress, cross_validate, make_model


class Stop(Exception):
    """What the tests' callbacks raise to stop a fit."""


def _examples(p=20, m=12, n=2, seed=3):
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 1.0, size=(p, m))
    Y = rng.uniform(0.1, 0.9, size=(p, n))
    return X, Y


def _collect():
    steps = []

    def progress(step):
        steps.append((step.epoch, step.epochs, step.train_rmse()))

    return steps, progress


@pytest.mark.parametrize('options', [{}, {'compressed_output': True, 'lr': 0.5}])
def test_classic_reports_every_epoch_and_fits_the_same_model(options):
    X, Y = _examples()
    plain = make_model('classic', epochs=60, seed=4, **options)
    summary_plain = plain.fit(X, Y)
    steps, progress = _collect()
    watched = make_model('classic', epochs=60, seed=4, **options)
    summary = watched.fit(X, Y, progress)
    np.testing.assert_array_equal(watched.weights, plain.weights)
    np.testing.assert_array_equal(watched.predict(X), plain.predict(X))
    assert summary.history == summary_plain.history
    assert summary.epochs == 60
    assert [s[0] for s in steps] == list(range(1, 61))
    assert {s[1] for s in steps} == {60}
    # the last step's error is that of the weights the fit kept: the summary's
    np.testing.assert_allclose(steps[-1][2], summary.train_rmse, rtol=0, atol=1e-12)
    # and each step's error is that of the kept weights: it matches the history (SSE
    # of the kept weights, overall) wherever the predictions need no clipping
    overall = [float(np.sqrt(np.mean(s[2] ** 2))) for s in steps]
    if not options:
        np.testing.assert_allclose(overall, summary.history, rtol=1e-9)


def test_classic_callback_raising_stops_the_fit_and_keeps_the_weights():
    X, Y = _examples()
    model = make_model('classic', epochs=40, seed=1)
    model.fit(X, Y)
    before = model.predict(X).copy()
    seen = []

    def progress(step):
        seen.append(step.epoch)
        if step.epoch == 5:
            raise Stop

    other = make_model('classic', epochs=4000, seed=2)
    with pytest.raises(Stop):
        other.fit(X, Y, progress)
    assert seen == [1, 2, 3, 4, 5]

    def stop_at_once(step):
        raise Stop

    with pytest.raises(Stop):    # a fitted model stopped in a new fit keeps its weights
        model.fit(X[:10, :5], Y[:10, :1], stop_at_once)
    np.testing.assert_array_equal(model.predict(X), before)
    assert (model.n_inputs, model.n_outputs) == (X.shape[1], Y.shape[1])


@pytest.mark.parametrize('kind', ['maxmin_alpha', 'maxmin_mbms', 'mbms', 'rbf', 'maxt_frank'])
def test_one_pass_fit_reports_once(kind):
    X, Y = _examples()
    steps, progress = _collect()
    model = make_model(kind)
    summary = model.fit(X, Y, progress)
    assert [(e, n) for e, n, _ in steps] == [(1, 1)]
    np.testing.assert_allclose(steps[0][2], summary.train_rmse, rtol=0, atol=1e-12)
    plain = make_model(kind)
    plain.fit(X, Y)
    np.testing.assert_array_equal(model.predict(X), plain.predict(X))


def test_maxt_frank_refinement_reports_each_epoch():
    X, Y = _examples()
    steps, progress = _collect()
    model = make_model('maxt_frank', refine_epochs=6)
    summary = model.fit(X, Y, progress)
    plain = make_model('maxt_frank', refine_epochs=6)
    plain.fit(X, Y)
    np.testing.assert_array_equal(model.weights, plain.weights)
    assert [(e, n) for e, n, _ in steps] == [(e, 7) for e in range(1, 8)]
    np.testing.assert_allclose(steps[-1][2], summary.train_rmse, rtol=0, atol=1e-12)
    great = make_model('maxt_frank')
    great.fit(X, Y)
    np.testing.assert_allclose(steps[0][2], great.fit(X, Y).train_rmse, rtol=0, atol=1e-12)
    # a kept step never raises the error
    overall = [float(np.sqrt(np.mean(s[2] ** 2))) for s in steps]
    assert overall[-1] <= overall[0] + 1e-12


@pytest.mark.parametrize('kind', ['classic', 'maxmin_alpha'])
def test_cross_validation_reports_folds_and_gives_the_same_errors(kind):
    X, Y = _examples()
    options = {'epochs': 30} if kind == 'classic' else {}
    calls = []
    got = cross_validate(kind, X, Y, k=4, progress=lambda f, k, step: calls.append(
        (f, k, None if step is None else step.epoch)), **options)
    np.testing.assert_array_equal(got, cross_validate(kind, X, Y, k=4, **options))
    starts = [f for f, k, e in calls if e is None]
    assert starts == [0, 1, 2, 3]
    assert {k for _, k, _ in calls} == {4}
    per_fold = {f: [e for g, _, e in calls if g == f and e is not None] for f in range(4)}
    expected = list(range(1, 31)) if kind == 'classic' else [1]
    assert all(epochs == expected for epochs in per_fold.values())


def test_cross_validation_stops_between_folds():
    X, Y = _examples()
    started = []

    def progress(fold, folds, step):
        if step is None:
            started.append(fold)
            if fold == 2:
                raise Stop

    with pytest.raises(Stop):
        cross_validate('maxmin_alpha', X, Y, k=5, progress=progress)
    assert started == [0, 1, 2]


def test_fit_progress_computes_the_error_once_on_demand():
    calls = []

    def rmse():
        calls.append(1)
        return np.array([0.1, 0.2])

    step = FitProgress(2, 9, rmse)
    assert calls == []
    assert step.train_rmse().tolist() == [0.1, 0.2]
    assert step.train_rmse().tolist() == [0.1, 0.2]
    assert calls == [1]
    assert repr(step) == 'FitProgress(epoch=2, epochs=9)'
