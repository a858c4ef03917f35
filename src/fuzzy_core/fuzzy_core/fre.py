"""Fuzzy relational equations ``X o W = Y``: solvability, greatest and minimal solutions, COAT.

Shapes: ``X (p x m)`` example inputs, ``W (m x n)`` relation, ``Y (p x n)`` outputs
(thesis eqs. 2.6, 2.38-2.39). The columns of W are independent systems (one neuron each).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import itertools
import logging
import math

import numpy as np

from ._validation import as_unit_array, check_examples, check_matrix, check_param
from .compositions import alpha, alpha_T, maxmin, maxt, st
from .norms import frank_s_reduce

__all__ = [
    'SolvabilityReport',
    'check_solvable',
    'greatest_solution',
    'minimal_solutions',
    'is_solution',
    'error_indices',
    'CoatTransform',
    'coat',
]

_LOG = logging.getLogger(__name__)
_COMPOSITIONS = ('maxmin', 'maxt')


def _check_composition(composition: object, s: object) -> float | None:
    """Validate the composition name and its parameter."""
    if composition not in _COMPOSITIONS:
        raise ValueError(f"composition must be one of 'maxmin', 'maxt', got {composition!r}")
    if composition == 'maxt':
        if s is None:
            raise ValueError("s is required for composition 'maxt' (Frank t-norm parameter "
                             "in [0, inf])")
        return check_param(s, 's', 0.0, math.inf)
    return None


@dataclass
class SolvabilityReport:
    """Diagnostics of a system of fuzzy relational equations ``X o W = Y``.

    Attributes
    ----------
    solvable : bool
        Exact solvability (the greatest-solution candidate reproduces Y).
    composition : str
        ``'maxmin'`` or ``'maxt'``.
    columns_solvable : list of bool
        Per output column j (each column is an independent system, eq. 2.8).
    unmet_equations : list of tuple of int
        ``(k, j)`` pairs not reproduced by the greatest-solution candidate.
    rows_failing_2_7 : list of int
        Rows k with ``hgt(X_k) < hgt(Y_k)`` (eq. 2.7 fails for that equation).
    rows_failing_2_25 : list of int
        Rows k with ``MAX_j Y[k, j] > S_i X[k, i]`` (eq. 2.25, S-T solvability; evaluated
        with the Frank S of parameter ``s_s``, MAX when ``s_s`` is None).
    columns_failing_6_1 : list of int
        Columns j with ``MIN_k Y[k, j] <= MAX_k MIN_i X[k, i]`` (eq. 6.1 per column).
    columns_failing_6_3 : dict
        Columns failing each inequality of eq. 6.3, keys ``'low'`` (``MAX_k MIN_i X <
        MIN_k Y``), ``'order'`` (``MIN_k Y < MAX_k Y``), ``'high'`` (``MAX_k Y <
        MIN_k MAX_i X``).
    band : tuple of float
        ``(MAX_k MIN_i X, MIN_k MAX_i X)``: the COAT band of sec. 6.3.1.
    """

    solvable: bool
    composition: str
    columns_solvable: list[bool]
    unmet_equations: list[tuple[int, int]]
    rows_failing_2_7: list[int]
    rows_failing_2_25: list[int]
    columns_failing_6_1: list[int]
    columns_failing_6_3: dict[str, list[int]] = field(default_factory=dict)
    band: tuple[float, float] = (0.0, 0.0)

    def to_dict(self) -> dict:
        """Return a JSON-able dictionary.

        Returns
        -------
        dict
            All fields with plain Python types.

        Examples
        --------
        >>> check_solvable([[1.0]], [[0.5]]).to_dict()['solvable']
        True
        """
        return {
            'solvable': bool(self.solvable), 'composition': self.composition,
            'columns_solvable': [bool(v) for v in self.columns_solvable],
            'unmet_equations': [list(map(int, e)) for e in self.unmet_equations],
            'rows_failing_2_7': list(map(int, self.rows_failing_2_7)),
            'rows_failing_2_25': list(map(int, self.rows_failing_2_25)),
            'columns_failing_6_1': list(map(int, self.columns_failing_6_1)),
            'columns_failing_6_3': {k: list(map(int, v))
                                    for k, v in self.columns_failing_6_3.items()},
            'band': [float(self.band[0]), float(self.band[1])],
        }


def greatest_solution(X: object, Y: object, composition: str = 'maxmin',
                      s: float | None = None) -> np.ndarray:
    """Greatest solution candidate of ``X o W = Y``.

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m).
    Y : array_like
        Outputs, shape (p, n).
    composition : {'maxmin', 'maxt'}
        MAX-MIN or MAX-T with the Frank t-norm.
    s : float, optional
        Frank parameter (required for ``'maxt'``).

    Returns
    -------
    numpy.ndarray
        ``W = X^T o_alpha Y`` (eq. 2.10) or ``X^T o_alphaT Y`` (eq. 2.22), shape (m, n).
        It is the greatest solution if the system is solvable (check with
        :func:`is_solution`); otherwise an approximate solution.

    Raises
    ------
    ValueError
        For invalid matrices, composition or parameter.

    Notes
    -----
    Thesis eqs. 2.10-2.11 (Sanchez) and 2.20-2.22 (Miyakoshi and Shimbo).

    Examples
    --------
    >>> greatest_solution([[1.0, 0.0], [0.0, 1.0]], [[0.3], [0.6]]).tolist()
    [[0.3], [0.6]]
    """
    Xa, Ya = check_examples(X, Y)
    sv = _check_composition(composition, s)
    if composition == 'maxmin':
        return alpha(Xa, Ya)
    return alpha_T(Xa, Ya, sv)


def _compose(X: np.ndarray, W: np.ndarray, composition: str, s: float | None,
             s_s: float | None = None) -> np.ndarray:
    if composition == 'maxmin':
        return maxmin(X, W)
    if composition == 'maxt':
        return maxt(X, W, s)
    return st(X, W, s, s_s)


def is_solution(X: object, W: object, Y: object, composition: str = 'maxmin',
                s: float | None = None, s_s: float | None = None,
                atol: float = 1e-12) -> bool:
    """Check ``X o W == Y`` by substitution.

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m).
    W : array_like
        Candidate relation, shape (m, n).
    Y : array_like
        Outputs, shape (p, n).
    composition : {'maxmin', 'maxt', 'st'}
        Composition used.
    s : float, optional
        Frank parameter for ``'maxt'``, synaptic parameter for ``'st'``.
    s_s : float, optional
        Somatic parameter for ``'st'`` (default ``s``).
    atol : float
        Absolute tolerance (>= 0).

    Returns
    -------
    bool
        True if every output is reproduced within ``atol``.

    Raises
    ------
    ValueError
        For invalid inputs or shapes.

    Examples
    --------
    >>> is_solution([[0.5, 1.0]], [[0.2], [0.7]], [[0.7]])
    True
    """
    Xa, Ya = check_examples(X, Y)
    Wa = check_matrix(W, 'W', ndim=(2,))
    tol = check_param(atol, 'atol', 0.0, math.inf)
    if composition not in ('maxmin', 'maxt', 'st'):
        raise ValueError(f"composition must be one of 'maxmin', 'maxt', 'st', got "
                         f"{composition!r}")
    if composition != 'maxmin' and s is None:
        raise ValueError(f"s is required for composition {composition!r}")
    if Wa.shape != (Xa.shape[1], Ya.shape[1]):
        raise ValueError(f'W must have shape ({Xa.shape[1]}, {Ya.shape[1]}) for X {Xa.shape} '
                         f'and Y {Ya.shape}, got {Wa.shape}')
    P = _compose(Xa, Wa, composition, s, s_s)
    return bool(np.all(np.abs(P - Ya) <= tol))


def check_solvable(X: object, Y: object, composition: str = 'maxmin',
                   s: float | None = None, s_s: float | None = None,
                   atol: float = 1e-12) -> SolvabilityReport:
    """Solvability of ``X o W = Y`` with per-equation and per-column diagnostics.

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m).
    Y : array_like
        Outputs, shape (p, n).
    composition : {'maxmin', 'maxt'}
        Composition (MAX-T uses the Frank t-norm of parameter ``s``).
    s : float, optional
        Frank parameter, required for ``'maxt'``.
    s_s : float, optional
        Somatic parameter used only for the S-T condition 2.25 (MAX if None).
    atol : float
        Tolerance of the substitution test.

    Returns
    -------
    SolvabilityReport
        Exact answer (``solvable``) and the conditions of the thesis with the rows or
        columns that fail them.

    Raises
    ------
    ValueError
        For invalid inputs, composition or parameters.

    Notes
    -----
    The exact test substitutes the greatest-solution candidate (eq. 2.10 / 2.22): a system
    of MAX-MIN (or MAX-T with continuous T) equations is solvable iff that candidate solves
    it, which is eq. 2.8 (the solution sets of the equations intersect). Also reported:
    eq. 2.7 (``hgt(X_k) >= hgt(Y_k)``, necessary and sufficient for one equation), eq. 2.25
    (the S-T analogue), and the chapter 6 necessary conditions 6.1 and 6.3 (strict), which
    exclude the trivial constant-output case.

    Examples
    --------
    >>> rep = check_solvable([[0.3, 0.7], [0.5, 0.1]], [[0.4], [0.9]])
    >>> rep.solvable, rep.rows_failing_2_7
    (False, [1])
    """
    Xa, Ya = check_examples(X, Y)
    sv = _check_composition(composition, s)
    tol = check_param(atol, 'atol', 0.0, math.inf)
    W = greatest_solution(Xa, Ya, composition, sv)
    P = maxmin(Xa, W) if composition == 'maxmin' else maxt(Xa, W, sv)
    bad = np.abs(P - Ya) > tol
    unmet = [(int(k), int(j)) for k, j in np.argwhere(bad)]
    cols_ok = (~bad).all(axis=0).tolist()
    hx = Xa.max(axis=1)
    hy = Ya.max(axis=1)
    rows_27 = np.flatnonzero(hx < hy).tolist()
    if s_s is None:
        sx = hx
    else:
        sx = np.asarray(frank_s_reduce(Xa, check_param(s_s, 's_s', 0.0, math.inf), axis=1))
    rows_225 = np.flatnonzero(hy > sx).tolist()
    low = float(Xa.min(axis=1).max())
    high = float(Xa.max(axis=1).min())
    ymin = Ya.min(axis=0)
    ymax = Ya.max(axis=0)
    cols_61 = np.flatnonzero(~(ymin > low)).tolist()
    cols_63 = {
        'low': np.flatnonzero(~(low < ymin)).tolist(),
        'order': np.flatnonzero(~(ymin < ymax)).tolist(),
        'high': np.flatnonzero(~(ymax < high)).tolist(),
    }
    return SolvabilityReport(solvable=not bad.any(), composition=composition,
                             columns_solvable=[bool(c) for c in cols_ok],
                             unmet_equations=unmet, rows_failing_2_7=rows_27,
                             rows_failing_2_25=rows_225, columns_failing_6_1=cols_61,
                             columns_failing_6_3=cols_63, band=(low, high))


def minimal_solutions(X: object, Y: object, max_candidates: int = 100_000) -> list[np.ndarray]:
    """All minimal solutions of a solvable MAX-MIN system (small systems).

    Parameters
    ----------
    X : array_like
        Inputs, shape (p, m).
    Y : array_like
        Outputs, shape (p, n).
    max_candidates : int
        Upper bound on the number of candidate combinations examined (per column and for
        the product over columns).

    Returns
    -------
    list of numpy.ndarray
        The minimal solutions, each of shape (m, n), in lexicographic order.

    Raises
    ------
    ValueError
        If the system has no solution, or the enumeration would exceed
        ``max_candidates``.

    Notes
    -----
    Thesis eqs. 2.12-2.13 and the set M* of sec. 2.2.1. Column by column: every equation k
    with ``Y[k, j] > 0`` picks an index ``i`` in ``G_k = {i : X[k, i] >= Y[k, j] and
    W_hat[i, j] >= Y[k, j]}`` (eq. 2.12 with the greatest solution W_hat, eq. 2.10); the
    candidate puts ``MAX`` of the picked ``Y[k, j]`` at each picked index and 0 elsewhere
    (a union of minimal solutions of the single equations, eq. 2.13). The minimal
    solutions are the minimal elements of these candidates; the system's minimal
    solutions combine the columns' minimal solutions.

    Examples
    --------
    >>> [w.tolist() for w in minimal_solutions([[1.0, 1.0]], [[0.5]])]
    [[[0.0], [0.5]], [[0.5], [0.0]]]
    """
    Xa, Ya = check_examples(X, Y)
    if not isinstance(max_candidates, (int, np.integer)) or max_candidates < 1:
        raise ValueError(f'max_candidates must be a positive integer, got {max_candidates!r}')
    W_hat = alpha(Xa, Ya)
    if not np.array_equal(maxmin(Xa, W_hat), Ya):
        raise ValueError('the MAX-MIN system has no solution (the greatest-solution '
                         'candidate does not reproduce Y); see check_solvable')
    m, n = W_hat.shape
    per_column: list[list[np.ndarray]] = []
    for j in range(n):
        y = Ya[:, j]
        rows = np.flatnonzero(y > 0)
        choices = [np.flatnonzero((Xa[k] >= y[k]) & (W_hat[:, j] >= y[k])) for k in rows]
        count = math.prod(len(c) for c in choices) if choices else 1
        if count > max_candidates:
            raise ValueError(f'column {j} needs {count} candidate combinations, more than '
                             f'max_candidates={max_candidates}')
        cands = set()
        for pick in itertools.product(*choices):
            w = np.zeros(m)
            for k, i in zip(rows, pick, strict=True):
                w[i] = max(w[i], y[k])
            cands.add(tuple(w.tolist()))
        arr = np.array(sorted(cands)).reshape(-1, m)
        # keep minimal elements: no other candidate <= it (and different)
        le = np.all(arr[:, None, :] <= arr[None, :, :], axis=2)  # le[a, b]: a <= b
        strict = le & ~np.eye(len(arr), dtype=bool) & ~np.all(
            arr[:, None, :] == arr[None, :, :], axis=2)
        minimal = [arr[b] for b in range(len(arr)) if not strict[:, b].any()]
        per_column.append(minimal)
    total = math.prod(len(c) for c in per_column)
    if total > max_candidates:
        raise ValueError(f'the system has {total} minimal solutions, more than '
                         f'max_candidates={max_candidates}')
    out = [np.stack(cols, axis=1) for cols in itertools.product(*per_column)]
    _LOG.debug('minimal_solutions: %d solutions for a %dx%d system', len(out), m, n)
    return out


def error_indices(Y_target: object, Y_obtained: object) -> dict:
    """Error indices of Appendix F between target and obtained outputs.

    Parameters
    ----------
    Y_target : array_like
        Target outputs, shape (p, n).
    Y_obtained : array_like
        Outputs of the model, shape (p, n).

    Returns
    -------
    dict
        ``M``: maximum absolute error per input-output pair (row), array of shape (p,);
        ``MM``: maximum absolute error in the matrix; ``SAE``: sum of absolute errors
        (fuzzy Hamming distance); ``SSE``: sum of squared errors (eq. 3.11).

    Raises
    ------
    ValueError
        If the shapes differ or entries are invalid.

    Notes
    -----
    Appendix F, Example 2 (criteria M, MM, SAE, SSE).

    Examples
    --------
    >>> d = error_indices([[0.5, 1.0]], [[0.4, 0.7]])
    >>> round(d['MM'], 12), round(d['SAE'], 12), round(d['SSE'], 12)
    (0.3, 0.4, 0.1)
    """
    T = check_matrix(Y_target, 'Y_target', ndim=(1, 2))
    O = check_matrix(Y_obtained, 'Y_obtained', ndim=(1, 2))  # noqa: E741
    if T.shape != O.shape:
        raise ValueError(f'Y_target and Y_obtained must have the same shape, got {T.shape} '
                         f'and {O.shape}')
    E = np.abs(T - O)
    E2 = E if E.ndim == 2 else E[None, :]
    return {'M': E2.max(axis=1), 'MM': float(E.max()), 'SAE': float(E.sum()),
            'SSE': float(np.sum(E * E))}


@dataclass(frozen=True)
class CoatTransform:
    """Affine output compression of COAT (sec. 6.3.1) and its inverse.

    Attributes
    ----------
    lo, hi : float
        Images of the targets 0 and 1 (``band_low < lo < hi < band_high``).
    band_low, band_high : float
        ``MAX_k MIN_i X`` and ``MIN_k MAX_i X``.
    """

    lo: float
    hi: float
    band_low: float
    band_high: float

    def forward(self, y: object) -> np.ndarray:
        """Compress targets: ``lo + (hi - lo) y``.

        Parameters
        ----------
        y : array_like
            Targets in [0, 1].

        Returns
        -------
        numpy.ndarray
            Compressed targets inside the band.

        Examples
        --------
        >>> CoatTransform(0.2, 0.6, 0.1, 0.7).forward([0.0, 1.0]).tolist()
        [0.2, 0.6]
        """
        return self.lo + (self.hi - self.lo) * as_unit_array(y, 'y')

    def inverse(self, yc: object) -> np.ndarray:
        """Decompress outputs: ``(yc - lo) / (hi - lo)``, clipped to [0, 1].

        Parameters
        ----------
        yc : array_like
            Compressed outputs (in [0, 1]).

        Returns
        -------
        numpy.ndarray
            Outputs on the target scale.

        Examples
        --------
        >>> CoatTransform(0.25, 0.75, 0.1, 0.9).inverse([0.5]).tolist()
        [0.5]
        """
        ya = as_unit_array(yc, 'yc')
        return np.clip((ya - self.lo) / (self.hi - self.lo), 0.0, 1.0)

    def to_dict(self) -> dict:
        """Return the four numbers as a JSON-able dict.

        Returns
        -------
        dict
            ``lo``, ``hi``, ``band_low``, ``band_high``.

        Examples
        --------
        >>> CoatTransform(0.2, 0.6, 0.1, 0.7).to_dict()['lo']
        0.2
        """
        return {'lo': self.lo, 'hi': self.hi, 'band_low': self.band_low,
                'band_high': self.band_high}


def coat(Y: object, X: object, margin: float = 0.05) -> tuple[np.ndarray, CoatTransform]:
    """COAT: compress targets into the band where a MAX-MIN system can be solvable.

    Parameters
    ----------
    Y : array_like
        Targets in [0, 1], shape (p, n) or (p,).
    X : array_like
        Inputs, shape (p, m).
    margin : float
        Fraction of the band ``(MAX_k MIN_i X, MIN_k MAX_i X)`` left free at each end,
        ``0 <= margin < 0.5``; with ``margin > 0`` the strict inequalities of eq. 6.3 hold
        for any targets in [0, 1] (not constant).

    Returns
    -------
    Y_compressed : numpy.ndarray
        ``lo + (hi - lo) Y``, same shape as Y.
    transform : CoatTransform
        The map and its inverse.

    Raises
    ------
    ValueError
        If the band is empty (``MAX_k MIN_i X >= MIN_k MAX_i X``), shapes disagree, or
        ``margin`` is outside ``[0, 0.5)``.

    Notes
    -----
    Sec. 6.3.1 ("Compressed Output As a Threshold"): outputs must lie above the noise level
    ``MAX_k MIN_i X`` and below the information level ``MIN_k MAX_i X`` (eq. 6.3).

    Examples
    --------
    >>> Yc, tr = coat([0.0, 1.0], [[0.1, 0.9], [0.2, 0.8]], margin=0.0)
    >>> Yc.round(12).tolist(), tr.lo, tr.hi
    ([0.2, 0.8], 0.2, 0.8)
    """
    Ya = check_matrix(Y, 'Y', ndim=(1, 2))
    Xa = check_matrix(X, 'X', ndim=(2,))
    mg = check_param(margin, 'margin', 0.0, 0.5, high_open=True)
    if Xa.shape[0] != Ya.shape[0]:
        raise ValueError(f'X and Y must have the same number of rows (examples), got '
                         f'{Xa.shape[0]} and {Ya.shape[0]}')
    low = float(Xa.min(axis=1).max())
    high = float(Xa.max(axis=1).min())
    if not low < high:
        raise ValueError(f'COAT needs MAX_k MIN_i X < MIN_k MAX_i X, got {low!r} >= '
                         f'{high!r}')
    width = high - low
    tr = CoatTransform(lo=low + mg * width, hi=high - mg * width, band_low=low,
                       band_high=high)
    return tr.lo + (tr.hi - tr.lo) * Ya, tr
