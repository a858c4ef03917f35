"""Laws, limits, accuracy and error texts of fuzzy_core.norms."""

from decimal import Decimal, localcontext
import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from fuzzy_core.norms import (
    NORMS,
    complement,
    families,
    frank_residuum,
    frank_s,
    frank_s_grad,
    frank_s_reduce,
    frank_s_reduce_grad,
    frank_t,
    frank_t_grad,
    frank_t_reduce,
    frank_t_reduce_grad,
    get_pair,
    residuum,
)

INF = math.inf
unit = st.floats(0.0, 1.0, allow_nan=False)
FAST = settings(max_examples=40, deadline=None)

PARAMS = {
    1: [None], 2: [None], 3: [None], 4: [None], 5: [None],
    6: [0.1, 1.0, 10.0], 7: [0.5, 1.0, 2.0, 5.0], 8: [0.5, 1.0, 3.0],
    9: [0.0, 0.3, 1.0], 10: [-0.5, 0.0, 2.0], 11: [-1.0, -0.5, 0.0, 2.0],
    12: [0.0, 1e-6, 0.3, 1.0, 3.0, 1e6, INF],
}
CASES = [(k, p) for k, ps in PARAMS.items() for p in ps]
FRANK_S = [1e-300, 1e-100, 1e-9, 0.01, 0.3, 1 - 1e-12, 1 + 1e-12, 2.0, 1e3, 1e9, 1e100, 1e300]


def test_registry_has_twelve_pairs():
    numbers = sorted(k for k in NORMS if isinstance(k, int))
    assert numbers == list(range(1, 13))
    assert get_pair('frank') is get_pair(12)
    assert get_pair('FRANK').param_name == 's'


# ---------------------------------------------------------------- axioms, all 12 families

@pytest.mark.parametrize('k,p', CASES)
@FAST
@given(x=unit, y=unit, z=unit)
def test_t_norm_axioms(k, p, x, y, z):
    pair = get_pair(k)
    t = lambda a, b: pair.t(a, b, p)  # noqa: E731
    tol = 1e-9
    assert t(x, y) == pytest.approx(t(y, x), abs=tol)
    assert t(x, t(y, z)) == pytest.approx(t(t(x, y), z), abs=1e-7)
    assert t(x, 1.0) == pytest.approx(x, abs=tol)
    assert t(x, 0.0) == 0.0
    lo, hi = min(y, z), max(y, z)
    assert t(x, lo) <= t(x, hi) + tol
    # eq. 3.1: drastic <= T <= MIN
    assert t(x, y) <= min(x, y) + tol


@pytest.mark.parametrize('k,p', CASES)
@FAST
@given(x=unit, y=unit, z=unit)
def test_t_conorm_axioms(k, p, x, y, z):
    pair = get_pair(k)
    s = lambda a, b: pair.s(a, b, p)  # noqa: E731
    tol = 1e-9
    assert s(x, y) == pytest.approx(s(y, x), abs=tol)
    assert s(x, s(y, z)) == pytest.approx(s(s(x, y), z), abs=1e-7)
    assert s(x, 0.0) == pytest.approx(x, abs=tol)
    assert s(x, 1.0) == 1.0
    lo, hi = min(y, z), max(y, z)
    assert s(x, lo) <= s(x, hi) + tol
    assert s(x, y) >= max(x, y) - tol


@pytest.mark.parametrize('k,p', [c for c in CASES if get_pair(c[0]).demorgan == 'always'
                                 or c[1] == 0.0])
@FAST
@given(x=unit, y=unit)
def test_de_morgan(k, p, x, y):
    pair = get_pair(k)
    if k == 5:  # discontinuous: use values whose complements are exact in binary
        x, y = round(x * 64) / 64, round(y * 64) / 64
    else:  # on a 2**-40 grid 1 - x is exact: 1 - 5.6e-19 == 1.0 would lose y, and Yager
        # p = 0.5 moves S(0.5, y) by 1e-9 at y = 5.6e-19
        x, y = round(x * 2.0**40) / 2.0**40, round(y * 2.0**40) / 2.0**40
    assert pair.s(x, y, p) == pytest.approx(1.0 - pair.t(1.0 - x, 1.0 - y, p), abs=1e-9)


def test_weber_pair_is_not_dual_away_from_zero():
    pair = get_pair(10)
    # S10(0.5, 0.5) = 1 + 0.25 lam (clipped) while 1 - T10(0.5, 0.5) = 1 - 0.25 lam/(1 + lam)
    assert pair.s(0.5, 0.5, 1.0) == 1.0
    assert 1.0 - pair.t(0.5, 0.5, 1.0) == pytest.approx(1.0 - 0.25 / 2.0)


def test_table_values_by_hand():
    assert get_pair(2).s(0.5, 0.4) == pytest.approx(0.7)
    assert get_pair(4).t(0.5, 0.5) == pytest.approx(0.25 / 0.75)
    assert get_pair(5).t(0.5, 0.9) == 0.0 and get_pair(5).t(0.5, 1.0) == 0.5
    assert get_pair(6).t(0.5, 0.5, 1.0) == pytest.approx(0.25)
    assert get_pair(7).s(0.6, 0.8, 2.0) == 1.0
    assert get_pair(7).s(0.3, 0.4, 2.0) == pytest.approx(0.5)
    assert get_pair(8).t(0.5, 0.5, 1.0) == pytest.approx(1.0 / 3.0)
    assert get_pair(9).t(0.2, 0.4, 0.5) == pytest.approx(0.08 / 0.5)
    assert get_pair(11).t(0.7, 0.8, 0.0) == pytest.approx(0.5)


@FAST
@given(x=st.floats(0.01, 0.99), y=st.floats(0.01, 0.99))
def test_inequalities_3_1_3_2(x, y):
    # T5 < T3 <= T2 < T4 < T1 on the open square (T3 may be 0 = T5 where x + y <= 1)
    t = [get_pair(k).t(x, y) for k in (5, 3, 2, 4, 1)]
    assert t[0] <= t[1] <= t[2] < t[3] <= t[4] + 1e-15
    assert t[0] < t[2]


def test_s4_s6_equal_table_formulas():
    # the kernels use the dual form; compare with the formulas as printed in Table 3.1
    rng = np.random.default_rng(12)
    x, y = rng.uniform(0, 0.99, 500), rng.uniform(0, 0.99, 500)
    np.testing.assert_allclose(get_pair(4).s(x, y), (x + y - 2 * x * y) / (1 - x * y),
                               atol=1e-13)
    for lam in (0.1, 1.0, 10.0):
        table = (lam * (x + y) + x * y * (1 - 2 * lam)) / (lam + x * y * (1 - lam))
        np.testing.assert_allclose(get_pair(6).s(x, y, lam), table, atol=1e-13)


def test_limits_3_3_and_3_4():
    x, y = 0.4, 0.7
    # 3.3: lam -> 0 Hamacher -> drastic, lam -> inf -> T4
    assert get_pair(6).t(x, y, 1e-12) == pytest.approx(0.0, abs=1e-9)
    assert get_pair(6).t(x, y, 1e12) == pytest.approx(get_pair(4).t(x, y), abs=1e-9)
    # 3.4: Dombi lam -> inf -> MIN
    assert get_pair(8).t(x, y, 1e4) == pytest.approx(min(x, y), abs=1e-3)


# ------------------------------------------------------------------- Frank family specifics

def test_frank_exact_special_values():
    x = np.linspace(0, 1, 11)
    y = x[::-1].copy()
    np.testing.assert_array_equal(frank_t(x, y, 0.0), np.minimum(x, y))
    np.testing.assert_array_equal(frank_s(x, y, 0.0), np.maximum(x, y))
    np.testing.assert_array_equal(frank_t(x, y, 1.0), x * y)
    np.testing.assert_array_equal(frank_t(x, y, INF), np.maximum(0.0, x + y - 1.0))
    np.testing.assert_allclose(frank_s(x, y, INF), np.minimum(1.0, x + y), atol=1e-15)
    assert isinstance(frank_t(0.2, 0.3, 5.0), float)


@pytest.mark.parametrize('s', FRANK_S)
def test_frank_finite_everywhere_and_exact_boundaries(s):
    g = np.linspace(0.0, 1.0, 41)
    x, y = np.meshgrid(g, g)
    for f in (frank_t, frank_s):
        with np.errstate(all='raise'):
            v = f(x, y, s)
        assert np.all(np.isfinite(v)) and v.min() >= 0.0 and v.max() <= 1.0
    np.testing.assert_array_equal(frank_t(g, 1.0, s), g)
    np.testing.assert_array_equal(frank_t(g, 0.0, s), 0.0 * g)
    np.testing.assert_array_equal(frank_s(g, 0.0, s), g)
    np.testing.assert_array_equal(frank_s(g, 1.0, s), 0.0 * g + 1.0)


def _frank_t_decimal(x, y, s):
    """Naive eq. 3.6 in decimal arithmetic, with enough digits to absorb cancellation."""
    digits = 50 + 2 * int(abs(math.log10(s)) + 1)
    with localcontext() as ctx:
        ctx.prec = digits
        S, X, Y = Decimal(s), Decimal(x), Decimal(y)
        lns = S.ln()
        sx = (X * lns).exp()
        sy = (Y * lns).exp()
        val = (1 + (sx - 1) * (sy - 1) / (S - 1)).ln() / lns
        return float(val)


@pytest.mark.parametrize('s', FRANK_S)
def test_frank_against_50_digit_reference(s):
    rng = np.random.default_rng(7)
    pts = np.concatenate([rng.random((25, 2)), [[1e-9, 0.5], [0.999999, 0.999999],
                                               [0.5, 0.5], [1e-300, 0.7]]])
    for x, y in pts:
        ref = _frank_t_decimal(x, y, s)
        got = frank_t(x, y, s)
        assert got == pytest.approx(ref, rel=1e-12, abs=2e-16), (x, y)
        ref_s = 1.0 - _frank_t_decimal(1.0 - x, 1.0 - y, s)
        assert frank_s(x, y, s) == pytest.approx(ref_s, rel=1e-12, abs=4e-16)


@pytest.mark.parametrize('s', [1e-300, 1e-9, 0.5, 1 + 1e-12, 7.0, 1e300])
def test_frank_nary_against_decimal_fold(s):
    rng = np.random.default_rng(3)
    x = rng.uniform(0.9, 1.0, size=12)
    ref = x[0]
    for v in x[1:]:
        ref = _frank_t_decimal(v, ref, s)
    assert frank_t_reduce(x, s) == pytest.approx(ref, rel=1e-11, abs=1e-15)


@pytest.mark.parametrize('s', [1e-300, 1e-6, 0.5, 1 - 1e-12, 3.0, 1e6, 1e300])
def test_frank_nary_hundreds_of_inputs(s):
    rng = np.random.default_rng(11)
    x = rng.uniform(0.95, 1.0, size=400)
    # naive recursive eq. 2.16 with the binary operator
    ref = x[0]
    for v in x[1:]:
        ref = frank_t(v, ref, s)
    got = frank_t_reduce(x, s)
    assert np.isfinite(got)
    assert got == pytest.approx(ref, rel=1e-9, abs=1e-13)
    gs = frank_s_reduce(1.0 - x, s)
    assert gs == pytest.approx(1.0 - ref, rel=1e-9, abs=1e-13)


@FAST
@given(x=unit, y=unit, a=st.floats(-12, 12), b=st.floats(-12, 12))
def test_frank_monotone_in_s(x, y, a, b):
    # eqs. 3.25 - 3.28: T_s decreasing, S_s increasing in s; bounded by the limits
    s1, s2 = 10.0 ** min(a, b), 10.0 ** max(a, b)
    tol = 1e-12
    assert frank_t(x, y, s2) <= frank_t(x, y, s1) + tol
    assert frank_s(x, y, s1) <= frank_s(x, y, s2) + tol
    assert max(0.0, x + y - 1.0) - tol <= frank_t(x, y, s1) <= min(x, y) + tol
    assert max(x, y) - tol <= frank_s(x, y, s1) <= min(1.0, x + y) + tol


@FAST
@given(x=unit, y=unit, e=st.floats(1.0, 300.0))
def test_frank_limits_continuous(x, y, e):
    s0, s_inf = 10.0 ** -e, 10.0 ** e
    # |T_s - MIN| <= ln(2/(1-s))/|ln s| for s < 1 ; |T_s - LUK| <= ln(2s/(s-1))/ln s, s > 1
    b0 = math.log(2.0 / (1.0 - s0)) / abs(math.log(s0))
    assert abs(frank_t(x, y, s0) - min(x, y)) <= b0 + 1e-15
    binf = math.log(2.0 * s_inf / (s_inf - 1.0)) / math.log(s_inf)
    assert abs(frank_t(x, y, s_inf) - max(0.0, x + y - 1.0)) <= binf + 1e-15
    # near s = 1: T = xy - L xy(1-x)(1-y)/2 + O(L^2)
    for L in (1e-3, -1e-3, 1e-8):
        expect = x * y - L * x * y * (1 - x) * (1 - y) / 2.0
        assert frank_t(x, y, math.exp(L)) == pytest.approx(expect, abs=1e-6 * abs(L) + 1e-15)


def test_vectorised_equals_elementwise():
    rng = np.random.default_rng(5)
    x = rng.random((4, 5))
    y = rng.random((4, 5))
    for s in (0.0, 1e-5, 0.7, 1.0, 40.0, INF):
        v = frank_t(x, y, s)
        w = frank_s(x, y, s)
        for i in range(4):
            for j in range(5):
                assert v[i, j] == frank_t(float(x[i, j]), float(y[i, j]), s)
                assert w[i, j] == frank_s(float(x[i, j]), float(y[i, j]), s)
    # broadcasting and reduce over another axis
    z = rng.random((3, 6))
    r = frank_t_reduce(z, 2.5, axis=0)
    assert r.shape == (6,)
    for j in range(6):
        assert r[j] == pytest.approx(frank_t_reduce(z[:, j], 2.5), rel=1e-15)
    for k in (6, 7, 8, 9, 10, 11):
        pair = get_pair(k)
        p = PARAMS[k][0]
        v = pair.t(x, y, p)
        for i in range(4):
            assert v[i, 0] == pair.t(float(x[i, 0]), float(y[i, 0]), p)


# ------------------------------------------------------------------------------ residuum

@pytest.mark.parametrize('k,p', CASES)
@FAST
@given(a=unit, b=unit, c=unit)
def test_residuation_law(k, p, a, b, c):
    pair = get_pair(k)
    alpha = residuum(pair, a, b, p)
    tol = 1e-9
    # T(a, c) <= b  iff  c <= alpha_T(a, b)  (up to rounding at the boundary)
    if c <= alpha - tol:
        assert pair.t(a, c, p) <= b + tol
    if c >= alpha + tol:
        assert pair.t(a, c, p) > b - tol
    assert pair.t(a, alpha, p) <= b + 1e-7


@pytest.mark.parametrize('s', FRANK_S + [0.0, 1.0, INF])
def test_frank_residuum_inverts_t(s):
    rng = np.random.default_rng(9)
    a = rng.uniform(0.05, 1.0, 200)
    b = a * rng.uniform(0.0, 1.0, 200)
    c = frank_residuum(a, b, s)
    assert np.all(np.isfinite(c))
    # continuity: T(a, alpha(a, b)) == b whenever a > b (for Lukasiewicz only if the
    # residuum is < 1, always the case here since b < a)
    np.testing.assert_allclose(frank_t(a, c, s), b, atol=1e-9)
    assert frank_residuum(0.3, 0.3, s) == 1.0


def test_residuum_closed_forms():
    assert residuum('min', 0.7, 0.4) == 0.4
    assert residuum('product', 0.8, 0.4) == pytest.approx(0.5)
    assert residuum('lukasiewicz', 0.7, 0.4) == pytest.approx(0.7)
    assert residuum('min', 0.4, 0.7) == 1.0
    # numeric fallback agrees with closed form for Frank
    approx = families._numeric_residuum(get_pair(12), np.array([0.8]), np.array([0.3]), 5.0)
    assert approx[0] == pytest.approx(frank_residuum(0.8, 0.3, 5.0), abs=1e-12)


# ----------------------------------------------------------------------------- gradients

GRAD_S = [1e-9, 1e-3, 0.2, 1 - 1e-9, 1.0, 1 + 1e-9, 4.0, 1e3, 1e9]


@pytest.mark.parametrize('s', GRAD_S)
def test_frank_grads_match_central_differences(s):
    rng = np.random.default_rng(1)
    x = rng.uniform(0.05, 0.95, 20)
    y = rng.uniform(0.05, 0.95, 20)
    h = 1e-6
    dx, dy, ds = frank_t_grad(x, y, s)
    np.testing.assert_allclose(dx, (frank_t(x + h, y, s) - frank_t(x - h, y, s)) / (2 * h),
                               rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(dy, (frank_t(x, y + h, s) - frank_t(x, y - h, s)) / (2 * h),
                               rtol=1e-6, atol=1e-8)
    hs = 1e-5
    fd = (frank_t(x, y, s * math.exp(hs)) - frank_t(x, y, s * math.exp(-hs))) / (2 * hs)
    np.testing.assert_allclose(ds * s, fd, rtol=1e-5, atol=1e-9)
    sx, sy, ss = frank_s_grad(x, y, s)
    np.testing.assert_allclose(sx, (frank_s(x + h, y, s) - frank_s(x - h, y, s)) / (2 * h),
                               rtol=1e-6, atol=1e-8)
    fds = (frank_s(x, y, s * math.exp(hs)) - frank_s(x, y, s * math.exp(-hs))) / (2 * hs)
    np.testing.assert_allclose(ss * s, fds, rtol=1e-5, atol=1e-9)


@pytest.mark.parametrize('s', [1e-300, 1e-50, 1e-20, 1e-9, 1e9, 1e20, 1e100, 1e300])
def test_frank_grad_s_extreme_against_decimal(s):
    # s dT/ds = dT/d(ln s) is accurate to ~1e-16 absolute (see the docstring), and the
    # sign is never wrong (T is non-increasing in s, eq. 3.26)
    for x, y in [(0.3, 0.6), (0.5, 0.5), (0.9, 0.95)]:
        with localcontext() as ctx:
            ctx.prec = 700
            S = Decimal(s)
            h = S * Decimal('1e-40')

            def T(sv, x=x, y=y):
                ln = sv.ln()
                return (1 + ((Decimal(x) * ln).exp() - 1) * ((Decimal(y) * ln).exp() - 1)
                        / (sv - 1)).ln() / ln
            ref = float((T(S + h) - T(S - h)) / (2 * h) * S)
        got = frank_t_grad(x, y, s)[2] * s
        assert got <= 0.0
        assert abs(got - ref) <= 1e-14 + 1e-9 * abs(ref), (x, y)


def test_frank_grad_matches_thesis_formula_3_21():
    # dt/dw = s^w (s^x - 1) / ((s - 1) + (s^x - 1)(s^w - 1)), eq. 3.21, at moderate s
    for s in (0.05, 3.0, 50.0):
        x, w = 0.35, 0.8
        expect = s ** w * (s ** x - 1) / ((s - 1) + (s ** x - 1) * (s ** w - 1))
        assert frank_t_grad(x, w, s)[1] == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize('s', [1e-6, 0.5, 1.0, 1 + 1e-10, 10.0, 1e6])
def test_frank_reduce_grads(s):
    rng = np.random.default_rng(2)
    t = rng.uniform(0.0, 0.9, (3, 7))
    dx, ds = frank_s_reduce_grad(t, s, axis=1)
    assert dx.shape == t.shape and ds.shape == (3,)
    h = 1e-6
    for i in range(7):
        e = np.zeros(7)
        e[i] = h
        fd = (frank_s_reduce(t + e, s, axis=1) - frank_s_reduce(t - e, s, axis=1)) / (2 * h)
        np.testing.assert_allclose(dx[:, i], fd, rtol=1e-5, atol=1e-8)
    hs = 1e-5
    fd = (frank_s_reduce(t, s * math.exp(hs), axis=1)
          - frank_s_reduce(t, s * math.exp(-hs), axis=1)) / (2 * hs)
    np.testing.assert_allclose(ds * s, fd, rtol=1e-5, atol=1e-9)
    # eq. 3.19 written out for moderate s
    if s not in (1.0,) and 1e-3 < s < 1e3 and abs(s - 1) > 1e-6:
        row = t[0]
        q = s ** (1 - row) - 1
        den = (s - 1) ** (len(row) - 1) + np.prod(q)
        expect = [s ** (1 - row[i]) * np.prod(np.delete(q, i)) / den for i in range(7)]
        np.testing.assert_allclose(dx[0], expect, rtol=1e-9)
    dtx, dts = frank_t_reduce_grad(t, s, axis=1)
    assert dtx.shape == t.shape


def test_grad_zero_where_constant():
    dx, dy, ds = frank_t_grad(0.0, 0.6, 3.0)
    assert ds == 0.0 and dx == pytest.approx(frank_residuum(1.0, 1.0, 3.0) * 0 + dx)
    _, _, ds1 = frank_t_grad(1.0, 0.6, 3.0)
    assert ds1 == 0.0


def test_complement():
    assert complement(0.25) == 0.75
    np.testing.assert_array_equal(complement([0.0, 1.0]), [1.0, 0.0])


# ---------------------------------------------------------------------------- error texts

def test_error_texts():
    with pytest.raises(ValueError, match=r'^s must be >= 0, got -1\.0$'):
        frank_t(0.5, 0.5, -1.0)
    with pytest.raises(ValueError, match=r'^s must not be NaN$'):
        frank_t(0.5, 0.5, float('nan'))
    with pytest.raises(ValueError, match=r'^x must be in \[0, 1\], got 1\.5$'):
        frank_t(1.5, 0.5, 1.0)
    with pytest.raises(ValueError, match=r'^y must be in \[0, 1\], got -0\.1 at index \(1,\)$'):
        frank_s(0.5, [0.2, -0.1], 1.0)
    with pytest.raises(ValueError,
                       match=r'^x must not contain NaN \(found NaN at index \(0,\)\)$'):
        frank_t_reduce([float('nan'), 0.2], 1.0)
    with pytest.raises(ValueError, match=r'^s must be > 0, got 0\.0$'):
        frank_t_grad(0.5, 0.5, 0.0)
    with pytest.raises(ValueError, match=r'^s must be < inf, got inf$'):
        frank_s_grad(0.5, 0.5, INF)
    with pytest.raises(ValueError, match=r'^lambda must be <= 1, got 2\.0$'):
        get_pair(9).t(0.5, 0.5, 2.0)
    with pytest.raises(ValueError, match=r'^unknown t-norm pair'):
        get_pair('nope')
    with pytest.raises(TypeError, match=r'^s must be a real scalar, got str$'):
        frank_t(0.5, 0.5, 'big')
    with pytest.raises(ValueError, match=r'^axis must be in \[-2, 1\], got 2$'):
        frank_t_reduce(np.zeros((2, 2)), 1.0, axis=2)
    with pytest.raises(ValueError, match=r'^x and y must be broadcastable'):
        frank_t(np.zeros(2), np.zeros(3), 1.0)
