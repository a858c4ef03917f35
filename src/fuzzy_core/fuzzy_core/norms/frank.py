"""The Frank (fundamental) t-norm and t-conorm, the complement and the Frank residuum.

Public, validating wrappers: ``frank_t``, ``frank_s`` (thesis eqs. 3.6, 3.7),
``frank_t_reduce``, ``frank_s_reduce`` (their n-ary forms, eqs. 2.16, 2.17, 3.9),
``complement`` (eq. 2.30) and ``frank_residuum`` (eq. 2.21). The kernels, and the log
domain in which they stay accurate for every ``s`` in ``[0, inf]``, are in
:mod:`fuzzy_core.norms._kernels`; the derivatives in :mod:`fuzzy_core.norms.frank_grad`.
"""

from __future__ import annotations

import numpy as np

from .._validation import as_unit_array, check_param
from ._kernels import (
    _INF,
    _frank_residuum_kernel,
    _frank_s2,
    _frank_s_nary,
    _frank_t2,
    _frank_t_nary,
    _move_axis_last,
    _out,
    _validate_pair,
)

__all__ = [
    'frank_t',
    'frank_s',
    'frank_t_reduce',
    'frank_s_reduce',
    'frank_residuum',
    'complement',
]


def _check_s(s: object, name: str = 's') -> float:
    """Validate a Frank parameter (``0 <= s <= inf``)."""
    return check_param(s, name, 0.0, _INF)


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
