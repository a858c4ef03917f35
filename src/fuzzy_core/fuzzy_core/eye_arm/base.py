"""Eye-arm models: the base class, options, fit summary, registry and cross-validation.

What every model kind shares lives here: :class:`EyeArmModel` (validation, fit,
partial_fit, predict, weights, to_arrays / from_arrays), the options of each family
(:class:`ClassicOptions`, :class:`FuzzyOptions`, :class:`RBFOptions`), :class:`FitSummary`,
the kinds (:data:`MODEL_KINDS`, :data:`FUZZY_KINDS`) and the registry behind
:func:`make_model`, which each model module fills with its classes, and
:func:`cross_validate`.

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
    EyeArmModel.fit(X, Y, progress=None) -> FitSummary
    EyeArmModel.partial_fit(x, y)
    EyeArmModel.predict(X)
    EyeArmModel.weights
    EyeArmModel.to_arrays() / EyeArmModel.from_arrays(d)
    FitProgress (what a fit's progress callback receives)

A ``progress`` callback given to ``fit`` (or to ``cross_validate``) is called between epochs
(the classic model, the refinement of ``maxt_frank``) or once after a one-pass fit; an
exception it raises stops the fit there and propagates (how a training is cancelled).
Without it, every fit runs exactly as before.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
import json
from typing import Any, ClassVar

import numpy as np

from fuzzy_core.classic import ClassicConfig
from fuzzy_core.mbms import CHANGED_EVERY_EXAMPLE_RULES, READOUTS, MBMSConfig

__all__ = [
    'FUZZY_KINDS',
    'MODEL_KINDS',
    'ClassicOptions',
    'EyeArmModel',
    'FitProgress',
    'FitSummary',
    'FuzzyOptions',
    'NotFittedError',
    'RBFOptions',
    'cross_validate',
    'make_model',
]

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


class FitProgress:
    """Where a fit is: what its ``progress`` callback receives after each epoch.

    Parameters
    ----------
    epoch : int
        Epochs done (1 for the one-pass solution).
    epochs : int
        Epochs the fit was asked for (it can stop earlier, e.g. the classic error goal).
    rmse : callable
        Returns the RMSE per output on the fit's training set, in the [0, 1] target scale,
        of the predictions (clipped to [0, 1]) of the weights at this epoch; called only
        when :meth:`train_rmse` is (so a callback that reports now and then costs little).

    Examples
    --------
    >>> step = FitProgress(3, 10, lambda: np.array([0.25, 0.5]))
    >>> step.epoch, step.epochs, step.train_rmse().tolist()
    (3, 10, [0.25, 0.5])
    """

    __slots__ = ('_rmse', '_value', 'epoch', 'epochs')

    def __init__(self, epoch: int, epochs: int, rmse: Callable[[], np.ndarray]) -> None:
        self.epoch = int(epoch)
        self.epochs = int(epochs)
        self._rmse = rmse
        self._value: np.ndarray | None = None

    def __repr__(self) -> str:
        return f'FitProgress(epoch={self.epoch}, epochs={self.epochs})'

    def train_rmse(self) -> np.ndarray:
        """RMSE per output on the training set at this epoch (computed once, on demand)."""
        if self._value is None:
            self._value = np.asarray(self._rmse(), dtype=float).copy()
        return self._value


#: A fit's progress callback: called with each :class:`FitProgress`; raising stops the fit.
ProgressCallback = Callable[[FitProgress], None]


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
    blur : float
        Standard deviation, in eye pixels, of a Gaussian blur applied to each eye image
        before any distance is taken (>= 0; 0, the default, uses the eye as it is).  See
        Notes of :class:`~fuzzy_core.eye_arm.RBFModel`.
    eye_shape : tuple of int
        ``(rows, cols)`` of one eye image, to blur it: an input of ``m = k * rows * cols``
        pixels is ``k`` such images one after the other (``k = 2``: two cameras' eyes).
    select_by_cv : bool
        Choose each joint's ``(blur, width, ridge)`` (``(blur, width)`` with ``normalised``)
        from ``cv_blurs`` x ``cv_widths`` x ``cv_ridges`` by the lowest ``cv_folds``-fold
        cross-validated error of that joint on the training examples alone (the folds of
        :func:`cross_validate`); ``blur``, ``width`` and ``ridge`` are then used only while
        there are too few examples for the folds (fewer than ``cv_folds + 2``).
    normalised : bool
        Read out by the normalised Gaussians (a weighted mean of the taught commands,
        ``sum_j phi_j(x) y_j / sum_j phi_j(x)``: a fuzzy rule base of one rule per example,
        learned in one pass) instead of solving for output weights; ``ridge`` is unused.
    cv_folds : int
        Folds of the selection (>= 2).
    cv_blurs, cv_widths, cv_ridges : tuple of float
        The grids of the selection.  ``cv_widths`` None (default) is
        :data:`RBF_CV_WIDTHS` or, with ``normalised``, :data:`RBF_CV_WIDTHS_NORMALISED`.
    """

    width: float = 1.0
    ridge: float = 1e-3
    blur: float = 0.0
    eye_shape: tuple[int, int] = (12, 16)
    select_by_cv: bool = False
    normalised: bool = False
    cv_folds: int = 5
    cv_blurs: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0)
    cv_widths: tuple[float, ...] | None = None
    cv_ridges: tuple[float, ...] = (1e-3, 1e-2, 1e-1)

    def __post_init__(self) -> None:
        """Validate the fields (lists, as options read back from JSON, become tuples)."""
        if not np.isfinite(self.width) or self.width <= 0:
            raise ValueError(f'width must be a finite number > 0, got {self.width}')
        if not np.isfinite(self.ridge) or self.ridge < 0:
            raise ValueError(f'ridge must be a finite number >= 0, got {self.ridge}')
        if not np.isfinite(self.blur) or self.blur < 0:
            raise ValueError(f'blur must be a finite number >= 0, got {self.blur}')
        shape = tuple(self.eye_shape)
        if len(shape) != 2 or not all(isinstance(v, (int, np.integer))
                                      and not isinstance(v, bool) and v >= 1 for v in shape):
            raise ValueError(f'eye_shape must be (rows, cols) of ints >= 1, got '
                             f'{self.eye_shape!r}')
        self.eye_shape = (int(shape[0]), int(shape[1]))
        for name in ('select_by_cv', 'normalised'):   # 0 / 1 from a service's numbers
            value = getattr(self, name)
            if value not in (0, 1):
                raise ValueError(f'{name} must be a bool (or 0 / 1), got {value!r}')
            setattr(self, name, bool(value))
        if isinstance(self.cv_folds, bool) or not isinstance(self.cv_folds, (int, np.integer)) \
                or self.cv_folds < 2:
            raise ValueError(f'cv_folds must be an int >= 2, got {self.cv_folds!r}')
        self.cv_folds = int(self.cv_folds)
        for name, low in (('cv_blurs', 0.0), ('cv_widths', None), ('cv_ridges', 0.0)):
            value = getattr(self, name)
            if value is None and name == 'cv_widths':
                continue
            grid = tuple(float(v) for v in np.atleast_1d(np.asarray(value, dtype=float)))
            if not grid or not all(np.isfinite(v) and (v > 0 if low is None else v >= low)
                                   for v in grid):
                bound = '> 0' if low is None else '>= 0'
                raise ValueError(f'{name} must be a non-empty sequence of finite numbers '
                                 f'{bound}, got {value!r}')
            setattr(self, name, grid)

    def width_grid(self) -> tuple[float, ...]:
        """The widths the selection tries (``cv_widths`` or the readout's default).

        Returns
        -------
        tuple of float

        Examples
        --------
        >>> RBFOptions(normalised=True).width_grid()[:2]
        (0.05, 0.1)
        """
        if self.cv_widths is not None:
            return tuple(self.cv_widths)
        return RBF_CV_WIDTHS_NORMALISED if self.normalised else RBF_CV_WIDTHS


#: Widths tried by the selection of the ``rbf`` model (multiples of the median distance).
RBF_CV_WIDTHS: tuple[float, ...] = (0.5, 1.0, 2.0, 4.0)
#: Widths tried with the normalised readout, whose good widths are several times smaller.
RBF_CV_WIDTHS_NORMALISED: tuple[float, ...] = (0.05, 0.1, 0.15, 0.2, 0.3, 0.5)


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
    def fit(self, X: np.ndarray, Y: np.ndarray,
            progress: ProgressCallback | None = None) -> FitSummary:
        """Learn from scratch on a whole training set.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Eye images, flattened, in [0, 1] (1 = black).
        Y : numpy.ndarray, shape (p, n)
            Normalised joint commands in [0, 1].
        progress : callable, optional
            Called with a :class:`FitProgress` after each epoch of the models that learn
            in epochs (``classic``; ``maxt_frank``: its one-pass solution is epoch 1, each
            refinement epoch one more), and once, as epoch 1 of 1, after a one-pass fit.
            An exception it raises stops the fit and propagates; the model is then to be
            discarded (a classic model keeps its previous weights). The fit's arithmetic
            is the same with or without it.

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
        self._progress, self._reported = progress, False
        try:
            epochs, history = self._fit(X, Y)
            if progress is not None and not self._reported:   # a one-pass fit
                progress(FitProgress(epochs, epochs, lambda: _rmse(self.predict(X), Y)))
        except Exception:
            self.n_inputs, self.n_outputs = previous
            raise
        finally:
            self._progress = None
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
    #: the progress callback of the fit that runs (None: none given, or no fit runs)
    _progress: ProgressCallback | None = None
    _reported = False

    def _report(self, epoch: int, epochs: int, rmse: Callable[[], np.ndarray]) -> None:
        """Hand the progress of an epoch to the running fit's callback, if it has one.

        ``_fit`` of a model that learns in epochs calls this after each epoch; ``rmse`` gives
        the RMSE per output on the training set (target scale, clipped predictions) of the
        weights at that epoch.
        """
        if self._progress is not None:
            self._reported = True
            self._progress(FitProgress(epoch, epochs, rmse))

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


# -- registry and cross-validation -----------------------------------------------------
#: The class of each kind; filled by :func:`_register` in the model modules.
_REGISTRY: dict[str, type[EyeArmModel]] = {}


def _register(cls: type[EyeArmModel]) -> type[EyeArmModel]:
    """Make ``cls`` the class that :func:`make_model` builds for its ``kind``.

    Parameters
    ----------
    cls : type
        A subclass of :class:`EyeArmModel` whose ``kind`` is in :data:`MODEL_KINDS`.

    Returns
    -------
    type
        ``cls`` (so that this can decorate a class).

    Raises
    ------
    ValueError
        If ``cls.kind`` is not one of :data:`MODEL_KINDS`.
    """
    if cls.kind not in MODEL_KINDS:
        raise ValueError(f'kind {cls.kind!r} of {cls.__name__} is not one of '
                         f'{list(MODEL_KINDS)}')
    _REGISTRY[cls.kind] = cls
    return cls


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
        (:class:`FuzzyOptions`).  ``rbf``: width, ridge, blur, eye_shape, select_by_cv,
        normalised, cv_folds, cv_blurs, cv_widths, cv_ridges (:class:`RBFOptions`).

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


#: A cross-validation's progress callback: ``(fold, folds, step)``, see :func:`cross_validate`.
FoldCallback = Callable[[int, int, 'FitProgress | None'], None]


def cross_validate(kind: str, X: Any, Y: Any, k: int = 5, *,
                   progress: FoldCallback | None = None, **options: Any) -> np.ndarray:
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
    progress : callable, optional
        Called as ``progress(fold, k, None)`` before fold ``fold`` (0-based) is fitted and
        as ``progress(fold, k, step)`` with each :class:`FitProgress` of that fold's fit
        (see :meth:`EyeArmModel.fit`). An exception it raises stops the cross-validation
        and propagates; so a one-pass kind stops between folds. Without it the result is
        the same.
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
        if progress is None:
            model.fit(X[inner], Y[inner])
        else:
            progress(f, k, None)
            model.fit(X[inner], Y[inner], lambda step, f=f: progress(f, k, step))
        pred[~inner] = np.clip(np.asarray(model.predict(X[~inner])).reshape(-1, Y.shape[1]),
                               0.0, 1.0)
    return _rmse(pred, Y)
