"""The ``classic`` eye-arm model: sum-product-logsig neurons trained in batch (sec. 6.2).

The thesis' comparison for the fuzzy models: one Appendix G neuron per joint
(:class:`fuzzy_core.classic.ClassicLayer`), options :class:`ClassicOptions`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzy_core.classic import ClassicLayer

from .base import ClassicOptions, EyeArmModel, _register

__all__ = ['ClassicModel']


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
        self.layer = ClassicLayer(X.shape[1], Y.shape[1], self.options.to_config())
        hist = self.layer.fit(X, Y)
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

