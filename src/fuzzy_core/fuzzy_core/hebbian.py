"""Fuzzy Hebbian learning (Appendix D), optionally with decay.

Thesis claim (Appendix D): the logic reading of Hebb's law, ``r_ij <- r_ij OR (x_i AND
y_j)``, with an s-norm for OR and a t-norm for AND, builds a fuzzy relation incrementally
(eqs. D.1-D.5) whose batch form is the S-T composition ``R = X^T o Y`` (eq. D.6).  The
result is close to the solution of the fuzzy relational equation and is a good starting
point for gradient descent; it never decreases, so a decay may be added.
"""

from __future__ import annotations

from dataclasses import dataclass
import logging

import numpy as np

from fuzzy_core.norms import frank_s, frank_s_reduce, frank_t

__all__ = ['FuzzyHebbian', 'HebbianConfig', 'hebbian_relation']

_LOG = logging.getLogger(__name__)


@dataclass
class HebbianConfig:
    """Norm parameters and decay of Hebbian learning.

    Attributes
    ----------
    s_T : float
        Frank parameter of the AND (t-norm); 0 is MIN.
    s_S : float
        Frank parameter of the OR (s-norm); 0 is MAX.
    decay : float
        Fraction forgotten before each update: ``r <- S((1 - decay) r, T(x, y))``.
        0 (default) is the plain law of eqs. D.1-D.5.
    """

    s_T: float = 0.0
    s_S: float = 0.0
    decay: float = 0.0

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in ('s_T', 's_S'):
            v = float(getattr(self, name))
            if np.isnan(v) or v < 0.0:
                raise ValueError(f'{name} must be >= 0, got {v}')
        if not 0.0 <= float(self.decay) < 1.0:
            raise ValueError(f'decay must be in [0, 1), got {self.decay}')


def _pair(X: object, Y: object) -> tuple[np.ndarray, np.ndarray]:
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    if X.ndim != 2 or Y.ndim != 2:
        raise ValueError(f'X and Y must be 2-D arrays (p, m) and (p, n), got shapes {X.shape} '
                         f'and {Y.shape}')
    if X.shape[0] != Y.shape[0]:
        raise ValueError(f'X and Y must have the same number of rows, got {X.shape[0]} and '
                         f'{Y.shape[0]}')
    for name, arr in (('X', X), ('Y', Y)):
        if not np.all(np.isfinite(arr)) or np.any(arr < 0) or np.any(arr > 1):
            raise ValueError(f'{name} must contain finite values in [0, 1]')
    return X, Y


def hebbian_relation(X: np.ndarray, Y: np.ndarray, s_T: float = 0.0, s_S: float = 0.0
                     ) -> np.ndarray:
    """Batch Hebbian relation ``R = X^T o Y`` (no decay).

    Parameters
    ----------
    X : numpy.ndarray, shape (p, m)
        Inputs of the p examples.
    Y : numpy.ndarray, shape (p, n)
        Outputs of the p examples.
    s_T, s_S : float
        Frank parameters of T and S (0: MIN and MAX).

    Returns
    -------
    numpy.ndarray, shape (m, n)
        ``r_ij = S_k T(x_ki, y_kj)``.

    Notes
    -----
    Eqs. (D.5), (D.6).

    Examples
    --------
    >>> hebbian_relation([[1.0, 0.2]], [[0.7]]).tolist()
    [[0.7], [0.2]]
    """
    X, Y = _pair(X, Y)
    t = np.asarray(frank_t(X[:, :, None], Y[:, None, :], s_T))        # (p, m, n)
    return np.asarray(frank_s_reduce(t, s_S, axis=0)).reshape(X.shape[1], Y.shape[1])


class FuzzyHebbian:
    """Incremental fuzzy Hebbian learner of an (m, n) relation.

    Parameters
    ----------
    n_inputs, n_outputs : int
        Sizes m and n.
    config : HebbianConfig, optional
        Norms and decay.

    Attributes
    ----------
    R : numpy.ndarray, shape (m, n)
        The relation, starting at 0 (eq. D.1).

    Notes
    -----
    Each example applies ``r_ij <- S((1 - decay) r_ij, T(x_i, y_j))`` (eqs. D.2-D.4 when
    ``decay = 0``).

    Examples
    --------
    >>> h = FuzzyHebbian(2, 1)
    >>> h.update([1.0, 0.2], [0.7]); h.update([0.1, 0.9], [0.4])
    >>> h.R.round(6).tolist()
    [[0.7], [0.4]]
    """

    def __init__(self, n_inputs: int, n_outputs: int, config: HebbianConfig | None = None):
        for name, value in (('n_inputs', n_inputs), ('n_outputs', n_outputs)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f'{name} must be an int, got {type(value).__name__}')
            if value < 1:
                raise ValueError(f'{name} must be >= 1, got {value}')
        self.config = HebbianConfig() if config is None else config
        self.R = np.zeros((int(n_inputs), int(n_outputs)))

    def update(self, x: object, y: object) -> None:
        """Present one example.

        Parameters
        ----------
        x : array_like, shape (m,)
            Input.
        y : array_like, shape (n,)
            Output.
        """
        X, Y = _pair(np.atleast_2d(np.asarray(x, dtype=float)),
                     np.atleast_2d(np.asarray(y, dtype=float)))
        if X.shape != (1, self.R.shape[0]) or Y.shape != (1, self.R.shape[1]):
            raise ValueError(f'x and y must have shapes ({self.R.shape[0]},) and '
                             f'({self.R.shape[1]},), got {X.shape[1:]} and {Y.shape[1:]}')
        cfg = self.config
        t = np.asarray(frank_t(X[0][:, None], Y[0][None, :], cfg.s_T))
        self.R = np.asarray(frank_s((1.0 - cfg.decay) * self.R, t, cfg.s_S))

    def fit(self, X: object, Y: object) -> np.ndarray:
        """Present every row of (X, Y) in order.

        Parameters
        ----------
        X : array_like, shape (p, m)
            Inputs.
        Y : array_like, shape (p, n)
            Outputs.

        Returns
        -------
        numpy.ndarray, shape (m, n)
            The relation after the last example.
        """
        X, Y = _pair(X, Y)
        for x, y in zip(X, Y, strict=True):
            self.update(x, y)
        _LOG.debug('Hebbian: %d examples, relation max %.3g', X.shape[0], self.R.max())
        return self.R.copy()
