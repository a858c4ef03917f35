"""The twelve t-norm / t-conorm pairs of Table 3.1 of the thesis and their residua.

``TNormPair`` holds a pair (number, name, parameter and its admissible range, De Morgan
duality) with its binary and n-ary (eqs. 2.16, 2.17) t-norm and t-conorm; ``NORMS`` and
``get_pair`` look the pairs up by number or name; ``residuum`` is the residuum of any of
their t-norms (eq. 2.21). The Frank pair (``T^12``, ``S^12``) runs on the kernels of
:mod:`fuzzy_core.norms._kernels`, as MIN, product and Lukasiewicz do for the residuum.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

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
)

__all__ = [
    'TNormPair',
    'NORMS',
    'get_pair',
    'residuum',
]


# ---------------------------------------------------------------------------------------
# Table 3.1: twelve pairs
# ---------------------------------------------------------------------------------------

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
