"""Shared input checks for fuzzy_core (membership arrays, norm parameters, matrices, examples).

Every public function of the package validates its inputs first with these helpers, so
the error texts are the same everywhere. Each message names the argument, says what was
wrong and what is accepted.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = [
    'as_unit_array',
    'check_matrix',
    'check_param',
    'check_same_rows',
    'check_examples',
    'check_axis',
]


def _fmt(value: float) -> str:
    """Format a float for an error message (repr-like, short)."""
    return repr(float(value))


def as_unit_array(value: object, name: str) -> np.ndarray:
    """Convert ``value`` to a float64 array whose elements are all in [0, 1].

    Parameters
    ----------
    value : array_like
        Real scalar or array of membership degrees.
    name : str
        Argument name used in the error messages.

    Returns
    -------
    numpy.ndarray
        Float64 array (0-d for scalar input).

    Raises
    ------
    TypeError
        If ``value`` is not real-valued numeric (strings, complex, objects, booleans arrays
        are accepted as 0/1).
    ValueError
        If an element is NaN or lies outside [0, 1].

    Examples
    --------
    >>> as_unit_array([0.0, 0.5], 'x')
    array([0. , 0.5])
    """
    if isinstance(value, (str, bytes)):
        raise TypeError(f'{name} must be a real number or array of reals in [0, 1], '
                        f'got {type(value).__name__}')
    try:
        arr = np.asarray(value)
    except Exception as exc:  # pragma: no cover - numpy raises for ragged input
        raise TypeError(f'{name} must be a real number or array of reals in [0, 1], '
                        f'got {type(value).__name__}') from exc
    if arr.dtype.kind not in 'biuf':
        raise TypeError(f'{name} must be a real number or array of reals in [0, 1], '
                        f'got dtype {arr.dtype}')
    arr = arr.astype(np.float64, copy=False)
    if arr.size:
        # fast path: two reductions (NaN makes both comparisons False)
        if arr.min() >= 0.0 and arr.max() <= 1.0:
            return arr
        nan = np.isnan(arr)
        if nan.any():
            idx = tuple(int(i) for i in np.argwhere(nan)[0])
            where = f' at index {idx}' if arr.ndim else ''
            raise ValueError(f'{name} must not contain NaN (found NaN{where})')
        bad = (arr < 0.0) | (arr > 1.0)
        if bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            where = f' at index {idx}' if arr.ndim else ''
            raise ValueError(f'{name} must be in [0, 1], got {_fmt(arr[idx])}{where}')
    return arr


def check_param(value: object, name: str, low: float, high: float,
                low_open: bool = False, high_open: bool = False) -> float:
    """Check a scalar norm parameter against its admissible interval.

    Parameters
    ----------
    value : float
        The parameter (a real scalar; ``inf`` allowed if ``high`` is ``inf`` and closed).
    name : str
        Argument name used in the error messages.
    low, high : float
        Interval bounds.
    low_open, high_open : bool
        Whether the bound is excluded.

    Returns
    -------
    float
        The parameter as a Python float.

    Raises
    ------
    TypeError
        If ``value`` is not a real scalar.
    ValueError
        If ``value`` is NaN or outside the interval.

    Examples
    --------
    >>> check_param(2, 's', 0.0, float('inf'))
    2.0
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.number)):
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in 'iuf':
            value = value.item()
        else:
            raise TypeError(f'{name} must be a real scalar, got {type(value).__name__}')
    v = float(value)
    if math.isnan(v):
        raise ValueError(f'{name} must not be NaN')
    lo_ok = v > low if low_open else v >= low
    hi_ok = v < high if high_open else v <= high
    if not lo_ok:
        op = '>' if low_open else '>='
        raise ValueError(f'{name} must be {op} {_bound(low)}, got {_fmt(v)}')
    if not hi_ok:
        op = '<' if high_open else '<='
        raise ValueError(f'{name} must be {op} {_bound(high)}, got {_fmt(v)}')
    return v


def _bound(b: float) -> str:
    """Format an interval bound: integers without decimals, inf as 'inf'."""
    if math.isinf(b):
        return 'inf' if b > 0 else '-inf'
    return str(int(b)) if float(b).is_integer() else repr(float(b))


def check_matrix(value: object, name: str, ndim: tuple[int, ...] = (2,)) -> np.ndarray:
    """Validate a membership matrix (or vector) with entries in [0, 1].

    Parameters
    ----------
    value : array_like
        The array.
    name : str
        Argument name used in the error messages.
    ndim : tuple of int
        Accepted numbers of dimensions.

    Returns
    -------
    numpy.ndarray
        Float64 array.

    Raises
    ------
    ValueError
        If the number of dimensions is not accepted, an axis is empty, or an element is
        NaN or outside [0, 1].
    TypeError
        If the array is not real-valued.

    Examples
    --------
    >>> check_matrix([[0.1, 0.2]], 'X').shape
    (1, 2)
    """
    arr = as_unit_array(value, name)
    if arr.ndim not in ndim:
        acc = ' or '.join(f'{d}-D' for d in ndim)
        raise ValueError(f'{name} must be {acc}, got {arr.ndim}-D array of shape {arr.shape}')
    if arr.size == 0:
        raise ValueError(f'{name} must not be empty, got shape {arr.shape}')
    return arr


def check_same_rows(a: np.ndarray, b: np.ndarray, name_a: str, name_b: str) -> None:
    """Check that two 2-D arrays have the same number of rows.

    Parameters
    ----------
    a, b : numpy.ndarray
        Arrays of shape (p, .) and (p, .).
    name_a, name_b : str
        Names used in the message.

    Raises
    ------
    ValueError
        If the numbers of rows differ.

    Examples
    --------
    >>> check_same_rows(np.zeros((2, 3)), np.zeros((2, 1)), 'X', 'Y')
    """
    if a.shape[0] != b.shape[0]:
        raise ValueError(f'{name_a} and {name_b} must have the same number of rows, '
                         f'got {a.shape[0]} and {b.shape[0]}')


def check_examples(X: object, Y: object) -> tuple[np.ndarray, np.ndarray]:
    """Validate the examples of a fuzzy relational system, ``X (p, m)`` and ``Y (p, n)``.

    Parameters
    ----------
    X : array_like, shape (p, m) or (m,)
        Example inputs in [0, 1], one row per example; a vector is one example.
    Y : array_like, shape (p, n) or (p,) or (n,)
        Example outputs in [0, 1]; a vector is one example if ``X`` has one row, otherwise
        one output per example (a column).

    Returns
    -------
    X, Y : numpy.ndarray
        Float64 arrays of shapes (p, m) and (p, n).

    Raises
    ------
    ValueError
        If either is not 1-D or 2-D, is empty, has an element that is NaN or outside
        [0, 1], or the numbers of examples differ.
    TypeError
        If either is not real-valued.

    Notes
    -----
    The one check of the examples that the compositions (alpha, alpha_m, alpha_0, alpha_T)
    and the equation solvers of :mod:`fuzzy_core.fre` run first.

    Examples
    --------
    >>> X, Y = check_examples([[0.2, 0.9], [0.5, 0.1]], [0.3, 0.4])
    >>> X.shape, Y.shape
    ((2, 2), (2, 1))
    >>> check_examples([0.2, 0.9], [0.3, 0.4])[1].shape
    (1, 2)
    """
    Xa = check_matrix(X, 'X', ndim=(1, 2))
    Ya = check_matrix(Y, 'Y', ndim=(1, 2))
    if Xa.ndim == 1:
        Xa = Xa[None, :]
    if Ya.ndim == 1:
        Ya = Ya[None, :] if Xa.shape[0] == 1 else Ya[:, None]
    if Xa.shape[0] != Ya.shape[0]:
        raise ValueError(f'X and Y must have the same number of rows (examples), got '
                         f'{Xa.shape[0]} and {Ya.shape[0]}')
    return Xa, Ya


def check_axis(axis: object, ndim: int) -> int:
    """Normalise an axis index for an array with ``ndim`` dimensions.

    Parameters
    ----------
    axis : int
        Axis index (negative counts from the end).
    ndim : int
        Number of dimensions of the array.

    Returns
    -------
    int
        Non-negative axis index.

    Raises
    ------
    TypeError
        If ``axis`` is not an integer.
    ValueError
        If ``axis`` is out of range.

    Examples
    --------
    >>> check_axis(-1, 2)
    1
    """
    if isinstance(axis, (bool, np.bool_)) or not isinstance(axis, (numbers.Integral, np.integer)):
        raise TypeError(f'axis must be an integer, got {type(axis).__name__}')
    ax = int(axis)
    if ndim == 0:
        raise ValueError('x must have at least 1 dimension for a reduction, got a scalar')
    if not -ndim <= ax < ndim:
        raise ValueError(f'axis must be in [{-ndim}, {ndim - 1}], got {ax}')
    return ax % ndim
