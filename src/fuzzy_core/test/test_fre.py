"""FRE solvers: substitution, brute-force maximality/minimality, conditions, COAT."""

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st_
import numpy as np
import pytest

from fuzzy_core.compositions import maxmin, maxt, st
from fuzzy_core.fre import (
    CoatTransform,
    check_solvable,
    coat,
    error_indices,
    greatest_solution,
    is_solution,
    minimal_solutions,
)

FAST = settings(max_examples=25, deadline=None)

# Appendix F, example 1 (from Blanco et al. 1994)
X_F1 = np.eye(5)
Y_F1 = np.array([[0.6, 0.5, 0.8, 0.3, 0.2],
                 [0.4, 0.1, 0.9, 0.6, 0.4],
                 [0.1, 0.1, 0.9, 0.8, 0.5],
                 [0.9, 0.2, 0.9, 0.1, 0.5],
                 [0.4, 0.5, 0.3, 0.8, 0.9]])


def test_appendix_f_example_1_unique_solution():
    W = greatest_solution(X_F1, Y_F1)
    assert is_solution(X_F1, W, Y_F1)
    np.testing.assert_array_equal(maxmin(X_F1, W), Y_F1)
    mins = minimal_solutions(X_F1, Y_F1)
    assert len(mins) == 1
    # sec. 3.4.1: the maximal (2.10) and minimal (2.13) solutions coincide: unique
    np.testing.assert_array_equal(mins[0], W)
    rep = check_solvable(X_F1, Y_F1)
    assert rep.solvable and all(rep.columns_solvable) and rep.unmet_equations == []


def _grid_solutions(X, y, levels):
    """All w (on the grid) with max_i min(X[k, i], w_i) == y_k for every k."""
    m = X.shape[1]
    sols = []
    for w in itertools.product(levels, repeat=m):
        w = np.array(w)
        if np.array_equal(np.minimum(X, w[None, :]).max(axis=1), y):
            sols.append(w)
    return np.array(sols)


@FAST
@given(seed=st_.integers(0, 1_000_000))
def test_greatest_and_minimal_by_brute_force(seed):
    rng = np.random.default_rng(seed)
    levels = np.round(np.arange(0, 11) / 10, 1)
    X = rng.choice(levels, size=(3, 3))
    w0 = rng.choice(levels, size=3)
    y = np.minimum(X, w0[None, :]).max(axis=1)
    sols = _grid_solutions(X, y, levels)
    assert len(sols) >= 1
    W_hat = greatest_solution(X, y[:, None])[:, 0]
    # maximality: every solution <= W_hat, and W_hat is itself a solution (on the grid)
    assert np.all(sols <= W_hat[None, :])
    assert any(np.array_equal(W_hat, s) for s in sols)
    # minimality: the minimal elements of the brute-force set are exactly ours
    le = np.all(sols[:, None, :] <= sols[None, :, :], axis=2)
    eq = np.all(sols[:, None, :] == sols[None, :, :], axis=2)
    brute_min = {tuple(sols[b]) for b in range(len(sols)) if not (le[:, b] & ~eq[:, b]).any()}
    ours = {tuple(w[:, 0]) for w in minimal_solutions(X, y[:, None])}
    assert ours == brute_min
    for w in minimal_solutions(X, y[:, None]):
        assert is_solution(X, w, y[:, None])


def test_minimal_solutions_two_columns_combine():
    X = np.array([[1.0, 1.0]])
    Y = np.array([[0.5, 0.3]])
    sols = minimal_solutions(X, Y)
    assert len(sols) == 4
    for w in sols:
        assert is_solution(X, w, Y)


def test_unsolvable_diagnostics():
    # sec. 6.3.2 example: second equation violates eq. 2.7
    rep = check_solvable([[0.3, 0.7], [0.5, 0.1]], [[0.4], [0.9]])
    assert not rep.solvable
    assert rep.rows_failing_2_7 == [1]
    assert rep.unmet_equations == [(1, 0)]
    with pytest.raises(ValueError, match='no solution'):
        minimal_solutions([[0.3, 0.7], [0.5, 0.1]], [[0.4], [0.9]])
    # every equation alone is solvable (2.7 holds) but the intersection (2.8) is empty
    rep = check_solvable([[1.0, 0.0], [1.0, 0.0]], [[0.5], [0.7]])
    assert rep.rows_failing_2_7 == [] and not rep.solvable
    assert rep.columns_solvable == [False]


def test_chapter_6_conditions_by_hand():
    X = np.array([[0.1, 0.9, 0.2], [0.05, 0.8, 0.7]])  # band: max min = 0.1, min max = 0.8
    Y = np.array([[0.3, 0.05, 0.5], [0.6, 0.4, 0.5]])
    rep = check_solvable(X, Y)
    assert rep.band == (0.1, 0.8)
    assert rep.columns_failing_6_1 == [1]
    assert rep.columns_failing_6_3 == {'low': [1], 'order': [2], 'high': []}


def test_condition_2_25_for_st():
    # Appendix C: P has 0.8 > hgt(Q row 0) = 0.7, so 2.7 fails, but S_{1e6}(0.3, 0.7) ~ 1
    Q = np.array([[0.3, 0.7], [0.4, 0.6]])
    P = np.array([[0.8, 0.6], [0.5, 0.9]])
    rep = check_solvable(Q, P, s_s=1e6)
    assert rep.rows_failing_2_7 == [0, 1]
    assert rep.rows_failing_2_25 == []
    assert check_solvable(Q, P).rows_failing_2_25 == [0, 1]


@pytest.mark.parametrize('s', [0.0, 0.01, 1.0, 20.0])
def test_maxt_greatest_solution(s):
    rng = np.random.default_rng(4)
    X = rng.random((5, 4))
    W0 = rng.random((4, 2))
    Y = maxt(X, W0, s)
    W = greatest_solution(X, Y, 'maxt', s=s)
    assert is_solution(X, W, Y, 'maxt', s=s, atol=1e-9)
    assert np.all(W >= W0 - 1e-9)
    assert check_solvable(X, Y, 'maxt', s=s, atol=1e-9).solvable


def test_is_solution_st():
    X = np.array([[0.8, 0.8]])
    W = np.array([[0.3, 0.8, 0.0], [0.0, 0.8, 0.3]])
    Y = st(X, W, 1e6)
    assert is_solution(X, W, Y, 'st', s=1e6)
    assert not is_solution(X, W, Y, 'maxmin')


def test_error_indices_by_hand():
    T = np.array([[0.5, 1.0], [0.2, 0.2]])
    O = np.array([[0.4, 0.7], [0.2, 0.6]])  # noqa: E741
    d = error_indices(T, O)
    np.testing.assert_allclose(d['M'], [0.3, 0.4])
    assert d['MM'] == pytest.approx(0.4)
    assert d['SAE'] == pytest.approx(0.1 + 0.3 + 0.0 + 0.4)
    assert d['SSE'] == pytest.approx(0.01 + 0.09 + 0.16)


@FAST
@given(seed=st_.integers(0, 100_000), margin=st_.floats(0.001, 0.45))
def test_coat_makes_condition_6_3_hold(seed, margin):
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 0.3, (8, 6))
    X[:, rng.integers(0, 6, 8)] = 0.0
    X[np.arange(8), rng.integers(0, 6, 8)] = rng.uniform(0.6, 1.0, 8)  # an "arm" pixel
    Y = rng.random((8, 2))
    Yc, tr = coat(Y, X, margin=margin)
    rep = check_solvable(X, Yc)
    assert rep.columns_failing_6_3 == {'low': [], 'order': [], 'high': []}
    np.testing.assert_allclose(tr.inverse(Yc), Y, atol=1e-12)
    np.testing.assert_allclose(tr.forward(Y), Yc)
    assert tr.band_low < tr.lo < tr.hi < tr.band_high


def test_coat_errors():
    with pytest.raises(ValueError, match=r'^COAT needs MAX_k MIN_i X < MIN_k MAX_i X, got '
                                         r'0\.5 >= 0\.4$'):
        coat([0.2, 0.3], [[0.5, 0.6], [0.1, 0.4]])
    with pytest.raises(ValueError, match=r'^margin must be < 0\.5, got 0\.5$'):
        coat([0.2, 0.3], [[0.0, 0.9], [0.1, 0.8]], margin=0.5)
    assert CoatTransform(0.2, 0.6, 0.1, 0.7).to_dict()['hi'] == 0.6


def test_error_texts():
    with pytest.raises(ValueError, match=r"^composition must be one of 'maxmin', 'maxt', "
                                         r"got 'st'$"):
        greatest_solution(X_F1, Y_F1, 'st')
    with pytest.raises(ValueError, match=r"^s is required for composition 'maxt'"):
        check_solvable(X_F1, Y_F1, 'maxt')
    with pytest.raises(ValueError, match=r'^W must have shape \(5, 5\) for X \(5, 5\) and Y '
                                         r'\(5, 5\), got \(5, 4\)$'):
        is_solution(X_F1, np.zeros((5, 4)), Y_F1)
    with pytest.raises(ValueError, match=r'^Y_target and Y_obtained must have the same shape'):
        error_indices(np.zeros((2, 2)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r'^column 0 needs 1024 candidate combinations, more '
                                         r'than max_candidates=10$'):
        minimal_solutions(np.ones((5, 4)), np.full((5, 1), 0.5), max_candidates=10)
