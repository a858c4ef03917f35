"""The online learner and the brain's online learning, without rclpy (issue 18, item 1)."""
from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
import threading

import numpy as np
import pytest

from eye_arm_nodes.cores.brain import EyeArmBrain
from eye_arm_nodes.cores.online import ONE_PASS_KINDS, OnlineLearner
from fuzzy_core.eye_arm import make_model

JOINTS = ('shoulder', 'elbow')


def data(n: int, m: int = 12, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Random eyes (n x m) and commands (n x 2) in [0, 1]."""
    rng = np.random.default_rng(seed)
    return rng.random((n, m)), rng.random((n, 2))


class ManualExecutor:
    """Holds the submitted jobs until the test runs them (a fake background worker)."""

    def __init__(self) -> None:
        self.jobs: list[tuple[Future, object, tuple]] = []

    def submit(self, fn, *args):
        future = Future()
        self.jobs.append((future, fn, args))
        return future

    def run_next(self) -> tuple:
        """Run the oldest waiting job; return its arguments."""
        future, fn, args = self.jobs.pop(0)
        future.set_result(fn(*args))
        return args


def naive_cv(kind: str, X: np.ndarray, Y: np.ndarray, k: int, **options) -> np.ndarray:
    """k-fold CV RMSE per joint, fold f = examples f, f + k, ...: batch fits, one per fold."""
    pred = np.empty_like(Y)
    for f in range(k):
        held = [i for i in range(len(X)) if i % k == f]
        rest = [i for i in range(len(X)) if i % k != f]
        model = make_model(kind, **options)
        model.fit(X[rest], Y[rest])
        pred[held] = np.clip(model.predict(X[held]), 0.0, 1.0)
    return np.sqrt(((pred - Y) ** 2).mean(axis=0))


def test_partial_fit_after_n_examples_is_the_batch_fit_on_them():
    X, Y = data(14)
    probe, _ = data(6, seed=1)
    learner = OnlineLearner(2, refit_kinds=(), cv_folds=3)
    for n, (x, y) in enumerate(zip(X, Y, strict=True), start=1):
        learner.add(x, y)
        if n in (1, 5, 14):
            for kind in ONE_PASS_KINDS:
                batch = make_model(kind)
                batch.fit(X[:n], Y[:n])
                online = learner.models[kind]
                np.testing.assert_allclose(online.weights, batch.weights, atol=1e-12)
                np.testing.assert_allclose(online.predict(probe), batch.predict(probe),
                                           atol=1e-12)
    assert learner.n_examples == 14
    assert learner.progress().current.all()


def test_running_cv_of_one_pass_models_equals_a_naive_recomputation():
    X, Y = data(11)
    k = 4
    learner = OnlineLearner(2, online_kinds=('maxmin_alpha', 'mbms', 'maxmin_alpha_0'),
                            refit_kinds=(), cv_folds=k)
    learner.learn_all(X, Y)
    points = {(p.kind, p.n): p.cv_rmse for p in learner.curve}
    # a point per kind and per n from k on; none before (no figure with fewer than k)
    assert sorted(n for kind, n in points if kind == 'mbms') == list(range(k, 12))
    for (kind, n), cv in points.items():
        np.testing.assert_allclose(cv, naive_cv(kind, X[:n], Y[:n], k), atol=1e-12)
    fresh = OnlineLearner(2, refit_kinds=(), cv_folds=k)
    fresh.add(X[0], Y[0])
    assert np.isnan(fresh.progress().cv_rmse).all()


def test_refits_run_in_the_worker_latest_data_wins_one_queued_at_most():
    X, Y = data(6)
    worker = ManualExecutor()
    learner = OnlineLearner(2, online_kinds=(), refit_kinds=('rbf',), cv_folds=2,
                            executor=worker)
    learner.add(X[0], Y[0])
    assert worker.jobs == []                   # nothing to fit on one example
    for x, y in zip(X[1:], Y[1:], strict=True):
        learner.add(x, y)
    # the first refit (2 examples) waits in the worker; the 4 later examples queued nothing
    assert len(worker.jobs) == 1
    assert learner.refitting('rbf') and 'rbf' not in learner.models
    assert len(worker.run_next()[1]) == 2
    assert learner.n_fitted['rbf'] == 2
    assert not learner.progress().current[0]
    # landing started the pending refit, on the newest examples (all 6), and only that one
    assert len(worker.jobs) == 1
    assert len(worker.run_next()[1]) == 6
    assert worker.jobs == [] and not learner.refitting('rbf')
    batch = make_model('rbf')
    batch.fit(X, Y)
    np.testing.assert_allclose(learner.models['rbf'].predict(X), batch.predict(X), atol=1e-12)
    np.testing.assert_allclose(learner.cv['rbf'], naive_cv('rbf', X, Y, 2), atol=1e-12)
    assert [(p.kind, p.n) for p in learner.curve] == [('rbf', 2), ('rbf', 6)]
    assert learner.progress().current.all()


def test_refits_are_asked_as_the_examples_grow_by_the_factor():
    # hand-worked schedule of refit_growth 1.25: a refit when n >= 2 and n >= 1.25 x the n of
    # the last one asked: 2, 3, 4, 5, 7 (6.25), 9 (8.75), 11 (11.25 -> 12), ...
    X, Y = data(20)
    worker = ManualExecutor()
    learner = OnlineLearner(2, online_kinds=('maxmin_alpha',), refit_kinds=('rbf',),
                            cv_folds=2, executor=worker, refit_growth=1.25)
    asked = []
    for x, y in zip(X, Y, strict=True):
        learner.add(x, y)
        while worker.jobs:      # the worker keeps up: each refit lands before the next example
            asked.append(len(worker.run_next()[1]))
    assert asked == [2, 3, 4, 5, 7, 9, 12, 15, 19]
    # the refit kind is behind (19 of 20), the one-pass kind current; a training of the refit
    # kind then gets no online model (it fits), that of the one-pass kind does
    assert learner.n_fitted == {'maxmin_alpha': 20, 'rbf': 19}
    assert list(learner.progress().current) == [True, False]
    assert learner.fitted('rbf', X, Y) is None
    assert learner.fitted('maxmin_alpha', X, Y) is not None
    assert [p.n for p in learner.curve if p.kind == 'rbf'] == asked


@pytest.mark.parametrize('growth', [0.5, 0.99, 101.0, True, '2'])
def test_a_refit_growth_below_one_or_absurd_is_refused(growth):
    with pytest.raises(ValueError, match='refit_growth must be a number from 1 to 100'):
        OnlineLearner(2, refit_growth=growth)


def test_a_refit_of_cleared_examples_is_dropped():
    X, Y = data(4)
    worker = ManualExecutor()
    learner = OnlineLearner(2, online_kinds=(), refit_kinds=('rbf',), cv_folds=2,
                            executor=worker)
    learner.learn_all(X, Y)
    learner.reset()
    worker.run_next()
    assert learner.models == {} and learner.curve == [] and learner.n_examples == 0


def test_prediction_never_waits_for_a_refit():
    X, Y = data(8)
    release, started = threading.Event(), threading.Event()
    pool = ThreadPoolExecutor(max_workers=1)

    class Blocked:
        """A worker whose jobs wait for ``release`` before they fit."""

        def submit(self, fn, *args):
            def job():
                started.set()
                release.wait(timeout=60.0)
                return fn(*args)
            return pool.submit(job)

    brain = EyeArmBrain(JOINTS, rows=3, cols=4,
                        online={'refit_kinds': ('classic', 'rbf'), 'cv_folds': 2,
                                'options': {'classic': {'epochs': 20}},
                                'executor': Blocked()})
    try:
        for x, y in zip(X, Y, strict=True):
            brain.add_example('train', x.reshape(3, 4), y)
        assert started.wait(timeout=60.0)
        command = brain.predict(X[0].reshape(3, 4))     # while the refit is held
        assert not release.is_set() and brain.learner.refitting('classic')
        served = brain.serving_kind()
        assert served in ONE_PASS_KINDS
        batch = make_model(served)
        batch.fit(X, Y)
        np.testing.assert_allclose(command, batch.predict(X[0]), atol=1e-12)
    finally:
        release.set()
        pool.shutdown(wait=True)


def test_serving_is_the_lowest_cv_error_among_current_models():
    X, Y = data(9)
    learner = OnlineLearner(2, refit_kinds=(), cv_folds=3)
    learner.learn_all(X, Y)
    means = {k: naive_cv(k, X, Y, 3).mean() for k in ONE_PASS_KINDS}
    assert learner.serving == min(ONE_PASS_KINDS, key=lambda k: (means[k],
                                                                 ONE_PASS_KINDS.index(k)))


def test_brain_serves_before_training_only_when_online():
    X, Y = data(3)
    online = EyeArmBrain(JOINTS, rows=3, cols=4, online={'refit_kinds': ()})
    offline = EyeArmBrain(JOINTS, rows=3, cols=4)
    for brain in (online, offline):
        for x, y in zip(X, Y, strict=True):
            brain.add_example('train', x.reshape(3, 4), y)
        brain.add_example('test', X[0].reshape(3, 4), Y[0])
    assert offline.predict(X[0]) is None and offline.learner is None
    assert online.predict(X[0]) is not None
    assert online.learner.n_examples == 3            # the test example is not learned


def test_training_an_online_kind_gives_what_a_batch_training_gives_and_keeps_learning():
    X, Y = data(12)
    worker = ManualExecutor()
    online = EyeArmBrain(JOINTS, rows=3, cols=4,
                         online={'refit_kinds': ('classic',), 'cv_folds': 5,
                                 'options': {'classic': {'epochs': 30}},
                                 'executor': worker})
    offline = EyeArmBrain(JOINTS, rows=3, cols=4)
    for brain in (online, offline):
        for x, y in zip(X[:10], Y[:10], strict=True):
            brain.add_example('train', x.reshape(3, 4), y)
    while worker.jobs:
        worker.run_next()
    for kind, options in (('maxmin_alpha_0', {}), ('maxmin_mbms', {}),
                          ('classic', {'epochs': 30})):
        a = online.train(kind, options, cv_folds=5)
        b = offline.train(kind, options, cv_folds=5)
        assert a.epochs == b.epochs
        np.testing.assert_allclose(a.rmse, b.rmse, atol=1e-12)
        np.testing.assert_allclose(a.cv_rmse, b.cv_rmse, atol=1e-12)
        np.testing.assert_allclose(online.predict(X[11]), offline.predict(X[11]),
                                   atol=1e-12)
        assert kind in online.tracking
    # other options than the learner's: a batch training of its own
    online.train('classic', {'epochs': 31})
    assert 'classic' not in online.tracking
    # the trained one-pass model keeps learning the later examples
    online.select('maxmin_alpha_0')
    for x, y in zip(X[10:], Y[10:], strict=True):
        online.add_example('train', x.reshape(3, 4), y)
    batch = make_model('maxmin_alpha_0')
    batch.fit(X, Y)
    np.testing.assert_allclose(online.predict(X[3]), batch.predict(X[3]), atol=1e-12)
    np.testing.assert_allclose(online.evaluate('train').rmse,
                               np.sqrt(((batch.predict(X) - Y) ** 2).mean(axis=0)),
                               atol=1e-12)


def test_clear_and_load_reset_the_learner(tmp_path):
    X, Y = data(6)
    brain = EyeArmBrain(JOINTS, rows=3, cols=4, online={'refit_kinds': ()})
    for x, y in zip(X, Y, strict=True):
        brain.add_example('train', x.reshape(3, 4), y)
    brain.save(tmp_path)
    brain.clear_examples('test')
    assert brain.learner.n_examples == 6
    brain.clear_examples('train')
    assert brain.learner.n_examples == 0 and brain.predict(X[0]) is None
    brain.load(tmp_path)
    assert brain.learner.n_examples == 6
    batch = make_model('mbms')
    batch.fit(X, Y)
    np.testing.assert_allclose(brain.predict(X[2], 'mbms'), batch.predict(X[2]), atol=1e-12)


@pytest.mark.parametrize('kwargs, words', [
    ({'online_kinds': ('classic',)}, 'not a one-pass kind'),
    ({'refit_kinds': ('maxmin_alpha',)}, 'cannot be refitted'),
    ({'cv_folds': 1}, 'cv_folds must be an int >= 2'),
    ({'options': {'classic': {'epochs': -1}}}, 'epochs'),
])
def test_bad_settings_are_refused_saying_what_is_accepted(kwargs, words):
    with pytest.raises(ValueError, match=words):
        OnlineLearner(2, **kwargs)


def test_bad_examples_are_refused():
    learner = OnlineLearner(2, refit_kinds=())
    with pytest.raises(ValueError, match='command has 3 values'):
        learner.add(np.full(4, 0.5), np.zeros(3))
    learner.add(np.array([0.1, 0.9, 0.2, 0.8]), np.zeros(2))
    with pytest.raises(ValueError, match='does not match'):
        learner.add(np.zeros(5), np.zeros(2))


def test_a_kind_that_refuses_an_example_stops_the_others_go_on():
    learner = OnlineLearner(2, refit_kinds=(), cv_folds=2)
    learner.add(np.array([0.1, 0.9, 0.2, 0.8]), np.array([0.3, 0.4]))
    learner.add(np.zeros(4), np.array([0.5, 0.6]))      # a black eye: COAT has no band
    assert set(learner.failed) == set(ONE_PASS_KINDS)   # every kind uses COAT
    assert 'example 2' in learner.failed['mbms'] and learner.models == {}
    assert not learner.progress().current.any() and learner.serving == ''
    learner.reset()
    assert learner.failed == {}


def test_training_a_refit_kind_waits_for_its_refit_and_takes_it():
    X, Y = data(9)
    online = EyeArmBrain(JOINTS, rows=3, cols=4,
                         online={'refit_kinds': ('rbf',), 'cv_folds': 3})
    offline = EyeArmBrain(JOINTS, rows=3, cols=4)
    try:
        for brain in (online, offline):
            for x, y in zip(X, Y, strict=True):
                brain.add_example('train', x.reshape(3, 4), y)
        a = online.train('rbf', cv_folds=3)      # the refit of the 9 may still be running
        b = offline.train('rbf', cv_folds=3)
        assert 'rbf' in online.tracking and online.learner.n_fitted['rbf'] == 9
        np.testing.assert_allclose(a.cv_rmse, b.cv_rmse, atol=1e-12)
        np.testing.assert_allclose(a.rmse, b.rmse, atol=1e-12)
        np.testing.assert_allclose(online.predict(X[4]), offline.predict(X[4]), atol=1e-12)
        # the training reports the time the refit spent fitting, not the instant it took
        # to hand its model over
        assert a.duration == online.learner.seconds['rbf'] > 0.0
        c = online.train('maxmin_alpha')           # one pass: the sum of its 9 updates
        assert c.duration == online.learner.seconds['maxmin_alpha'] > 0.0
    finally:
        online.learner.close()
