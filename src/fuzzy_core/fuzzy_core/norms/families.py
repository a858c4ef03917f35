"""Triangular norms and conorms: the Frank (fundamental) family and Table 3.1 of the thesis.

The Frank family (thesis eqs. 3.6, 3.7) is computed in a log domain that stays accurate for
every parameter ``s`` in ``[0, inf]``:

* Write ``L = ln s`` and ``R_s(z) = (s**z - 1) / (s - 1)``, which lies in [0, 1] for every
  ``s`` and is increasing in ``z`` with ``R(0) = 0`` and ``R(1) = 1``. The n-ary t-norm
  (eq. 2.16 applied to eq. 3.6, the synaptic-somatic form of eq. 3.9) is
  ``T_s(z_1..z_n) = log_s(1 + (s - 1) * P)`` with ``P = prod_i R_s(z_i)``.
* ``r_i = ln R_s(z_i)`` is computed as ``log(expm1(z L) / expm1(L))`` when ``|L| <= 1``
  (no cancellation near ``s = 1``) and as ``ln|expm1(z L)| - ln|expm1(L)|`` otherwise, with
  ``ln|expm1(u)|`` evaluated by the branch that has no cancellation. ``ln P`` is the sum of
  the ``r_i``: no product can overflow or underflow, for hundreds of inputs.
* For ``s > 1``: ``T = logaddexp(0, ln(s - 1) + ln P) / L`` (never forms ``s**x``).
* For ``s < 1``: with ``w = (1 - s) P``, ``T = log1p(-w) / L`` when ``w <= 1/2``; otherwise
  ``1 - w = -expm1(ln P) + s P`` is a sum of two non-negative terms, so ``T = ln(...) / L``
  keeps full accuracy for ``s`` down to the smallest doubles.

Exact limits are used at ``s = 0`` (MIN/MAX), ``s = 1`` (product / probabilistic sum) and
``s = inf`` (Lukasiewicz), and the boundary laws hold exactly (``T(x, 1) = x``,
``T(x, 0) = 0``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math

import numpy as np

from .._validation import as_unit_array, check_axis, check_param

__all__ = [
    'frank_t',
    'frank_s',
    'frank_t_reduce',
    'frank_s_reduce',
    'frank_residuum',
    'frank_t_grad',
    'frank_s_grad',
    'frank_t_reduce_grad',
    'frank_s_reduce_grad',
    'complement',
    'TNormPair',
    'NORMS',
    'get_pair',
    'residuum',
]

_INF = math.inf
_LN2 = math.log(2.0)


# ---------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------

def _out(arr: np.ndarray, scalar: bool) -> np.ndarray | float:
    """Return a Python float for scalar input, the array otherwise."""
    return float(arr) if scalar else arr


def _check_s(s: object, name: str = 's') -> float:
    """Validate a Frank parameter (``0 <= s <= inf``)."""
    return check_param(s, name, 0.0, _INF)


def _lnabsexpm1(u: np.ndarray) -> np.ndarray:
    """``ln|exp(u) - 1|`` without cancellation or overflow (``-inf`` at ``u = 0``).

    ``u > 0``: ``log(expm1(u))`` (``u + log1p(-exp(-u))`` beyond 700); ``u < 0``:
    ``log(-expm1(u))`` on ``[-ln 2, 0)``, ``log1p(-exp(u))`` below. Each element is
    evaluated by its own branch only.
    """
    u = np.asarray(u, dtype=np.float64)
    out = np.empty_like(u)
    pos = u >= 0.0
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        if pos.all():
            groups = ((u <= 700.0, lambda v: np.log(np.expm1(v))),
                      (u > 700.0, lambda v: v + np.log1p(-np.exp(-v))))
        else:
            groups = ((pos & (u <= 700.0), lambda v: np.log(np.expm1(v))),
                      (u > 700.0, lambda v: v + np.log1p(-np.exp(-v))),
                      ((u < 0.0) & (u >= -_LN2), lambda v: np.log(-np.expm1(v))),
                      (u < -_LN2, lambda v: np.log1p(-np.exp(v))))
        for mask, f in groups:
            if mask.all():
                return f(u)
            if mask.any():
                out[mask] = f(u[mask])
    return out


def _lnabsexpm1_scalar(u: float) -> float:
    """Scalar ``ln|exp(u) - 1|`` (``u != 0``), same branches as :func:`_lnabsexpm1`."""
    if u > 0.0:
        return u + math.log1p(-math.exp(-u)) if u > 30.0 else math.log(math.expm1(u))
    return math.log1p(-math.exp(u)) if u < -_LN2 else math.log(-math.expm1(u))


def _log_ratio(z: np.ndarray, L: float) -> np.ndarray:
    """``r = ln R_s(z) = ln((s**z - 1) / (s - 1))`` for ``s = exp(L) != 1``; ``-inf`` at 0."""
    with np.errstate(divide='ignore', invalid='ignore'):
        if abs(L) <= 1.0:
            r = np.log(np.expm1(z * L) / math.expm1(L))
        else:
            r = _lnabsexpm1(z * L) - _lnabsexpm1_scalar(L)
    # exact boundary values and r <= 0 (R <= 1)
    r = np.where(z >= 1.0, 0.0, np.minimum(r, 0.0))
    return np.where(z <= 0.0, -np.inf, r)


def _finish(lnP: np.ndarray, L: float) -> np.ndarray:
    """``log_s(1 + (s - 1) exp(lnP))`` for ``s = exp(L)``, ``lnP <= 0`` (may be ``-inf``)."""
    s = math.exp(L)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore', under='ignore'):
        if L > 0.0:
            lnc = _lnabsexpm1_scalar(L)
            return np.logaddexp(0.0, lnc + lnP) / L
        lnc = _lnabsexpm1_scalar(L)  # ln(1 - s)
        w = np.exp(lnc + lnP)
        small = np.log1p(-np.minimum(w, 0.5))
        P = np.exp(lnP)
        big = np.log(-np.expm1(np.minimum(lnP, 0.0)) + s * P)
        return np.where(w <= 0.5, small, big) / L


def _frank_t_nary(z: np.ndarray, s: float) -> np.ndarray:
    """n-ary Frank t-norm over the last axis of ``z`` (validated), scalar ``s``."""
    n = z.shape[-1]
    if s == 0.0:
        return z.min(axis=-1)
    if math.isinf(s):
        return np.maximum(0.0, z.sum(axis=-1) - (n - 1))
    if s == 1.0:
        return np.prod(z, axis=-1)
    L = math.log(s)
    r = _log_ratio(z, L)
    lnP = r.sum(axis=-1)
    t = _finish(lnP, L)
    zmin = z.min(axis=-1)
    t = np.clip(t, 0.0, zmin)
    # exact identity: if all inputs but (at most) one are 1, T equals the smallest input
    n_not_one = np.count_nonzero(z < 1.0, axis=-1)
    return np.where(n_not_one <= 1, zmin, t)


def _frank_s_nary(z: np.ndarray, s: float) -> np.ndarray:
    """n-ary Frank t-conorm over the last axis: ``1 - T_s(1 - z)`` with exact limits."""
    n = z.shape[-1]
    if s == 0.0:
        return z.max(axis=-1)
    if math.isinf(s):
        return np.minimum(1.0, z.sum(axis=-1))
    v = 1.0 - _frank_t_nary(1.0 - z, s)
    zmax = z.max(axis=-1)
    v = np.clip(v, zmax, 1.0)
    # exact identity: if all inputs but (at most) one are 0, S equals the largest input
    n_not_zero = np.count_nonzero(z > 0.0, axis=-1)
    del n
    return np.where(n_not_zero <= 1, zmax, v)


def _validate_pair(x: object, y: object) -> tuple[np.ndarray, np.ndarray, bool]:
    """Validate and broadcast two membership arguments."""
    xa = as_unit_array(x, 'x')
    ya = as_unit_array(y, 'y')
    try:
        xb, yb = np.broadcast_arrays(xa, ya)
    except ValueError as exc:
        raise ValueError(f'x and y must be broadcastable, got shapes {xa.shape} and '
                         f'{ya.shape}') from exc
    return xb, yb, xb.ndim == 0


def _frank_t2(x: np.ndarray, y: np.ndarray, s: float) -> np.ndarray:
    """Binary Frank t-norm on validated, broadcast arrays (same maths as the n-ary path).

    ``|ln s| <= 300``: ``s>1`` or ``|ln s| <= 1``: ``log1p(expm1(xL) expm1(yL)/expm1(L))/L``;
    ``s < 1/e``: ``log(Rc(x) + R(x) (Rc(y) + s R(y))) / L`` (a sum of non-negative terms
    equal to ``s**T``). Beyond: the two-term log-sum-exp of ``s**T (s - 1)``.
    """
    if s == 0.0:
        return np.minimum(x, y)
    if math.isinf(s):
        return np.maximum(0.0, x + y - 1.0)
    if s == 1.0:
        return x * y
    L = math.log(s)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore', under='ignore'):
        if abs(L) <= 300.0:
            c = math.expm1(L)
            if L > 0.0 or abs(L) <= 1.0:
                t = np.log1p(np.expm1(x * L) * np.expm1(y * L) / c) / L
            else:
                k = -s / c
                Rx, Ry = np.expm1(x * L) / c, np.expm1(y * L) / c
                Rcx, Rcy = np.expm1((x - 1.0) * L) * k, np.expm1((y - 1.0) * L) * k
                t = np.log(Rcx + Rx * (Rcy + s * Ry)) / L
        else:
            num = np.logaddexp(x * L + _lnabsexpm1(y * L), y * L + _lnabsexpm1((1.0 - y) * L))
            t = (num - _lnabsexpm1_scalar(L)) / L
    t = np.clip(t, 0.0, np.minimum(x, y))
    t = np.where(y == 1.0, x, np.where(x == 1.0, y, t))
    return np.where((x == 0.0) | (y == 0.0), 0.0, t)


def _frank_s2(x: np.ndarray, y: np.ndarray, s: float) -> np.ndarray:
    """Binary Frank t-conorm ``1 - T(1 - x, 1 - y)`` with exact limits and boundaries."""
    if s == 0.0:
        return np.maximum(x, y)
    if math.isinf(s):
        return np.minimum(1.0, x + y)
    v = np.clip(1.0 - _frank_t2(1.0 - x, 1.0 - y, s), np.maximum(x, y), 1.0)
    v = np.where(y == 0.0, x, np.where(x == 0.0, y, v))
    return np.where((x == 1.0) | (y == 1.0), 1.0, v)


def _stack_pair(x: object, y: object) -> tuple[np.ndarray, bool]:
    """Validate and broadcast two membership arguments into shape (..., 2)."""
    xa = as_unit_array(x, 'x')
    ya = as_unit_array(y, 'y')
    try:
        xb, yb = np.broadcast_arrays(xa, ya)
    except ValueError as exc:
        raise ValueError(f'x and y must be broadcastable, got shapes {xa.shape} and '
                         f'{ya.shape}') from exc
    scalar = xb.ndim == 0
    return np.stack([xb, yb], axis=-1), scalar


def _move_axis_last(x: object, axis: object) -> tuple[np.ndarray, bool]:
    """Validate ``x`` for a reduction and move ``axis`` to the end."""
    xa = as_unit_array(x, 'x')
    ax = check_axis(axis, xa.ndim)
    if xa.shape[ax] == 0:
        raise ValueError(f'x must have at least one element along axis {ax}, got shape '
                         f'{xa.shape}')
    z = np.moveaxis(xa, ax, -1)
    return z, z.ndim == 1


# ---------------------------------------------------------------------------------------
# Frank family: values
# ---------------------------------------------------------------------------------------

def frank_t(x: object, y: object, s: float) -> np.ndarray | float:
    """Frank (fundamental) t-norm ``T_s(x, y)``.

    Parameters
    ----------
    x, y : array_like
        Membership degrees in [0, 1]; broadcastable shapes.
    s : float
        Parameter in ``[0, inf]``: 0 gives MIN, 1 the product, ``inf`` Lukasiewicz.

    Returns
    -------
    float or numpy.ndarray
        ``T_s(x, y)``, broadcast shape; a float for scalar inputs.

    Raises
    ------
    ValueError
        If an input is NaN or outside [0, 1], or ``s`` is negative or NaN.

    Notes
    -----
    Thesis eq. 3.6 (``T^12`` of Table 3.1):
    ``T_s(x, y) = log_s[1 + (s**x - 1)(s**y - 1)/(s - 1)]`` for ``0 < s < inf, s != 1``.
    Computed in the log domain described in the module notes.

    Examples
    --------
    >>> frank_t(0.5, 0.5, 1.0)
    0.25
    >>> frank_t(0.3, 0.8, 0.0)
    0.3
    >>> round(frank_t(0.6, 0.7, float('inf')), 12)
    0.3
    """
    xb, yb, scalar = _validate_pair(x, y)
    sv = _check_s(s)
    return _out(_frank_t2(xb, yb, sv), scalar)


def frank_s(x: object, y: object, s: float) -> np.ndarray | float:
    """Frank (fundamental) t-conorm ``S_s(x, y) = 1 - T_s(1 - x, 1 - y)``.

    Parameters
    ----------
    x, y : array_like
        Membership degrees in [0, 1]; broadcastable shapes.
    s : float
        Parameter in ``[0, inf]``: 0 gives MAX, 1 the probabilistic sum, ``inf`` the
        bounded sum ``MIN(1, x + y)``.

    Returns
    -------
    float or numpy.ndarray
        ``S_s(x, y)``.

    Raises
    ------
    ValueError
        If an input is NaN or outside [0, 1], or ``s`` is negative or NaN.

    Notes
    -----
    Thesis eq. 3.7 (``S^12`` of Table 3.1).

    Examples
    --------
    >>> frank_s(0.5, 0.5, 1.0)
    0.75
    >>> frank_s(0.3, 0.8, 0.0)
    0.8
    """
    xb, yb, scalar = _validate_pair(x, y)
    sv = _check_s(s)
    return _out(_frank_s2(xb, yb, sv), scalar)


def frank_t_reduce(x: object, s: float, axis: int = -1) -> np.ndarray | float:
    """n-ary Frank t-norm of the elements of ``x`` along ``axis``.

    Parameters
    ----------
    x : array_like
        Membership degrees in [0, 1], shape (..., n, ...).
    s : float
        Parameter in ``[0, inf]``.
    axis : int
        Axis of the n arguments.

    Returns
    -------
    float or numpy.ndarray
        Array with ``axis`` removed (a float for 1-D input).

    Raises
    ------
    ValueError
        If an element is NaN or outside [0, 1], the axis is out of range or empty, or
        ``s`` is invalid.

    Notes
    -----
    Recursive n-ary extension (eq. 2.16) of eq. 3.6; its closed form
    ``log_s[1 + prod_i (s**x_i - 1) / (s - 1)**(n - 1)]`` (the form of eq. 3.9) is summed
    as ``sum_i ln R_s(x_i)``, so it is stable for hundreds of inputs.

    Examples
    --------
    >>> round(frank_t_reduce([0.5, 0.5, 0.5], 1.0), 12)
    0.125
    """
    z, scalar = _move_axis_last(x, axis)
    sv = _check_s(s)
    return _out(_frank_t_nary(z, sv), scalar)


def frank_s_reduce(x: object, s: float, axis: int = -1) -> np.ndarray | float:
    """n-ary Frank t-conorm of the elements of ``x`` along ``axis``.

    Parameters
    ----------
    x : array_like
        Membership degrees in [0, 1], shape (..., n, ...).
    s : float
        Parameter in ``[0, inf]``.
    axis : int
        Axis of the n arguments.

    Returns
    -------
    float or numpy.ndarray
        Array with ``axis`` removed (a float for 1-D input).

    Raises
    ------
    ValueError
        As :func:`frank_t_reduce`.

    Notes
    -----
    Eq. 2.17 applied to eq. 3.7; with the synaptic values ``t_i`` as inputs this is the
    somatic part of the fundamental fuzzy neuron, eq. 3.9.

    Examples
    --------
    >>> round(frank_s_reduce([0.5, 0.5, 0.5], 1.0), 12)
    0.875
    """
    z, scalar = _move_axis_last(x, axis)
    sv = _check_s(s)
    return _out(_frank_s_nary(z, sv), scalar)


def complement(x: object) -> np.ndarray | float:
    """Return the standard fuzzy complement ``1 - x``.

    Parameters
    ----------
    x : array_like
        Membership degrees in [0, 1].

    Returns
    -------
    float or numpy.ndarray
        ``1 - x``.

    Raises
    ------
    ValueError
        If an element is NaN or outside [0, 1].

    Notes
    -----
    Thesis eq. 2.30.

    Examples
    --------
    >>> complement(0.25)
    0.75
    """
    xa = as_unit_array(x, 'x')
    return _out(1.0 - xa, xa.ndim == 0)


# ---------------------------------------------------------------------------------------
# Frank residuum (T-relative pseudocomplement)
# ---------------------------------------------------------------------------------------

def _frank_residuum_kernel(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    """``sup{c : T_s(a, c) <= b}`` for validated, broadcast arrays."""
    le = a <= b
    if s == 0.0:
        return np.where(le, 1.0, b)
    if math.isinf(s):
        return np.minimum(1.0, 1.0 - a + b)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        if s == 1.0:
            return np.where(le, 1.0, b / np.where(le, 1.0, a))
        L = math.log(s)
        if abs(L) <= 1.0:
            # c = log_s(1 + (s - 1) R(b) / R(a)), ratios without cancellation near s = 1
            ratio = np.expm1(b * L) / np.expm1(a * L)
            c = np.log1p(ratio * math.expm1(L)) / L
        else:
            # (s**a - 1) + (s**b - 1)(s - 1) = s**b (s**(a-b) - 1) + s (s**b - 1):
            # two terms of the sign of L, so a log-sum-exp keeps full accuracy.
            num = np.logaddexp(b * L + _lnabsexpm1((a - b) * L), L + _lnabsexpm1(b * L))
            c = (num - _lnabsexpm1(a * L)) / L
    c = np.where(b <= 0.0, 0.0, c)
    return np.where(le, 1.0, np.clip(c, 0.0, 1.0))


def frank_residuum(a: object, b: object, s: float) -> np.ndarray | float:
    """Residuum (T-relative pseudocomplement) of the Frank t-norm, ``a alpha_T b``.

    Parameters
    ----------
    a, b : array_like
        Membership degrees in [0, 1]; broadcastable shapes.
    s : float
        Frank parameter in ``[0, inf]``.

    Returns
    -------
    float or numpy.ndarray
        ``sup{c in [0, 1] : T_s(a, c) <= b}``.

    Raises
    ------
    ValueError
        If an input is NaN or outside [0, 1], or ``s`` is invalid.

    Notes
    -----
    Thesis eq. 2.21. It is 1 when ``a <= b``; otherwise, solving ``T_s(a, c) = b`` for c,
    ``c = log_s[1 + (s**b - 1)(s - 1)/(s**a - 1)]`` (``0 < s < inf``, ``s != 1``), which
    tends to the Goedel (``s = 0``: ``b``), Goguen (``s = 1``: ``b/a``) and Lukasiewicz
    (``s = inf``: ``MIN(1, 1 - a + b)``) residua.

    Examples
    --------
    >>> frank_residuum(0.8, 0.4, 1.0)
    0.5
    >>> frank_residuum(0.3, 0.4, 10.0)
    1.0
    """
    aa = as_unit_array(a, 'a')
    ba = as_unit_array(b, 'b')
    sv = _check_s(s)
    try:
        ab, bb = np.broadcast_arrays(aa, ba)
    except ValueError as exc:
        raise ValueError(f'a and b must be broadcastable, got shapes {aa.shape} and '
                         f'{ba.shape}') from exc
    return _out(_frank_residuum_kernel(ab, bb, sv), ab.ndim == 0)


# ---------------------------------------------------------------------------------------
# Frank family: gradients (for the learning equations 3.11 - 3.22)
# ---------------------------------------------------------------------------------------

_D_SERIES = (1.0 / 12.0, -1.0 / 720.0, 1.0 / 30240.0, -1.0 / 1209600.0)


def _dlogE(u: np.ndarray) -> np.ndarray:
    """``D(u) = d/du ln(expm1(u)/u) = 1 + 1/expm1(u) - 1/u`` (``D(0) = 1/2``)."""
    u = np.asarray(u, dtype=np.float64)
    u2 = u * u
    series = 0.5 + u * (_D_SERIES[0] + u2 * (_D_SERIES[1] + u2 * (_D_SERIES[2]
                                                                 + u2 * _D_SERIES[3])))
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        uu = np.where(np.abs(u) < 0.1, 1.0, u)
        direct = 1.0 + 1.0 / np.expm1(uu) - 1.0 / uu
    return np.where(np.abs(u) < 0.1, series, direct)


def _lam(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Lambda(v) = log1p(v)/v`` and its derivative, accurate near ``v = 0``."""
    v = np.asarray(v, dtype=np.float64)
    small = np.abs(v) < 0.05
    vs = np.where(small, v, 0.0)
    # Lambda = sum_k (-v)^k/(k+1); Lambda' = sum_{k>=1} k (-1)^k v^(k-1)/(k+1) (Horner)
    lam_series = np.zeros_like(vs)
    dlam_series = np.zeros_like(vs)
    for k in range(13, -1, -1):
        lam_series = lam_series * (-vs) + 1.0 / (k + 1.0)
        if k >= 1:
            dlam_series = dlam_series * vs + k * (-1.0) ** k / (k + 1.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        vv = np.where(small, 1.0, v)
        lam_direct = np.log1p(vv) / vv
        dlam_direct = (1.0 / (1.0 + vv) - lam_direct) / vv
    return (np.where(small, lam_series, lam_direct), np.where(small, dlam_series, dlam_direct))


def _phi(u: np.ndarray) -> np.ndarray:
    """``phi(u) = u / expm1(u)`` with ``phi(0) = 1`` (``u >= 0``)."""
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        uu = np.where(u == 0.0, 1.0, u)
        return np.where(u == 0.0, 1.0, uu / np.expm1(uu))


def _frank_t_nary_grad(z: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value, ``dT/dz_i`` (shape of z) and ``dT/ds`` of the n-ary Frank t-norm, 0 < s < inf."""
    n = z.shape[-1]
    t = _frank_t_nary(z, s)
    if s == 1.0:
        L = 0.0
        with np.errstate(divide='ignore'):
            r = np.log(z)
    else:
        L = math.log(s)
        r = _log_ratio(z, L)
    # sum of r over g != i, robust to -inf entries (zeros of z)
    fin = np.isfinite(r)
    r0 = np.where(fin, r, 0.0)
    tot = r0.sum(axis=-1, keepdims=True)
    nzero = np.count_nonzero(~fin, axis=-1)[..., None]
    excl = np.where(fin, np.where(nzero == 0, tot - r0, -np.inf),
                    np.where(nzero == 1, tot, -np.inf))
    with np.errstate(over='ignore', under='ignore', invalid='ignore'):
        dz = np.exp((z - t[..., None]) * L + excl)
    # ds: dT/dL then / s
    if abs(L) <= 1.0:
        # T = G * Lambda(L G), G = prod_i z_i E(z_i L) / E(L)^(n-1), E(u) = expm1(u)/u
        lnP = np.where(fin, r, -np.inf).sum(axis=-1)
        EL = 1.0 if L == 0.0 else math.expm1(L) / L
        G = EL * np.exp(lnP)
        v = L * G
        lam, dlam = _lam(v)
        dG = G * ((z * _dlogE(z * L)).sum(axis=-1) - (n - 1) * float(_dlogE(np.float64(L))))
        dT_dL = dG * lam + G * dlam * (G + L * dG)
    else:
        with np.errstate(over='ignore', invalid='ignore'):
            factor = -np.expm1(-t * L)  # (q - 1)/q with q = s**T
            if L > 0.0:
                B = z.sum(axis=-1) - (n - 1) + (_phi(z * L).sum(axis=-1)
                                                - (n - 1) * float(_phi(np.float64(L)))) / L
            else:
                aL = -L
                B = (_phi(z * aL).sum(axis=-1) - (n - 1) * float(_phi(np.float64(aL)))) / L
            dT_dL = (factor * B - t) / L
    # exact zeros where T does not depend on s: a zero input, or all inputs but one are 1
    n_not_one = np.count_nonzero(z < 1.0, axis=-1)
    const = (nzero[..., 0] > 0) | (n_not_one <= 1)
    # T_s is non-increasing in s (eq. 3.26): remove the sign of rounding noise
    dT_dL = np.where(const, 0.0, np.minimum(dT_dL, 0.0))
    ds = dT_dL / s
    return t, dz, ds


def _frank_t2_grad(x: np.ndarray, y: np.ndarray,
                   s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``dT/dx``, ``dT/dy``, ``dT/ds`` of the binary Frank t-norm, ``0 < s < inf``.

    Same formulas as :func:`_frank_t_nary_grad` for n = 2, without the stacking.
    """
    t = _frank_t2(x, y, s)
    if s == 1.0:
        dx, dy = y.copy(), x.copy()
        dT_dL = 0.5 * x * y * (x + y - 1.0 - x * y)
        return dx, dy, np.where((x == 0) | (y == 0) | (x == 1) | (y == 1), 0.0, dT_dL)
    L = math.log(s)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore', under='ignore'):
        ry = _log_ratio(y, L)
        rx = _log_ratio(x, L)
        dx = np.exp((x - t) * L + ry)
        dy = np.exp((y - t) * L + rx)
        if abs(L) <= 1.0:
            G = math.expm1(L) / L * np.exp(rx + ry)
            v = L * G
            lam, dlam = _lam(v)
            dG = G * (x * _dlogE(x * L) + y * _dlogE(y * L) - float(_dlogE(np.float64(L))))
            dT_dL = dG * lam + G * dlam * (G + L * dG)
        else:
            factor = -np.expm1(-t * L)
            if L > 0.0:
                B = x + y - 1.0 + (_phi(x * L) + _phi(y * L) - float(_phi(np.float64(L)))) / L
            else:
                aL = -L
                B = (_phi(x * aL) + _phi(y * aL) - float(_phi(np.float64(aL)))) / L
            dT_dL = (factor * B - t) / L
    const = (x == 0.0) | (y == 0.0) | (x == 1.0) | (y == 1.0)
    dx = np.where(y == 0.0, 0.0, dx)
    dy = np.where(x == 0.0, 0.0, dy)
    dT_dL = np.where(const, 0.0, np.minimum(dT_dL, 0.0))
    return dx, dy, dT_dL / s


def _check_s_grad(s: object) -> float:
    """Validate a Frank parameter for derivatives (``0 < s < inf``)."""
    return check_param(s, 's', 0.0, _INF, low_open=True, high_open=True)


def frank_t_grad(x: object, y: object, s: float) -> tuple:
    """Partial derivatives of the Frank t-norm: ``(dT/dx, dT/dy, dT/ds)``.

    Parameters
    ----------
    x, y : array_like
        Membership degrees in [0, 1]; broadcastable shapes.
    s : float
        Parameter in the open interval ``(0, inf)`` (the fundamental fuzzy neuron range).

    Returns
    -------
    tuple of (float or numpy.ndarray)
        ``dT/dx``, ``dT/dy``, ``dT/ds``, each of the broadcast shape.

    Raises
    ------
    ValueError
        If an input is NaN or outside [0, 1], or ``s`` is not in ``(0, inf)``.

    Notes
    -----
    Thesis eqs. 3.20-3.21: ``dT/dx = s**x (s**y - 1) / ((s - 1) + (s**x - 1)(s**y - 1))``,
    evaluated as ``exp((x - T) ln s) R_s(y)``. ``dT/ds`` is obtained by implicit
    differentiation of ``s**T = 1 + (s - 1) R_s(x) R_s(y)`` with Bernoulli-type series
    near ``s = 1``. Accuracy: ``dT/dx``, ``dT/dy`` to a few ulps; ``s dT/ds`` (the
    derivative in ``ln s``) to about ``1e-16`` absolute, so ``dT/ds`` is relatively
    accurate wherever ``|s dT/ds| >> 1e-14`` (for moderate inputs, about
    ``1e-20 < s < 1e9``) and only absolutely accurate beyond (e.g. where ``T_s`` has
    practically reached its MIN or Lukasiewicz limit).

    Examples
    --------
    >>> dx, dy, ds = frank_t_grad(0.5, 0.4, 1.0)
    >>> round(dx, 12), round(dy, 12)
    (0.4, 0.5)
    """
    xb, yb, scalar = _validate_pair(x, y)
    sv = _check_s_grad(s)
    dx, dy, ds = _frank_t2_grad(xb, yb, sv)
    return (_out(dx, scalar), _out(dy, scalar), _out(ds, scalar))


def frank_s_grad(x: object, y: object, s: float) -> tuple:
    """Partial derivatives of the Frank t-conorm: ``(dS/dx, dS/dy, dS/ds)``.

    Parameters
    ----------
    x, y : array_like
        Membership degrees in [0, 1]; broadcastable shapes.
    s : float
        Parameter in ``(0, inf)``.

    Returns
    -------
    tuple of (float or numpy.ndarray)
        ``dS/dx``, ``dS/dy``, ``dS/ds``.

    Raises
    ------
    ValueError
        As :func:`frank_t_grad`.

    Notes
    -----
    From ``S(x, y) = 1 - T(1 - x, 1 - y)`` (eq. 3.7); the somatic derivative of eq. 3.19
    for two inputs.

    Examples
    --------
    >>> dx, dy, ds = frank_s_grad(0.5, 0.4, 1.0)
    >>> round(dx, 12), round(dy, 12)
    (0.6, 0.5)
    """
    xb, yb, scalar = _validate_pair(x, y)
    sv = _check_s_grad(s)
    dx, dy, ds = _frank_t2_grad(1.0 - xb, 1.0 - yb, sv)
    return (_out(dx, scalar), _out(dy, scalar), _out(-ds, scalar))


def frank_t_reduce_grad(x: object, s: float, axis: int = -1) -> tuple:
    """Gradient of the n-ary Frank t-norm: ``(dT/dx_i, dT/ds)``.

    Parameters
    ----------
    x : array_like
        Membership degrees in [0, 1], shape (..., n, ...).
    s : float
        Parameter in ``(0, inf)``.
    axis : int
        Axis of the n arguments.

    Returns
    -------
    dx : numpy.ndarray
        Same shape as ``x``.
    ds : float or numpy.ndarray
        Shape of ``x`` with ``axis`` removed.

    Raises
    ------
    ValueError
        As :func:`frank_t_reduce`, and for ``s`` outside ``(0, inf)``.

    Notes
    -----
    Derivative of eqs. 2.16 / 3.6 in closed form:
    ``dT/dx_i = s**(x_i - T) prod_{g != i} R_s(x_g)``.

    Examples
    --------
    >>> dx, ds = frank_t_reduce_grad([0.5, 0.5], 1.0)
    >>> dx.round(12).tolist()
    [0.5, 0.5]
    """
    xa = as_unit_array(x, 'x')
    ax = check_axis(axis, xa.ndim)
    z, scalar = _move_axis_last(xa, ax)
    sv = _check_s_grad(s)
    _, dz, ds = _frank_t_nary_grad(z, sv)
    return np.moveaxis(dz, -1, ax), _out(ds, scalar)


def frank_s_reduce_grad(x: object, s: float, axis: int = -1) -> tuple:
    """Gradient of the n-ary Frank t-conorm: ``(dS/dx_i, dS/ds)``.

    Parameters
    ----------
    x : array_like
        Membership degrees in [0, 1], shape (..., n, ...), e.g. the synaptic values
        ``t_i`` of a neuron.
    s : float
        Somatic parameter in ``(0, inf)``.
    axis : int
        Axis of the n arguments.

    Returns
    -------
    dx : numpy.ndarray
        ``dS/dx_i``, same shape as ``x``.
    ds : float or numpy.ndarray
        ``dS/ds``, shape of ``x`` without ``axis``.

    Raises
    ------
    ValueError
        As :func:`frank_s_reduce`, and for ``s`` outside ``(0, inf)``.

    Notes
    -----
    Thesis eq. 3.19: ``dy/dt_i = s**(1 - t_i) prod_{g != i}(s**(1 - t_g) - 1) /
    ((s - 1)**(m - 1) + prod_g (s**(1 - t_g) - 1))``, evaluated in log form.

    Examples
    --------
    >>> dx, ds = frank_s_reduce_grad([0.5, 0.5], 1.0)
    >>> dx.round(12).tolist()
    [0.5, 0.5]
    """
    xa = as_unit_array(x, 'x')
    ax = check_axis(axis, xa.ndim)
    z, scalar = _move_axis_last(xa, ax)
    sv = _check_s_grad(s)
    _, dz, ds = _frank_t_nary_grad(1.0 - z, sv)
    return np.moveaxis(dz, -1, ax), _out(-ds, scalar)


# ---------------------------------------------------------------------------------------
# Table 3.1: twelve pairs
# ---------------------------------------------------------------------------------------

def _safe_div(num: np.ndarray, den: np.ndarray, fill: float) -> np.ndarray:
    """``num / den`` with ``fill`` where ``den == 0``."""
    with np.errstate(divide='ignore', invalid='ignore'):
        out = num / np.where(den == 0.0, 1.0, den)
    return np.where(den == 0.0, fill, out)


def _t1(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return np.minimum(x, y)


def _s1(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return np.maximum(x, y)


def _t2(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return x * y


def _s2(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return x + y - x * y


def _t3(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return np.maximum(x + y - 1.0, 0.0)


def _s3(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return np.minimum(x + y, 1.0)


def _t4(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return _safe_div(x * y, x + y - x * y, 0.0)


def _s4(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    # (x + y - 2xy) / (1 - xy) of Table 3.1, written as 1 - T4(1 - x, 1 - y) (no cancellation)
    return 1.0 - _t4(1.0 - x, 1.0 - y, p)


def _t5(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return np.where(y == 1.0, x, np.where(x == 1.0, y, 0.0))


def _s5(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    return np.where(y == 0.0, x, np.where(x == 0.0, y, 1.0))


def _t6(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    return _safe_div(lam * x * y, 1.0 - (1.0 - lam) * (x + y - x * y), 0.0)


def _s6(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    # (lam (x + y) + xy (1 - 2 lam)) / (lam + xy (1 - lam)) of Table 3.1, written as its
    # equal 1 - T6(1 - x, 1 - y), which has no cancellation near x = y = 1
    return 1.0 - _t6(1.0 - x, 1.0 - y, lam)


def _t7(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    with np.errstate(over='ignore'):
        return np.maximum(1.0 - ((1.0 - x) ** p + (1.0 - y) ** p) ** (1.0 / p), 0.0)


def _s7(x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    with np.errstate(over='ignore'):
        return np.minimum((x ** p + y ** p) ** (1.0 / p), 1.0)


def _dombi(x: np.ndarray, y: np.ndarray, lam: float) -> np.ndarray:
    """``1 / (1 + ((1/x - 1)**lam + (1/y - 1)**lam)**(1/lam))`` in log form (x, y in (0, 1))."""
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        la = np.log1p(-x) - np.log(x)
        lb = np.log1p(-y) - np.log(y)
        u = np.logaddexp(lam * la, lam * lb) / lam
        return 0.5 * (1.0 - np.tanh(0.5 * u))  # = 1 / (1 + exp(u)), overflow-free


def _t8(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    xi = np.clip(x, 1e-300, 1.0 - 1e-16)
    yi = np.clip(y, 1e-300, 1.0 - 1e-16)
    out = _dombi(xi, yi, lam)
    out = np.where((x == 1.0), y, np.where(y == 1.0, x, out))
    return np.where((x == 0.0) | (y == 0.0), 0.0, out)


def _s8(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    xi = np.clip(x, 1e-300, 1.0 - 1e-16)
    yi = np.clip(y, 1e-300, 1.0 - 1e-16)
    out = _dombi(xi, yi, -lam)
    out = np.where(x == 0.0, y, np.where(y == 0.0, x, out))
    return np.where((x == 1.0) | (y == 1.0), 1.0, out)


def _t9(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    return _safe_div(x * y, np.maximum(np.maximum(x, y), lam), 0.0)


def _s9(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    u, v = 1.0 - x, 1.0 - y
    return 1.0 - _safe_div(u * v, np.maximum(np.maximum(u, v), lam), 0.0)


def _t10(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    return np.maximum((x + y - 1.0 + lam * x * y) / (1.0 + lam), 0.0)


def _s10(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    return np.minimum(x + y + lam * x * y, 1.0)


def _t11(x: np.ndarray, y: np.ndarray, lam: float | None) -> np.ndarray:
    return np.maximum((1.0 + lam) * (x + y - 1.0) - lam * x * y, 0.0)


def _t12(x: np.ndarray, y: np.ndarray, s: float | None) -> np.ndarray:
    return _frank_t2(*np.broadcast_arrays(x, y), s)


def _s12(x: np.ndarray, y: np.ndarray, s: float | None) -> np.ndarray:
    return _frank_s2(*np.broadcast_arrays(x, y), s)


Kernel = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


def _t_exact(kernel: Kernel, x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    """Evaluate a t-norm kernel and impose the boundary laws exactly (1 identity, 0 null)."""
    v = np.clip(kernel(x, y, p), 0.0, 1.0)
    v = np.where(y == 1.0, x, np.where(x == 1.0, y, v))
    return np.where((x == 0.0) | (y == 0.0), 0.0, v)


def _s_exact(kernel: Kernel, x: np.ndarray, y: np.ndarray, p: float | None) -> np.ndarray:
    """Evaluate a t-conorm kernel and impose the boundary laws exactly (0 identity, 1 null)."""
    v = np.clip(kernel(x, y, p), 0.0, 1.0)
    v = np.where(y == 0.0, x, np.where(x == 0.0, y, v))
    return np.where((x == 1.0) | (y == 1.0), 1.0, v)


@dataclass(frozen=True)
class TNormPair:
    """A t-norm / t-conorm pair of Table 3.1, with its parameter and admissible range.

    Parameters
    ----------
    number : int
        Index 1..12 in Table 3.1 (``T^number``, ``S^number``).
    name : str
        Short name (e.g. ``'frank'``).
    param_name : str or None
        Parameter symbol (``'lambda'``, ``'p'``, ``'s'``) or None for fixed pairs.
    low, high : float
        Admissible parameter interval.
    low_open, high_open : bool
        Whether the interval bounds are excluded.
    default : float or None
        Parameter used when none is given.
    demorgan : str
        ``'always'`` if ``S(x, y) = 1 - T(1 - x, 1 - y)`` for every parameter,
        ``'never'`` or a description of where it holds.
    t_kernel, s_kernel : callable
        Private vectorised kernels ``f(x, y, param)`` on validated arrays.

    Examples
    --------
    >>> pair = get_pair('product')
    >>> pair.t(0.5, 0.4)
    0.2
    """

    number: int
    name: str
    param_name: str | None
    low: float
    high: float
    low_open: bool
    high_open: bool
    default: float | None
    demorgan: str
    t_kernel: Kernel
    s_kernel: Kernel

    def check(self, param: object = None) -> float | None:
        """Validate (or default) the parameter.

        Parameters
        ----------
        param : float or None
            Parameter value; None uses :attr:`default`.

        Returns
        -------
        float or None
            The parameter (None for fixed pairs).

        Raises
        ------
        ValueError
            If the parameter is outside the admissible range.

        Examples
        --------
        >>> get_pair(12).check(None)
        1.0
        """
        if self.param_name is None:
            if param is not None:
                raise ValueError(f'pair {self.number} ({self.name}) takes no parameter, '
                                 f'got {param!r}')
            return None
        if param is None:
            return self.default
        return check_param(param, self.param_name, self.low, self.high,
                           self.low_open, self.high_open)

    def t(self, x: object, y: object, param: object = None) -> np.ndarray | float:
        """T-norm ``T^k(x, y)`` of Table 3.1.

        Parameters
        ----------
        x, y : array_like
            Membership degrees in [0, 1]; broadcastable.
        param : float, optional
            Family parameter (``lambda``, ``p`` or ``s``).

        Returns
        -------
        float or numpy.ndarray
            ``T(x, y)``.

        Examples
        --------
        >>> get_pair(1).t(0.2, 0.7)
        0.2
        """
        z, scalar = _stack_pair(x, y)
        p = self.check(param)
        return _out(_t_exact(self.t_kernel, z[..., 0], z[..., 1], p), scalar)

    def s(self, x: object, y: object, param: object = None) -> np.ndarray | float:
        """T-conorm ``S^k(x, y)`` of Table 3.1.

        Parameters
        ----------
        x, y : array_like
            Membership degrees in [0, 1]; broadcastable.
        param : float, optional
            Family parameter.

        Returns
        -------
        float or numpy.ndarray
            ``S(x, y)``.

        Examples
        --------
        >>> get_pair(1).s(0.2, 0.7)
        0.7
        """
        z, scalar = _stack_pair(x, y)
        p = self.check(param)
        return _out(_s_exact(self.s_kernel, z[..., 0], z[..., 1], p), scalar)

    def t_reduce(self, x: object, param: object = None, axis: int = -1) -> np.ndarray | float:
        """n-ary t-norm along ``axis`` (eq. 2.16).

        Parameters
        ----------
        x : array_like
            Membership degrees, shape (..., n, ...).
        param : float, optional
            Family parameter.
        axis : int
            Axis of the arguments.

        Returns
        -------
        float or numpy.ndarray
            Reduced array.

        Examples
        --------
        >>> get_pair(2).t_reduce([0.5, 0.5, 0.5])
        0.125
        """
        z, scalar = _move_axis_last(x, axis)
        p = self.check(param)
        if self.number == 12:
            return _out(_frank_t_nary(z, p), scalar)
        return _out(self._fold(_t_exact, self.t_kernel, z, p), scalar)

    def s_reduce(self, x: object, param: object = None, axis: int = -1) -> np.ndarray | float:
        """n-ary t-conorm along ``axis`` (eq. 2.17).

        Parameters
        ----------
        x : array_like
            Membership degrees, shape (..., n, ...).
        param : float, optional
            Family parameter.
        axis : int
            Axis of the arguments.

        Returns
        -------
        float or numpy.ndarray
            Reduced array.

        Examples
        --------
        >>> get_pair(1).s_reduce([0.1, 0.9, 0.3])
        0.9
        """
        z, scalar = _move_axis_last(x, axis)
        p = self.check(param)
        if self.number == 12:
            return _out(_frank_s_nary(z, p), scalar)
        return _out(self._fold(_s_exact, self.s_kernel, z, p), scalar)

    @staticmethod
    def _fold(exact: Callable, kernel: Kernel, z: np.ndarray, p: float | None) -> np.ndarray:
        """Recursive n-ary extension ``F(x_{m+1}, F(x_1..x_m))`` over the last axis."""
        acc = z[..., 0]
        for i in range(1, z.shape[-1]):
            acc = exact(kernel, z[..., i], acc, p)
        return acc


_PAIRS = (
    TNormPair(1, 'min', None, 0.0, 0.0, False, False, None, 'always', _t1, _s1),
    TNormPair(2, 'product', None, 0.0, 0.0, False, False, None, 'always', _t2, _s2),
    TNormPair(3, 'lukasiewicz', None, 0.0, 0.0, False, False, None, 'always', _t3, _s3),
    TNormPair(4, 'hamacher_product', None, 0.0, 0.0, False, False, None, 'always', _t4, _s4),
    TNormPair(5, 'drastic', None, 0.0, 0.0, False, False, None, 'always', _t5, _s5),
    TNormPair(6, 'hamacher', 'lambda', 0.0, _INF, True, True, 1.0, 'always', _t6, _s6),
    TNormPair(7, 'yager', 'p', 0.0, _INF, True, True, 1.0, 'always', _t7, _s7),
    TNormPair(8, 'dombi', 'lambda', 0.0, _INF, True, True, 1.0, 'always', _t8, _s8),
    TNormPair(9, 'dubois_prade', 'lambda', 0.0, 1.0, False, False, 0.5, 'always', _t9, _s9),
    TNormPair(10, 'weber', 'lambda', -1.0, _INF, True, True, 0.0, 'only at lambda = 0',
              _t10, _s10),
    TNormPair(11, 'sugeno', 'lambda', -1.0, _INF, False, True, 0.0, 'always', _t11, _s10),
    TNormPair(12, 'frank', 's', 0.0, _INF, False, False, 1.0, 'always', _t12, _s12),
)

#: Registry of the twelve pairs of Table 3.1, by number and by name.
NORMS: dict[int | str, TNormPair] = {}
for _p in _PAIRS:
    NORMS[_p.number] = _p
    NORMS[_p.name] = _p


def get_pair(key: int | str | TNormPair) -> TNormPair:
    """Look up a pair of Table 3.1 by number (1..12) or name.

    Parameters
    ----------
    key : int or str or TNormPair
        ``1..12`` or one of the names ``min, product, lukasiewicz, hamacher_product,
        drastic, hamacher, yager, dombi, dubois_prade, weber, sugeno, frank``.

    Returns
    -------
    TNormPair
        The pair.

    Raises
    ------
    ValueError
        If the key is unknown.

    Examples
    --------
    >>> get_pair(12).name
    'frank'
    """
    if isinstance(key, TNormPair):
        return key
    if isinstance(key, str):
        k: int | str = key.lower()
    elif isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        k = int(key)
    else:
        raise TypeError(f'pair key must be an int 1..12 or a name, got {type(key).__name__}')
    if k not in NORMS:
        names = ', '.join(p.name for p in _PAIRS)
        raise ValueError(f'unknown t-norm pair {key!r}; accepted: 1..12 or {names}')
    return NORMS[k]


def _numeric_residuum(pair: TNormPair, a: np.ndarray, b: np.ndarray, p: float | None,
                      iters: int = 60) -> np.ndarray:
    """``sup{c : T(a, c) <= b}`` by vectorised bisection (T is non-decreasing in c)."""
    lo = np.zeros_like(a)
    hi = np.ones_like(a)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        ok = _t_exact(pair.t_kernel, a, mid, p) <= b
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    at_one = a <= b
    return np.where(at_one, 1.0, lo)


def residuum(pair_or_name: int | str | TNormPair, a: object, b: object,
             param: object = None) -> np.ndarray | float:
    """Residuum ``a alpha_T b = sup{c in [0, 1] : T(a, c) <= b}`` for a Table 3.1 t-norm.

    Parameters
    ----------
    pair_or_name : int or str or TNormPair
        The t-norm (see :func:`get_pair`).
    a, b : array_like
        Membership degrees in [0, 1]; broadcastable.
    param : float, optional
        Family parameter.

    Returns
    -------
    float or numpy.ndarray
        The residuum.

    Raises
    ------
    ValueError
        For invalid inputs, parameter or pair.

    Notes
    -----
    Thesis eq. 2.21. Closed forms: MIN (Goedel, eq. 2.9: 1 if ``a <= b`` else ``b``),
    product (Goguen: ``MIN(1, b/a)``), Lukasiewicz (``MIN(1, 1 - a + b)``) and Frank
    (:func:`frank_residuum`); other pairs use a 60-step bisection on ``c`` (to about
    ``1e-18``), valid because every t-norm is non-decreasing in ``c``.

    Examples
    --------
    >>> residuum('min', 0.7, 0.4)
    0.4
    >>> round(residuum(3, 0.7, 0.4), 12)
    0.7
    """
    pair = get_pair(pair_or_name)
    aa = as_unit_array(a, 'a')
    ba = as_unit_array(b, 'b')
    try:
        ab, bb = np.broadcast_arrays(aa, ba)
    except ValueError as exc:
        raise ValueError(f'a and b must be broadcastable, got shapes {aa.shape} and '
                         f'{ba.shape}') from exc
    p = pair.check(param)
    scalar = ab.ndim == 0
    if pair.number == 1:
        out = _frank_residuum_kernel(ab, bb, 0.0)
    elif pair.number == 2:
        out = _frank_residuum_kernel(ab, bb, 1.0)
    elif pair.number == 3:
        out = _frank_residuum_kernel(ab, bb, _INF)
    elif pair.number == 12:
        out = _frank_residuum_kernel(ab, bb, p)
    else:
        out = _numeric_residuum(pair, ab.astype(np.float64), bb.astype(np.float64), p)
    return _out(np.asarray(out, dtype=np.float64), scalar)
