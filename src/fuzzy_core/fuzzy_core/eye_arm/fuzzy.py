"""The fuzzy eye-arm models: MAX-MIN and MAX-T (Frank) neurons learned by FREs, with COAT.

The thesis' models of secs. 6.3.1-6.3.7 (the kinds of :data:`FUZZY_KINDS`): the shared
machinery (example buffer, COAT band of eq. 6.3, greatest solution updated one example
at a time), :class:`MaxMinModel` (alpha, alpha_m, alpha_0, alpha with the MBMS filter,
raw MBMS; one registered subclass per kind) and :class:`MaxTFrankModel` (alpha_T, with
an optional gradient refinement). Options :class:`FuzzyOptions`.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from fuzzy_core.compositions import alpha, alpha_0, alpha_m, alpha_T, maxmin, maxt
from fuzzy_core.fre import coat
from fuzzy_core.mbms import MBMS, winner_readout
from fuzzy_core.norms import frank_t, frank_t_grad

from .base import EyeArmModel, _register

__all__ = ['MaxMinModel', 'MaxTFrankModel']

_LOG = logging.getLogger(__name__)


# -- fuzzy models ----------------------------------------------------------------------
class _FuzzyModel(EyeArmModel):
    """Shared machinery of the fuzzy models: example buffer, COAT band, greatest solution.

    The greatest (alpha / alpha_T) solution is a minimum over examples, so it is updated
    one example at a time.  The COAT band depends on every image seen (eq. 6.3); when a new
    image moves it, the solution is recomputed from the buffered examples, so that any
    sequence of ``partial_fit`` calls gives the same model as ``fit`` on the same data.
    """

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self._X: np.ndarray | None = None       # buffered raw examples
        self._Y: np.ndarray | None = None
        self._lo = 0.0
        self._hi = 1.0
        self._W_great: np.ndarray | None = None  # greatest solution in the compressed scale
        self._mbms: MBMS | None = None

    def _is_fitted(self) -> bool:
        return self._W_great is not None

    # COAT ----------------------------------------------------------------------------
    def _band_for(self, X: np.ndarray, Y: np.ndarray) -> tuple[float, float]:
        if self.options.band is not None:
            return self.options.band
        return _coat_band(X, Y, self.options.coat_margin)

    def compress(self, Y: np.ndarray) -> np.ndarray:
        """Map targets in [0, 1] into the COAT band ``[lo, hi]`` (eq. 6.3).

        Parameters
        ----------
        Y : numpy.ndarray, shape (p, n) or (n,)
            Targets in [0, 1].

        Returns
        -------
        numpy.ndarray
            ``lo + (hi - lo) * Y``, same shape.
        """
        return self._lo + (self._hi - self._lo) * np.asarray(Y, dtype=float)

    def decompress(self, Yc: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`compress` (not clipped).

        Parameters
        ----------
        Yc : numpy.ndarray
            Values in the compressed scale.

        Returns
        -------
        numpy.ndarray
            ``(Yc - lo) / (hi - lo)``, same shape.
        """
        return (np.asarray(Yc, dtype=float) - self._lo) / (self._hi - self._lo)

    @property
    def band(self) -> tuple[float, float]:
        """Current COAT band ``(lo, hi)``: targets 0 and 1 map to lo and hi."""
        return (self._lo, self._hi)

    # learning --------------------------------------------------------------------------
    def _solution(self, X: np.ndarray, Yc: np.ndarray) -> np.ndarray:
        """Greatest solution for a batch, shape (m, n)."""
        raise NotImplementedError

    def _rebuild(self) -> None:
        assert self._X is not None and self._Y is not None
        self._lo, self._hi = self._band_for(self._X, self._Y)
        Yc = self.compress(self._Y)
        self._W_great = self._solution(self._X, Yc)
        self._mbms = MBMS(self._X.shape[1], self._Y.shape[1], self.options.mbms_config())
        for x, yc in zip(self._X, Yc, strict=True):
            self._mbms.partial_fit(x, yc)
        self._after_update()

    def _after_update(self) -> None:
        """Refresh the served weights after every change of the greatest solution."""

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        self._band_for(X, Y)                      # raises before any state changes
        self._X, self._Y = X.copy(), Y.copy()
        self._rebuild()
        return 1, []

    def _partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        if self._X is None or self._Y is None:
            self._band_for(x[None, :], y[None, :])   # raises before any state changes
            self._X, self._Y = x[None, :].copy(), y[None, :].copy()
            self._rebuild()
            return
        X_new = np.vstack([self._X, x[None, :]])
        Y_new = np.vstack([self._Y, y[None, :]])
        band = self._band_for(X_new, Y_new)       # raises before any state changes
        self._X, self._Y = X_new, Y_new
        if band != (self._lo, self._hi):
            _LOG.debug('%s: COAT band moved to %s, rebuilding from %d examples', self.kind,
                       band, self._X.shape[0])
            self._rebuild()
            return
        assert self._W_great is not None and self._mbms is not None
        yc = self.compress(y)
        self._W_great = np.minimum(self._W_great, self._solution(x[None, :], yc[None, :]))
        self._mbms.partial_fit(x, yc)
        self._after_update()

    # persistence ----------------------------------------------------------------------
    def _state(self) -> dict[str, np.ndarray]:
        assert self._X is not None and self._Y is not None and self._W_great is not None
        assert self._mbms is not None
        state = {'X': self._X, 'Y': self._Y, 'band': np.array([self._lo, self._hi]),
                 'W_great': self._W_great}
        state.update({'mbms_' + k: v for k, v in self._mbms.to_arrays().items()})
        return state

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        X = np.asarray(state['X'], dtype=float)
        Y = np.asarray(state['Y'], dtype=float)
        W = np.asarray(state['W_great'], dtype=float)
        band = np.asarray(state['band'], dtype=float)
        m, n = self.n_inputs, self.n_outputs
        if (X.ndim != 2 or X.shape[1] != m or Y.shape != (X.shape[0], n) or W.shape != (m, n)
                or band.shape != (2,)):
            raise ValueError(f'{self.kind} state has inconsistent shapes: X {X.shape}, '
                             f'Y {Y.shape}, W_great {W.shape}, band {band.shape} for '
                             f'n_inputs={m}, n_outputs={n}')
        self._X, self._Y, self._W_great = X.copy(), Y.copy(), W.copy()
        self._lo, self._hi = float(band[0]), float(band[1])
        self._mbms = MBMS.from_arrays({k[len('mbms_'):]: v for k, v in state.items()
                                       if k.startswith('mbms_')})
        if self._mbms.raw_weights.shape != (m, n):
            raise ValueError(f'MBMS state shape {self._mbms.raw_weights.shape} does not match '
                             f'({m}, {n})')
        self._after_update()


class MaxMinModel(_FuzzyModel):
    """MAX-MIN neurons: alpha, alpha_m, alpha_0, alpha filtered by MBMS, or raw MBMS.

    Notes
    -----
    * ``maxmin_alpha``: greatest solution ``W = X^T alpha Y_c`` (eqs. 2.10, 2.11);
    * ``maxmin_alpha_m``: the 1's of the alpha solution replaced by ``max_k Y_c`` (eq. 6.4);
    * ``maxmin_alpha_0``: the 1's replaced by 0 (sec. 6.3.2; not a general solver);
    * ``maxmin_mbms``: the alpha solution times the MBMS filter (secs. 6.3.3-6.3.4);
    * ``mbms``: the MBMS weights (Fig. 6.18).

    The output is ``Y = decompress(X o W)`` with the MAX-MIN composition (eq. 2.6); for
    ``mbms`` with ``mbms_readout='winner'`` it is the weight of the winning synapse
    instead (the listing's ``outmbms``, :func:`fuzzy_core.mbms.winner_readout`).
    """

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self._W: np.ndarray | None = None

    def _solution(self, X: np.ndarray, Yc: np.ndarray) -> np.ndarray:
        return alpha(X, Yc)

    def _after_update(self) -> None:
        assert self._W_great is not None and self._mbms is not None
        if self.kind == 'maxmin_alpha':
            self._W = self._W_great
        elif self.kind in ('maxmin_alpha_m', 'maxmin_alpha_0'):
            assert self._X is not None and self._Y is not None
            fn = alpha_m if self.kind == 'maxmin_alpha_m' else alpha_0
            self._W = fn(self._X, self.compress(self._Y))
        elif self.kind == 'maxmin_mbms':
            self._W = self._W_great * self._mbms.filter[:, None]
        else:   # 'mbms'
            self._W = self._mbms.weights

    @property
    def mbms_filter(self) -> np.ndarray:
        """The MBMS filter, shape (m,) (1 keeps a pixel): the arm's envelope."""
        self._check_fitted()
        assert self._mbms is not None
        return self._mbms.filter

    def _predict(self, X: np.ndarray) -> np.ndarray:
        assert self._W is not None
        if self.kind == 'mbms' and self.options.mbms_readout == 'winner':
            return self.decompress(winner_readout(X, self._W))
        return self.decompress(maxmin(X, self._W))

    def _weights(self) -> np.ndarray:
        assert self._W is not None
        return self._W


@_register
class MaxTFrankModel(_FuzzyModel):
    """MAX-T neurons with the Frank t-norm: greatest solution by alpha_T (sec. 6.3.7).

    Notes
    -----
    ``W = X^T alpha_T Y_c`` (eqs. 2.21, 2.22) is the greatest solution of the MAX-T
    equation ``X o_T W = Y_c`` (eq. 2.19) and is exact whenever the system is solvable.
    Unlike MAX-MIN, the output ``max_i T_s(x_i, w_i)`` varies continuously with the grey
    level of every pixel, so the model interpolates between training commands.

    Default ``s = 10``: sec. 3.3.2 recommends a synaptic parameter of 10 or more for the
    192-input eye-arm neurons, and Appendix F example 4 uses s = 10; between product
    (s = 1) and Lukasiewicz (s -> infinity) it keeps a smooth dependence on grey levels.

    With ``refine_epochs > 0`` the greatest solution is refined by gradient descent on the
    sum of squared errors (subgradient of MAX through the winning synapse, exact
    ``dT/dw`` of the Frank t-norm); a step is kept only if it lowers the error.  The
    refinement is redone by ``fit``; ``partial_fit`` returns to the (incremental) greatest
    solution.
    """

    kind = 'maxt_frank'

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self._W_refined: np.ndarray | None = None

    def _solution(self, X: np.ndarray, Yc: np.ndarray) -> np.ndarray:
        return alpha_T(X, Yc, self.options.s)

    def _after_update(self) -> None:
        self._W_refined = None

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        super()._fit(X, Y)
        assert self._W_great is not None
        Yc = self.compress(Y)
        history = [self._rmse_c(X, Yc, self._W_great)]
        if self.options.refine_epochs > 0:
            W, hist = _refine_maxt(X, Yc, self._W_great, self.options.s,
                                   self.options.refine_epochs, self.options.refine_lr)
            self._W_refined = W
            history += [h / (self._hi - self._lo) for h in hist]
        return 1 + self.options.refine_epochs, history

    def _rmse_c(self, X: np.ndarray, Yc: np.ndarray, W: np.ndarray) -> float:
        # same measure as the refinement history: unclipped outputs, target units
        err = maxt(X, W, self.options.s) - Yc
        return float(np.sqrt(np.mean(err ** 2))) / (self._hi - self._lo)

    def _current(self) -> np.ndarray:
        W = self._W_refined if self._W_refined is not None else self._W_great
        assert W is not None
        return W

    def _predict(self, X: np.ndarray) -> np.ndarray:
        return self.decompress(maxt(X, self._current(), self.options.s))

    def _weights(self) -> np.ndarray:
        return self._current()

    def _state(self) -> dict[str, np.ndarray]:
        state = super()._state()
        if self._W_refined is not None:
            state['W_refined'] = self._W_refined
        return state

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        super()._restore(state)
        if 'W_refined' in state:
            W = np.asarray(state['W_refined'], dtype=float)
            if W.shape != (self.n_inputs, self.n_outputs):
                raise ValueError(f'W_refined must have shape ({self.n_inputs}, '
                                 f'{self.n_outputs}), got {W.shape}')
            self._W_refined = W.copy()


def _coat_band(X: np.ndarray, Y: np.ndarray, margin: float) -> tuple[float, float]:
    """COAT band from :func:`fuzzy_core.fre.coat`: where targets 0 and 1 are sent."""
    _, transform = coat(Y, X, margin)
    lo, hi = transform.lo, transform.hi
    return float(lo), float(hi)


def _refine_maxt(X: np.ndarray, Yc: np.ndarray, W0: np.ndarray, s: float, epochs: int,
                 lr: float) -> tuple[np.ndarray, list[float]]:
    """Gradient descent on SSE of the MAX-T composition, W kept in [0, 1].

    Returns the refined W and the RMSE (compressed scale) after each epoch.
    """
    p, n = Yc.shape
    W = W0.copy()
    cols = np.arange(n)[None, :]

    def forward(Wc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # contributions T_s(x_ki, w_ij), shape (p, m, n)
        Tk = frank_t(X[:, :, None], Wc[None, :, :], s)
        win = np.argmax(Tk, axis=1)                        # (p, n)
        return np.take_along_axis(Tk, win[:, None, :], axis=1)[:, 0, :], win

    Yp, win = forward(W)
    sse = float(np.sum((Yp - Yc) ** 2))
    history = []
    rate = lr
    for _ in range(epochs):
        xw = X[np.arange(p)[:, None], win]                 # winning input, (p, n)
        ww = W[win, cols]                                  # winning weight, (p, n)
        _, dT_dw, _ = frank_t_grad(xw, ww, s)
        g = 2.0 * (Yp - Yc) * dT_dw
        grad = np.zeros_like(W)
        np.add.at(grad, (win, np.broadcast_to(cols, win.shape)), g)
        W_new = np.clip(W - rate * grad, 0.0, 1.0)
        Yp_new, win_new = forward(W_new)
        sse_new = float(np.sum((Yp_new - Yc) ** 2))
        if sse_new < sse:
            W, Yp, win, sse = W_new, Yp_new, win_new, sse_new
            rate *= 1.05
        else:
            rate *= 0.5
        history.append(float(np.sqrt(sse / (p * n))))
    return W, history


# one MaxMinModel subclass per MAX-MIN kind, registered for make_model
for _kind in ('maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0', 'maxmin_mbms', 'mbms'):
    _register(type(f'MaxMinModel_{_kind}', (MaxMinModel,), {'kind': _kind}))
