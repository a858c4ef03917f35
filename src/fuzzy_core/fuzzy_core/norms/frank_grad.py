"""Derivatives of the Frank t-norm and t-conorm, binary and n-ary.

``frank_t_grad``, ``frank_s_grad`` (thesis eqs. 3.20, 3.21) and ``frank_t_reduce_grad``,
``frank_s_reduce_grad`` (eq. 3.19) give the partial derivatives in the inputs and in the
parameter ``s`` that the learning equations 3.11-3.22 of the fundamental fuzzy neuron
use, in closed form and in the log domain of :mod:`fuzzy_core.norms._kernels`.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import as_unit_array, check_axis, check_param
from ._kernels import (
    _INF,
    _frank_t2,
    _frank_t_nary,
    _log_ratio,
    _move_axis_last,
    _out,
    _validate_pair,
)

__all__ = [
    'frank_t_grad',
    'frank_s_grad',
    'frank_t_reduce_grad',
    'frank_s_reduce_grad',
]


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
