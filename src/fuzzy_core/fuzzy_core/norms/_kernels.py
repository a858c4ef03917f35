"""Private kernels of :mod:`fuzzy_core.norms`, shared by its public modules.

Here live the Frank t-norm and t-conorm on validated arrays (binary ``_frank_t2``,
``_frank_s2``; n-ary ``_frank_t_nary``, ``_frank_s_nary``), the Frank residuum kernel,
the log-domain helpers they share with the gradients and with
:mod:`fuzzy_core.compositions`, and the argument checks and output conversion of every
public function (``_validate_pair``, ``_move_axis_last``, ``_out``).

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

import math

import numpy as np

from .._validation import as_unit_array, check_axis

_INF = math.inf
_LN2 = math.log(2.0)


# ---------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------

def _out(arr: np.ndarray, scalar: bool) -> np.ndarray | float:
    """Return a Python float for scalar input, the array otherwise."""
    return float(arr) if scalar else arr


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
# Frank residuum kernel (T-relative pseudocomplement)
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
