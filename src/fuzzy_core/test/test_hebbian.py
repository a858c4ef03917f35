"""Tests of fuzzy Hebbian learning (Appendix D)."""

import numpy as np
import pytest

from fuzzy_core.hebbian import FuzzyHebbian, HebbianConfig, hebbian_relation


def test_maxmin_case_by_hand():
    X = np.array([[1.0, 0.2], [0.3, 0.9]])
    Y = np.array([[0.7, 0.1], [0.4, 0.8]])
    # r_ij = max_k min(x_ki, y_kj)
    expected = np.array([[max(0.7, 0.3), max(0.1, 0.3)], [max(0.2, 0.4), max(0.1, 0.8)]])
    np.testing.assert_allclose(hebbian_relation(X, Y), expected)


@pytest.mark.parametrize(('s_T', 's_S'), [(0.0, 0.0), (1.0, 1.0), (10.0, 0.1), (0.5, 3.0)])
def test_incremental_equals_batch(s_T, s_S):
    rng = np.random.default_rng(0)
    X = rng.uniform(size=(7, 4))
    Y = rng.uniform(size=(7, 3))
    learner = FuzzyHebbian(4, 3, HebbianConfig(s_T=s_T, s_S=s_S))
    np.testing.assert_allclose(learner.fit(X, Y), hebbian_relation(X, Y, s_T, s_S),
                               atol=1e-12)


def test_product_probabilistic_sum_by_hand():
    X = np.array([[0.5], [0.4]])
    Y = np.array([[0.6], [0.5]])
    # T = product: 0.3 and 0.2; S = probabilistic sum: 0.3 + 0.2 - 0.06
    assert hebbian_relation(X, Y, 1.0, 1.0)[0, 0] == pytest.approx(0.44)


def test_relation_never_decreases_without_decay_and_decays_with_it():
    rng = np.random.default_rng(1)
    X = rng.uniform(size=(10, 3))
    Y = rng.uniform(size=(10, 2))
    plain = FuzzyHebbian(3, 2)
    prev = plain.R.copy()
    for x, y in zip(X, Y, strict=True):
        plain.update(x, y)
        assert np.all(plain.R >= prev - 1e-15)
        prev = plain.R.copy()
    # decay with MAX-MIN: r <- max((1 - d) r, min(x, y)), worked by hand for one weight
    dec = FuzzyHebbian(1, 1, HebbianConfig(decay=0.5))
    dec.update([0.8], [0.9])        # max(0, 0.8) = 0.8
    dec.update([0.1], [0.1])        # max(0.4, 0.1) = 0.4
    assert dec.R[0, 0] == pytest.approx(0.4)


def test_bad_inputs():
    with pytest.raises(ValueError, match=r'decay must be in \[0, 1\), got 1.0'):
        HebbianConfig(decay=1.0)
    with pytest.raises(ValueError, match='s_T must be >= 0, got -1.0'):
        HebbianConfig(s_T=-1.0)
    with pytest.raises(ValueError, match='X and Y must have the same number of rows, got 2 '
                                         'and 1'):
        hebbian_relation(np.zeros((2, 2)), np.zeros((1, 2)))
    learner = FuzzyHebbian(2, 1)
    with pytest.raises(ValueError, match=r'x and y must have shapes \(2,\) and \(1,\)'):
        learner.update([0.1, 0.2, 0.3], [0.5])
