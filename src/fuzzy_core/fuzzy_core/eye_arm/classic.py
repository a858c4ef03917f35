"""The ``classic`` eye-arm model: sum-product-logsig neurons trained in batch (sec. 6.2).

The thesis' comparison for the fuzzy models: one Appendix G neuron per joint
(:class:`fuzzy_core.classic.ClassicLayer`), options :class:`ClassicOptions`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from fuzzy_core.classic import COMPRESSED_BAND, ClassicConfig, ClassicLayer, logsig

from .base import ClassicOptions, EyeArmModel, _register

__all__ = ['ClassicModel']


class _ReportingLayer(ClassicLayer):
    """A :class:`ClassicLayer` whose ``fit`` reports each epoch: the same arithmetic.

    ``ClassicLayer.fit`` evaluates the error once before its loop and once per epoch, for
    the step it tries; this keeps the weights the fit keeps (a step is kept unless it
    raises the error by more than ``max_perf_inc``) and hands ``report(epoch, rmse)`` the
    epoch and a function giving the RMSE per output (target scale) of those weights. An
    exception ``report`` raises leaves ``fit`` before it changes the layer's weights.
    """

    def __init__(self, n_inputs: int, n_outputs: int, config: ClassicConfig, Y: np.ndarray,
                 report: Callable[[int, Callable[[], np.ndarray]], None]) -> None:
        super().__init__(n_inputs, n_outputs, config)
        self._targets = Y
        self._report = report
        self._evaluations = 0
        self._kept: tuple[float, np.ndarray, np.ndarray] | None = None

    def _sse_grad(self, X: np.ndarray, T: np.ndarray, W: np.ndarray, b: np.ndarray,
                  need_grad: bool = True) -> tuple[float, np.ndarray, np.ndarray]:
        out = super()._sse_grad(X, T, W, b, need_grad)
        sse = out[0]
        if self._kept is None or sse <= self._kept[0] * self.config.max_perf_inc:
            self._kept = (sse, W, b)
        if self._evaluations:
            _, Wk, bk = self._kept
            self._report(self._evaluations, lambda: self._rmse(X, Wk, bk))
        self._evaluations += 1
        return out

    def _rmse(self, X: np.ndarray, W: np.ndarray, b: np.ndarray) -> np.ndarray:
        y = logsig(X @ W + b)
        if self.config.compressed_output:
            lo, hi = COMPRESSED_BAND
            y = (y - lo) / (hi - lo)
        return np.sqrt(np.mean((np.clip(y, 0.0, 1.0) - self._targets) ** 2, axis=0))


# -- classic ---------------------------------------------------------------------------
@_register
class ClassicModel(EyeArmModel):
    """Classic sum-product-logsig neurons (Appendix G) trained in batch (sec. 6.2).

    Notes
    -----
    ``partial_fit`` raises :class:`NotImplementedError`: the classic model learns in
    batch; collect the examples and call ``fit``.
    """

    kind = 'classic'
    options_class = ClassicOptions

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self.layer: ClassicLayer | None = None

    def _is_fitted(self) -> bool:
        return self.layer is not None

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        config = self.options.to_config()
        if self._progress is None:
            self.layer = ClassicLayer(X.shape[1], Y.shape[1], config)
            hist = self.layer.fit(X, Y)
        else:   # report each epoch; the weights are those of the plain layer's fit
            observed = _ReportingLayer(
                X.shape[1], Y.shape[1], config, Y,
                lambda epoch, rmse: self._report(epoch, config.epochs, rmse))
            hist = observed.fit(X, Y)    # a callback's exception keeps the previous layer
            self.layer = ClassicLayer(X.shape[1], Y.shape[1], config)
            self.layer.weights, self.layer.bias = observed.weights, observed.bias
        p, n = Y.shape
        scale = 1.0
        if self.options.compressed_output:
            scale = 2.0          # training-scale errors are half the target-scale ones
        history = [float(np.sqrt(sse / (p * n))) * scale for sse in hist.sse[1:]]
        return len(hist.sse) - 1, history

    def _partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        raise NotImplementedError('the classic model learns in batch only: collect the '
                                  'examples and call fit(X, Y)')

    def _predict(self, X: np.ndarray) -> np.ndarray:
        assert self.layer is not None
        return self.layer.predict(X)

    def _weights(self) -> np.ndarray:
        assert self.layer is not None
        return self.layer.weights

    def _state(self) -> dict[str, np.ndarray]:
        assert self.layer is not None
        return {'weights': self.layer.weights, 'bias': self.layer.bias}

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        W = np.asarray(state['weights'], dtype=float)
        b = np.asarray(state['bias'], dtype=float)
        if W.shape != (self.n_inputs, self.n_outputs) or b.shape != (self.n_outputs,):
            raise ValueError(f'classic weights/bias must have shapes ({self.n_inputs}, '
                             f'{self.n_outputs}) and ({self.n_outputs},), got {W.shape} and '
                             f'{b.shape}')
        assert self.n_inputs is not None and self.n_outputs is not None
        self.layer = ClassicLayer(self.n_inputs, self.n_outputs, self.options.to_config())
        self.layer.weights, self.layer.bias = W.copy(), b.copy()

