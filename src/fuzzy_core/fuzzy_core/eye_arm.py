"""Eye-arm coordination models: one neuron per joint, image in, joint command out.

Beyond the thesis, ``rbf`` is a Gaussian radial-basis-function network (a kernel
interpolator of the taught examples), for maps a single neuron per joint cannot represent.

Thesis claim (chapter 6): a direct map from a low-resolution grey image of the arm
(p examples of m pixels in [0, 1], 1 = black) to normalised joint commands (n joints in
[0, 1]) is learned either by classic sum-product-logsig neurons trained by batch gradient
descent (sec. 6.2) or by MAX-MIN fuzzy neurons learned in one pass by solving a fuzzy
relational equation: alpha, alpha_m and alpha_0 compositions (secs. 6.3.1-6.3.2), MBMS and
its filter (secs. 6.3.3-6.3.4), or a MAX-T neuron with a Frank t-norm, which can
interpolate (sec. 6.3.7).  The fuzzy models compress the targets into the solvable band
between the noise level and the information level of the images (COAT, eq. 6.3).

Public API (used by the ``eye_arm_neuron`` node)::

    MODEL_KINDS
    make_model(kind, **options) -> EyeArmModel
    cross_validate(kind, X, Y, k=5, **options) -> RMSE per joint
    EyeArmModel.fit(X, Y) -> FitSummary
    EyeArmModel.partial_fit(x, y)
    EyeArmModel.predict(X)
    EyeArmModel.weights
    EyeArmModel.to_arrays() / EyeArmModel.from_arrays(d)
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
import json
import logging
from typing import Any, ClassVar

import numpy as np

from fuzzy_core.classic import ClassicConfig, ClassicLayer
from fuzzy_core.compositions import alpha, alpha_0, alpha_m, alpha_T, maxmin, maxt
from fuzzy_core.fre import coat
from fuzzy_core.mbms import (
    CHANGED_EVERY_EXAMPLE_RULES,
    MBMS,
    READOUTS,
    MBMSConfig,
    winner_readout,
)
from fuzzy_core.norms import frank_t, frank_t_grad

__all__ = [
    'FUZZY_KINDS',
    'MODEL_KINDS',
    'ClassicModel',
    'ClassicOptions',
    'EyeArmModel',
    'FitSummary',
    'FuzzyOptions',
    'MaxMinModel',
    'MaxTFrankModel',
    'NotFittedError',
    'RBFModel',
    'RBFOptions',
    'cross_validate',
    'make_model',
]

_LOG = logging.getLogger(__name__)

MODEL_KINDS: tuple[str, ...] = ('classic', 'maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0',
                                'maxmin_mbms', 'mbms', 'maxt_frank', 'rbf')
#: The thesis' fuzzy kinds (the others: ``classic``, its comparison, and ``rbf``, beyond it).
FUZZY_KINDS: tuple[str, ...] = ('maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0',
                                'maxmin_mbms', 'mbms', 'maxt_frank')


class NotFittedError(RuntimeError):
    """Raised when a model is used before it has seen any example."""


@dataclass
class FitSummary:
    """What :meth:`EyeArmModel.fit` did.

    Attributes
    ----------
    epochs : int
        Passes through the data (1 for the one-pass fuzzy models, plus the refinement
        epochs of ``maxt_frank``).
    train_rmse : numpy.ndarray, shape (n,)
        Root mean squared error per output on the training set, in the [0, 1] target scale.
    history : list of float
        Overall training RMSE after each epoch, in target units, of the outputs before
        they are clipped to [0, 1] (so the last entry can exceed ``train_rmse``).
    """

    epochs: int
    train_rmse: np.ndarray
    history: list[float] = field(default_factory=list)


# -- options ---------------------------------------------------------------------------
@dataclass
class ClassicOptions:
    """Options of the ``classic`` model (Appendix G neuron, sec. 6.2 training).

    Attributes
    ----------
    epochs : int
        Batch epochs (8000 in the thesis).
    lr : float
        Initial learning rate.
    momentum : float
        Momentum constant.
    compressed_output : bool
        Train on targets in [0.25, 0.75] (footnote 4 of sec. 6.2).
    seed : int
        Seed of the weight initialisation.
    weight_decay : float
        L2 penalty on the weights (:class:`~fuzzy_core.classic.ClassicConfig`); 0 (the
        thesis' plain batch GD) by default.
    """

    epochs: int = 8000
    lr: float = 0.01
    momentum: float = 0.95
    compressed_output: bool = False
    seed: int = 0
    weight_decay: float = 0.0

    def to_config(self) -> ClassicConfig:
        """Build the (validated) :class:`~fuzzy_core.classic.ClassicConfig`."""
        return ClassicConfig(epochs=self.epochs, lr=self.lr, momentum=self.momentum,
                             compressed_output=bool(self.compressed_output), seed=self.seed,
                             weight_decay=float(self.weight_decay))

    def __post_init__(self) -> None:
        """Validate through :class:`ClassicConfig`."""
        self.to_config()


@dataclass
class FuzzyOptions:
    """Options of the fuzzy models.

    Attributes
    ----------
    coat_margin : float
        Fraction of the COAT band ``(MAX_k MIN_i X, MIN_k MAX_i X)`` left free at each end
        (passed to :func:`fuzzy_core.fre.coat`), in [0, 0.5).
    band : tuple of float or None
        Fixed COAT band ``(lo, hi)``: target 0 maps to ``lo`` and 1 to ``hi``.  None
        (default) derives the band from the images seen (eq. 6.3).
    threshold : float
        MBMS 'darker'/'same' level (0.04 in the thesis).
    s : float
        Frank parameter of ``maxt_frank`` (default 10, see Notes of
        :class:`MaxTFrankModel`).
    refine_epochs : int
        ``maxt_frank`` only: gradient-descent epochs refining the greatest solution.
    refine_lr : float
        Learning rate of the refinement.
    mbms_readout : str
        ``mbms`` only: 'maxmin' (MAX-MIN composition of the MBMS weights, the default: the
        MATLAB ``mbms`` gives "an approximate solution for MAX-MIN FRE") or 'winner' (the
        weight of the synapse with the largest ``min(x_i, w_i)``, as the C listing
        ``outmbms`` outputs); see :mod:`fuzzy_core.mbms`.
    mbms_changed_every_example : str
        MBMS reset rule for pixels that changed in every example (``mbms`` and
        ``maxmin_mbms``): 'n_examples' (Fig. 6.18, the default) or 'max_counter' (the
        listing's ``s(i) == max(s)``).
    """

    coat_margin: float = 0.05
    band: tuple[float, float] | None = None
    threshold: float = 0.04
    s: float = 10.0
    refine_epochs: int = 0
    refine_lr: float = 0.05
    mbms_readout: str = 'maxmin'
    mbms_changed_every_example: str = 'n_examples'

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not 0.0 <= float(self.coat_margin) < 0.5:
            raise ValueError(f'coat_margin must be in [0, 0.5), got {self.coat_margin}')
        if self.band is not None:
            band = tuple(float(v) for v in self.band)
            if len(band) != 2 or not 0.0 <= band[0] < band[1] <= 1.0:
                raise ValueError(f'band must be (lo, hi) with 0 <= lo < hi <= 1, got {self.band}')
            self.band = (band[0], band[1])
        self.mbms_config()
        if self.mbms_readout not in READOUTS:
            raise ValueError(f'mbms_readout must be one of {list(READOUTS)}, got '
                             f'{self.mbms_readout!r}')
        if not np.isfinite(self.s) or self.s <= 0 or self.s == 1.0:
            raise ValueError(f's must be a finite number > 0 and != 1, got {self.s}')
        if isinstance(self.refine_epochs, bool) or not isinstance(self.refine_epochs,
                                                                  (int, np.integer)):
            raise TypeError(f'refine_epochs must be an int, got '
                            f'{type(self.refine_epochs).__name__}')
        if self.refine_epochs < 0:
            raise ValueError(f'refine_epochs must be >= 0, got {self.refine_epochs}')
        if not np.isfinite(self.refine_lr) or self.refine_lr <= 0:
            raise ValueError(f'refine_lr must be a finite number > 0, got {self.refine_lr}')

    def mbms_config(self) -> MBMSConfig:
        """The (validated) :class:`~fuzzy_core.mbms.MBMSConfig` of these options.

        Returns
        -------
        MBMSConfig
            Threshold and reset rule.

        Examples
        --------
        >>> FuzzyOptions(mbms_changed_every_example='max_counter').mbms_config().threshold
        0.04
        """
        if self.mbms_changed_every_example not in CHANGED_EVERY_EXAMPLE_RULES:
            raise ValueError(f'mbms_changed_every_example must be one of '
                             f'{list(CHANGED_EVERY_EXAMPLE_RULES)}, got '
                             f'{self.mbms_changed_every_example!r}')
        return MBMSConfig(threshold=self.threshold,
                          changed_every_example=self.mbms_changed_every_example)


@dataclass
class RBFOptions:
    """Options of the ``rbf`` model (beyond the thesis).

    Attributes
    ----------
    width : float
        Width of the Gaussians as a multiple of the median distance between the training
        images (> 0): small widths interpolate only between near neighbours, large ones
        smooth towards an affine map.
    ridge : float
        Tikhonov regularisation of the output weights (>= 0; 0 interpolates the training
        examples exactly when the Gram matrix is regular).
    """

    width: float = 1.0
    ridge: float = 1e-3

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not np.isfinite(self.width) or self.width <= 0:
            raise ValueError(f'width must be a finite number > 0, got {self.width}')
        if not np.isfinite(self.ridge) or self.ridge < 0:
            raise ValueError(f'ridge must be a finite number >= 0, got {self.ridge}')


# -- validation helpers ----------------------------------------------------------------
def _unit_matrix(name: str, value: Any, width: int | None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f'{name} must be a 2-D array (p, {"m" if name == "X" else "n"}), '
                         f'got shape {arr.shape}')
    if arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ValueError(f'{name} must have at least one row and one column, got shape '
                         f'{arr.shape}')
    if width is not None and arr.shape[1] != width:
        raise ValueError(f'{name} must have {width} columns, got shape {arr.shape}')
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
        raise ValueError(f'{name} must contain finite values in [0, 1]')
    return arr


def _pair(X: Any, Y: Any, n_inputs: int | None, n_outputs: int | None
          ) -> tuple[np.ndarray, np.ndarray]:
    X = _unit_matrix('X', X, n_inputs)
    Y = _unit_matrix('Y', Y, n_outputs)
    if X.shape[0] != Y.shape[0]:
        raise ValueError(f'X and Y must have the same number of rows, got {X.shape[0]} and '
                         f'{Y.shape[0]}')
    return X, Y


def _rmse(P: np.ndarray, Y: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean((P - Y) ** 2, axis=0))


# -- base class ------------------------------------------------------------------------
class EyeArmModel:
    """Base class: one neuron per output joint, images (p, m) to commands (p, n).

    Subclasses set ``kind`` and implement ``_fit``, ``_partial_fit``, ``_predict``,
    ``_weights``, ``_state`` and ``_restore``.  Use :func:`make_model` to build one.

    Attributes
    ----------
    kind : str
        One of :data:`MODEL_KINDS`.
    n_inputs : int or None
        Number of pixels m, fixed by the first example.
    n_outputs : int or None
        Number of joints n, fixed by the first example.
    """

    kind: ClassVar[str] = ''
    options_class: ClassVar[type] = FuzzyOptions

    def __init__(self, **options: Any) -> None:
        names = {f.name for f in fields(self.options_class)}
        unknown = sorted(set(options) - names)
        if unknown:
            raise TypeError(f'unknown option(s) {unknown} for kind {self.kind!r}; accepted: '
                            f'{sorted(names)}')
        self.options = self.options_class(**options)
        self.n_inputs: int | None = None
        self.n_outputs: int | None = None

    def __repr__(self) -> str:
        return (f'{type(self).__name__}(kind={self.kind!r}, n_inputs={self.n_inputs}, '
                f'n_outputs={self.n_outputs})')

    # public API ------------------------------------------------------------------------
    def fit(self, X: np.ndarray, Y: np.ndarray) -> FitSummary:
        """Learn from scratch on a whole training set.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Eye images, flattened, in [0, 1] (1 = black).
        Y : numpy.ndarray, shape (p, n)
            Normalised joint commands in [0, 1].

        Returns
        -------
        FitSummary
            Epochs, training RMSE per output and per-epoch history.

        Examples
        --------
        >>> model = make_model('maxmin_alpha')
        >>> X = np.array([[0.9, 0.05], [0.05, 0.9]])
        >>> summary = model.fit(X, np.array([[0.2], [0.8]]))
        >>> summary.epochs
        1
        """
        X, Y = _pair(X, Y, None, None)
        previous = (self.n_inputs, self.n_outputs)
        self.n_inputs, self.n_outputs = X.shape[1], Y.shape[1]
        try:
            epochs, history = self._fit(X, Y)
        except Exception:
            self.n_inputs, self.n_outputs = previous
            raise
        rmse = _rmse(self.predict(X), Y)
        if not history:
            history = [float(np.sqrt(np.mean(rmse ** 2)))]
        return FitSummary(epochs=epochs, train_rmse=rmse, history=history)

    def partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        """Learn one more example.

        Parameters
        ----------
        x : numpy.ndarray, shape (m,)
            One eye image, flattened, in [0, 1].
        y : numpy.ndarray, shape (n,)
            Its joint commands in [0, 1].

        Examples
        --------
        >>> model = make_model('maxmin_alpha', band=(0.2, 0.6))
        >>> model.partial_fit(np.array([0.9, 0.0]), np.array([0.5]))
        >>> model.partial_fit(np.array([0.0, 0.9]), np.array([1.0]))
        >>> model.predict(np.array([0.0, 0.9])).round(6).tolist()
        [1.0]
        """
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or y.ndim != 1:
            raise ValueError(f'x and y must be 1-D (m,) and (n,), got shapes {x.shape} and '
                             f'{y.shape}')
        X, Y = _pair(x[None, :], y[None, :], self.n_inputs, self.n_outputs)
        previous = (self.n_inputs, self.n_outputs)
        if self.n_inputs is None:
            self.n_inputs, self.n_outputs = X.shape[1], Y.shape[1]
        try:
            self._partial_fit(X[0], Y[0])
        except Exception:
            self.n_inputs, self.n_outputs = previous
            raise

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Predict joint commands.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m) or (m,)
            Eye images in [0, 1].

        Returns
        -------
        numpy.ndarray, shape (p, n) or (n,)
            Commands in [0, 1]; 1-D for a single 1-D image.

        Examples
        --------
        >>> model = make_model('maxmin_alpha_m')
        >>> _ = model.fit(np.array([[0.9, 0.05], [0.05, 0.9]]), np.array([[0.0], [1.0]]))
        >>> model.predict(np.array([[0.9, 0.05], [0.05, 0.9]])).round(6).tolist()
        [[0.0], [1.0]]
        """
        self._check_fitted()
        arr = np.asarray(X, dtype=float)
        single = arr.ndim == 1
        X2 = _unit_matrix('X', arr[None, :] if single else arr, self.n_inputs)
        out = np.clip(self._predict(X2), 0.0, 1.0)
        return out[0] if single else out

    @property
    def weights(self) -> np.ndarray:
        """Weights, shape (m, n), for display as weight maps (one column per joint)."""
        self._check_fitted()
        return self._weights().copy()

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Every parameter and state as plain arrays (no objects, safe for npz).

        Returns
        -------
        dict of str to numpy.ndarray
            ``kind`` (str), ``options`` (JSON str), ``n_inputs``, ``n_outputs`` (int, -1
            when unset) and the model state.
        """
        d = {
            'kind': np.array(self.kind),
            'options': np.array(json.dumps(asdict(self.options), sort_keys=True)),
            'n_inputs': np.array(-1 if self.n_inputs is None else self.n_inputs),
            'n_outputs': np.array(-1 if self.n_outputs is None else self.n_outputs),
        }
        if self._is_fitted():
            for key, value in self._state().items():
                d['state_' + key] = np.asarray(value)
        return d

    @classmethod
    def from_arrays(cls, d: dict[str, np.ndarray]) -> EyeArmModel:
        """Rebuild a model from :meth:`to_arrays` output.

        Parameters
        ----------
        d : dict of str to numpy.ndarray
            Arrays as written by :meth:`to_arrays`.

        Returns
        -------
        EyeArmModel
            A model of the stored kind, with the stored state.
        """
        for key in ('kind', 'options', 'n_inputs', 'n_outputs'):
            if key not in d:
                raise ValueError(f'model arrays are missing {key!r}')
        kind = str(np.asarray(d['kind']))
        if kind not in _REGISTRY:
            raise ValueError(f'unknown model kind {kind!r}; known kinds: {list(MODEL_KINDS)}')
        try:
            options = json.loads(str(np.asarray(d['options'])))
        except json.JSONDecodeError as exc:
            raise ValueError(f'model options are not valid JSON: {exc}') from exc
        if not isinstance(options, dict):
            raise ValueError('model options must be a JSON object')
        if options.get('band') is not None:
            options['band'] = tuple(options['band'])
        model = _REGISTRY[kind](**options)
        m, n = int(d['n_inputs']), int(d['n_outputs'])
        if m >= 1 and n >= 1:
            state = {k[len('state_'):]: np.asarray(v) for k, v in d.items()
                     if k.startswith('state_')}
            model.n_inputs, model.n_outputs = m, n
            try:
                model._restore(state)
            except (KeyError, TypeError, IndexError) as exc:
                raise ValueError(f'model state of kind {kind!r} is incomplete or malformed: '
                                 f'{exc!r}') from exc
        return model

    # subclass hooks ----------------------------------------------------------------------
    def _is_fitted(self) -> bool:
        raise NotImplementedError

    def _check_fitted(self) -> None:
        if not self._is_fitted():
            raise NotFittedError(f'{self.kind} model is not fitted: call fit(X, Y) or '
                                 f'partial_fit(x, y) first')

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        raise NotImplementedError

    def _partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        raise NotImplementedError

    def _predict(self, X: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _weights(self) -> np.ndarray:
        raise NotImplementedError

    def _state(self) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        raise NotImplementedError


# -- classic ---------------------------------------------------------------------------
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


# -- radial basis functions (beyond the thesis) -----------------------------------------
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


_REGISTRY: dict[str, type[EyeArmModel]] = {
    'classic': ClassicModel,
    'maxt_frank': MaxTFrankModel,
    'rbf': RBFModel,
}
for _kind in ('maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0', 'maxmin_mbms', 'mbms'):
    _REGISTRY[_kind] = type(f'MaxMinModel_{_kind}', (MaxMinModel,), {'kind': _kind})


def make_model(kind: str, **options: Any) -> EyeArmModel:
    """Build an eye-arm model of the given kind.

    Parameters
    ----------
    kind : str
        One of :data:`MODEL_KINDS`.
    **options
        ``classic``: epochs, lr, momentum, compressed_output, seed, weight_decay
        (:class:`ClassicOptions`).  Fuzzy kinds: coat_margin, band, threshold, s,
        refine_epochs, refine_lr, mbms_readout, mbms_changed_every_example
        (:class:`FuzzyOptions`).  ``rbf``: width, ridge
        (:class:`RBFOptions`).

    Returns
    -------
    EyeArmModel
        An unfitted model.

    Raises
    ------
    ValueError
        For an unknown kind (the message lists :data:`MODEL_KINDS`) or a bad option value.
    TypeError
        For an option the kind does not accept.

    Examples
    --------
    >>> make_model('classic', epochs=100).kind
    'classic'
    """
    if not isinstance(kind, str) or kind not in _REGISTRY:
        raise ValueError(f'unknown model kind {kind!r}; accepted: {list(MODEL_KINDS)}')
    return _REGISTRY[kind](**options)


def cross_validate(kind: str, X: Any, Y: Any, k: int = 5, **options: Any) -> np.ndarray:
    """k-fold cross-validated RMSE per joint of a model kind on examples.

    Parameters
    ----------
    kind : str
        One of :data:`MODEL_KINDS`.
    X : array_like, shape (p, m)
        Eyes in [0, 1], in the order they were taught.
    Y : array_like, shape (p, n)
        Normalised commands in [0, 1].
    k : int
        Folds, ``2 <= k <= p``.
    **options
        Model options, as for :func:`make_model`.

    Returns
    -------
    numpy.ndarray, shape (n,)
        RMSE per joint, normalised units, of the out-of-fold predictions (each example
        predicted by the model fitted on the other folds), clipped to [0, 1] as the
        models' commands are.

    Raises
    ------
    ValueError
        For a bad kind, bad examples or ``k`` outside ``[2, p]``.

    Notes
    -----
    Fold ``f`` holds examples ``f, f + k, f + 2k, ...``: the teaching poses follow a
    serpentine over the workspace (sec. 6.1.4), so every fold is spread over all of it, as
    the held-out poses are.  The estimate uses the training examples only, so a model can
    be chosen by it without looking at the test set.

    Examples
    --------
    >>> X = np.tile(np.array([[0.9, 0.1], [0.1, 0.9]]), (3, 1))
    >>> Y = np.tile(np.array([[0.2], [0.8]]), (3, 1))
    >>> cross_validate('maxmin_alpha', X, Y, k=3).round(6).tolist()
    [0.0]
    """
    X, Y = _pair(X, Y, None, None)
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 2 <= k <= len(X):
        raise ValueError(f'k must be an int in [2, {len(X)}] for {len(X)} examples, got {k!r}')
    fold = np.arange(len(X)) % k
    pred = np.zeros_like(Y)
    for f in range(k):
        inner = fold != f
        model = make_model(kind, **options)
        model.fit(X[inner], Y[inner])
        pred[~inner] = np.clip(np.asarray(model.predict(X[~inner])).reshape(-1, Y.shape[1]),
                               0.0, 1.0)
    return _rmse(pred, Y)
