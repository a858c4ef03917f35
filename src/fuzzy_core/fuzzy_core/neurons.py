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

__all__ = ['LN_S_RANGE', 'MIN_STEP_SCALE', 'SELECT_MIN_STEP', 'STOP_REASONS', 'S_ADAPT_MODES',
           'STHistory', 'STLayer', 'STNeuron', 'STTrainConfig']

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


#: Range of ``ln s`` an unbounded search may use: s stays a finite, positive double
#: (about 1e-304 to 1e304), where the Frank norms of :mod:`fuzzy_core.norms` are accurate
#: and have practically reached their limits (MIN/MAX at 0, Lukasiewicz at infinity).
LN_S_RANGE: tuple[float, float] = (-700.0, 700.0)

#: Smallest step on ``ln s`` of the 'select' mode: below it the three candidates give the
#: same SSE to rounding, and the step could never grow again.
SELECT_MIN_STEP = 1e-9

#: Why :meth:`STLayer.fit` stopped.
STOP_REASONS: tuple[str, ...] = ('epochs', 'tol', 'converged', 'stalled')

#: With ``line_search``, the run stops ('stalled') when a step this much shorter than the
#: nominal one still raises the SSE: no descent is left along the gradient.
MIN_STEP_SCALE = 1e-12


@dataclass
class STTrainConfig:
    """Gradient-descent settings of :meth:`STLayer.fit`.

    Attributes
    ----------
    epochs : int
        Most batch steps (200 in Appendix F example 2).  With a convergence rule
        (``window > 0``) it is a cap, and :attr:`STHistory.stopped` says whether the run
        reached it.
    lr : float
        Learning rate rho of eq. (3.12) on the full SSE of eq. (3.11) (the thesis' listing
        ``frenodess`` steps by ``inc * e * dy/dw``, without the factor 2 of eq. 3.13, so its
        ``inc`` is ``2 * lr``).
    adapt_s : str
        'none' keeps ``s_T``, ``s_S`` fixed.  'gradient' descends on ``u = ln s`` with the
        analytic derivatives: ``u <- u - lr_s * dSSE/du`` (``dSSE/du = s dSSE/ds``).
        'select' follows Appendix F example 4: after every weight step the parameter is
        replaced by the best (lowest SSE) of the same, a higher and a lower value,
        ``ln s`` and ``ln s -/+ step``; the step is continuous, not a fixed factor: it is
        multiplied by ``select_grow`` after a move and by ``select_shrink`` when 'same'
        wins (never below :data:`SELECT_MIN_STEP`), so s can settle anywhere.
    lr_s : float
        Learning rate of ``ln s`` in the 'gradient' mode.
    select_step : float
        First step on ``ln s`` of the 'select' mode (> 0; ``ln 1.1`` by default).
    select_grow, select_shrink : float
        Step factors of the 'select' mode (``select_grow > 1 > select_shrink > 0``).
    corresponding : bool
        In the adaptive modes keep ``s_S = s_T`` (corresponding norms, sec. 3.3.1): one
        parameter, whose derivative is ``dSSE/ds_T + dSSE/ds_S``, and the layer must start
        with ``s_S == s_T``.  Otherwise the two are adapted separately ('select' tries the
        3 x 3 combinations).
    s_min, s_max : float or None
        Optional bounds of the adapted parameters.  None (the default): unbounded, except
        that ``ln s`` stays in :data:`LN_S_RANGE`; :attr:`STHistory.at_limit` says whether
        a bound was touched.
    tol : float
        Stop when the SSE falls to or below this value.
    window : int
        Convergence rule (0: none, run all ``epochs``): stop when, over the last
        ``window`` steps, the SSE stayed within ``rtol`` times its largest value (neither
        falling nor oscillating) and each ``ln s`` within a range of ``log_s_tol``.  An SSE
        range below the round-off of the targets (machine epsilon times ``sum(B**2)``)
        also counts as steady: a fit that reached the data exactly only jitters there.
    rtol : float
        Relative SSE range of the convergence rule.
    log_s_tol : float
        Range of ``ln s`` of the convergence rule.
    line_search : bool
        Safeguard the steps (False: plain eq. 3.12 with a fixed rho): a step that would
        raise the SSE is halved until it does not, and the next step may double again up
        to the nominal ``lr`` (and ``lr_s``); the run stops ('stalled') when even a step
        :data:`MIN_STEP_SCALE` times the nominal one raises the SSE.

    Examples
    --------
    >>> STTrainConfig(epochs=50, adapt_s='select').select_step > 0
    True
    """

    epochs: int = 200
    lr: float = 1.0
    adapt_s: str = 'none'
    lr_s: float = 0.05
    select_step: float = math.log(1.1)
    select_grow: float = 2.0
    select_shrink: float = 0.5
    corresponding: bool = True
    s_min: float | None = None
    s_max: float | None = None
    tol: float = 0.0
    window: int = 0
    rtol: float = 1e-6
    log_s_tol: float = 1e-3
    line_search: bool = False

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in ('epochs', 'window'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f'{name} must be an int, got {type(value).__name__}')
            if value < 0:
                raise ValueError(f'{name} must be >= 0, got {value}')
        if self.adapt_s not in S_ADAPT_MODES:
            raise ValueError(f'adapt_s must be one of {list(S_ADAPT_MODES)}, got '
                             f'{self.adapt_s!r}')
        for name in ('lr', 'lr_s', 'select_step'):
            _check_s(getattr(self, name), name)
        for name in ('s_min', 's_max'):
            if getattr(self, name) is not None:
                _check_s(getattr(self, name), name)
        if not float(self.select_grow) > 1.0:
            raise ValueError(f'select_grow must be > 1, got {self.select_grow}')
        if not 0.0 < float(self.select_shrink) < 1.0:
            raise ValueError(f'select_shrink must be in (0, 1), got {self.select_shrink}')
        if (self.s_min is not None and self.s_max is not None
                and not self.s_min < self.s_max):
            raise ValueError(f's_min must be < s_max, got {self.s_min} and {self.s_max}')
        for name in ('tol', 'rtol', 'log_s_tol'):
            v = float(getattr(self, name))
            if not math.isfinite(v) or v < 0.0:
                raise ValueError(f'{name} must be a finite number >= 0, got '
                                 f'{getattr(self, name)}')

    def ln_s_bounds(self) -> tuple[float, float]:
        """Bounds of ``ln s`` during adaptation: the given ones, else :data:`LN_S_RANGE`.

        Returns
        -------
        tuple of float
            ``(lo, hi)``.

        Examples
        --------
        >>> STTrainConfig().ln_s_bounds()
        (-700.0, 700.0)
        """
        lo = LN_S_RANGE[0] if self.s_min is None else max(math.log(self.s_min), LN_S_RANGE[0])
        hi = LN_S_RANGE[1] if self.s_max is None else min(math.log(self.s_max), LN_S_RANGE[1])
        return lo, hi


@dataclass
class STHistory:
    """Per-epoch record of :meth:`STLayer.fit` (entry 0: before the first step).

    Attributes
    ----------
    sse : list of float
        Sum of squared errors, eq. (3.11).
    s_T, s_S : list of float
        Synaptic and somatic parameters.
    stopped : str
        Why the run ended (one of :data:`STOP_REASONS`): 'epochs' (the step cap was
        reached), 'tol' (SSE at or below ``tol``), 'converged' (the convergence rule) or
        'stalled' (``line_search`` found no descending step).
    at_limit : bool
        Whether an adapted parameter touched a bound (``s_min``/``s_max`` or
        :data:`LN_S_RANGE`).
    """

    sse: list[float] = field(default_factory=list)
    s_T: list[float] = field(default_factory=list)
    s_S: list[float] = field(default_factory=list)
    stopped: str = 'epochs'
    at_limit: bool = False

    @property
    def steps(self) -> int:
        """Number of steps taken."""
        return len(self.sse) - 1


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

        Raises
        ------
        ValueError
            For bad X or B, or ``corresponding=True`` in an adaptive mode while
            ``s_T != s_S``.

        Notes
        -----
        Eq. (3.12): ``w <- w - rho dSSE/dw``, then clipped to [0, 1] (the weights are
        membership degrees of a fuzzy relation).  'gradient' adaptation updates
        ``ln s <- ln s - lr_s * s * dSSE/ds`` (sec. 3.4.2); 'select' implements the search
        of Appendix F example 4 with a continuous step (see :class:`STTrainConfig`).

        Examples
        --------
        >>> layer = STLayer(2, 1, s_T=0.5, s_S=0.5, seed=1)
        >>> X = np.array([[1.0, 0.0], [0.0, 1.0]])
        >>> h = layer.fit(X, np.array([[0.3], [0.6]]), STTrainConfig(epochs=50, lr=0.5))
        >>> h.sse[-1] < h.sse[0], h.stopped
        (True, 'epochs')
        """
        cfg = STTrainConfig() if config is None else config
        if not isinstance(cfg, STTrainConfig):
            raise TypeError(f'config must be an STTrainConfig, got {type(cfg).__name__}')
        X = _matrix('X', X, self.n_inputs)
        B = _matrix('B', B, self.n_outputs)
        if X.shape[0] != B.shape[0]:
            raise ValueError(f'X and B must have the same number of rows, got {X.shape[0]} '
                             f'and {B.shape[0]}')
        adapt = cfg.adapt_s != 'none'
        if adapt and cfg.corresponding and self.s_T != self.s_S:
            raise ValueError(f'corresponding=True needs s_T == s_S, got s_T={self.s_T} and '
                             f's_S={self.s_S}')
        lo, hi = cfg.ln_s_bounds()
        W = self.weights.copy()
        u = [math.log(self.s_T), math.log(self.s_S)]
        s_T, s_S = self.s_T, self.s_S
        if adapt:
            u = [min(max(v, lo), hi) for v in u]
            s_T, s_S = math.exp(u[0]), math.exp(u[1])
        steps = [float(cfg.select_step)] * 2
        scale = 1.0
        sse, dW, ds_T, ds_S = self._gradients(X, B, W, s_T, s_S)
        hist = STHistory(sse=[sse], s_T=[s_T], s_S=[s_S])
        ln_hist = [list(u)]
        floor = float(np.finfo(float).eps * np.sum(np.square(B)))   # SSE round-off
        for _ in range(cfg.epochs):
            if sse <= cfg.tol:
                hist.stopped = 'tol'
                break
            if cfg.window and self._converged(hist.sse, ln_hist, cfg, floor):
                hist.stopped = 'converged'
                break
            g_ln_s = (s_T * ds_T, s_S * ds_S)                 # dSSE / d ln s
            W_new, u_new = self._step(W, dW, u, g_ln_s, scale, cfg, lo, hi)
            while cfg.line_search and self._sse_at(X, B, W_new, *self._s_of(u_new, s_T, s_S,
                                                                           adapt)) > sse:
                scale *= 0.5
                if scale < MIN_STEP_SCALE:
                    break
                W_new, u_new = self._step(W, dW, u, g_ln_s, scale, cfg, lo, hi)
            if scale < MIN_STEP_SCALE:
                hist.stopped = 'stalled'
                break
            if cfg.line_search:
                scale = min(1.0, 2.0 * scale)
            W, u = W_new, u_new
            if cfg.adapt_s == 'select':
                u, steps = self._select(X, B, W, u, steps, cfg, lo, hi)
            if adapt:
                hist.at_limit = hist.at_limit or any(v in (lo, hi) for v in u)
            s_T, s_S = self._s_of(u, s_T, s_S, adapt)
            sse, dW, ds_T, ds_S = self._gradients(X, B, W, s_T, s_S)
            hist.sse.append(sse)
            hist.s_T.append(s_T)
            hist.s_S.append(s_S)
            ln_hist.append(list(u))
        else:
            if cfg.epochs and sse <= cfg.tol:
                hist.stopped = 'tol'
            elif cfg.window and self._converged(hist.sse, ln_hist, cfg, floor):
                hist.stopped = 'converged'
        self.weights, self.s_T, self.s_S = W, s_T, s_S
        _LOG.debug('ST fit: %d epochs (%s), SSE %.6g -> %.6g, s_T %.4g, s_S %.4g',
                   hist.steps, hist.stopped, hist.sse[0], hist.sse[-1], s_T, s_S)
        return hist

    @staticmethod
    def _s_of(u: list[float], s_T: float, s_S: float, adapt: bool) -> tuple[float, float]:
        return (math.exp(u[0]), math.exp(u[1])) if adapt else (s_T, s_S)

    @staticmethod
    def _step(W: np.ndarray, dW: np.ndarray, u: list[float], g_ln_s: tuple[float, float],
              scale: float, cfg: STTrainConfig, lo: float, hi: float
              ) -> tuple[np.ndarray, list[float]]:
        """Weight step of eq. (3.12) (and the ``ln s`` step of the 'gradient' mode)."""
        W_new = np.clip(W - scale * cfg.lr * dW, 0.0, 1.0)
        if cfg.adapt_s != 'gradient':
            return W_new, list(u)
        g = list(g_ln_s)
        if cfg.corresponding:
            g = [g[0] + g[1]] * 2
        return W_new, [min(max(v - scale * cfg.lr_s * gv, lo), hi)
                       for v, gv in zip(u, g, strict=True)]

    @staticmethod
    def _converged(sse: list[float], ln_s: list[list[float]], cfg: STTrainConfig,
                   floor: float = 0.0) -> bool:
        k = cfg.window
        if len(sse) <= k:
            return False
        recent = sse[-1 - k:]
        top = max(recent)
        if top - min(recent) > max(cfg.rtol * top, floor):   # still falling, or oscillating
            return False
        moved = max(max(v[i] for v in ln_s[-1 - k:]) - min(v[i] for v in ln_s[-1 - k:])
                    for i in range(2))
        return moved <= cfg.log_s_tol

    def _select(self, X: np.ndarray, B: np.ndarray, W: np.ndarray, u: list[float],
                steps: list[float], cfg: STTrainConfig, lo: float, hi: float
                ) -> tuple[list[float], list[float]]:
        """One 'select' move: same, lower or higher ``ln s``; the step adapts continuously."""
        def cand(v: float, k: int, d: float) -> float:
            return min(max(v + k * d, lo), hi)

        if cfg.corresponding:
            moves = [(k, k) for k in (0, -1, 1)]
        else:
            moves = [(a, b) for a in (0, -1, 1) for b in (0, -1, 1)]
        errs = []
        for a, b in moves:
            uT = cand(u[0], a, steps[0])
            uS = uT if cfg.corresponding else cand(u[1], b, steps[1])
            errs.append(self._sse_at(X, B, W, math.exp(uT), math.exp(uS)))
        a, b = moves[int(np.argmin(errs))]          # ties: 'same' (listed first) wins
        uT = cand(u[0], a, steps[0])
        new_u = [uT, uT if cfg.corresponding else cand(u[1], b, steps[1])]
        new_steps = []
        for k, d in zip((a, b), steps, strict=True):
            d = d * (cfg.select_grow if k else cfg.select_shrink)
            new_steps.append(max(d, SELECT_MIN_STEP))
        return new_u, new_steps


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
