"""Online learning of the eye-arm models, without ROS (issue 18, item 1).

Every training example the neuron stores is learned at once by the one-pass fuzzy models
(:data:`ONE_PASS_KINDS`, ``partial_fit``: the thesis' incremental learning, sec. 6.3.3),
while the batch models (:data:`REFIT_KINDS`, classic and RBF) are refitted by a background
worker on the newest examples. Predictions never wait for a refit: a refit runs in the
worker, and only its finished model is swapped in.

What is published as the running cross-validated error
--------------------------------------------------------
For every kind, the k-fold cross-validated RMSE per joint of the kind on the first ``n``
training examples, with the folds of :func:`fuzzy_core.eye_arm.cross_validate` (fold ``f``
holds examples ``f, f + k, f + 2k, ...``): each example is predicted (clipped to [0, 1]) by
the model fitted on the examples of the other folds, and the RMSE is taken over these
out-of-fold predictions. It is the number the TrainModel service returns as ``cv_rmse``
with ``cv_folds = k``, so the curve and the choice of the follow model use one measure.

* One-pass kinds: the ``k`` fold models are kept and updated with ``partial_fit`` too (an
  example of fold ``g`` goes to every fold model but ``g``'s), and the out-of-fold
  predictions of the folds whose model changed are recomputed, so the figure is exact at
  every ``n >= k`` (``k + 1`` ``partial_fit`` per example and kind, and ``n`` predictions).
* Refit kinds: each background refit fits the model and runs the same cross-validation on
  the snapshot it was given; its figure belongs to that snapshot's ``n`` (the curve of a
  refit kind has a point for each refit that landed, not for every ``n``).

Before ``k`` examples there is no figure (NaN).

Scheduling of the refits: latest data wins. At most one refit of a kind runs; an example
that arrives meanwhile marks the kind pending (one flag, however many examples), and when
the running refit ends, one new refit starts on the examples of that moment. A result whose
examples were cleared since is dropped. With ``refit_growth`` g > 1 a refit is asked only
once the examples have grown by the factor g since the last refit asked (at 2, 3, 4, 5, 7,
9, 11, 14, ... examples for g = 1.25): the refits' cost over a session of n examples is then
a few times that of one fit on all n, instead of a fit for every example (each classic
refit is its 5-fold CV too: six fits), and a refit kind's model is at most a fraction
1 - 1/g of the examples behind; the one-pass kinds are always current, and a training asks
for a model of every example (:meth:`OnlineLearner.fitted` gives none that is behind).
"""
from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from dataclasses import dataclass
import logging
import threading
import time

import numpy as np

from fuzzy_core.eye_arm import FitSummary, cross_validate, make_model

_LOG = logging.getLogger(__name__)

#: The fuzzy kinds whose ``partial_fit`` learns one example at a time (one pass):
#: ``maxt_frank`` is left to TrainModel (its gradient refinement is a batch step).
ONE_PASS_KINDS: tuple[str, ...] = ('maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0',
                                   'maxmin_mbms', 'mbms')
#: The batch kinds refitted in the background.
REFIT_KINDS: tuple[str, ...] = ('classic', 'rbf')
#: Epochs of the background refits of the classic model: the main job's ``--epochs``
#: default, so that its TrainModel takes the refitted model.
ONLINE_CLASSIC_EPOCHS = 3000


@dataclass
class CurvePoint:
    """One point of a learning curve: the CV error of ``kind`` on the first ``n`` examples."""

    kind: str
    n: int
    cv_rmse: np.ndarray     # per joint, normalised units


@dataclass
class Progress:
    """The learner's state, as published (one row per kind).

    Attributes
    ----------
    n_examples : int
        Training examples learned.
    cv_folds : int
        Folds of the cross-validation.
    kinds : tuple of str
        Kinds learned online.
    n_fitted : numpy.ndarray of int, shape (kinds,)
        Examples each kind's current model (and its figure) was fitted on.
    cv_rmse : numpy.ndarray, shape (kinds, joints)
        Cross-validated RMSE (normalised units; NaN where none yet).
    serving : str
        The kind :meth:`OnlineLearner.serving_kind` names ('' when none).
    """

    n_examples: int
    cv_folds: int
    kinds: tuple[str, ...]
    n_fitted: np.ndarray
    cv_rmse: np.ndarray
    serving: str

    @property
    def current(self) -> np.ndarray:
        """Whether each kind's model has learned every example."""
        return self.n_fitted == self.n_examples


def refit(kind: str, X: np.ndarray, Y: np.ndarray, options: dict, cv_folds: int):
    """Fit ``kind`` on ``(X, Y)`` and cross-validate it: the background worker's job.

    Returns
    -------
    tuple
        (model, :class:`~fuzzy_core.eye_arm.FitSummary`, CV RMSE per joint or None when
        there are fewer examples than folds, seconds the fit took (the CV not included)).
    """
    model = make_model(kind, **options)
    start = time.perf_counter()
    summary = model.fit(X, Y)
    seconds = time.perf_counter() - start
    cv = cross_validate(kind, X, Y, k=cv_folds, **options) if len(X) >= cv_folds else None
    return model, summary, cv, seconds


def copy_model(model):
    """An independent copy of a model, through its plain-array state."""
    return type(model).from_arrays(model.to_arrays())


class OnlineLearner:
    """Learns each training example as it arrives; refits the batch models in the background.

    Parameters
    ----------
    n_outputs : int
        Commands per example (2 or 3).
    online_kinds : sequence of str
        One-pass kinds learned by ``partial_fit`` (a subset of :data:`ONE_PASS_KINDS`).
    refit_kinds : sequence of str
        Kinds refitted in the background (a subset of :data:`REFIT_KINDS`).
    cv_folds : int
        Folds of the running cross-validation, >= 2.
    options : dict, optional
        Model options per kind (``{'classic': {'epochs': 3000}}``); default options
        otherwise.
    executor : concurrent.futures.Executor, optional
        Runs the refits (``submit(fn, *args) -> Future``); default one worker thread.
    on_refit : callable, optional
        ``on_refit(kind, model, summary)``, called from the worker when a refit lands.
    refit_growth : float
        >= 1: a refit is asked when the examples have grown by this factor since the last
        one asked (1: at every example); see the module docstring.
    """

    def __init__(self, n_outputs: int, online_kinds=ONE_PASS_KINDS, refit_kinds=REFIT_KINDS,
                 cv_folds: int = 5, options: dict | None = None,
                 executor: Executor | None = None,
                 on_refit: Callable | None = None, refit_growth: float = 1.0) -> None:
        if isinstance(refit_growth, bool) or not isinstance(refit_growth, (int, float)) or \
                not 1.0 <= refit_growth <= 100.0:
            raise ValueError(f'refit_growth must be a number from 1 to 100, got '
                             f'{refit_growth!r}')
        self.refit_growth = float(refit_growth)
        online_kinds, refit_kinds = tuple(online_kinds), tuple(refit_kinds)
        for kind in online_kinds:
            if kind not in ONE_PASS_KINDS:
                raise ValueError(f'{kind!r} is not a one-pass kind; accepted: '
                                 + ', '.join(ONE_PASS_KINDS))
        for kind in refit_kinds:
            if kind not in REFIT_KINDS:
                raise ValueError(f'{kind!r} cannot be refitted in the background; accepted: '
                                 + ', '.join(REFIT_KINDS))
        if isinstance(cv_folds, bool) or not isinstance(cv_folds, (int, np.integer)) or \
                cv_folds < 2:
            raise ValueError(f'cv_folds must be an int >= 2, got {cv_folds!r}')
        self.n_outputs = int(n_outputs)
        self.online_kinds, self.refit_kinds = online_kinds, refit_kinds
        self.kinds = online_kinds + refit_kinds
        self.cv_folds = int(cv_folds)
        self.options = {k: dict((options or {}).get(k, {})) for k in self.kinds}
        for kind in self.kinds:
            make_model(kind, **self.options[kind])   # bad options fail here
        self._executor = executor
        self.on_refit = on_refit
        self._lock = threading.RLock()
        self._landing = threading.Condition(self._lock)   # notified when a refit lands
        self._reset_state()

    def _reset_state(self) -> None:
        self._X: list[np.ndarray] = []
        self._Y: list[np.ndarray] = []
        self.models: dict = {}
        self._summaries: dict[str, FitSummary] = {}
        #: seconds each kind's model took to learn what it knows: the sum of its one-pass
        #: updates, or the fit of the refit that is installed (CV and the fold models aside)
        self.seconds = {k: 0.0 for k in self.kinds}
        self.n_fitted = {k: 0 for k in self.kinds}
        self.cv = {k: np.full(self.n_outputs, np.nan) for k in self.kinds}
        self.curve: list[CurvePoint] = []
        self._folds = {k: [make_model(k, **self.options[k]) for _ in range(self.cv_folds)]
                       for k in self.online_kinds}
        self._oof = {k: [] for k in self.online_kinds}   # out-of-fold predictions
        self._running: dict[str, Future | None] = {k: None for k in self.refit_kinds}
        self._pending: set[str] = set()
        #: examples when each refit kind's last refit was asked (refit_growth)
        self._asked = {k: 0 for k in self.refit_kinds}
        self._generation = getattr(self, '_generation', 0) + 1
        self.refit_errors: list[str] = []
        #: one-pass kinds that refused an example (why), left out until :meth:`reset`
        self.failed: dict[str, str] = {}
        #: the kind :meth:`serving_kind` named after the last change (read without the lock)
        self.serving = ''

    # ------------------------------------------------------------------ data
    @property
    def n_examples(self) -> int:
        """Training examples learned."""
        return len(self._X)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(X, Y) of the examples learned, in order (copies)."""
        with self._lock:
            if not self._X:
                return np.zeros((0, 0)), np.zeros((0, self.n_outputs))
            return np.stack(self._X), np.stack(self._Y)

    def reset(self) -> None:
        """Forget every example, model and curve point (a running refit's result is dropped)."""
        with self._lock:
            self._reset_state()

    def add(self, x, y) -> None:
        """Learn one training example.

        Parameters
        ----------
        x : array_like, shape (m,) or eye shape
            The eye, in [0, 1] (flattened here).
        y : array_like, shape (n_outputs,)
            Its normalised commands.

        A one-pass kind that refuses the example (its ``partial_fit`` raises ``ValueError``)
        is left out from then on (:attr:`failed` says why), the others go on.
        """
        x = np.asarray(x, dtype=np.float64).ravel()
        y = np.asarray(y, dtype=np.float64).ravel()
        if y.size != self.n_outputs:
            raise ValueError(f'command has {y.size} values; the learner learns '
                             f'{self.n_outputs}')
        if self._X and x.size != self._X[0].size:
            raise ValueError(f'eye of {x.size} cells does not match the {self._X[0].size} '
                             'of the examples learned; reset the learner to change resolution')
        with self._lock:
            i = len(self._X)
            self._X.append(x)
            self._Y.append(y)
            n = i + 1
            for kind in self.online_kinds:
                if kind in self.failed:
                    continue
                try:
                    self._learn_one_pass(kind, i, x, y)
                except ValueError as exc:   # e.g. COAT refuses the images: the kind stops
                    self.failed[kind] = f'{kind} refused example {n}: {exc}'
                    self.models.pop(kind, None)
                    self.n_fitted[kind] = 0
                    self.cv[kind] = np.full(self.n_outputs, np.nan)
                    _LOG.warning('online learning of %s stops until the examples are '
                                 'cleared: %s', kind, self.failed[kind])
            for kind in self.refit_kinds:
                if n >= 2 and n >= self.refit_growth * self._asked[kind]:
                    self._asked[kind] = n
                    self._request_refit(kind)
            self.serving = self.serving_kind()

    def learn_all(self, X, Y) -> None:
        """Learn examples in order (e.g. those of a loaded memory)."""
        for x, y in zip(np.asarray(X), np.asarray(Y), strict=True):
            self.add(x, y)

    def _learn_one_pass(self, kind: str, i: int, x: np.ndarray, y: np.ndarray) -> None:
        k = self.cv_folds
        model = self.models.get(kind)
        if model is None:
            model = make_model(kind, **self.options[kind])
        start = time.perf_counter()
        model.partial_fit(x, y)
        self.seconds[kind] += time.perf_counter() - start
        self.models[kind] = model
        n = i + 1
        self.n_fitted[kind] = n
        folds, oof = self._folds[kind], self._oof[kind]
        g = i % k
        oof.append(np.full(self.n_outputs, np.nan))
        for f in range(k):
            if f != g:
                folds[f].partial_fit(x, y)
        X = np.stack(self._X)
        for f in range(k):
            held = np.arange(f, n, k)
            if len(held) == 0 or n - len(held) == 0:   # no example to predict, or no model
                continue
            if f == g:                   # its model did not change: only the new example
                held = held[-1:]
            P = np.clip(np.asarray(folds[f].predict(X[held])).reshape(len(held), -1),
                        0.0, 1.0)
            for row, j in zip(P, held, strict=True):
                oof[j] = row
        if n >= k:
            P = np.stack(oof)
            Y = np.stack(self._Y)
            cv = np.sqrt(np.mean((P - Y) ** 2, axis=0))
            self.cv[kind] = cv
            self.curve.append(CurvePoint(kind, n, cv.copy()))

    # ------------------------------------------------------------------ background refits
    def _request_refit(self, kind: str) -> None:
        if self._running[kind] is not None:
            self._pending.add(kind)     # one flag: the next refit takes the newest data
            return
        self._submit(kind)

    def _submit(self, kind: str) -> None:
        X, Y = np.stack(self._X), np.stack(self._Y)
        if self._executor is None:
            self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix='refit')
        future = self._executor.submit(refit, kind, X, Y, self.options[kind], self.cv_folds)
        self._running[kind] = future
        n, generation = len(X), self._generation
        future.add_done_callback(
            lambda fut, kind=kind, n=n, gen=generation: self._landed(kind, n, gen, fut))

    def _landed(self, kind: str, n: int, generation: int, future: Future) -> None:
        """A refit ended (worker thread): install its model, start the pending one."""
        installed = None
        with self._lock:
            if generation != self._generation:
                return                       # the examples were cleared since
            self._running[kind] = None
            try:
                model, summary, cv, seconds = future.result()
            except Exception as exc:  # noqa: BLE001 - logged, the old model stays
                self.refit_errors.append(f'{kind} on {n} examples: {exc}')
                _LOG.warning('background refit of %s on %d examples failed: %s', kind, n, exc)
            else:
                if n > self.n_fitted[kind]:
                    self.models[kind] = model
                    self._summaries[kind] = summary
                    self.seconds[kind] = float(seconds)
                    self.n_fitted[kind] = n
                    if cv is not None:
                        self.cv[kind] = np.asarray(cv, dtype=float)
                        self.curve.append(CurvePoint(kind, n, self.cv[kind].copy()))
                    installed = (kind, model, summary)
                    self.serving = self.serving_kind()
            if kind in self._pending:
                self._pending.discard(kind)
                try:
                    self._submit(kind)
                except RuntimeError as exc:   # the worker is shut down (the node ends)
                    _LOG.info('no refit of %s: %s', kind, exc)
            self._landing.notify_all()
        if installed is not None and self.on_refit is not None:
            self.on_refit(*installed)

    def refitting(self, kind: str) -> bool:
        """Whether a refit of ``kind`` is running or pending."""
        with self._lock:
            return self._running.get(kind) is not None or kind in self._pending

    def learns_with(self, kind: str, options: dict | None) -> bool:
        """Whether ``kind`` is learned online with these options (defaults filled in)."""
        if kind not in self.kinds:
            return False
        try:
            return make_model(kind, **(options or {})).options == \
                make_model(kind, **self.options[kind]).options
        except (TypeError, ValueError):
            return False

    def wait_refit(self, kind: str, timeout: float | None = None) -> bool:
        """Wait until no refit of ``kind`` runs or is pending (not from the image thread).

        Returns
        -------
        bool
            Whether it is so (False after ``timeout`` seconds).
        """
        with self._landing:
            return self._landing.wait_for(
                lambda: self._running.get(kind) is None and kind not in self._pending,
                timeout)

    def close(self, wait: bool = True) -> None:
        """Stop the default worker; pending refits are dropped.

        Parameters
        ----------
        wait : bool
            Wait for a running refit to end (else it ends unseen in its thread).
        """
        if isinstance(self._executor, ThreadPoolExecutor):
            self._executor.shutdown(wait=wait, cancel_futures=True)

    # ------------------------------------------------------------------ serving
    def serving_kind(self) -> str:
        """The kind to serve before any training: lowest mean CV error among the current.

        Models that have learned every example are preferred; among them the lowest mean
        CV RMSE over joints wins (ties and no figure yet: the order of :attr:`kinds`).
        '' when no model exists.
        """
        with self._lock:
            n = self.n_examples
            ready = [k for k in self.kinds if k in self.models and self.n_fitted[k] == n] \
                or [k for k in self.kinds if k in self.models]
            if not ready:
                return ''

            def score(kind: str) -> tuple[float, int]:
                mean = float(np.mean(self.cv[kind]))
                return (mean if np.isfinite(mean) else np.inf, self.kinds.index(kind))

            return min(ready, key=score)

    def fitted(self, kind: str, X: np.ndarray, Y: np.ndarray, options: dict | None = None):
        """A copy of the online model of ``kind`` if it is what ``fit(X, Y)`` would give.

        That is when ``kind`` is learned online with these options and its model has learned
        exactly ``(X, Y)``, in order.

        Returns
        -------
        tuple or None
            (model copy, FitSummary, seconds it took to learn: :attr:`seconds`) or None
            (then fit it).
        """
        with self._lock:
            model = self.models.get(kind)
            if model is None or kind not in self.kinds or \
                    self.n_fitted[kind] != len(X) or len(X) != self.n_examples:
                return None
            if not self.learns_with(kind, options):
                return None
            Xo, Yo = self.arrays()
            if Xo.shape != np.shape(X) or not (np.array_equal(Xo, X) and
                                               np.array_equal(Yo, Y)):
                return None
            copy = copy_model(model)
            summary = self._summaries.get(kind)
            seconds = self.seconds[kind]
        if summary is None:     # one pass: what fit reports for these kinds
            rmse = np.sqrt(np.mean((copy.predict(X) - Y) ** 2, axis=0))
            summary = FitSummary(epochs=1, train_rmse=rmse,
                                 history=[float(np.sqrt(np.mean(rmse ** 2)))])
        return copy, summary, seconds

    def progress(self) -> Progress:
        """The state to publish."""
        with self._lock:
            return Progress(self.n_examples, self.cv_folds, self.kinds,
                            np.array([self.n_fitted[k] for k in self.kinds], dtype=int),
                            np.stack([self.cv[k] for k in self.kinds]) if self.kinds
                            else np.zeros((0, self.n_outputs)),
                            self.serving)
