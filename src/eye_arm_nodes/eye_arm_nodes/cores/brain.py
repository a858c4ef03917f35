"""The eye-arm neuron's core, without ROS: eye, examples, models, training, evaluation.

The node ``eye_arm_neuron`` converts messages and calls this; tests drive it directly.
One neuron per joint: a model maps the flattened eye (rows * cols inputs in [0, 1]) to the
normalised commands (shoulder, elbow[, z]) (thesis sec. 6.1.4, Fig. 6.4).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
import logging
import math
from pathlib import Path
import time

import numpy as np

from eye_arm_nodes.cores.memory import (
    CHECKSUM_FIELD,
    ExampleMemory,
    atomic_write_json,
    load_json_object,
    verify_json_checksum,
)
from eye_arm_nodes.cores.online import OnlineLearner
from fuzzy_core.eye_arm import MODEL_KINDS, FitProgress, cross_validate, make_model
from fuzzy_core.persistence import load_model, save_model
from rtx_sim import Eye, commands

_LOG = logging.getLogger(__name__)
#: Normalised units -> SI: shoulder and elbow span 180 degrees (pi rad); z spans the column
#: stroke (:data:`rtx_sim.commands.ZED_SPAN_M`), the ``z_span_si`` of :class:`EyeArmBrain`.
JOINT_SPANS_SI = {j: commands.joint_span(j, 'si') for j in ('shoulder', 'elbow')}
BRAIN_FILE = 'brain.json'
#: The fields of :data:`BRAIN_FILE`, as :meth:`EyeArmBrain.save` writes them.
BRAIN_FIELDS = ('format_version', 'joints', 'active', 'models', 'epochs_total', 'histories',
                'eye', CHECKSUM_FIELD)
#: Longest wait of a training for the background refit of the same kind and examples (s);
#: after it the training fits on its own.
REFIT_WAIT_S = 600.0


@dataclass
class TrainResult:
    """What training a model gave."""

    kind: str
    epochs: int
    duration: float
    rmse: np.ndarray
    history: list[float] = field(default_factory=list)
    cv_rmse: np.ndarray | None = None   # per joint, normalised; None without cross-validation


class TrainingCancelled(Exception):
    """Raised by a training's progress callback to stop it; the brain is left as it was."""


@dataclass(frozen=True)
class TrainProgress:
    """Where a training is, as :meth:`EyeArmBrain.train` hands it to its progress callback.

    Attributes
    ----------
    phase : str
        ``cross-validating fold k/K``, ``fitting`` or ``waiting for the background refit``.
    epoch, epochs : int
        Epochs done and asked of the fit that runs (0 and 0 before it reports).
    step : FitProgress or None
        The fit's own progress (its training RMSE on demand); None before it reports.
    """

    phase: str
    epoch: int = 0
    epochs: int = 0
    step: FitProgress | None = None

    def train_rmse(self) -> np.ndarray | None:
        """RMSE per joint (normalised) of the running fit on its examples; None if none."""
        return None if self.step is None else self.step.train_rmse()


#: A training's progress callback; raising :class:`TrainingCancelled` in it stops the training.
TrainCallback = Callable[[TrainProgress], None]
#: How often a training with a progress callback looks up from waiting for a refit (s).
_WAIT_SLICE_S = 0.2


def _phase(phase: str, step: FitProgress | None) -> TrainProgress:
    if step is None:
        return TrainProgress(phase)
    return TrainProgress(phase, step.epoch, step.epochs, step)


@dataclass
class EvalResult:
    """Errors of a model on a set of examples, per joint, in normalised units."""

    kind: str
    which: str
    n: int
    rmse: np.ndarray
    max_error: np.ndarray
    predictions: np.ndarray
    targets: np.ndarray


def counted(n: int, noun: str) -> str:
    """``n`` and a noun, singular or plural: ``1 epoch``, ``3000 epochs``.

    Examples
    --------
    >>> counted(1, 'epoch'), counted(0, 'example'), counted(88, 'example')
    ('1 epoch', '0 examples', '88 examples')
    """
    return f'{n} {noun}' if n == 1 else f'{n} {noun}s'


def si_text(joints, values_si) -> str:
    """Errors in SI units as text: degrees for shoulder and elbow, millimetres for z.

    Examples
    --------
    >>> si_text(('shoulder', 'elbow', 'z'), [math.pi / 180, 0.5 * math.pi / 180, 0.0125])
    'shoulder 1.00 deg, elbow 0.50 deg, z 12.50 mm'
    """
    return ', '.join(f'{j} {v * 1000:.2f} mm' if j == 'z' else f'{j} {math.degrees(v):.2f} deg'
                     for j, v in zip(joints, values_si, strict=True))


def describe_known(kind: str, trained) -> str:
    """Why ``kind`` cannot be the active model (unknown, or known but not trained); '' if it can.

    Parameters
    ----------
    kind : str
        The model kind asked for.
    trained : collection of str
        The kinds trained so far.

    Examples
    --------
    >>> describe_known('klassic', ['maxmin_mbms'])[:42]
    "unknown model kind 'klassic'; known kinds:"
    >>> describe_known('classic', ['maxmin_mbms'])[:60]
    "model 'classic' is not trained; trained: maxmin_mbms. Train "
    >>> describe_known('maxmin_mbms', ['maxmin_mbms'])
    ''
    """
    if kind not in MODEL_KINDS:
        return f'unknown model kind {kind!r}; known kinds: ' + ', '.join(MODEL_KINDS)
    if kind not in trained:
        return (f'model {kind!r} is not trained; trained: '
                f'{", ".join(sorted(trained)) or "none yet"}. Train it first: ros2 service '
                'call /eye_arm/train apprentice_msgs/srv/TrainModel "{model_kind: '
                f'{kind}}}" (it becomes the active model)')
    return ''


def parse_options(names, values) -> dict:
    """Pair option names with values; integral values become int (epochs, seeds)."""
    names, values = list(names), list(values)
    if len(names) != len(values):
        raise ValueError(f'{len(names)} option names but {len(values)} values; give one value '
                         'per name')
    options = {}
    for name, value in zip(names, values, strict=True):
        if not name.isidentifier():
            raise ValueError(f'option name {name!r} is not a valid identifier')
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f'option {name} must be finite, got {value}')
        options[name] = int(value) if value.is_integer() else value
    return options


class EyeArmBrain:
    """Eye, example memory and eye-arm models of the apprentice.

    Parameters
    ----------
    joints : tuple of str
        Names of the commands the neurons output, e.g. ('shoulder', 'elbow').
    rows, cols : int
        Eye resolution (12 x 16 or 24 x 32).
    soft_light_offset : float
        Background level subtracted by the eye (thesis' soft-light option).
    z_span_si : float
        Metres spanned by the normalised z command (3D), for SI errors (default the
        column stroke of the 3D commands, :data:`rtx_sim.commands.ZED_SPAN_M`).
    online : dict or None
        Keyword arguments of the :class:`~eye_arm_nodes.cores.online.OnlineLearner` that
        learns each training example as it is added (``{}``: its defaults); None
        (the default) turns online learning off: models learn only when trained.

    Notes
    -----
    With online learning, the brain serves a command before any training: that of the
    learner's :attr:`~eye_arm_nodes.cores.online.OnlineLearner.serving` kind. Training a
    kind the learner keeps, with its options, on the examples it has learned takes the
    learner's model (the same one ``fit`` gives, without fitting again; for a refit kind
    after waiting for its refit of those examples, up to :data:`REFIT_WAIT_S`); that model
    then keeps learning the examples added later (a refit kind: when its refit lands).
    """

    def __init__(self, joints: tuple[str, ...], rows: int = 12, cols: int = 16,
                 soft_light_offset: float = 0.0,
                 z_span_si: float = commands.ZED_SPAN_M,
                 online: dict | None = None) -> None:
        self.joints = tuple(joints)
        self.eye = Eye(rows=rows, cols=cols, soft_light_offset=soft_light_offset)
        self.memory = ExampleMemory(len(self.joints))
        self.models: dict = {}
        self.active: str = ''
        self.epochs_total = 0
        self.histories: dict[str, list[float]] = {}
        self.spans_si = np.array([JOINT_SPANS_SI.get(j, z_span_si) for j in self.joints])
        self.learner = OnlineLearner(len(self.joints), **online) if online is not None \
            else None
        #: trained kinds served by the learner's (live) model
        self.tracking: set[str] = set()
        #: counts every change of examples, models or the active model (a load included)
        self.revision = 0

    def model(self, kind: str | None = None):
        """The model of ``kind`` (default the serving one) that predictions use; None if none."""
        kind = kind or self.serving_kind()
        if self.learner is not None and (kind in self.tracking or kind not in self.models):
            live = self.learner.models.get(kind)
            if live is not None:
                return live
        return self.models.get(kind)

    def serving_kind(self) -> str:
        """The active model once one is trained; before, the online learner's choice."""
        if self.active in self.models:
            return self.active
        return self.learner.serving if self.learner is not None else ''

    # ------------------------------------------------------------------ eye and prediction
    def see(self, grey: np.ndarray) -> np.ndarray:
        """Camera image (uint8, H x W) -> eye (rows x cols in [0, 1])."""
        return self.eye(grey)

    def reads(self, eye: np.ndarray) -> bool:
        """Whether the active model takes eyes of this size (True before any training).

        An eye of two stacked camera views does not fit a model trained on one view.
        """
        model = self.model()
        return model is None or model.n_inputs in (None, np.size(eye))

    def predict(self, eye: np.ndarray, kind: str | None = None) -> np.ndarray | None:
        """Command the serving (or named) model gives for an eye; None before any model."""
        model = self.model(kind)
        if model is None:
            return None
        out = np.asarray(model.predict(np.asarray(eye, dtype=np.float64).ravel()))
        return np.clip(out.ravel(), 0.0, 1.0)

    # ------------------------------------------------------------------ learning
    def add_example(self, which: str, eye: np.ndarray, command, source: str = '') -> None:
        """Store an example in the train or test set; the online learner learns a train one."""
        self.memory.add(which, eye, command, source)
        self.revision += 1
        if which == 'train' and self.learner is not None:
            X, Y = self.memory.eyes['train'][-1], self.memory.commands['train'][-1]
            self.learner.add(X, Y)

    def clear_examples(self, which: str) -> None:
        """Forget a set of examples (``train``, ``test`` or ``all``); the learner's with train."""
        self.memory.clear(which)
        self.revision += 1
        if which in ('train', 'all') and self.learner is not None:
            self.learner.reset()

    def train(self, kind: str, options: dict | None = None, cv_folds: int = 0,
              progress: TrainCallback | None = None) -> TrainResult:
        """Train a model of ``kind`` on the train set and make it the active one.

        Parameters
        ----------
        kind : str
            A :data:`fuzzy_core.eye_arm.MODEL_KINDS` entry.
        options : dict, optional
            Model options (:func:`fuzzy_core.eye_arm.make_model`).
        cv_folds : int
            0, or the folds of a cross-validation on the training examples run first
            (:func:`fuzzy_core.eye_arm.cross_validate`), from 2 to their number: an error
            estimate that does not look at the test set, to choose a model by.
        progress : callable, optional
            Called from the training's thread with a :class:`TrainProgress` before each
            cross-validation fold, after each epoch of a fit that learns in epochs (once
            after a one-pass fit), and every 0.2 s while waiting for a background refit.
            An exception it raises (:class:`TrainingCancelled` to cancel) stops the
            training there and propagates, and the brain is left unchanged: the previous
            models, the active one and the examples. Without it the training is the same.

        Returns
        -------
        TrainResult
            Epochs, wall time (training only; for a model taken from the online learner the
            time it spent learning these examples, :attr:`OnlineLearner.seconds`), training
            RMSE and, with ``cv_folds``, the cross-validated RMSE per joint (normalised
            units).
        """
        if kind not in MODEL_KINDS:
            raise ValueError(f'unknown model kind {kind!r}; accepted: ' + ', '.join(MODEL_KINDS))
        X, Y = self.memory.arrays('train')
        if len(X) < 2:
            raise ValueError(f'training needs at least 2 training examples, have {len(X)}')
        if cv_folds and not 2 <= cv_folds <= len(X):
            raise ValueError(f'cv_folds must be 0 or in [2, {len(X)}] for {len(X)} training '
                             f'examples, got {cv_folds}')
        model = make_model(kind, **(options or {}))   # bad options fail before any CV
        if self.learner is not None and kind in self.learner.refit_kinds and \
                self.learner.learns_with(kind, options):
            # the background refit of these examples is the fit asked for: wait for it
            if progress is None:
                self.learner.wait_refit(kind, REFIT_WAIT_S)
            else:       # in slices, so that the callback can stop the wait
                deadline = time.monotonic() + REFIT_WAIT_S
                while not self.learner.wait_refit(kind, _WAIT_SLICE_S) and \
                        time.monotonic() < deadline:
                    progress(TrainProgress('waiting for the background refit'))
        online = self.learner.fitted(kind, X, Y, options) if self.learner is not None \
            else None
        if online is not None and cv_folds == self.learner.cv_folds and \
                np.all(np.isfinite(self.learner.cv[kind])):
            cv_rmse = self.learner.cv[kind].copy()   # the same k-fold CV, already run
        else:
            on_fold = None if progress is None else (
                lambda f, k, step: progress(_phase(f'cross-validating fold {f + 1}/{k}', step)))
            cv_rmse = cross_validate(kind, X, Y, k=int(cv_folds), progress=on_fold,
                                     **(options or {})) if cv_folds else None
        if online is not None:
            # the time it took to learn these examples: its one-pass updates, or its refit
            model, summary, duration = online
            if progress is not None:
                epochs = int(getattr(summary, 'epochs', 1))
                progress(TrainProgress('fitting', epochs, epochs))
            self.tracking.add(kind)
        else:
            start = time.perf_counter()
            summary = model.fit(X, Y, None if progress is None else (
                lambda step: progress(_phase('fitting', step))))
            duration = time.perf_counter() - start
            self.tracking.discard(kind)
        self.models[kind] = model
        self.active = kind
        self.revision += 1
        self.histories[kind] = [float(v) for v in getattr(summary, 'history', [])]
        epochs = int(getattr(summary, 'epochs', 1))
        self.epochs_total += epochs
        rmse = np.asarray(getattr(summary, 'train_rmse', self.evaluate('train').rmse))
        _LOG.info('trained %s on %s in %.2f s (%s)', kind, counted(len(X), 'example'),
                  duration, counted(epochs, 'epoch'))
        return TrainResult(kind, epochs, duration, rmse,
                           list(getattr(summary, 'history', [])), cv_rmse)

    def select(self, kind: str) -> None:
        """Make an already trained model the active one; ``ValueError`` saying why not."""
        problem = describe_known(kind, self.models)
        if problem:
            raise ValueError(problem)
        self.active = kind
        self.revision += 1

    def evaluate(self, which: str = 'test', kind: str | None = None) -> EvalResult:
        """Errors of the active (or named) model on a set, per joint."""
        kind = kind or self.active
        model = self.model(kind) if kind in self.models else None
        if model is None:
            raise ValueError('no trained model to evaluate; train one first')
        X, Y = self.memory.arrays(which)
        if len(X) == 0:
            raise ValueError(f'the {which} set is empty')
        P = np.clip(np.asarray(model.predict(X)).reshape(Y.shape), 0.0, 1.0)
        err = P - Y
        return EvalResult(kind, which, len(X), np.sqrt(np.mean(err ** 2, axis=0)),
                          np.abs(err).max(axis=0), P, Y)

    def to_si(self, normalised: np.ndarray) -> np.ndarray:
        """Errors in normalised units -> SI (rad for shoulder and elbow, m for z)."""
        return np.asarray(normalised) * self.spans_si

    # ------------------------------------------------------------------ memory
    def save(self, directory: Path) -> None:
        """Write examples, every trained model and the brain's state into ``directory``."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        self.memory.save(directory / 'examples.npz')
        for kind in self.models:
            save_model(directory / f'model_{kind}.npz', self.model(kind),
                       {'joints': list(self.joints)})
        atomic_write_json(directory / BRAIN_FILE, {
            'format_version': 1, 'joints': list(self.joints), 'active': self.active,
            'models': sorted(self.models), 'epochs_total': self.epochs_total,
            'histories': {k: v for k, v in self.histories.items() if k in self.models},
            'eye': [self.eye.rows, self.eye.cols]}, checksum=True)

    def load(self, directory: Path) -> None:
        """Replace examples and models by those saved in ``directory`` (all or nothing)."""
        directory = Path(directory)
        path = directory / BRAIN_FILE
        if not path.is_file():
            raise ValueError(f'{directory} holds no {BRAIN_FILE}; not a saved memory')
        state = load_json_object(path)
        unknown = sorted(set(state) - set(BRAIN_FIELDS))
        if unknown:
            raise ValueError(f'{path} has unknown fields {unknown}; accepted: '
                             f'{", ".join(BRAIN_FIELDS)}; it is refused')
        joints = state.get('joints', ())
        if not isinstance(joints, list) or tuple(joints) != self.joints:
            raise ValueError(f'{path} holds joints {joints!r}, this neuron has '
                             f'{list(self.joints)}; it is refused')
        kinds = state.get('models', [])
        if not isinstance(kinds, list) or not all(k in MODEL_KINDS for k in kinds):
            raise ValueError(f'{path}: models must be a list of model kinds '
                             f'({", ".join(MODEL_KINDS)}), got {kinds!r}; it is refused')
        epochs_total = state.get('epochs_total', 0)
        if isinstance(epochs_total, bool) or not isinstance(epochs_total, int) or \
                epochs_total < 0:
            raise ValueError(f'{path}: epochs_total must be an int >= 0, got '
                             f'{epochs_total!r}; it is refused')
        histories = state.get('histories', {})
        if not isinstance(histories, dict) or not all(
                k in kinds and isinstance(v, list) and all(
                    isinstance(x, float) and 0.0 <= x < 1e300 for x in v)
                for k, v in histories.items()):
            raise ValueError(f'{path}: histories must map model kinds to lists of finite '
                             'floats >= 0 (RMSE after each epoch), saved models only; it is '
                             'refused')
        histories = {str(k): [float(x) for x in v] for k, v in histories.items()}
        active = state.get('active', '')
        if not isinstance(active, str) or active not in ('', *kinds):
            raise ValueError(f'{path}: active must be a model kind (a string), got '
                             f"{active!r}; accepted: '' (none) or a saved model {kinds}; it "
                             'is refused')
        eye = state.get('eye', [self.eye.rows, self.eye.cols])   # absent in early memories
        if eye != [self.eye.rows, self.eye.cols]:
            raise ValueError(f'{path}: eye must be [{self.eye.rows}, {self.eye.cols}] (the '
                             f'rows and columns of the eye this neuron sees), got {eye!r}; '
                             'it is refused')
        memory = ExampleMemory.load(directory / 'examples.npz')
        if memory.n_commands != len(self.joints):
            raise ValueError(f'{directory / "examples.npz"} holds {memory.n_commands}-value '
                             f'commands, this neuron learns {len(self.joints)}; it is refused')
        models = {}
        for kind in kinds:
            loaded = load_model(directory / f'model_{kind}.npz')
            models[kind] = loaded[0] if isinstance(loaded, tuple) else loaded
        verify_json_checksum(path, state)
        self.memory, self.models = memory, models
        self.revision += 1
        self.active = active if active in models else ''
        self.epochs_total = epochs_total
        self.histories = histories
        self.tracking = set()
        if self.learner is not None:     # the learner learns the loaded examples again
            self.learner.reset()
            X, Y = memory.arrays('train')
            self.learner.learn_all(X, Y)
