"""Fundamental fuzzy neurons (S-T neurons on Frank norms) and their gradient learning.

Thesis claim (secs. 3.2-3.4): a fundamental fuzzy neuron computes
``y_j = S_{s_S}(T_{s_T}(x_1, w_1j), ..., T_{s_T}(x_m, w_mj))`` (eqs. 3.9, 3.10).  Because the
Frank norms have finite non-zero derivatives for ``0 < s < inf``, the weights can be found
by gradient descent on the sum of squared errors (eqs. 3.11-3.22); with ``s -> 0`` this
solves MAX-MIN relational equations numerically, and adapting ``s_S`` and ``s_T`` as well
(adaptive composition, sec. 3.4.2) finds both the fuzzy relation and the fuzzy logic that
fit the data best.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import logging
import math

import numpy as np

from fuzzy_core.norms import frank_s_reduce, frank_s_reduce_grad, frank_t, frank_t_grad

__all__ = ['S_ADAPT_MODES', 'STHistory', 'STLayer', 'STNeuron', 'STTrainConfig']

_LOG = logging.getLogger(__name__)

#: Ways of adapting the synaptic/somatic parameters during training.
S_ADAPT_MODES: tuple[str, ...] = ('none', 'gradient', 'select')


def _check_s(value: float, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f'{name} must be a real number, got {type(value).__name__}')
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f'{name} must be a finite number > 0, got {v}')
    return v


@dataclass
class STTrainConfig:
    """Gradient-descent settings of :meth:`STLayer.fit`.

    Attributes
    ----------
    epochs : int
        Number of batch steps (200 in Appendix F example 2).
    lr : float
        Learning rate rho of eq. (3.12).
    adapt_s : str
        'none' keeps ``s_T``, ``s_S`` fixed; 'gradient' descends on ``ln s_T`` and
        ``ln s_S`` with the analytic derivatives; 'select' follows Appendix F example 4:
        after every weight step the parameter is replaced by the best (lowest SSE) of
        ``s / s_factor``, ``s`` and ``s * s_factor``.
    lr_s : float
        Learning rate of ``ln s`` in the 'gradient' mode.
    s_factor : float
        Multiplicative step of the 'select' mode (> 1).
    corresponding : bool
        In the 'select' mode keep ``s_S = s_T`` (corresponding norms, sec. 3.3.1);
        otherwise the 3 x 3 combinations are tried.
    s_min, s_max : float
        Bounds of the adapted parameters.
    tol : float
        Stop when the SSE falls to or below this value.
    """

    epochs: int = 200
    lr: float = 1.0
    adapt_s: str = 'none'
    lr_s: float = 0.05
    s_factor: float = 1.2
    corresponding: bool = True
    s_min: float = 1e-9
    s_max: float = 1e6
    tol: float = 0.0

    def __post_init__(self) -> None:
        """Validate the fields."""
        if isinstance(self.epochs, bool) or not isinstance(self.epochs, (int, np.integer)):
            raise TypeError(f'epochs must be an int, got {type(self.epochs).__name__}')
        if self.epochs < 0:
            raise ValueError(f'epochs must be >= 0, got {self.epochs}')
        if self.adapt_s not in S_ADAPT_MODES:
            raise ValueError(f'adapt_s must be one of {list(S_ADAPT_MODES)}, got '
                             f'{self.adapt_s!r}')
        for name in ('lr', 'lr_s', 's_min', 's_max'):
            _check_s(getattr(self, name), name)
        if not float(self.s_factor) > 1.0:
            raise ValueError(f's_factor must be > 1, got {self.s_factor}')
        if not self.s_min < self.s_max:
            raise ValueError(f's_min must be < s_max, got {self.s_min} and {self.s_max}')
        if float(self.tol) < 0.0:
            raise ValueError(f'tol must be >= 0, got {self.tol}')


@dataclass
class STHistory:
    """Per-epoch record of :meth:`STLayer.fit` (entry 0: before the first step).

    Attributes
    ----------
    sse : list of float
        Sum of squared errors, eq. (3.11).
    s_T, s_S : list of float
        Synaptic and somatic parameters.
    """

    sse: list[float] = field(default_factory=list)
    s_T: list[float] = field(default_factory=list)
    s_S: list[float] = field(default_factory=list)


def _matrix(name: str, value: object, cols: int | None = None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f'{name} must be a 2-D array, got shape {arr.shape}')
    if cols is not None and arr.shape[1] != cols:
        raise ValueError(f'{name} must have {cols} columns, got shape {arr.shape}')
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
        raise ValueError(f'{name} must contain finite values in [0, 1]')
    return arr


class STLayer:
    """A layer of n fundamental fuzzy neurons sharing m inputs: ``Y = X o W``.

    Parameters
    ----------
    n_inputs : int
        Number of inputs m.
    n_outputs : int
        Number of neurons n.
    s_T : float
        Synaptic (t-norm) parameter, ``0 < s_T < inf``.
    s_S : float
        Somatic (s-norm) parameter, ``0 < s_S < inf``.
    weights : array_like, shape (m, n), optional
        Initial weights in [0, 1]; uniform random with ``seed`` if omitted.
    seed : int
        Seed of the random initial weights.

    Notes
    -----
    Output (eqs. 3.9, 3.10): ``t_kij = T_{s_T}(x_ki, w_ij)`` and
    ``y_kj = S_{s_S}(t_k1j, ..., t_kmj)``, with the Frank norms of eqs. (3.6), (3.7).

    Examples
    --------
    >>> layer = STLayer(2, 1, s_T=1.0, s_S=1.0, weights=[[1.0], [0.5]])
    >>> layer.forward(np.array([[0.5, 0.5]])).round(6).tolist()
    [[0.625]]
    """

    def __init__(self, n_inputs: int, n_outputs: int, s_T: float = 0.1, s_S: float = 0.1,
                 weights: object | None = None, seed: int = 0) -> None:
        for name, value in (('n_inputs', n_inputs), ('n_outputs', n_outputs)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f'{name} must be an int, got {type(value).__name__}')
            if value < 1:
                raise ValueError(f'{name} must be >= 1, got {value}')
        self.n_inputs = int(n_inputs)
        self.n_outputs = int(n_outputs)
        self.s_T = _check_s(s_T, 's_T')
        self.s_S = _check_s(s_S, 's_S')
        if weights is None:
            self.weights = np.random.default_rng(seed).uniform(size=(self.n_inputs,
                                                                      self.n_outputs))
        else:
            W = _matrix('weights', weights, self.n_outputs)
            if W.shape[0] != self.n_inputs:
                raise ValueError(f'weights must have shape ({self.n_inputs}, '
                                 f'{self.n_outputs}), got {W.shape}')
            self.weights = W.copy()

    # -- forward ---------------------------------------------------------------------
    def synaptic(self, X: np.ndarray, W: np.ndarray | None = None) -> np.ndarray:
        """Synaptic contributions ``t_kij = T_{s_T}(x_ki, w_ij)``, shape (p, m, n).

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs in [0, 1].
        W : numpy.ndarray, shape (m, n), optional
            Weights (default: the layer's).

        Returns
        -------
        numpy.ndarray, shape (p, m, n)
            Eq. (3.10).
        """
        W = self.weights if W is None else W
        return np.asarray(frank_t(X[:, :, None], W[None, :, :], self.s_T))

    def forward(self, X: np.ndarray) -> np.ndarray:
        """Compute the outputs ``Y = X o W``.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs in [0, 1].

        Returns
        -------
        numpy.ndarray, shape (p, n)
            Eq. (3.9) for every example and neuron.

        Examples
        --------
        >>> STLayer(3, 2).forward(np.zeros((4, 3))).shape
        (4, 2)
        """
        X = _matrix('X', X, self.n_inputs)
        return np.asarray(frank_s_reduce(self.synaptic(X), self.s_S, axis=1))

    # -- gradients ---------------------------------------------------------------------
    def gradients(self, X: np.ndarray, B: np.ndarray) -> tuple[float, np.ndarray, float,
                                                                float]:
        """SSE and its analytic gradients with respect to W, ``s_T`` and ``s_S``.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs in [0, 1].
        B : numpy.ndarray, shape (p, n)
            Targets in [0, 1].

        Returns
        -------
        sse : float
            Eq. (3.11).
        dW : numpy.ndarray, shape (m, n)
            ``d SSE / d w_ij`` (eqs. 3.13, 3.17-3.22).
        ds_T : float
            ``d SSE / d s_T``.
        ds_S : float
            ``d SSE / d s_S``.

        Notes
        -----
        ``dSSE/dw_ij = sum_k 2 (y_kj - b_kj) (dy_kj/dt_kij) (dt_kij/dw_ij)`` with the
        somatic derivative of eq. (3.19) and the synaptic one of eq. (3.21), both in the
        non-corresponding form (``s_S`` in the first factor, ``s_T`` in the second).  The
        parameter derivatives follow by the same chain rule:
        ``dSSE/ds_T = sum 2 e (dy/dt)(dt/ds_T)`` and ``dSSE/ds_S = sum 2 e dy/ds_S``.
        """
        X = _matrix('X', X, self.n_inputs)
        B = _matrix('B', B, self.n_outputs)
        if X.shape[0] != B.shape[0]:
            raise ValueError(f'X and B must have the same number of rows, got {X.shape[0]} '
                             f'and {B.shape[0]}')
        return self._gradients(X, B, self.weights, self.s_T, self.s_S)

    def _gradients(self, X: np.ndarray, B: np.ndarray, W: np.ndarray, s_T: float,
                   s_S: float) -> tuple[float, np.ndarray, float, float]:
        xb = X[:, :, None]
        wb = W[None, :, :]
        t = np.asarray(frank_t(xb, wb, s_T))                       # (p, m, n)
        _, dt_dw, dt_ds = frank_t_grad(xb, wb, s_T)                # (p, m, n) each
        y = np.asarray(frank_s_reduce(t, s_S, axis=1))             # (p, n)
        dy_dt, dy_ds = frank_s_reduce_grad(t, s_S, axis=1)         # (p, m, n), (p, n)
        e2 = 2.0 * (y - B)                                         # (p, n)
        sse = float(np.sum((y - B) ** 2))
        g = e2[:, None, :] * dy_dt                                 # dSSE/dt, (p, m, n)
        dW = np.einsum('kij,kij->ij', g, np.broadcast_to(dt_dw, g.shape))
        ds_T = float(np.sum(g * dt_ds))
        ds_S = float(np.sum(e2 * dy_ds))
        return sse, dW, ds_T, ds_S

    def sse(self, X: np.ndarray, B: np.ndarray) -> float:
        """Sum of squared errors, eq. (3.11).

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs.
        B : numpy.ndarray, shape (p, n)
            Targets.

        Returns
        -------
        float
            ``sum (y - b)^2``.
        """
        Y = self.forward(X)
        B = _matrix('B', B, self.n_outputs)
        return float(np.sum((Y - B) ** 2))

    def _sse_at(self, X: np.ndarray, B: np.ndarray, W: np.ndarray, s_T: float,
                s_S: float) -> float:
        t = np.asarray(frank_t(X[:, :, None], W[None, :, :], s_T))
        y = np.asarray(frank_s_reduce(t, s_S, axis=1))
        return float(np.sum((y - B) ** 2))

    # -- learning ----------------------------------------------------------------------
    def fit(self, X: np.ndarray, B: np.ndarray, config: STTrainConfig | None = None
            ) -> STHistory:
        """Gradient descent on W (and optionally on ``s_T``, ``s_S``), from the current state.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Inputs in [0, 1].
        B : numpy.ndarray, shape (p, n)
            Targets in [0, 1].
        config : STTrainConfig, optional
            Settings (default ``STTrainConfig()``).

        Returns
        -------
        STHistory
            SSE, ``s_T`` and ``s_S`` before training and after every epoch.

        Notes
        -----
        Eq. (3.12): ``w <- w - rho dSSE/dw``, then clipped to [0, 1] (the weights are
        membership degrees of a fuzzy relation).  'gradient' adaptation updates
        ``ln s <- ln s - lr_s * s * dSSE/ds`` (sec. 3.4.2); 'select' implements the search
        of Appendix F example 4.

        Examples
        --------
        >>> layer = STLayer(2, 1, s_T=0.5, s_S=0.5, seed=1)
        >>> X = np.array([[1.0, 0.0], [0.0, 1.0]])
        >>> h = layer.fit(X, np.array([[0.3], [0.6]]), STTrainConfig(epochs=50, lr=0.5))
        >>> h.sse[-1] < h.sse[0]
        True
        """
        cfg = STTrainConfig() if config is None else config
        if not isinstance(cfg, STTrainConfig):
            raise TypeError(f'config must be an STTrainConfig, got {type(cfg).__name__}')
        X = _matrix('X', X, self.n_inputs)
        B = _matrix('B', B, self.n_outputs)
        if X.shape[0] != B.shape[0]:
            raise ValueError(f'X and B must have the same number of rows, got {X.shape[0]} '
                             f'and {B.shape[0]}')
        W, s_T, s_S = self.weights.copy(), self.s_T, self.s_S
        sse, dW, ds_T, ds_S = self._gradients(X, B, W, s_T, s_S)
        hist = STHistory(sse=[sse], s_T=[s_T], s_S=[s_S])
        for _ in range(cfg.epochs):
            if sse <= cfg.tol:
                break
            W = np.clip(W - cfg.lr * dW, 0.0, 1.0)
            if cfg.adapt_s == 'gradient':
                s_T = self._log_step(s_T, ds_T, cfg)
                s_S = self._log_step(s_S, ds_S, cfg)
            elif cfg.adapt_s == 'select':
                s_T, s_S = self._select(X, B, W, s_T, s_S, cfg)
            sse, dW, ds_T, ds_S = self._gradients(X, B, W, s_T, s_S)
            hist.sse.append(sse)
            hist.s_T.append(s_T)
            hist.s_S.append(s_S)
        self.weights, self.s_T, self.s_S = W, s_T, s_S
        _LOG.debug('ST fit: %d epochs, SSE %.6g -> %.6g, s_T %.4g, s_S %.4g',
                   len(hist.sse) - 1, hist.sse[0], hist.sse[-1], s_T, s_S)
        return hist

    @staticmethod
    def _log_step(s: float, ds: float, cfg: STTrainConfig) -> float:
        u = math.log(s) - cfg.lr_s * s * ds
        return float(np.clip(math.exp(u), cfg.s_min, cfg.s_max))

    def _select(self, X: np.ndarray, B: np.ndarray, W: np.ndarray, s_T: float, s_S: float,
                cfg: STTrainConfig) -> tuple[float, float]:
        f = float(cfg.s_factor)

        def clip(v: float) -> float:
            return float(np.clip(v, cfg.s_min, cfg.s_max))

        if cfg.corresponding:
            cands = [(clip(s_T * k), clip(s_T * k)) for k in (1.0, 1.0 / f, f)]
        else:
            cands = [(clip(s_T * a), clip(s_S * b)) for a in (1.0, 1.0 / f, f)
                     for b in (1.0, 1.0 / f, f)]
        errs = [self._sse_at(X, B, W, a, b) for a, b in cands]
        return cands[int(np.argmin(errs))]


class STNeuron(STLayer):
    """A single fundamental fuzzy neuron (FFN, sec. 3.2): an :class:`STLayer` with n = 1.

    Parameters
    ----------
    n_inputs : int
        Number of inputs m.
    s_T, s_S : float
        Synaptic and somatic parameters.
    weights : array_like, shape (m,), optional
        Initial weights.
    seed : int
        Seed of the random initial weights.

    Examples
    --------
    >>> neuron = STNeuron(2, s_T=1.0, s_S=1.0, weights=[1.0, 0.5])
    >>> round(float(neuron.output([0.5, 0.5])), 6)
    0.625
    """

    def __init__(self, n_inputs: int, s_T: float = 0.1, s_S: float = 0.1,
                 weights: object | None = None, seed: int = 0) -> None:
        w = None if weights is None else np.asarray(weights, dtype=float).reshape(-1, 1)
        super().__init__(n_inputs, 1, s_T=s_T, s_S=s_S, weights=w, seed=seed)

    def output(self, x: object) -> float:
        """Output of eq. (3.9) for one input vector.

        Parameters
        ----------
        x : array_like, shape (m,)
            Inputs in [0, 1].

        Returns
        -------
        float
            ``y``.
        """
        xa = np.asarray(x, dtype=float)
        if xa.shape != (self.n_inputs,):
            raise ValueError(f'x must have shape ({self.n_inputs},), got {xa.shape}')
        return float(self.forward(xa[None, :])[0, 0])
