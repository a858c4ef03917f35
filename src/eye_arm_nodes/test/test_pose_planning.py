"""Tests of the active pose plan (cores/pose_planning.py) on toy problems with known answers."""
from __future__ import annotations

import numpy as np
import pytest

from eye_arm_nodes.cores import pose_planning as pp


class Line:
    """Least-squares line y = a x + b per output (a naive reference model)."""

    def fit(self, X, Y):
        A = np.column_stack([X, np.ones(len(X))])
        self.coef = np.linalg.lstsq(A, Y, rcond=None)[0]
        return self

    def predict(self, X):
        return np.column_stack([X, np.ones(len(X))]) @ self.coef


def test_novelty_is_the_distance_to_the_nearest_eye_seen():
    seen = np.array([[0.0, 0.0], [1.0, 0.0]])
    pool = np.array([[0.1, 0.0], [0.5, 0.0], [1.0, 3.0], [3.0, 0.0]])
    np.testing.assert_allclose(pp.novelty(seen, pool), [0.1, 0.5, 3.0, 2.0], atol=1e-12)
    # next pose by novelty: the candidate farthest from every eye seen; a taken one is skipped
    assert pp.next_pose(seen, seen[:, :1], pool, rule='novelty') == 2
    taken = np.array([False, False, True, False])
    assert pp.next_pose(seen, seen[:, :1], pool, taken, rule='novelty') == 3


def test_disagreement_of_bootstrap_lines_grows_away_from_the_data():
    rng = np.random.default_rng(0)
    x = rng.uniform(0.0, 1.0, 30)[:, None]
    y = 2.0 * x + 1.0 + rng.normal(0.0, 0.1, x.shape)
    pool = np.array([[0.5], [1.5], [-3.0], [0.0]])
    spread = pp.disagreement(x, y, pool, model=Line, members=40, seed=1)
    # the spread of a fitted line is smallest at the mean of x and grows with |x - mean|
    order = np.argsort(np.abs(pool[:, 0] - x.mean()))
    assert np.all(np.diff(spread[order]) > 0)
    assert pp.next_pose(x, y, pool, rule='disagreement', model=Line, members=40) == 2
    # data exactly on a line: every replica fits the same line, no disagreement anywhere
    exact = pp.disagreement(x, 2.0 * x + 1.0, pool, model=Line, members=10)
    np.testing.assert_allclose(exact, 0.0, atol=1e-9)


def test_disagreement_matches_a_hand_built_ensemble():
    X = np.array([[0.0], [0.3], [0.6], [1.0]])
    Y = X ** 2
    pool = np.array([[0.2], [2.0]])
    rng = np.random.default_rng(7)
    preds = []
    for _ in range(5):
        idx = rng.integers(0, 4, 4)
        preds.append(Line().fit(X[idx], Y[idx]).predict(pool))
    expected = np.sqrt(np.var(np.stack(preds), axis=0).mean(axis=1))
    np.testing.assert_allclose(pp.disagreement(X, Y, pool, model=Line, members=5, seed=7),
                               expected, rtol=1e-12)


def test_combined_rule_scales_both_scores_to_the_untaught_candidates():
    X = np.array([[0.0], [0.3], [0.6], [1.0]])
    Y = X ** 2
    pool = np.array([[0.5], [2.0], [-1.0]])
    taken = np.array([False, False, True])
    s = pp.acquisition(X, Y, pool, 'combined', taken, model=Line, members=6, seed=3)
    d = pp.disagreement(X, Y, pool, model=Line, members=6, seed=3)
    nov = pp.novelty(X, pool)
    np.testing.assert_allclose(s, d / d[:2].max() + nov / nov[:2].max())
    # candidate 1 is both the least sure and the farthest of the untaught ones: score 2
    assert s[1] == pytest.approx(2.0)
    assert pp.next_pose(X, Y, pool, taken, model=Line, members=6, seed=3) == 1


def test_active_plan_by_novelty_bisects_a_line():
    pool = np.arange(11.0)[:, None]             # integers: the distances tie exactly
    calls = []

    def observe(k):
        calls.append(k)
        return pool[k], 3.0 * pool[k]

    order, X, Y = pp.active_plan(pool, observe, 5, [0], rule='novelty')
    # farthest from {0} is 10, then the middle 5; then 2, 3, 7 and 8 are all 2 from the
    # nearest pose taught and the lowest index, 2, wins; then 7 and 8 are 2 away (3 only 1
    # from 2): 7
    assert order == [0, 10, 5, 2, 7]
    assert calls == order
    np.testing.assert_array_equal(X, pool[order])
    np.testing.assert_array_equal(Y, 3.0 * pool[order])


def test_active_plan_with_rbf_ensemble_runs_and_never_repeats():
    rng = np.random.default_rng(0)
    pool = rng.uniform(0.0, 1.0, (40, 6))
    target = pool[:, :2].copy()
    order, X, Y = pp.active_plan(pool, lambda k: (pool[k], target[k]), 12, [0, 1],
                                 model='rbf', members=4, seed=0, width=1.0)
    assert len(order) == 12 and len(set(order)) == 12 and order[:2] == [0, 1]
    np.testing.assert_array_equal(Y, target[order])


def test_bad_input_is_refused():
    pool = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"rule must be one of \('combined', 'disagreement', "
                                         r"'novelty'\), got 'max'"):
        pp.acquisition(pool, pool, pool, rule='max')
    with pytest.raises(ValueError, match='every candidate is taken'):
        pp.next_pose(pool, pool, pool, np.ones(3, bool), rule='novelty')
    with pytest.raises(ValueError, match=r'pool_X must have shape \(p, 2\), got \(3, 4\)'):
        pp.novelty(pool, np.zeros((3, 4)))
    with pytest.raises(ValueError, match='disagreement needs at least 2 examples, got 1'):
        pp.disagreement(pool[:1], pool[:1], pool)
    with pytest.raises(ValueError, match='members must be an int >= 2, got 1'):
        pp.disagreement(pool, pool, pool, members=1)
    with pytest.raises(ValueError, match="model must be one of .* got 'svm'"):
        pp.disagreement(pool, pool, pool, model='svm')
    with pytest.raises(ValueError, match=r'initial must hold at least 2 distinct candidate '
                                         r'indices in \[0, 2\], got \[0, 0\]'):
        pp.active_plan(pool, lambda k: (pool[k], pool[k]), 3, [0, 0])
    with pytest.raises(ValueError, match=r'n must be in \[2, 3\]'):
        pp.active_plan(pool, lambda k: (pool[k], pool[k]), 4, [0, 1])
    with pytest.raises(ValueError, match=r'taken must be a bool array of shape \(3,\)'):
        pp.next_pose(pool, pool, pool, [0, 1, 0], rule='novelty')


def test_docstring_examples_run():
    import doctest
    result = doctest.testmod(pp)
    assert result.failed == 0 and result.attempted > 0


def test_imports_no_rclpy():
    import ast
    import inspect
    tree = ast.parse(inspect.getsource(pp))
    names = {a.name.split('.')[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
             for a in n.names}
    names |= {n.module.split('.')[0] for n in ast.walk(tree)
              if isinstance(n, ast.ImportFrom) and n.module}
    assert 'rclpy' not in names
