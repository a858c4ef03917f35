"""Classic sum-product-logsig neuron layer of Appendix G, trained by batch gradient descent.

The thesis calls *classic neuron* the perceptron followed by a squashing sigmoid
(Appendix G, eqs. G.1 and G.2 with gamma = beta = 1, MATLAB ``logsig``).  In chapter 6 one
such neuron per joint maps a low-resolution eye image to a joint command, trained by batch
gradient descent with momentum and an adaptive learning rate (MATLAB ``trainbpx``), and the
footnote of sec. 6.2 reports that compressing the targets into [0.25, 0.75] speeds learning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import logging

import numpy as np

__all__ = [
    'COMPRESSED_BAND',
    'ClassicConfig',
    'ClassicHistory',
    'ClassicLayer',
    'logsig',
]

_LOG = logging.getLogger(__name__)

#: Target band of the compressed-output option (footnote 4 of sec. 6.2).
COMPRESSED_BAND: tuple[float, float] = (0.25, 0.75)


def logsig(a: np.ndarray | float) -> np.ndarray | float:
    """Logarithmic sigmoid ``1 / (1 + exp(-a))``, computed without overflow.

    Parameters
    ----------
    a : array_like
        Activations of any shape.

    Returns
    -------
    numpy.ndarray or float
        Values in (0, 1) with the shape of ``a``; a float for scalar input.

    Notes
    -----
    Eq. (G.2) with gamma = 1 and beta = 1 (MATLAB ``logsig``).

    Examples
    --------
    >>> float(logsig(0.0))
    0.5
    """
    arr = np.asarray(a, dtype=float)
    out = np.empty_like(arr)
    pos = arr >= 0
    out[pos] = 1.0 / (1.0 + np.exp(-arr[pos]))
    ex = np.exp(arr[~pos])
    out[~pos] = ex / (1.0 + ex)
    if out.ndim == 0:
        return float(out)
    return out


@dataclass
class ClassicConfig:
    """Training configuration of :class:`ClassicLayer`.

    Attributes
    ----------
    epochs : int
        Number of batch epochs (the thesis used 8000).
    lr : float
        Initial learning rate (MATLAB default 0.01).
    momentum : float
        Momentum constant (0.95 as in ``trainbpx``/``traingdx``).
    lr_inc : float
        Learning-rate factor applied when the error decreases (1.05).
    lr_dec : float
        Learning-rate factor applied when a step is discarded (0.7).
    max_perf_inc : float
        A step whose error exceeds ``max_perf_inc`` times the previous error is discarded
        (1.04, i.e. more than 4 % growth).
    compressed_output : bool
        Train on targets compressed into [0.25, 0.75] and decompress the outputs.
    init_scale : float
        Initial weights and biases are uniform in ``[-init_scale, init_scale]``.
    goal : float
        Stop when the sum of squared errors falls to or below this value.
    seed : int
        Seed of the weight initialisation.
    weight_decay : float
        L2 penalty ``weight_decay * sum(W ** 2)`` added to the sum of squared errors
        (biases are not penalised); 0 (default) is the thesis' plain batch GD.  Not in the
        thesis: a regulariser for the under-determined case of more pixels than examples,
        to be chosen by cross-validation on the training set.
    """

    epochs: int = 8000
    lr: float = 0.01
    momentum: float = 0.95
    lr_inc: float = 1.05
    lr_dec: float = 0.7
    max_perf_inc: float = 1.04
    compressed_output: bool = False
    init_scale: float = 0.1
    goal: float = 0.0
    seed: int = 0
    weight_decay: float = 0.0

    def __post_init__(self) -> None:
        """Validate every field."""
        if isinstance(self.epochs, bool) or not isinstance(self.epochs, (int, np.integer)):
            raise TypeError(f'epochs must be an int, got {type(self.epochs).__name__}')
        if self.epochs < 0:
            raise ValueError(f'epochs must be >= 0, got {self.epochs}')
        for name in ('lr', 'init_scale'):
            value = float(getattr(self, name))
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f'{name} must be a finite number > 0, got {value}')
        if not 0.0 <= float(self.momentum) < 1.0:
            raise ValueError(f'momentum must be in [0, 1), got {self.momentum}')
        if float(self.lr_inc) < 1.0:
            raise ValueError(f'lr_inc must be >= 1, got {self.lr_inc}')
        if not 0.0 < float(self.lr_dec) < 1.0:
            raise ValueError(f'lr_dec must be in (0, 1), got {self.lr_dec}')
        if float(self.max_perf_inc) < 1.0:
            raise ValueError(f'max_perf_inc must be >= 1, got {self.max_perf_inc}')
        if float(self.goal) < 0.0:
            raise ValueError(f'goal must be >= 0, got {self.goal}')
        if not np.isfinite(float(self.weight_decay)) or float(self.weight_decay) < 0.0:
            raise ValueError(f'weight_decay must be a finite number >= 0, got '
                             f'{self.weight_decay}')


@dataclass
class ClassicHistory:
    """Per-epoch record of a :meth:`ClassicLayer.fit` run.

    Attributes
    ----------
    sse : list of float
        Sum of squared errors (in the training target scale) after each epoch, plus the
        weight-decay penalty when ``weight_decay > 0``; entry 0 is the error of the
        initial weights.
    lr : list of float
        Learning rate used at each epoch.
    accepted : list of bool
        Whether the step of each epoch was kept (False: discarded, error grew > 4 %).
    """

    sse: list[float] = field(default_factory=list)
    lr: list[float] = field(default_factory=list)
    accepted: list[bool] = field(default_factory=list)


def _as_matrix(name: str, value: np.ndarray, width: int | None = None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f'{name} must be a 2-D array (p, m), got shape {arr.shape}')
    if arr.shape[0] == 0:
        raise ValueError(f'{name} must have at least one row, got shape {arr.shape}')
    if width is not None and arr.shape[1] != width:
        raise ValueError(f'{name} must have {width} columns, got shape {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name} must contain only finite values')
    return arr


class ClassicLayer:
    """A layer of n independent sum-product-logsig neurons with biases.

    Parameters
    ----------
    n_inputs : int
        Number of inputs m (e.g. 192 pixels of a 12x16 eye image).
    n_outputs : int
        Number of neurons n (one per joint).
    config : ClassicConfig, optional
        Training configuration; defaults to ``ClassicConfig()``.

    Attributes
    ----------
    weights : numpy.ndarray, shape (m, n)
        Synaptic weights.
    bias : numpy.ndarray, shape (n,)
        Biases.

    Notes
    -----
    Output ``y = logsig(x @ W + b)``: eqs. (G.1) and (G.2) with a bias term.

    Examples
    --------
    >>> layer = ClassicLayer(2, 1, ClassicConfig(epochs=200, seed=1))
    >>> X = np.array([[0.0, 0.0], [1.0, 1.0]])
    >>> hist = layer.fit(X, np.array([[0.3], [0.7]]))
    >>> hist.sse[-1] < hist.sse[0]
    True
    """

    def __init__(self, n_inputs: int, n_outputs: int, config: ClassicConfig | None = None):
        for name, value in (('n_inputs', n_inputs), ('n_outputs', n_outputs)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f'{name} must be an int, got {type(value).__name__}')
            if value < 1:
                raise ValueError(f'{name} must be >= 1, got {value}')
        self.config = ClassicConfig() if config is None else config
        if not isinstance(self.config, ClassicConfig):
            raise TypeError(f'config must be a ClassicConfig, got {type(config).__name__}')
        self.n_inputs = int(n_inputs)
        self.n_outputs = int(n_outputs)
        rng = np.random.default_rng(self.config.seed)
        scale = self.config.init_scale
        self.weights = rng.uniform(-scale, scale, size=(self.n_inputs, self.n_outputs))
        self.bias = rng.uniform(-scale, scale, size=self.n_outputs)

    # -- forward -----------------------------------------------------------------------
    def activate(self, X: np.ndarray) -> np.ndarray:
        """Raw neuron outputs in the training scale (compressed band if configured).

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs.

        Returns
        -------
        numpy.ndarray, shape (p, n)
            ``logsig(X @ W + b)``.
        """
        X = _as_matrix('X', X, self.n_inputs)
        return logsig(X @ self.weights + self.bias)

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Predict outputs in the target scale [0, 1] (decompressed if ``compressed_output``).

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs.

        Returns
        -------
        numpy.ndarray, shape (p, n)
            Predicted targets, clipped to [0, 1].

        Examples
        --------
        >>> ClassicLayer(3, 2).predict(np.zeros((4, 3))).shape
        (4, 2)
        """
        y = self.activate(X)
        if self.config.compressed_output:
            lo, hi = COMPRESSED_BAND
            y = (y - lo) / (hi - lo)
        return np.clip(y, 0.0, 1.0)

    # -- learning ----------------------------------------------------------------------
    def _sse_grad(self, X: np.ndarray, T: np.ndarray, W: np.ndarray, b: np.ndarray,
                  need_grad: bool = True) -> tuple[float, np.ndarray, np.ndarray]:
        y = logsig(X @ W + b)
        err = y - T
        sse = float(np.sum(err * err))
        wd = float(self.config.weight_decay)
        if wd > 0.0:
            sse += wd * float(np.sum(W * W))
        if not need_grad:
            return sse, W, b
        delta = 2.0 * err * y * (1.0 - y)          # d SSE / d a, shape (p, n)
        gW = X.T @ delta
        if wd > 0.0:
            gW = gW + 2.0 * wd * W
        return sse, gW, delta.sum(axis=0)

    def gradient(self, X: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Analytic gradient of the training objective in the training scale.

        The objective is the sum of squared errors plus, when ``weight_decay > 0``,
        ``weight_decay * sum(W ** 2)``.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs.
        T : numpy.ndarray, shape (p, n)
            Training-scale targets (already compressed if that option is used).

        Returns
        -------
        dW : numpy.ndarray, shape (m, n)
            ``d SSE / d W``.
        db : numpy.ndarray, shape (n,)
            ``d SSE / d b``.
        """
        X = _as_matrix('X', X, self.n_inputs)
        T = _as_matrix('T', T, self.n_outputs)
        _, dW, db = self._sse_grad(X, T, self.weights, self.bias)
        return dW, db

    def fit(self, X: np.ndarray, Y: np.ndarray) -> ClassicHistory:
        """Batch gradient descent with momentum and an adaptive learning rate.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Training inputs.
        Y : numpy.ndarray, shape (p, n)
            Targets in [0, 1].

        Returns
        -------
        ClassicHistory
            Sum of squared errors, learning rate and acceptance per epoch.

        Notes
        -----
        The rule of MATLAB ``trainbpx``/``traingdx`` cited in sec. 6.2: the step is
        ``dW = mc * dW_prev - (1 - mc) * lr * grad``; when the new error exceeds the old one
        by more than ``max_perf_inc`` the step is discarded, ``lr`` is multiplied by
        ``lr_dec`` and the momentum memory is cleared; when the error decreases ``lr`` is
        multiplied by ``lr_inc``.  Training continues from the current weights, so calling
        ``fit`` again resumes learning.

        Examples
        --------
        >>> layer = ClassicLayer(1, 1, ClassicConfig(epochs=50))
        >>> len(layer.fit(np.array([[0.2], [0.8]]), np.array([[0.4], [0.6]])).sse)
        51
        """
        X = _as_matrix('X', X, self.n_inputs)
        Y = _as_matrix('Y', Y, self.n_outputs)
        if X.shape[0] != Y.shape[0]:
            raise ValueError(f'X and Y must have the same number of rows, got {X.shape[0]} '
                             f'and {Y.shape[0]}')
        if np.any(Y < 0.0) or np.any(Y > 1.0):
            raise ValueError('Y must lie in [0, 1]')
        cfg = self.config
        T = Y
        if cfg.compressed_output:
            lo, hi = COMPRESSED_BAND
            T = lo + (hi - lo) * Y
        W, b = self.weights.copy(), self.bias.copy()
        vW = np.zeros_like(W)
        vb = np.zeros_like(b)
        lr = float(cfg.lr)
        mc = float(cfg.momentum)
        sse, gW, gb = self._sse_grad(X, T, W, b)
        hist = ClassicHistory(sse=[sse], lr=[lr], accepted=[True])
        for _ in range(cfg.epochs):
            if sse <= cfg.goal:
                break
            vW_new = mc * vW - (1.0 - mc) * lr * gW
            vb_new = mc * vb - (1.0 - mc) * lr * gb
            W_new, b_new = W + vW_new, b + vb_new
            sse_new, gW_new, gb_new = self._sse_grad(X, T, W_new, b_new)
            used_lr = lr
            if sse_new > sse * cfg.max_perf_inc:
                lr *= cfg.lr_dec
                vW = np.zeros_like(W)
                vb = np.zeros_like(b)
                accepted = False
            else:
                if sse_new < sse:
                    lr *= cfg.lr_inc
                W, b, vW, vb = W_new, b_new, vW_new, vb_new
                sse, gW, gb = sse_new, gW_new, gb_new
                accepted = True
            hist.sse.append(sse)
            hist.lr.append(used_lr)
            hist.accepted.append(accepted)
        self.weights, self.bias = W, b
        _LOG.debug('classic fit: %d epochs, SSE %.6g -> %.6g', len(hist.sse) - 1,
                   hist.sse[0], hist.sse[-1])
        return hist
