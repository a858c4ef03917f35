"""The ``rbf`` eye-arm model (beyond the thesis): a Gaussian radial-basis-function network.

A kernel interpolator of the taught examples, for maps a single neuron per joint cannot
represent; options :class:`RBFOptions`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import EyeArmModel, RBFOptions, _pair, _register

__all__ = ['RBFModel']


# -- radial basis functions (beyond the thesis) -----------------------------------------
@_register
class RBFModel(EyeArmModel):
    """Gaussian radial-basis-function network centred on the training images.

    Beyond the thesis.  One Gaussian unit per training image ``c_j``,
    ``phi_j(x) = exp(-|x - c_j|^2 / (2 sigma^2))``, with ``sigma = width * median_{j<k}
    |c_j - c_k|``; each joint's output is ``mean(Y) + sum_j a_j phi_j(x)``, the weights
    ``A`` solving ``(Phi + ridge I) A = Y - mean(Y)`` over the training set (ridge
    regression in the Gaussians' space).  Unlike one sum-product-logsig neuron per joint
    (sec. 6.2), which is monotone in a weighted sum of pixels, it can represent an arm
    position that moves a dark blob across the image; the price is one unit per example.

    Notes
    -----
    ``partial_fit`` appends the example and solves again (the Gram matrix is ``p x p``),
    so any sequence of ``partial_fit`` calls equals ``fit`` on the same examples.
    :attr:`weights` are the mean gradients ``d y / d x`` over the training images, the
    pixels' signed influence on each joint, for display as weight maps.

    Examples
    --------
    >>> from fuzzy_core.eye_arm import make_model
    >>> model = make_model('rbf', ridge=0.0)
    >>> _ = model.fit(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0.2], [0.6]]))
    >>> model.predict(np.array([[0.0, 0.0], [0.5, 0.0]])).round(6).tolist()
    [[0.2], [0.4]]
    """

    kind = 'rbf'
    options_class = RBFOptions

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self._centres: np.ndarray | None = None
        self._targets: np.ndarray | None = None
        self._coef: np.ndarray | None = None
        self._mean: np.ndarray | None = None
        self._sigma = 1.0

    def _is_fitted(self) -> bool:
        return self._coef is not None

    @staticmethod
    def _sq_dist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
        d = (A * A).sum(1)[:, None] + (B * B).sum(1)[None, :] - 2.0 * A @ B.T
        return np.maximum(d, 0.0)

    def _solve(self) -> None:
        C, Y = self._centres, self._targets
        assert C is not None and Y is not None
        D = self._sq_dist(C, C)
        upper = np.sqrt(D[np.triu_indices(len(C), 1)])
        positive = upper[upper > 0]
        median = float(np.median(positive)) if positive.size else 1.0
        self._sigma = self.options.width * median
        Phi = np.exp(-D / (2.0 * self._sigma ** 2))
        self._mean = Y.mean(axis=0)
        # a tiny floor under the ridge keeps the solve regular for repeated images
        self._coef = np.linalg.solve(Phi + (self.options.ridge + 1e-12) * np.eye(len(C)),
                                     Y - self._mean)

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        self._centres, self._targets = X.copy(), Y.copy()
        self._solve()
        return 1, []

    def _partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        if self._centres is None:
            self._centres, self._targets = x[None, :].copy(), y[None, :].copy()
        else:
            self._centres = np.vstack([self._centres, x])
            self._targets = np.vstack([self._targets, y])
        self._solve()

    def _phi(self, X: np.ndarray) -> np.ndarray:
        assert self._centres is not None
        return np.exp(-self._sq_dist(X, self._centres) / (2.0 * self._sigma ** 2))

    def _predict(self, X: np.ndarray) -> np.ndarray:
        assert self._coef is not None and self._mean is not None
        return self._mean + self._phi(X) @ self._coef

    def _weights(self) -> np.ndarray:
        C, A = self._centres, self._coef
        assert C is not None and A is not None
        Phi = self._phi(C)                                     # (p, p): x_i against c_j
        # d y / d x at x_i = sum_j a_j phi_j(x_i) (c_j - x_i) / sigma^2, averaged over i
        G = np.einsum('ij,jm,jn->mn', Phi, C, A) - np.einsum('im,in->mn', C, Phi @ A)
        return G / (len(C) * self._sigma ** 2)

    def _state(self) -> dict[str, np.ndarray]:
        return {'centres': self._centres, 'targets': self._targets}

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        C = np.asarray(state['centres'], dtype=float)
        Y = np.asarray(state['targets'], dtype=float)
        if C.ndim != 2 or C.shape[1] != self.n_inputs or Y.shape != (len(C), self.n_outputs):
            raise ValueError(f'rbf centres/targets must have shapes (p, {self.n_inputs}) and '
                             f'(p, {self.n_outputs}), got {C.shape} and {Y.shape}')
        _pair(C, Y, self.n_inputs, self.n_outputs)
        self._centres, self._targets = C.copy(), Y.copy()
        self._solve()
