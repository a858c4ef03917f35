"""The ``rbf`` eye-arm model (beyond the thesis): a Gaussian radial-basis-function network.

A kernel interpolator of the taught examples, for maps a single neuron per joint cannot
represent; options :class:`RBFOptions`.  Optionally the eye images are blurred before any
distance is taken (:func:`blur_eyes`), each joint's blur, width and ridge are chosen by
cross-validation on the training examples, and the readout is the normalised Gaussians (a
fuzzy rule base of one rule per example) instead of solved output weights.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import EyeArmModel, RBFOptions, _pair, _register

__all__ = ['RBFModel', 'blur_eyes', 'gaussian_blur_matrix']

#: Half-width of the blur kernel in standard deviations (as ``scipy.ndimage``'s default).
TRUNCATE = 4.0


def gaussian_blur_matrix(n: int, sigma: float, truncate: float = TRUNCATE) -> np.ndarray:
    """The ``n x n`` matrix of a 1-D Gaussian blur with zero outside the line.

    Parameters
    ----------
    n : int
        Length of the line (>= 1).
    sigma : float
        Standard deviation in samples (>= 0; 0 gives the identity).
    truncate : float
        The kernel is cut at ``r = int(truncate * sigma + 0.5)`` samples.

    Returns
    -------
    numpy.ndarray, shape (n, n)
        ``G[i, k] = g(i - k)`` with ``g(d) = exp(-d^2 / (2 sigma^2)) / sum_{|e| <= r}
        exp(-e^2 / (2 sigma^2))`` for ``|d| <= r``, else 0: the kernel sums to 1 over its
        support, and what falls outside the line is lost (the background of an eye is 0).

    Examples
    --------
    >>> gaussian_blur_matrix(3, 0.0).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    >>> bool(np.allclose(gaussian_blur_matrix(50, 2.0)[25].sum(), 1.0))
    True
    """
    if sigma == 0:
        return np.eye(n)
    r = int(truncate * sigma + 0.5)
    e = np.arange(-r, r + 1)
    g = np.exp(-e * e / (2.0 * sigma * sigma))
    g /= g.sum()
    d = np.arange(n)[:, None] - np.arange(n)[None, :]
    return np.where(np.abs(d) <= r, g[np.clip(d + r, 0, 2 * r)], 0.0)


def blur_eyes(X: np.ndarray, sigma: float, eye_shape: tuple[int, int]) -> np.ndarray:
    """Blur each eye image of the rows of ``X`` by a Gaussian of ``sigma`` eye pixels.

    Parameters
    ----------
    X : numpy.ndarray, shape (p, m)
        Flattened eye images (row-major), ``m = k * rows * cols``: ``k`` images per row
        (e.g. two cameras' eyes), each blurred on its own.
    sigma : float
        Standard deviation in eye pixels (0 returns ``X`` unchanged).
    eye_shape : tuple of int
        ``(rows, cols)`` of one image.

    Returns
    -------
    numpy.ndarray, shape (p, m)
        The blurred images, flattened as ``X``; zero is assumed outside each image, so a
        blurred image stays in [0, 1] when ``X`` is.

    Raises
    ------
    ValueError
        If ``sigma > 0`` and ``m`` is not a multiple of ``rows * cols``.

    Examples
    --------
    >>> X = np.zeros((1, 9)); X[0, 4] = 1.0
    >>> blur_eyes(X, 1.0, (3, 3)).reshape(3, 3).round(3).tolist()
    [[0.059, 0.097, 0.059], [0.097, 0.159, 0.097], [0.059, 0.097, 0.059]]
    """
    X = np.asarray(X, dtype=float)
    if sigma == 0:
        return X
    rows, cols = eye_shape
    if X.shape[1] % (rows * cols):
        raise ValueError(f'an input of {X.shape[1]} pixels is not a whole number of eye '
                         f'images of eye_shape {eye_shape} ({rows * cols} pixels): give the '
                         'eye_shape option')
    images = X.reshape(-1, rows, cols)
    Gr, Gc = gaussian_blur_matrix(rows, sigma), gaussian_blur_matrix(cols, sigma)
    return np.einsum('ij,pjk,lk->pil', Gr, images, Gc).reshape(X.shape)


def _sq_dist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    d = (A * A).sum(1)[:, None] + (B * B).sum(1)[None, :] - 2.0 * A @ B.T
    return np.maximum(d, 0.0)


def _median_distance(D: np.ndarray) -> float:
    """Median of the positive distances between distinct rows (1 when there is none)."""
    upper = np.sqrt(D[np.triu_indices(len(D), 1)])
    positive = upper[upper > 0]
    return float(np.median(positive)) if positive.size else 1.0


def _normalised(D: np.ndarray, s2: float, Y: np.ndarray) -> np.ndarray:
    """Weighted mean of ``Y`` by ``exp(-D / s2)`` per row, shifted so no row underflows."""
    W = np.exp(-(D - D.min(axis=1, keepdims=True)) / s2)
    return (W @ Y) / W.sum(axis=1, keepdims=True)


# -- radial basis functions (beyond the thesis) -----------------------------------------
@_register
class RBFModel(EyeArmModel):
    """Gaussian radial-basis-function network centred on the training images.

    Beyond the thesis.  One Gaussian unit per training image ``c_j``,
    ``phi_j(x) = exp(-|B x - B c_j|^2 / (2 sigma^2))``, where ``B`` blurs each eye image by
    a Gaussian of ``blur`` eye pixels (the identity for ``blur = 0``, the default) and
    ``sigma = width * median_{j<k} |B c_j - B c_k|``; each joint's output is
    ``mean(Y) + sum_j a_j phi_j(x)``, the weights ``A`` solving ``(Phi + ridge I) A = Y -
    mean(Y)`` over the training set (ridge regression in the Gaussians' space).  Unlike one
    sum-product-logsig neuron per joint (sec. 6.2), which is monotone in a weighted sum of
    pixels, it can represent an arm position that moves a dark blob across the image; the
    price is one unit per example.  With ``normalised`` the output is ``sum_j phi_j(x) y_j
    / sum_j phi_j(x)`` instead: one fuzzy rule per example ("if the eye is like c_j, the
    command is y_j", Gaussian membership, weighted-mean defuzzification), learned in one
    pass.  With ``select_by_cv`` each joint takes its own ``(blur, width, ridge)`` from the
    option grids by cross-validation on the training examples.

    Notes
    -----
    Why blur: an arm is about one eye pixel wide, so two postures whose forearms do not
    overlap give eyes at about the same distance whatever the angle between them, and
    the Gaussians of the raw eye cannot tell a near miss from a far one; blurred, the
    distance grows with the displacement over a few pixels, and interpolating between
    taught postures follows the angles.

    ``partial_fit`` appends the example and solves again (the Gram matrix is ``p x p``;
    with ``select_by_cv`` the selection runs again too), so any sequence of ``partial_fit``
    calls equals ``fit`` on the same examples.  :attr:`weights` are the mean gradients
    ``d y / d x`` over the training images, the pixels' signed influence on each joint,
    for display as weight maps.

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
        #: per joint: (blur, width, ridge) in use
        self._chosen: np.ndarray | None = None
        #: one entry per distinct (blur, width, ridge): joints, blur, blurred centres,
        #: sigma, output weights (or None for the normalised readout) and mean
        self._groups: list[dict[str, Any]] = []

    def _is_fitted(self) -> bool:
        return bool(self._groups)

    @property
    def chosen(self) -> np.ndarray:
        """Per joint, the ``(blur, width, ridge)`` in use, shape (n, 3).

        Examples
        --------
        >>> from fuzzy_core.eye_arm import make_model
        >>> m = make_model('rbf', width=2.0)
        >>> _ = m.fit(np.array([[0.0], [1.0]]), np.array([[0.0], [1.0]]))
        >>> m.chosen.tolist()
        [[0.0, 2.0, 0.001]]
        """
        self._check_fitted()
        assert self._chosen is not None
        return self._chosen.copy()

    @property
    def sigma(self) -> float:
        """Width of the Gaussians (input units) of the first joint's network."""
        self._check_fitted()
        return float(self._groups[0]['sigma'])

    # -- selection and solve -----------------------------------------------------------
    def _fixed(self, n: int) -> np.ndarray:
        o = self.options
        return np.tile([o.blur, o.width, o.ridge], (n, 1)).astype(float)

    def _select(self, C: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Each joint's (blur, width, ridge) of lowest k-fold CV error on (C, Y)."""
        o = self.options
        k = o.cv_folds
        fold = np.arange(len(C)) % k
        ridges = (o.ridge,) if o.normalised else o.cv_ridges
        keys, sse = [], []
        for b in o.cv_blurs:
            F = blur_eyes(C, b, o.eye_shape)
            D = _sq_dist(F, F)
            cell = np.zeros((len(o.width_grid()), len(ridges), Y.shape[1]))
            for f in range(k):
                tr, te = fold != f, fold == f
                Dtr, Dte = D[np.ix_(tr, tr)], D[np.ix_(te, tr)]
                median = _median_distance(Dtr)
                mu = Y[tr].mean(axis=0)
                for a, w in enumerate(o.width_grid()):
                    s2 = 2.0 * (w * median) ** 2
                    if o.normalised:
                        pred = _normalised(Dte, s2, Y[tr])[None]
                    else:
                        lam, V = np.linalg.eigh(np.exp(-Dtr / s2))
                        Pte_V = np.exp(-Dte / s2) @ V
                        proj = V.T @ (Y[tr] - mu)
                        pred = np.stack([mu + Pte_V @ (proj / (lam + r + 1e-12)[:, None])
                                         for r in ridges])
                    cell[a] += ((np.clip(pred, 0.0, 1.0) - Y[te]) ** 2).sum(axis=1)
            for a, w in enumerate(o.width_grid()):
                for c, r in enumerate(ridges):
                    keys.append((b, w, r))
                    sse.append(cell[a, c])
        sse_arr = np.asarray(sse)                       # (candidates, n)
        best = np.argmin(sse_arr, axis=0)               # the first of equal errors
        return np.array([keys[i] for i in best], dtype=float)

    def _solve(self, chosen: np.ndarray | None = None) -> None:
        C, Y = self._centres, self._targets
        assert C is not None and Y is not None
        o = self.options
        if chosen is None:
            chosen = (self._select(C, Y) if o.select_by_cv and len(C) >= o.cv_folds + 2
                      else self._fixed(Y.shape[1]))
        groups = []
        for key in np.unique(chosen, axis=0):
            joints = np.flatnonzero(np.all(chosen == key, axis=1))
            b, w, r = (float(v) for v in key)
            F = blur_eyes(C, b, o.eye_shape)
            D = _sq_dist(F, F)
            sigma = w * _median_distance(D)
            mean = Y[:, joints].mean(axis=0)
            coef = None
            if not o.normalised:
                Phi = np.exp(-D / (2.0 * sigma ** 2))
                # a tiny floor under the ridge keeps the solve regular for repeated images
                coef = np.linalg.solve(Phi + (r + 1e-12) * np.eye(len(C)), Y[:, joints] - mean)
            groups.append({'joints': joints, 'blur': b, 'F': F, 'sigma': sigma,
                           'coef': coef, 'mean': mean})
        self._chosen, self._groups = chosen, groups

    def _check_shape(self, m: int) -> None:
        o = self.options
        blurs = o.cv_blurs if o.select_by_cv else (o.blur,)
        if any(b > 0 for b in blurs + (o.blur,)):
            rows, cols = o.eye_shape
            if m % (rows * cols):
                raise ValueError(f'an input of {m} pixels is not a whole number of eye images '
                                 f'of eye_shape {o.eye_shape}: give the eye_shape option '
                                 '(or no blur)')

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        self._check_shape(X.shape[1])
        self._centres, self._targets = X.copy(), Y.copy()
        self._solve()
        return 1, []

    def _partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        self._check_shape(len(x))
        if self._centres is None:
            self._centres, self._targets = x[None, :].copy(), y[None, :].copy()
        else:
            self._centres = np.vstack([self._centres, x])
            self._targets = np.vstack([self._targets, y])
        self._solve()

    # -- readout -----------------------------------------------------------------------
    def _group_predict(self, g: dict[str, Any], X: np.ndarray) -> np.ndarray:
        D = _sq_dist(blur_eyes(X, g['blur'], self.options.eye_shape), g['F'])
        s2 = 2.0 * g['sigma'] ** 2
        if g['coef'] is None:
            assert self._targets is not None
            return _normalised(D, s2, self._targets[:, g['joints']])
        return g['mean'] + np.exp(-D / s2) @ g['coef']

    def _predict(self, X: np.ndarray) -> np.ndarray:
        assert self.n_outputs is not None
        out = np.zeros((len(X), self.n_outputs))
        for g in self._groups:
            out[:, g['joints']] = self._group_predict(g, X)
        return out

    def _weights(self) -> np.ndarray:
        C, Yall = self._centres, self._targets
        assert C is not None and Yall is not None and self.n_outputs is not None
        G = np.zeros((C.shape[1], self.n_outputs))
        for g in self._groups:
            F, s2 = g['F'], g['sigma'] ** 2
            Phi = np.exp(-_sq_dist(F, F) / (2.0 * s2))            # (p, p): x_i against c_j
            if g['coef'] is None:
                # y(x) = sum_j phi_j y_j / S: dy/dF = sum_j phi_j (y_j - y) (c_j - F) / (s2 S)
                Yg = Yall[:, g['joints']]
                S = Phi.sum(axis=1, keepdims=True)
                Wn = Phi / S                                       # normalised weights
                y = Wn @ Yg                                        # (p, n_g)
                A = np.einsum('ij,jn->ijn', Wn, Yg) - Wn[:, :, None] * y[:, None, :]
                Gf = (np.einsum('ijn,jm->mn', A, F) - np.einsum('ijn,im->mn', A, F)) / s2
            else:
                A = g['coef']
                # d y / d F at F_i = sum_j a_j phi_j(F_i) (c_j - F_i) / sigma^2
                Gf = (np.einsum('ij,jm,jn->mn', Phi, F, A)
                      - np.einsum('im,in->mn', F, Phi @ A)) / s2
            Gf /= len(C)
            # F = B x with B symmetric (a product of symmetric 1-D blurs): dy/dx = B dy/dF
            G[:, g['joints']] = blur_eyes(Gf.T, g['blur'], self.options.eye_shape).T
        return G

    # -- persistence -------------------------------------------------------------------
    def _state(self) -> dict[str, np.ndarray]:
        state = {'centres': self._centres, 'targets': self._targets}
        if self.options.select_by_cv:
            assert self._chosen is not None
            state['chosen'] = self._chosen
        return state

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        C = np.asarray(state['centres'], dtype=float)
        Y = np.asarray(state['targets'], dtype=float)
        if C.ndim != 2 or C.shape[1] != self.n_inputs or Y.shape != (len(C), self.n_outputs):
            raise ValueError(f'rbf centres/targets must have shapes (p, {self.n_inputs}) and '
                             f'(p, {self.n_outputs}), got {C.shape} and {Y.shape}')
        _pair(C, Y, self.n_inputs, self.n_outputs)
        chosen = None
        if self.options.select_by_cv and 'chosen' in state:
            chosen = np.asarray(state['chosen'], dtype=float)
            if chosen.shape != (self.n_outputs, 3) or not np.all(np.isfinite(chosen)) \
                    or np.any(chosen < 0) or np.any(chosen[:, 1] <= 0):
                raise ValueError(f'rbf chosen settings must be finite (blur >= 0, width > 0, '
                                 f'ridge >= 0) of shape ({self.n_outputs}, 3), got '
                                 f'{chosen.shape}')
        self._check_shape(C.shape[1])
        self._centres, self._targets = C.copy(), Y.copy()
        self._solve(chosen)
