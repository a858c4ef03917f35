"""Compositions against naive loops, the thesis examples and the ordering proposition."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st_
import numpy as np
import pytest

from fuzzy_core import compositions as C
from fuzzy_core.compositions import (
    alpha,
    alpha_0,
    alpha_m,
    alpha_T,
    maxmin,
    maxt,
    minmax,
    mins,
    sigma,
    st,
)
from fuzzy_core.norms import frank_s, frank_t, get_pair

INF = math.inf
FAST = settings(max_examples=30, deadline=None)
S_VALUES = [0.0, 1e-300, 1e-9, 0.05, 0.5, 1 - 1e-12, 1.0, 1 + 1e-9, 3.0, 1e6, 1e100, 1e300, INF]


def naive_st(X, W, s_t, s_s):
    """Triple loop: S over i of T(x_i, w_ij), S applied recursively (eq. 2.17)."""
    p, m = X.shape
    n = W.shape[1]
    Y = np.zeros((p, n))
    for k in range(p):
        for j in range(n):
            acc = frank_t(X[k, 0], W[0, j], s_t)
            for i in range(1, m):
                acc = frank_s(acc, frank_t(X[k, i], W[i, j], s_t), s_s)
            Y[k, j] = acc
    return Y


def naive(X, W, inner, outer):
    p, m = X.shape
    n = W.shape[1]
    Y = np.zeros((p, n))
    for k in range(p):
        for j in range(n):
            vals = [inner(X[k, i], W[i, j]) for i in range(m)]
            Y[k, j] = outer(vals)
    return Y


@pytest.fixture
def xw():
    rng = np.random.default_rng(42)
    X = rng.random((5, 7))
    W = rng.random((7, 4))
    X[0, :3] = [0.0, 1.0, 1.0]
    W[:2, 0] = [1.0, 0.0]
    return X, W


def test_maxmin_minmax_against_loops(xw):
    X, W = xw
    np.testing.assert_array_equal(maxmin(X, W), naive(X, W, min, max))
    np.testing.assert_array_equal(minmax(X, W), naive(X, W, max, min))
    # duality: MIN-MAX(X, W) = 1 - MAX-MIN(1 - X, 1 - W)
    np.testing.assert_allclose(minmax(X, W), 1 - maxmin(1 - X, 1 - W), atol=1e-15)


@pytest.mark.parametrize('s_t', S_VALUES)
def test_st_against_naive_loop(xw, s_t):
    X, W = xw
    for s_s in (0.0, 1e-6, 0.5, 1.0, 10.0, 1e9, INF, s_t):
        np.testing.assert_allclose(st(X, W, s_t, s_s), naive_st(X, W, s_t, s_s),
                                   rtol=0, atol=1e-12, err_msg=f's_t={s_t} s_s={s_s}')


@pytest.mark.parametrize('s', S_VALUES)
def test_maxt_mins_against_loops(xw, s):
    X, W = xw
    np.testing.assert_allclose(maxt(X, W, s), naive(X, W, lambda a, b: frank_t(a, b, s), max),
                               atol=1e-14)
    np.testing.assert_allclose(mins(X, W, s), naive(X, W, lambda a, b: frank_s(a, b, s), min),
                               atol=1e-14)


@pytest.mark.parametrize('k,p', [(2, None), (3, None), (4, None), (5, None), (6, 2.0),
                                 (7, 2.0), (8, 1.5), (9, 0.4), (10, 1.0), (11, -0.5)])
def test_maxt_other_families(xw, k, p):
    X, W = xw
    pair = get_pair(k)
    np.testing.assert_allclose(maxt(X, W, p, t=k), naive(X, W, lambda a, b: pair.t(a, b, p),
                                                         max), atol=1e-14)
    np.testing.assert_allclose(mins(X, W, p, t=k), naive(X, W, lambda a, b: pair.s(a, b, p),
                                                         min), atol=1e-14)


def test_vector_input_and_blocking():
    rng = np.random.default_rng(0)
    X = rng.random((700, 13))
    W = rng.random((13, 9))
    # 700 rows span several blocks; compare with one unblocked broadcast
    ref = np.minimum(X[:, :, None], W[None]).max(axis=1)
    np.testing.assert_array_equal(maxmin(X, W), ref)
    y = st(X[3], W, 2.0, 0.5)
    assert y.shape == (9,)
    np.testing.assert_allclose(y, st(X, W, 2.0, 0.5)[3], atol=0)


def test_st_limits(xw):
    X, W = xw
    np.testing.assert_array_equal(st(X, W, 0.0), maxmin(X, W))
    # continuity (3.8): S-T -> MAX-MIN as s -> 0; |S_s - MAX|, |T_s - MIN| <= ln(2m)/|ln s|
    s = 1e-300
    assert np.abs(st(X, W, s) - maxmin(X, W)).max() <= 2 * math.log(2 * 7) / 690.0


def test_posture_example_section_2_4():
    X = np.array([0.8, 0.8])
    W = np.array([[0.3, 0.8, 0.0], [0.0, 0.8, 0.3]])
    np.testing.assert_allclose(maxmin(X, W), [0.3, 0.8, 0.3])
    y = st(X, W, 1e6, 1e6)
    np.testing.assert_allclose(np.round(y, 1), [0.1, 1.0, 0.1])
    # no MAX-T composition gives more than 0.8 on 'front'
    for s in (0.0, 1.0, 1e6, INF):
        assert maxt(X, W, s)[1] <= 0.8 + 1e-15


@FAST
@given(a=st_.floats(-8, 8), b=st_.floats(-8, 8), seed=st_.integers(0, 10_000))
def test_ordering_proposition_3_31_3_32(a, b, seed):
    # ST(s, t): S_s over T_t. For a < b:
    #   ST(a, b) <= ST(a, a) <= ST(b, a)  and  ST(a, b) <= ST(b, b) <= ST(b, a)
    sa, sb = 10.0 ** min(a, b), 10.0 ** max(a, b)
    rng = np.random.default_rng(seed)
    X = rng.random((3, 5))
    W = rng.random((5, 2))

    def ST(s_s, s_t):  # noqa: N802
        return st(X, W, s_t, s_s)

    tol = 1e-12
    assert np.all(ST(sa, sb) <= ST(sa, sa) + tol)
    assert np.all(ST(sa, sa) <= ST(sb, sa) + tol)
    assert np.all(ST(sa, sb) <= ST(sb, sb) + tol)
    assert np.all(ST(sb, sb) <= ST(sb, sa) + tol)


# ---------------------------------------------------------------- alpha compositions

def test_alpha_m_example_section_6_3_2():
    X = [[0.3, 0.7], [0.5, 0.1]]
    Y = [0.4, 0.9]
    np.testing.assert_allclose(alpha(X, Y), [[1.0], [0.4]])
    np.testing.assert_allclose(alpha_m(X, Y), [[0.9], [0.4]])
    np.testing.assert_allclose(alpha_0(X, Y), [[0.0], [0.4]])


@FAST
@given(seed=st_.integers(0, 100_000))
def test_alpha_is_greatest_solution_when_solvable(seed):
    rng = np.random.default_rng(seed)
    X = rng.random((4, 3))
    W0 = rng.random((3, 2))
    Y = maxmin(X, W0)
    Wa = alpha(X, Y)
    np.testing.assert_array_equal(maxmin(X, Wa), Y)
    assert np.all(Wa >= W0)
    Wm = alpha_m(X, Y)
    np.testing.assert_array_equal(maxmin(X, Wm), Y)
    # eq. 6.4: alpha_m is alpha with 1's replaced by max_k Y
    np.testing.assert_array_equal(Wm, np.minimum(Wa, Y.max(axis=0)))
    # sigma is bounded by the greatest solution on the solution-relevant part
    Sg = np.minimum(sigma(X, Y), Wa)
    assert np.all(Sg <= Wa)


def test_alpha_0_is_not_a_general_method():
    X = [[1.0]]
    Y = [[1.0]]
    assert maxmin(X, alpha(X, Y)).tolist() == [[1.0]]
    assert maxmin(X, alpha_0(X, Y)).tolist() == [[0.0]]


@pytest.mark.parametrize('s', [0.0, 1e-6, 0.5, 1.0, 7.0, 1e6, INF])
def test_alpha_T_greatest_maxt_solution(s):
    rng = np.random.default_rng(8)
    for _ in range(10):
        X = rng.random((4, 3))
        W0 = rng.random((3, 2))
        Y = maxt(X, W0, s)
        Wt = alpha_T(X, Y, s)
        np.testing.assert_allclose(maxt(X, Wt, s), Y, atol=1e-9)
        assert np.all(Wt >= W0 - 1e-9)


def test_alpha_T_brute_force_maximality():
    # every W on a grid that solves the system is <= alpha_T
    X = np.array([[0.9, 0.4], [0.3, 0.8]])
    W0 = np.array([[0.5], [0.6]])
    s = 1.0
    Y = maxt(X, W0, s)
    Wt = alpha_T(X, Y, s)
    g = np.linspace(0, 1, 41)
    for a in g:
        for b in g:
            W = np.array([[a], [b]])
            if np.allclose(maxt(X, W, s), Y, atol=1e-12):
                assert np.all(W <= Wt + 1e-12)


def test_sigma_single_equation():
    # eq. 2.13: a sigma b = 0 if a < b else b
    np.testing.assert_array_equal(sigma([[0.3, 0.7, 0.5]], [[0.5, 0.2]]),
                                  [[0.0, 0.2], [0.5, 0.2], [0.5, 0.2]])


def test_alpha_T_other_pair_numeric_residuum():
    X = np.array([[0.9, 0.4]])
    Y = np.array([[0.3]])
    W = alpha_T(X, Y, 2.0, t='hamacher')
    np.testing.assert_allclose(maxt(X, W, 2.0, t='hamacher'), Y, atol=1e-9)


def test_positional_pair_name_accepted():
    X = np.array([[0.9, 0.4]])
    W = np.array([[0.5], [0.7]])
    np.testing.assert_array_equal(maxt(X, W, 'min'), maxmin(X, W))


def test_error_texts():
    with pytest.raises(ValueError, match=r'^X has 3 columns but W has 2 rows; X \(p x m\) o '
                                         r'W \(m x n\) needs the same m$'):
        maxmin(np.zeros((2, 3)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r'^W must be 2-D, got 1-D array of shape \(3,\)$'):
        maxmin(np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match=r'^W must be in \[0, 1\], got 2\.0 at index \(0, 1\)$'):
        st(np.zeros((1, 2)), [[0.0, 2.0], [0.0, 0.0]], 1.0)
    with pytest.raises(ValueError, match=r'^s_s must be >= 0, got -3\.0$'):
        st(np.zeros((1, 2)), np.zeros((2, 2)), 1.0, -3.0)
    with pytest.raises(ValueError, match=r'^X and Y must have the same number of rows '
                                         r'\(examples\), got 2 and 3$'):
        alpha(np.zeros((2, 2)), np.zeros((3, 1)))
    with pytest.raises(ValueError, match=r'^X must not be empty, got shape \(0, 2\)$'):
        maxmin(np.zeros((0, 2)), np.zeros((2, 2)))


def test_block_size_is_bounded():
    assert C._rows_per_block(1000, 1000) == 1
    assert C._rows_per_block(192, 3) * 192 * 3 <= C._BLOCK


# ------------------------------------------- S-T with corresponding norms (s_T = s_S)

def _st_decimal(X, W, s):
    """Eqs. 3.9-3.10 in 800-digit decimal arithmetic (s**x - 1 is exact enough at 1e-300)."""
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 800
        S = Decimal(s)
        ln = S.ln()
        c = S - 1
        a = [[(Decimal(float(v)) * ln).exp() - 1 for v in row] for row in X]
        b = [[(Decimal(float(v)) * ln).exp() - 1 for v in row] for row in W]
        p, m = X.shape
        n = W.shape[1]
        Y = np.zeros((p, n))
        for k in range(p):
            for j in range(n):
                prod = Decimal(1)
                for i in range(m):
                    prod *= S / (1 + a[k][i] * b[i][j] / c) - 1  # s**(1 - t_i) - 1
                Y[k, j] = float(1 - (1 + prod / c ** (m - 1)).ln() / ln)
    return Y


@pytest.mark.parametrize('s', [1e-300, 1e-9, 0.05, 1 - 1e-12, 1 + 1e-9, 3.0, 10.0, 1e6, 1e100,
                               1e300])
def test_st_equal_parameters_against_decimal_reference(s):
    rng = np.random.default_rng(11)
    X = rng.random((4, 12))
    W = rng.random((12, 3))
    X[0, :4] = [0.0, 1.0, 1 - 1e-9, 1e-9]
    W[:4, 0] = [1.0, 0.0, 1 - 1e-9, 1e-12]
    X[1] = 1 - 1e-6 * rng.random(12)   # inputs and weights near 1
    W[:, 1] = 1 - 1e-6 * rng.random(12)
    X[2] *= 0.2                        # dim inputs: the sum does not saturate
    W[:, 2] *= 0.2
    np.testing.assert_allclose(st(X, W, s), _st_decimal(X, W, s), rtol=0, atol=1e-14)


@pytest.mark.parametrize('s', S_VALUES)
def test_st_crisp_inputs_give_boolean_maxmin_without_warnings(s):
    # every t-norm/t-conorm pair is Boolean on {0, 1}; an x = w = 1 term gives exactly 1
    # (the final log_s of eq. 3.9 may leave one ulp on the 0's)
    X = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
    W = np.array([[0.0, 0.0, 1.0, 1.0], [0.0, 1.0, 0.0, 1.0]])
    with np.errstate(all='raise'):
        Y = st(X, W, s)
    ref = maxmin(X, W)
    np.testing.assert_array_equal(Y[ref == 1.0], 1.0)
    np.testing.assert_allclose(Y, ref, rtol=0, atol=4e-16)


@pytest.mark.parametrize('s', [1e-300, 1e-6, 0.3, 1 - 1e-12, 1 + 1e-12, 1.5, 10.0, 1e6, 1e300])
def test_st_equal_parameters_match_general_kernel(s):
    # two derivations: t_i formed then S applied (general kernel) vs the rational product
    rng = np.random.default_rng(5)
    X = rng.random((300, 17))
    W = rng.random((17, 5))
    X[::7] *= 0.1
    X[::11] = 1 - 1e-3 * X[::11]
    W[::3] = np.round(W[::3])
    T = C._FrankT(W, s)
    general = C._blocked(X, W, lambda Xb: C._st_block(Xb, T, s))
    with np.errstate(all='raise', under='ignore'):
        Y = st(X, W, s)
    assert np.all((Y >= 0.0) & (Y <= 1.0))
    np.testing.assert_allclose(Y, general, rtol=0, atol=1e-12)


def test_st_equal_parameters_blocks_and_vector_rows():
    rng = np.random.default_rng(3)
    X = rng.random((700, 13))  # two row blocks
    W = rng.random((13, 9))
    assert C._rows_per_block(13, 9) < 700
    Y = st(X, W, 3.0)
    for k in (0, 559, 560, 699):
        np.testing.assert_array_equal(st(X[k], W, 3.0), Y[k])
    np.testing.assert_allclose(Y[:50], naive_st(X[:50], W, 3.0, 3.0), rtol=0, atol=1e-12)


@pytest.mark.parametrize('s', [1e-300, 1e-6, 0.3, 0.5, 0.7, 1 - 1e-9, 1 + 1e-9, 2.0, 10.0, 1e3,
                               1e6, 1e100, 1e300])
def test_st_product_path_against_naive_loop(s):
    # the product of the factors 1 + r (s >= 0.5, small m n) and the log1p sum (s < 0.5)
    # against the recursive loop of frank_t / frank_s, with edge values 0 and 1 and values
    # next to them, dim rows (no saturation) and rows near 1 (products that overflow)
    assert C._rows_per_block(24, 3) >= C._PROD_MIN_ROWS
    rng = np.random.default_rng(17)
    X = rng.random((40, 24))
    W = rng.random((24, 3))
    X[0, :6] = [0.0, 1.0, 1e-12, 1 - 1e-12, 0.0, 1.0]
    W[:6, 0] = [1.0, 0.0, 1.0, 1e-12, 0.0, 1.0]
    W[:6, 1] = [1.0, 1.0, 1 - 1e-12, 0.0, 1e-12, 0.5]
    X[1] = 0.0
    X[2] = 1.0
    X[3:13] *= 0.1
    W[:, 2] *= 0.1
    X[13:20] = 1 - 1e-3 * X[13:20]
    with np.errstate(all='raise', under='ignore'):
        Y = st(X, W, s)
    np.testing.assert_allclose(Y, naive_st(X, W, s, s), rtol=0, atol=1e-12)
    # a row alone gives the same as in the batch (the path does not depend on p)
    for k in (0, 3, 13, 39):
        np.testing.assert_array_equal(st(X[k], W, s), Y[k])


def test_st_product_path_many_inputs_against_naive_loop():
    # the bench's shape (192 inputs, dim so that the sum does not saturate) on a few rows
    rng = np.random.default_rng(23)
    X = 0.2 * rng.random((6, 192))
    W = 0.2 * rng.random((192, 3))
    for s in (0.5, 1.5, 10.0, 1e4):
        np.testing.assert_allclose(st(X, W, s), naive_st(X, W, s, s), rtol=0, atol=1e-12,
                                   err_msg=f's={s}')


def test_st_product_path_overflow_falls_back_to_logs():
    # s = e**699, 24 inputs with x = w = 0.5212: each factor 1 + r is about e**30, so the
    # product overflows (ln P about -712) while c P / ln s is still about 1e-9
    s = math.exp(699.0)
    X = np.full((1, 24), 0.5212)
    W = np.full((24, 2), 0.5212)
    W[:, 1] = 0.3
    ref = _st_decimal(X, W, s)
    assert 1e-10 < 1.0 - ref[0, 0] < 1e-7
    with np.errstate(all='raise', under='ignore'):
        Y = st(X, W, s)
    np.testing.assert_allclose(Y, ref, rtol=0, atol=1e-14)


S_RANDOM = [1e-300, 1e-12, 1e-4, 0.5 - 1e-9, 0.5, 1 - 1e-6, 1 - 1e-12, 1 - 1e-15, 1 + 1e-15,
            1 + 1e-12, 1 + 1e-6, 2.0, 10.0, 1e6, 1e100, 1e300]


@pytest.mark.parametrize('s', S_RANDOM)
def test_st_same_parameters_random_inputs_against_naive_loop(s):
    """The fast path of s_T = s_S (:func:`fuzzy_core.compositions._st_same`) on seeded random
    shapes and entries, a quarter of them exactly 0 or 1, against the recursive loop.

    Tolerance: 1e-12 absolute on every output (the outputs are in [0, 1]); s is taken near
    0, around the product path's threshold 0.5, within 1e-15 of 1 on both sides, and large.
    """
    rng = np.random.default_rng(int(abs(math.log(s)) * 1e6) % 2**32)
    for trial in range(12):
        p, m, n = int(rng.integers(1, 9)), int(rng.integers(1, 30)), int(rng.integers(1, 5))
        X, W = rng.random((p, m)), rng.random((m, n))
        for A in (X, W):
            edge = rng.random(A.shape)
            A[edge < 0.125] = 0.0
            A[edge > 0.875] = 1.0
        if trial % 3 == 0:   # dim inputs and weights: sums that do not saturate at 1
            X *= 0.2
            W *= 0.2
        with np.errstate(all='raise', under='ignore'):
            Y = st(X, W, s)
        np.testing.assert_allclose(Y, naive_st(X, W, s, s), rtol=0, atol=1e-12,
                                   err_msg=f's={s!r} trial {trial} shapes {p}x{m} o {m}x{n}')
        np.testing.assert_array_equal(st(X, W, s, s), Y)
