"""Fuzzy relational compositions: MAX-MIN, MIN-MAX, MAX-T, MIN-S, S-T and the alpha family.

Shapes follow the thesis (eqs. 2.5, 2.6, 2.38-2.39): ``X (p x m) o W (m x n) -> Y (p x n)``;
a vector ``x (m,)`` composed with ``W (m, n)`` gives ``y (n,)``. The alpha-type
compositions go the other way: from examples ``(X, Y)`` they compute a relation ``W``.

Performance notes
-----------------
All compositions work on row blocks of X so that the ``(block, m, n)`` intermediate stays
near 64 k elements (cache-sized; memory is bounded for any p). For the Frank S-T
composition the per-input and per-weight exponential terms are computed once (O(pm + mn)).
With equal synaptic and somatic parameters (the corresponding norms, ``s_T = s_S = s``) the
somatic factor of eq. 3.9 is rational in the synaptic product of eq. 3.10, so the O(pmn)
part is one add, one divide and one ``log1p`` per (k, i, j), fused in place, and for
``s >= 0.5`` (where it keeps the error at a few ulps per input) not even the ``log1p``: a
running product of the factors, one add and one multiply, and one log per output (see
:func:`_st_same`). For ``s_T != s_S`` it costs one ``logaddexp`` (or one ``log1p`` when
``|ln s_T| <= 1``) for the synaptic t-norm and one ``expm1``/``exp`` plus one
``log``/``log1p`` for the somatic s-norm term.
"""

from __future__ import annotations

from collections.abc import Callable
import math

import numpy as np

from ._validation import check_examples, check_matrix, check_param
from .norms import TNormPair, get_pair, residuum
from .norms._kernels import _finish, _frank_residuum_kernel, _lnabsexpm1, _lnabsexpm1_scalar
from .norms.families import _s_exact, _t_exact

__all__ = [
    'maxmin',
    'minmax',
    'maxt',
    'mins',
    'st',
    'alpha',
    'alpha_T',
    'alpha_m',
    'alpha_0',
    'sigma',
]

_BLOCK = 1 << 16  # elements of the (rows, m, n) intermediate


def _prepare(X: object, W: object) -> tuple[np.ndarray, np.ndarray, bool]:
    """Validate ``X (p, m) | (m,)`` and ``W (m, n)``; return 2-D X and a vector flag."""
    Xa = check_matrix(X, 'X', ndim=(1, 2))
    Wa = check_matrix(W, 'W', ndim=(2,))
    vec = Xa.ndim == 1
    if vec:
        Xa = Xa[None, :]
    if Xa.shape[1] != Wa.shape[0]:
        raise ValueError(f'X has {Xa.shape[1]} columns but W has {Wa.shape[0]} rows; '
                         f'X (p x m) o W (m x n) needs the same m')
    return Xa, Wa, vec


def _rows_per_block(m: int, n: int) -> int:
    """Return the X rows per block that make a (rows, m, n) array about ``_BLOCK`` items."""
    return max(1, _BLOCK // max(1, m * n))


def _blocked(Xa: np.ndarray, Wa: np.ndarray,
             kernel: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Apply ``kernel(X_block) -> (rows, n)`` over row blocks of X."""
    p, m = Xa.shape
    n = Wa.shape[1]
    out = np.empty((p, n), dtype=np.float64)
    step = _rows_per_block(m, n)
    for a in range(0, p, step):
        out[a:a + step] = kernel(Xa[a:a + step])
    return out


def _ret(Y: np.ndarray, vec: bool) -> np.ndarray:
    """Drop the row axis for vector input."""
    return Y[0] if vec else Y


# ------------------------------------------------------------------------ MAX-MIN, MIN-MAX

def maxmin(X: object, W: object) -> np.ndarray:
    """MAX-MIN composition ``Y = X o W``.

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m) or (m,), entries in [0, 1].
    W : array_like
        Relation (weights), shape (m, n), entries in [0, 1].

    Returns
    -------
    numpy.ndarray
        ``Y[k, j] = MAX_i MIN(X[k, i], W[i, j])``, shape (p, n) or (n,).

    Raises
    ------
    ValueError
        For entries outside [0, 1], NaN, wrong dimensions or mismatched m.

    Notes
    -----
    Thesis eqs. 2.5-2.6 (the MAX-MIN case of eq. 2.23).

    Examples
    --------
    >>> maxmin([0.8, 0.8], [[0.3, 0.8, 0.0], [0.0, 0.8, 0.3]]).tolist()
    [0.3, 0.8, 0.3]
    """
    Xa, Wa, vec = _prepare(X, W)

    WT = np.ascontiguousarray(Wa.T)

    def k(Xb: np.ndarray) -> np.ndarray:
        return np.minimum(Xb[:, None, :], WT[None, :, :]).max(axis=-1)

    return _ret(_blocked(Xa, Wa, k), vec)


def minmax(X: object, W: object) -> np.ndarray:
    """MIN-MAX composition (dual of MAX-MIN).

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m) or (m,).
    W : array_like
        Relation, shape (m, n).

    Returns
    -------
    numpy.ndarray
        ``Y[k, j] = MIN_i MAX(X[k, i], W[i, j])``.

    Raises
    ------
    ValueError
        As :func:`maxmin`.

    Notes
    -----
    Dual composition of eq. 2.6 (footnote 8 of chapter 2).

    Examples
    --------
    >>> minmax([0.2, 0.6], [[0.5], [0.1]]).tolist()
    [0.5]
    """
    Xa, Wa, vec = _prepare(X, W)

    WT = np.ascontiguousarray(Wa.T)

    def k(Xb: np.ndarray) -> np.ndarray:
        return np.maximum(Xb[:, None, :], WT[None, :, :]).min(axis=-1)

    return _ret(_blocked(Xa, Wa, k), vec)


# ------------------------------------------------------------------------- Frank kernels

def _ratio_terms(v: np.ndarray, L: float) -> tuple[np.ndarray, np.ndarray]:
    """``R_s(v) = (s**v - 1)/(s - 1)`` and ``1 - R_s(v) = s (1 - s**(v - 1))/(s - 1)``.

    Both are ratios of ``expm1`` values of the same sign, accurate for ``|ln s| <= 300``.
    """
    c = math.expm1(L)
    R = np.expm1(v * L)
    R *= 1.0 / c
    Rc = np.expm1((v - 1.0) * L)
    Rc *= -math.exp(L) / c
    return R, Rc


class _FrankT:
    """Synaptic Frank t-norm ``T_s(x, w)`` on an outer grid, with per-weight precomputation.

    Modes: ``special`` (s = 0, 1, inf), ``fast`` (``|ln s| <= 300``: products of the
    per-element ratios ``R_s``, one ``log``/``log1p`` per (k, i, j)), ``nform`` (larger
    ``|ln s|``: log-sum-exp of two same-sign terms, immune to underflow).
    """

    def __init__(self, Wa: np.ndarray, s: float) -> None:
        self.s = s
        self.W = np.ascontiguousarray(Wa.T)  # (n, m): reductions over the last axis
        Wa = self.W
        if s == 0.0 or s == 1.0 or math.isinf(s):
            self.mode = 'special'
            return
        L = math.log(s)
        self.L = L
        if abs(L) <= 300.0:
            self.mode = 'fast'
            self.C = math.expm1(L)
            self.Rw, self.Rcw = _ratio_terms(Wa, L)
            self.use_log1p = L > 0.0 or abs(L) <= 1.0
            if not self.use_log1p:
                self.Ew = self.Rcw + s * self.Rw
        else:
            self.mode = 'nform'
            with np.errstate(divide='ignore'):
                self.aw = _lnabsexpm1(Wa * L)
                self.bw = Wa * L + _lnabsexpm1((1.0 - Wa) * L)
            self.lnc = _lnabsexpm1_scalar(L)

    def log_n(self, Xb: np.ndarray) -> np.ndarray:
        """``ln|s**(x+w) - s**x - s**w + s|`` (the N-form), shape (rows, n, m)."""
        A = (Xb * self.L)[:, None, :] + self.aw[None, :, :]
        np.logaddexp(A, self.bw[None, :, :], out=A)
        return A

    def log_q(self, Xb: np.ndarray) -> np.ndarray:
        """``ln s**T = T ln s`` for every (k, i, j) in ``fast`` mode."""
        if self.use_log1p:
            # C R(x) = expm1(x L): one expm1 per input
            A = np.expm1(Xb * self.L)[:, None, :] * self.Rw[None, :, :]
            np.log1p(A, out=A)
        else:
            Rx, Rcx = _ratio_terms(Xb, self.L)
            A = Rx[:, None, :] * self.Ew[None, :, :]
            A += Rcx[:, None, :]
            with np.errstate(divide='ignore'):
                np.log(A, out=A)
        return A

    def __call__(self, Xb: np.ndarray) -> np.ndarray:
        """``T_s(X[k, i], W[i, j])``, shape (rows, n, m), clipped to [0, MIN(x, w)]."""
        x = Xb[:, None, :]
        w = self.W[None, :, :]
        s = self.s
        if self.mode == 'special':
            if s == 0.0:
                return np.minimum(x, w)
            if s == 1.0:
                return x * w
            return np.maximum(x + w - 1.0, 0.0)
        if self.mode == 'fast':
            t = self.log_q(Xb)
        else:
            t = self.log_n(Xb)
            t -= self.lnc
        t *= 1.0 / self.L
        np.clip(t, 0.0, None, out=t)
        return np.minimum(t, np.minimum(x, w), out=t)


def _frank_s_log_p(zL: np.ndarray, Ls: float) -> np.ndarray:
    """``ln P = sum_i ln R_s(z_i)`` over the last axis, given ``z ln s`` (destroys ``zL``)."""
    m = zL.shape[-1]
    with np.errstate(divide='ignore'):
        if abs(Ls) <= 1.0:
            np.expm1(zL, out=zL)
            zL *= 1.0 / math.expm1(Ls)
            np.log(zL, out=zL)
            return zL.sum(axis=-1)
        if Ls > 0.0:
            np.expm1(zL, out=zL)
            np.log(zL, out=zL)
        else:
            np.exp(zL, out=zL)
            np.negative(zL, out=zL)
            np.log1p(zL, out=zL)
    return zL.sum(axis=-1) - m * _lnabsexpm1_scalar(Ls)


def _st_block(Xb: np.ndarray, T: _FrankT, s_s: float) -> np.ndarray:
    """S-T composition of a block of rows: ``S_{s_s}`` over i of ``T_{s_t}(x_i, w_ij)``."""
    if s_s == 0.0:
        return T(Xb).max(axis=-1)
    if math.isinf(s_s):
        return np.minimum(1.0, T(Xb).sum(axis=-1))
    if s_s == 1.0:
        t = T(Xb)
        np.negative(t, out=t)
        with np.errstate(divide='ignore'):
            np.log1p(t, out=t)
        return -np.expm1(t.sum(axis=-1))
    Ls = math.log(s_s)
    if T.mode == 'nform':
        # z L_s = (1 - t) L_s with t = (lnN - lnc_t) / L_t, fused in place
        A = T.log_n(Xb)
        k = Ls / T.L
        A *= -k
        A += Ls + k * T.lnc
    elif T.mode == 'fast':
        A = T.log_q(Xb)
        A *= -Ls / T.L
        A += Ls
    else:
        A = T(Xb)
        A *= -Ls
        A += Ls
    # keep z = 1 - t inside [0, 1] where rounding could push it out (NaN in the logs);
    # the other side only costs an O(eps) term, removed by the clamp of ln P below
    if Ls > 0.0:
        np.maximum(A, 0.0, out=A)
    else:
        np.minimum(A, 0.0, out=A)
    lnP = _frank_s_log_p(A, Ls)
    np.minimum(lnP, 0.0, out=lnP)
    return 1.0 - np.clip(_finish(lnP, Ls), 0.0, 1.0)


_SAME_S_MAX_LN = 700.0  # |ln s| up to which every term of _st_same stays finite
_PROD_MIN_S = 0.5  # product path from this s on: d y / d ln P <= 1.5 there (Notes of _st_same)
_PROD_MIN_ROWS = 16  # rows per full block below which the (m, n, rows) layout is slow
_PROD_HUGE = 1e280  # a product above this may have overflowed: redone in logs


def _neg_u(Xa: np.ndarray, L: float, c: float) -> np.ndarray:
    """``-U(x) = expm1((x - 1) L) / expm1(x L)`` with one ``expm1`` per input where it can.

    ``expm1((x - 1) L) = (expm1(x L) - c) / s`` is free of cancellation while
    ``|expm1(x L)| <= |c| / 2``, i.e. for ``x <= log1p(c / 2) / L`` (both signs of L);
    above that the second ``expm1`` is evaluated, on those inputs only.
    """
    E = Xa * L
    np.expm1(E, out=E)
    D = E - c
    D *= math.exp(-L)
    far = Xa > math.log1p(0.5 * c) / L
    if far.any():
        D[far] = np.expm1((Xa[far] - 1.0) * L)
    D /= E  # -inf at x = 0
    return D


def _st_same_prod(UnT: np.ndarray, Rw: np.ndarray, Vw: np.ndarray, lnP: np.ndarray) -> None:
    """``ln P[k, j] = -ln prod_i (1 + r)`` into ``lnP`` (p, n), layout (m, n, rows).

    ``UnT`` is ``-U`` transposed, (m, p) C-contiguous; ``Rw`` and ``Vw`` are (n, m). Each
    factor ``1 + r = 1 + R/(U + V)`` is at least 1, so the running product only grows: a
    (k, j) whose product ends above ``_PROD_HUGE`` (it may have overflowed; or an exact inf
    from ``x = w = 1``) is recomputed as ``-sum log1p(r)``. One scratch array per block
    (the (m, n, rows) intermediate), reused in place.
    """
    m, p = UnT.shape
    n = Rw.shape[0]
    V3 = np.ascontiguousarray(Vw.T)[:, :, None]  # (m, n, 1)
    R3 = np.ascontiguousarray(Rw.T)[:, :, None]
    step = _rows_per_block(m, n)
    for a in range(0, p, step):
        A = np.subtract(V3, UnT[:, None, a:a + step])  # U + V, +inf at x = 0
        np.divide(R3, A, out=A)  # r, +inf where x = w = 1
        A += 1.0
        P = np.multiply.reduce(A, axis=0)  # (n, rows)
        high = P > _PROD_HUGE
        np.log(P, out=P)
        if high.any():
            js, ks = np.nonzero(high)
            r = np.subtract(Vw[js], UnT[:, a + ks].T)
            np.divide(Rw[js], r, out=r)
            np.log1p(r, out=r)
            P[js, ks] = r.sum(axis=-1)
        np.negative(P.T, out=lnP[a:a + step])


def _st_same(Xa: np.ndarray, Wa: np.ndarray, s: float) -> np.ndarray:
    """Frank S-T composition with ``s_T = s_S = s`` (``0 < s < inf``, ``s != 1``).

    Parameters
    ----------
    Xa : numpy.ndarray
        Validated inputs, shape (p, m).
    Wa : numpy.ndarray
        Validated weights, shape (m, n).
    s : float
        Common parameter, ``|ln s| <= 700``.

    Returns
    -------
    numpy.ndarray
        ``Y[k, j] = S_s over i of T_s(X[k, i], W[i, j])``, shape (p, n).

    Notes
    -----
    With ``c = s - 1``, ``R(v) = (s**v - 1)/c`` and ``q = R(x) R(w)``, eq. 3.6 gives
    ``s**t = 1 + c q``, so the factor of eq. 3.9 (eqs. 3.7 and 3.10 with ``s_S = s_T``) is
    ``R(1 - t) = (s**(1 - t) - 1)/c = (1 - q)/(1 + c q) = 1/(1 + r)`` with
    ``r = s q/(1 - q) = R(w)/(U(x) + V(w))``, where ``V(v) = (1 - R(v))/s =
    -expm1((v - 1) ln s)/c`` and ``U(x) = V(x)/R(x) = -expm1((x - 1) ln s)/expm1(x ln s)``.
    ``U``, ``V`` and ``R`` are positive (``U = inf`` at ``x = 0``), so ``r`` has no
    cancellation. Eq. 3.9 is then ``y = 1 - log_s(1 + c P)``, one final log per output.

    ``ln P`` is formed one of two ways. For ``s >= 0.5`` and at least ``_PROD_MIN_ROWS``
    rows per block, as minus the log of the product of the factors ``1 + r`` (two adds,
    one divide and one multiply per (k, i, j), one log per output; see
    :func:`_st_same_prod`): that costs ``ln P`` an absolute error of a few ulps per input,
    and ``|d y / d ln P| <= max(1, (1 - s)/(s ln(1/s))) <= 1.5`` there keeps it in y.
    Otherwise as ``-sum_i log1p(r_i)``, accurate to a few ulps of each term for every
    ``s`` (below ``s = 0.5`` the error of 1 - P is amplified up to ``1/(s ln(1/s))``).
    """
    L = math.log(s)
    c = math.expm1(L)
    WT = np.ascontiguousarray(Wa.T)  # (n, m): the reduction over i runs on the last axis
    Rw = WT * L
    np.expm1(Rw, out=Rw)
    Rw *= 1.0 / c
    Vw = WT - 1.0
    Vw *= L
    np.expm1(Vw, out=Vw)
    Vw *= -1.0 / c
    Vw += 0.0  # +0.0 at w = 1 (not -0.0), so that U + V = +0.0 and r = +inf at x = w = 1
    p, m = Xa.shape
    n = WT.shape[0]
    lnP = np.empty((p, n), dtype=np.float64)
    step = _rows_per_block(m, n)
    with np.errstate(divide='ignore', over='ignore', under='ignore'):
        if s >= _PROD_MIN_S and step >= _PROD_MIN_ROWS:  # not on p: a row's result is
            # the same alone or in a batch
            _st_same_prod(_neg_u(np.ascontiguousarray(Xa.T), L, c), Rw, Vw, lnP)
        else:
            Un = _neg_u(Xa, L, c)  # -U(x); -inf at x = 0
            for a in range(0, p, step):
                A = np.subtract(Vw[None, :, :], Un[a:a + step, None, :])  # U + V
                np.divide(Rw[None, :, :], A, out=A)  # r, inf where x = w = 1
                np.log1p(A, out=A)
                A.sum(axis=-1, out=lnP[a:a + step])
            np.negative(lnP, out=lnP)
    Y = _finish(lnP, L)
    np.clip(Y, 0.0, 1.0, out=Y)
    np.subtract(1.0, Y, out=Y)
    return Y


def _pair_and_param(t: object, s: object) -> tuple[TNormPair, float | None]:
    """Resolve a t-norm specification and validate its parameter."""
    pair = get_pair(t)  # type: ignore[arg-type]
    return pair, pair.check(s)


# ------------------------------------------------------------------------- MAX-T, MIN-S

def maxt(X: object, W: object, s: object = None, t: object = 'frank') -> np.ndarray:
    """MAX-T composition ``Y[k, j] = MAX_i T(X[k, i], W[i, j])``.

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m) or (m,).
    W : array_like
        Relation, shape (m, n).
    s : float, optional
        Parameter of the t-norm (for Frank, ``s in [0, inf]``; default 1, the product).
        For compatibility with ``maxt(X, W, 'frank', s=...)`` a pair name or
        :class:`~fuzzy_core.norms.TNormPair` given here is taken as ``t``.
    t : int or str or TNormPair
        The t-norm of Table 3.1 (default ``'frank'``).

    Returns
    -------
    numpy.ndarray
        Shape (p, n) or (n,).

    Raises
    ------
    ValueError
        As :func:`maxmin`, and for a parameter outside the family's range.

    Notes
    -----
    Thesis eqs. 2.18-2.19.

    Examples
    --------
    >>> maxt([0.5, 1.0], [[1.0], [0.4]], 1.0).tolist()
    [0.5]
    """
    if isinstance(s, (str, TNormPair)):
        s, t = None, s
    Xa, Wa, vec = _prepare(X, W)
    pair, p = _pair_and_param(t, s)
    if pair.number == 12:
        T = _FrankT(Wa, p)
        return _ret(_blocked(Xa, Wa, lambda Xb: T(Xb).max(axis=-1)), vec)
    if pair.number == 1:
        return _ret(maxmin(Xa, Wa), vec)

    def k(Xb: np.ndarray) -> np.ndarray:
        xb, wb = np.broadcast_arrays(Xb[:, :, None], Wa[None, :, :])
        return _t_exact(pair.t_kernel, xb, wb, p).max(axis=1)

    return _ret(_blocked(Xa, Wa, k), vec)


def mins(X: object, W: object, s: object = None, t: object = 'frank') -> np.ndarray:
    """MIN-S composition (dual of MAX-T): ``Y[k, j] = MIN_i S(X[k, i], W[i, j])``.

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m) or (m,).
    W : array_like
        Relation, shape (m, n).
    s : float, optional
        Parameter of the pair (Frank default 1).
    t : int or str or TNormPair
        The pair of Table 3.1 whose t-conorm is used (default ``'frank'``).

    Returns
    -------
    numpy.ndarray
        Shape (p, n) or (n,).

    Raises
    ------
    ValueError
        As :func:`maxt`.

    Notes
    -----
    Dual of eq. 2.19 (footnote 8 of chapter 2). For Frank,
    ``S_s(x, w) = 1 - T_s(1 - x, 1 - w)``.

    Examples
    --------
    >>> mins([0.5, 0.0], [[0.0], [0.4]], 0.0).tolist()
    [0.4]
    """
    if isinstance(s, (str, TNormPair)):
        s, t = None, s
    Xa, Wa, vec = _prepare(X, W)
    pair, p = _pair_and_param(t, s)
    if pair.number == 12:
        T = _FrankT(1.0 - Wa, p)
        return _ret(_blocked(Xa, Wa, lambda Xb: 1.0 - T(1.0 - Xb).max(axis=-1)), vec)

    def k(Xb: np.ndarray) -> np.ndarray:
        xb, wb = np.broadcast_arrays(Xb[:, :, None], Wa[None, :, :])
        return _s_exact(pair.s_kernel, xb, wb, p).min(axis=1)

    return _ret(_blocked(Xa, Wa, k), vec)


# ------------------------------------------------------------------------------------ S-T

def st(X: object, W: object, s_t: float, s_s: float | None = None) -> np.ndarray:
    """S-T composition with Frank norms: ``Y[k, j] = S_{s_s, i} T_{s_t}(X[k, i], W[i, j])``.

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m) or (m,).
    W : array_like
        Relation (weights), shape (m, n).
    s_t : float
        Synaptic (t-norm) parameter in ``[0, inf]``.
    s_s : float, optional
        Somatic (t-conorm) parameter in ``[0, inf]``; defaults to ``s_t`` (corresponding
        norms).

    Returns
    -------
    numpy.ndarray
        Shape (p, n) or (n,). ``s_t = s_s = 0`` gives MAX-MIN.

    Raises
    ------
    ValueError
        As :func:`maxmin`, and for parameters that are negative or NaN.

    Notes
    -----
    Thesis eqs. 2.23-2.24 / 2.39, evaluated as the fundamental fuzzy neuron of eqs.
    3.9-3.10: ``y = 1 - log_sS[1 + prod_i (sS**(1 - t_i) - 1) / (sS - 1)**(m - 1)]`` with
    ``t_i = log_sT[1 + (sT**x_i - 1)(sT**w_i - 1)/(sT - 1)]``. When ``s_T = s_S`` the
    factor ``(s**(1 - t_i) - 1)/(s - 1)`` is rational in ``(s**x_i - 1)(s**w_i - 1)``
    (eq. 3.6), so ``t_i`` is never formed: one ``log1p`` per (k, i, j) and one final
    log per output.

    Examples
    --------
    >>> y = st([0.8, 0.8], [[0.3, 0.8, 0.0], [0.0, 0.8, 0.3]], 1e6)
    >>> [round(v, 1) for v in y.tolist()]
    [0.1, 1.0, 0.1]
    """
    Xa, Wa, vec = _prepare(X, W)
    st_ = check_param(s_t, 's_t', 0.0, math.inf)
    ss_ = st_ if s_s is None else check_param(s_s, 's_s', 0.0, math.inf)
    if ss_ == st_ and 0.0 < st_ < math.inf and st_ != 1.0 \
            and abs(math.log(st_)) <= _SAME_S_MAX_LN:
        return _ret(_st_same(Xa, Wa, st_), vec)
    T = _FrankT(Wa, st_)
    return _ret(_blocked(Xa, Wa, lambda Xb: _st_block(Xb, T, ss_)), vec)


# ------------------------------------------------------------------- alpha compositions

def _min_over_examples(Xa: np.ndarray, Ya: np.ndarray,
                       op: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> np.ndarray:
    """``W[i, j] = MIN_k op(X[k, i], Y[k, j])`` accumulated over examples (memory O(mn))."""
    p, m = Xa.shape
    n = Ya.shape[1]
    W = np.ones((m, n))
    step = max(1, _BLOCK // max(1, m * n))
    for a in range(0, p, step):
        xb = Xa[a:a + step, :, None]
        yb = Ya[a:a + step, None, :]
        np.minimum(W, op(xb, yb).min(axis=0), out=W)
    return W


def alpha(X: object, Y: object) -> np.ndarray:
    """Alpha-composition: the greatest solution of the MAX-MIN system ``X o W = Y``.

    Parameters
    ----------
    X : array_like
        Example inputs, shape (p, m) (or (m,) for one example).
    Y : array_like
        Example outputs, shape (p, n) (or (n,)).

    Returns
    -------
    numpy.ndarray
        ``W = X^T o_alpha Y``, shape (m, n):
        ``W[i, j] = MIN_k (X[k, i] alpha Y[k, j])`` with ``a alpha b = 1 if a <= b else b``.

    Raises
    ------
    ValueError
        For invalid entries or a different number of examples.

    Notes
    -----
    Thesis eqs. 2.9-2.11 (Sanchez). If the system has a solution this is its greatest
    solution; otherwise it is the usual approximate one (sec. 6.3.1).

    Examples
    --------
    >>> alpha([[0.3, 0.7], [0.5, 0.1]], [0.4, 0.9]).tolist()
    [[1.0], [0.4]]
    """
    Xa, Ya = check_examples(X, Y)
    return _min_over_examples(Xa, Ya, lambda x, y: np.where(x <= y, 1.0, y))


def alpha_T(X: object, Y: object, s: float | None = None,  # noqa: N802
            t: object = 'frank') -> np.ndarray:
    """Alpha_T-composition: greatest solution of the MAX-T system ``X o_T W = Y``.

    Parameters
    ----------
    X : array_like
        Example inputs, shape (p, m).
    Y : array_like
        Example outputs, shape (p, n).
    s : float, optional
        T-norm parameter (Frank: ``[0, inf]``; default 1).
    t : int or str or TNormPair
        The t-norm (default ``'frank'``).

    Returns
    -------
    numpy.ndarray
        ``W[i, j] = MIN_k (X[k, i] alpha_T Y[k, j])``, shape (m, n).

    Raises
    ------
    ValueError
        For invalid entries, parameter or shapes.

    Notes
    -----
    Thesis eqs. 2.20-2.22 (Miyakoshi and Shimbo); the residuum is eq. 2.21, in closed form
    for Frank (:func:`fuzzy_core.norms.frank_residuum`).

    Examples
    --------
    >>> alpha_T([[0.8, 0.2]], [[0.4]], 1.0).tolist()
    [[0.5], [1.0]]
    """
    if isinstance(s, (str, TNormPair)):
        s, t = None, s
    Xa, Ya = check_examples(X, Y)
    pair, p = _pair_and_param(t, s)
    if pair.number in (1, 2, 3, 12):
        sv = {1: 0.0, 2: 1.0, 3: math.inf}.get(pair.number, p)

        def op(x: np.ndarray, y: np.ndarray) -> np.ndarray:
            xb, yb = np.broadcast_arrays(x, y)
            return _frank_residuum_kernel(xb, yb, sv)
    else:
        def op(x: np.ndarray, y: np.ndarray) -> np.ndarray:
            xb, yb = np.broadcast_arrays(x, y)
            return np.asarray(residuum(pair, xb, yb, p))
    return _min_over_examples(Xa, Ya, op)


def alpha_m(X: object, Y: object) -> np.ndarray:
    """Minimized alpha-composition (alpha_m) of sec. 6.3.2.

    Parameters
    ----------
    X : array_like
        Example inputs, shape (p, m).
    Y : array_like
        Example outputs, shape (p, n).

    Returns
    -------
    numpy.ndarray
        Shape (m, n): ``W[i, j] = MIN_k (X[k, i] alpha_m Y[k, j])`` where
        ``a alpha_m b = MAX_k Y[k, j]`` if ``a <= b`` else ``b``.

    Raises
    ------
    ValueError
        As :func:`alpha`.

    Notes
    -----
    Thesis eq. 6.4: the 1's of the alpha-composition are replaced by the largest output of
    the column, which equals ``MIN(alpha(X, Y), MAX_k Y[k, :])``. If the MAX-MIN system has
    a solution, alpha_m gives one (sec. 6.3.2), and the weights then respect eq. 6.5.

    Examples
    --------
    >>> alpha_m([[0.3, 0.7], [0.5, 0.1]], [0.4, 0.9]).tolist()
    [[0.9], [0.4]]
    """
    Xa, Ya = check_examples(X, Y)
    ymax = Ya.max(axis=0)
    return _min_over_examples(Xa, Ya, lambda x, y: np.where(x <= y, ymax[None, None, :], y))


def alpha_0(X: object, Y: object) -> np.ndarray:
    """Alpha_0-composition of sec. 6.3.2: the alpha solution with its 1's replaced by 0's.

    Parameters
    ----------
    X : array_like
        Example inputs, shape (p, m).
    Y : array_like
        Example outputs, shape (p, n).

    Returns
    -------
    numpy.ndarray
        Shape (m, n): ``alpha(X, Y)`` where it is below 1, 0 where it is 1 (the "don't
        care" weights: ``X[k, i] <= Y[k, j]`` for every example k).

    Raises
    ------
    ValueError
        As :func:`alpha`.

    Notes
    -----
    Sec. 6.3.2 (Fig. 6.15). Unlike alpha_m this is not a general resolution method: the
    system may have solutions while alpha_0 is not one.

    Examples
    --------
    >>> alpha_0([[0.3, 0.7], [0.5, 0.1]], [0.4, 0.9]).tolist()
    [[0.0], [0.4]]
    """
    W = alpha(X, Y)
    return np.where(W >= 1.0, 0.0, W)


def sigma(X: object, Y: object) -> np.ndarray:
    """Sigma-composition: union of the minimal solutions of the single equations.

    Parameters
    ----------
    X : array_like
        Example inputs, shape (p, m).
    Y : array_like
        Example outputs, shape (p, n).

    Returns
    -------
    numpy.ndarray
        ``W[i, j] = MAX_k (X[k, i] sigma Y[k, j])`` with ``a sigma b = 0 if a < b else b``,
        shape (m, n). For one example this is eq. 2.13.

    Raises
    ------
    ValueError
        As :func:`alpha`.

    Notes
    -----
    Thesis eq. 2.13; for a system, ``Sigma* = [MAX_k (Q_k sigma P_k)] MIN R_hat`` is the
    union of the elements of M* (sec. 2.2.1), i.e. ``MIN(sigma(X, Y), alpha(X, Y))``.

    Examples
    --------
    >>> sigma([[0.3, 0.7]], [[0.4]]).tolist()
    [[0.0], [0.4]]
    """
    Xa, Ya = check_examples(X, Y)
    p, m = Xa.shape
    n = Ya.shape[1]
    W = np.zeros((m, n))
    step = max(1, _BLOCK // max(1, m * n))
    for a in range(0, p, step):
        xb = Xa[a:a + step, :, None]
        yb = Ya[a:a + step, None, :]
        np.maximum(W, np.where(xb < yb, 0.0, yb).max(axis=0), out=W)
    return W
