"""Active teaching: the next pose is where the current model is least sure or least informed.

Beyond the thesis, whose teaching poses are fixed in advance (sec. 6.1.4). Here the apprentice
chooses each next teaching pose from a pool of candidate commands, given the examples taught
so far. For every candidate the planner needs the eye image it *expects* to see if the pose
is taught (in the emulation: the person rendered at the commanded posture, without imitation
error); once the pose is taught, the eye actually seen (with the person's error) and the
robot's command become an example.

Two scores of a candidate with expected eye ``x``, given the examples ``(X, Y)``:

* **disagreement** (how unsure the current model is): ``B`` bootstrap replicas of the
  examples (``p`` draws with replacement, seeded), one fast model fitted on each;
  ``sqrt(mean over joints of the variance over the replicas of the predicted command)``, in
  normalised command units;
* **novelty** (how far from what it has seen): the Euclidean distance in eye space from
  ``x`` to the nearest eye of the examples, ``min_i |x - X_i|``.

``rule='combined'`` (the default) adds the two, each divided by its largest value over the
candidates not yet taught (a score of 0 when that largest value is 0), so each counts
equally whatever its units. The next pose is the untaught candidate of highest score, the
lowest index on a tie. The module is ROS-free; the fitted models are
:func:`fuzzy_core.eye_arm.make_model` kinds or any object with ``fit(X, Y)`` and
``predict(X)``.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from fuzzy_core.eye_arm import MODEL_KINDS, make_model

__all__ = [
    'RULES',
    'acquisition',
    'active_plan',
    'disagreement',
    'next_pose',
    'novelty',
]

#: Scores by which :func:`next_pose` chooses.
RULES = ('combined', 'disagreement', 'novelty')


class _Model(Protocol):
    def fit(self, X: np.ndarray, Y: np.ndarray) -> Any: ...

    def predict(self, X: np.ndarray) -> np.ndarray: ...


ModelSpec = str | Callable[[], _Model]


def _matrix(name: str, value: object, cols: int | None = None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or (cols is not None and arr.shape[1] != cols):
        want = f'(p, {cols})' if cols is not None else '(p, m)'
        raise ValueError(f'{name} must have shape {want}, got {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name} must be finite')
    return arr


def _factory(model: ModelSpec, options: dict) -> Callable[[], _Model]:
    if isinstance(model, str):
        if model not in MODEL_KINDS:
            raise ValueError(f'model must be one of {MODEL_KINDS} or a callable returning a '
                             f'model, got {model!r}')
        return lambda: make_model(model, **options)
    if callable(model):
        if options:
            raise ValueError('model options are accepted only with a model kind (str)')
        return model
    raise TypeError(f'model must be a str or a callable, got {type(model).__name__}')


def novelty(seen_X: object, pool_X: object) -> np.ndarray:
    """Distance in eye space from each candidate to the nearest eye seen.

    Parameters
    ----------
    seen_X : array_like, shape (p, m)
        Eyes of the examples taught so far, ``p >= 1``.
    pool_X : array_like, shape (c, m)
        Expected eyes of the candidates.

    Returns
    -------
    numpy.ndarray, shape (c,)
        ``min_i |pool_X[k] - seen_X[i]|``.

    Examples
    --------
    >>> novelty([[0.0, 0.0], [1.0, 0.0]], [[0.1, 0.0], [3.0, 4.0]]).round(6).tolist()
    [0.1, 4.472136]
    """
    S = _matrix('seen_X', seen_X)
    P = _matrix('pool_X', pool_X, S.shape[1])
    if len(S) == 0:
        raise ValueError('seen_X must hold at least one eye')
    d2 = (P * P).sum(1)[:, None] + (S * S).sum(1)[None, :] - 2.0 * P @ S.T
    return np.sqrt(np.maximum(d2.min(axis=1), 0.0))


def disagreement(seen_X: object, seen_Y: object, pool_X: object, model: ModelSpec = 'rbf',
                 members: int = 8, seed: int = 0, **options: Any) -> np.ndarray:
    """Spread of a bootstrap ensemble's predictions at each candidate.

    Parameters
    ----------
    seen_X : array_like, shape (p, m)
        Eyes of the examples, ``p >= 2``.
    seen_Y : array_like, shape (p, n)
        Their commands (the targets).
    pool_X : array_like, shape (c, m)
        Expected eyes of the candidates.
    model : str or callable
        A :data:`fuzzy_core.eye_arm.MODEL_KINDS` kind (fast ones: ``'rbf'``, the one-pass
        fuzzy models) or a callable returning a fresh model with ``fit`` and ``predict``.
    members : int
        Bootstrap replicas, ``>= 2``.
    seed : int
        Seed of the resampling.
    **options
        Options of the model kind.

    Returns
    -------
    numpy.ndarray, shape (c,)
        ``sqrt(mean_j var_b prediction_bj)``, normalised command units.

    Examples
    --------
    >>> X = np.array([[0.0], [0.5], [1.0]])
    >>> disagreement(X, 0.5 * X + 0.2, [[0.2], [0.9]], model='rbf', members=4).shape
    (2,)
    """
    S = _matrix('seen_X', seen_X)
    Y = _matrix('seen_Y', seen_Y)
    P = _matrix('pool_X', pool_X, S.shape[1])
    if len(Y) != len(S):
        raise ValueError(f'seen_X and seen_Y must hold as many rows, got {len(S)} and {len(Y)}')
    if len(S) < 2:
        raise ValueError(f'disagreement needs at least 2 examples, got {len(S)}')
    if isinstance(members, bool) or not isinstance(members, (int, np.integer)) or members < 2:
        raise ValueError(f'members must be an int >= 2, got {members!r}')
    make = _factory(model, options)
    rng = np.random.default_rng(seed)
    preds = []
    for _ in range(int(members)):
        idx = rng.integers(0, len(S), len(S))
        m = make()
        m.fit(S[idx], Y[idx])
        preds.append(np.asarray(m.predict(P), dtype=float).reshape(len(P), -1))
    return np.sqrt(np.stack(preds).var(axis=0).mean(axis=1))


def _scaled(v: np.ndarray, free: np.ndarray) -> np.ndarray:
    top = float(v[free].max()) if free.any() else 0.0
    return v / top if top > 0 else np.zeros_like(v)


def acquisition(seen_X: object, seen_Y: object, pool_X: object, rule: str = 'combined',
                taken: object = None, model: ModelSpec = 'rbf', members: int = 8,
                seed: int = 0, **options: Any) -> np.ndarray:
    """Score of each candidate for being taught next (higher: more useful).

    Parameters
    ----------
    seen_X, seen_Y : array_like
        The examples so far (see :func:`disagreement`).
    pool_X : array_like, shape (c, m)
        Expected eyes of the candidates.
    rule : {'combined', 'disagreement', 'novelty'}
        The score (module docstring).
    taken : array_like of bool, shape (c,), optional
        Candidates already taught; they are left out of the scaling of ``'combined'``.
    model, members, seed, **options
        The ensemble of :func:`disagreement` (unused by ``'novelty'``).

    Returns
    -------
    numpy.ndarray, shape (c,)
        The score; ``'combined'`` is in [0, 2] over the untaught candidates.
    """
    if rule not in RULES:
        raise ValueError(f'rule must be one of {RULES}, got {rule!r}')
    P = _matrix('pool_X', pool_X)
    free = _free(taken, len(P))
    if rule == 'novelty':
        return novelty(seen_X, P)
    spread = disagreement(seen_X, seen_Y, P, model, members, seed, **options)
    if rule == 'disagreement':
        return spread
    return _scaled(spread, free) + _scaled(novelty(seen_X, P), free)


def _free(taken: object, c: int) -> np.ndarray:
    if taken is None:
        return np.ones(c, dtype=bool)
    t = np.asarray(taken)
    if t.shape != (c,) or t.dtype != bool:
        raise ValueError(f'taken must be a bool array of shape ({c},), got {t.dtype} '
                         f'{t.shape}')
    return ~t


def next_pose(seen_X: object, seen_Y: object, pool_X: object, taken: object = None,
              rule: str = 'combined', model: ModelSpec = 'rbf', members: int = 8,
              seed: int = 0, **options: Any) -> int:
    """Index of the untaught candidate to teach next.

    Parameters
    ----------
    seen_X, seen_Y, pool_X, rule, model, members, seed, **options
        As :func:`acquisition`.
    taken : array_like of bool, shape (c,), optional
        Candidates already taught (never chosen again).

    Returns
    -------
    int
        The untaught candidate of highest score (the lowest index on a tie).

    Raises
    ------
    ValueError
        When every candidate is taken.

    Examples
    --------
    >>> next_pose([[0.0], [1.0]], [[0.0], [1.0]], [[0.4], [0.9], [2.5]], rule='novelty')
    2
    """
    P = _matrix('pool_X', pool_X)
    free = _free(taken, len(P))
    if not free.any():
        raise ValueError('every candidate is taken; nothing left to choose')
    score = acquisition(seen_X, seen_Y, P, rule, taken, model, members, seed, **options)
    return int(np.flatnonzero(free)[np.argmax(score[free])])


def active_plan(pool_X: object, observe: Callable[[int], tuple[np.ndarray, np.ndarray]],
                n: int, initial: Sequence[int], rule: str = 'combined',
                model: ModelSpec = 'rbf', members: int = 8, seed: int = 0,
                **options: Any) -> tuple[list[int], np.ndarray, np.ndarray]:
    """Teach ``n`` poses of a pool: the ``initial`` ones, then one :func:`next_pose` at a time.

    Parameters
    ----------
    pool_X : array_like, shape (c, m)
        Expected eyes of the candidates.
    observe : callable
        ``observe(k) -> (x, y)``: teach candidate ``k``; the eye actually seen (m,) and the
        target command (n_out,).
    n : int
        Poses to teach, ``len(initial) <= n <= c``.
    initial : sequence of int
        Candidates taught first (a small covering design), distinct, at least 2 for the
        ensemble rules and 1 for ``'novelty'``.
    rule, model, members, **options
        As :func:`acquisition`.
    seed : int
        Seed of the ensemble; step ``s`` resamples with ``seed + s``.

    Returns
    -------
    order : list of int
        The candidates in teaching order (a prefix is the plan of a smaller budget).
    X : numpy.ndarray, shape (n, m)
        Eyes seen.
    Y : numpy.ndarray, shape (n, n_out)
        Targets.

    Examples
    --------
    >>> pool = np.linspace(0.0, 1.0, 11)[:, None]
    >>> order, X, Y = active_plan(pool, lambda k: (pool[k], pool[k]), 3, [0], rule='novelty')
    >>> order
    [0, 10, 5]
    """
    P = _matrix('pool_X', pool_X)
    c = len(P)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise TypeError(f'n must be an int, got {type(n).__name__}')
    order = [int(k) for k in initial]
    least = 1 if rule == 'novelty' else 2
    if len(order) < least or len(set(order)) != len(order) or \
            any(not 0 <= k < c for k in order):
        raise ValueError(f'initial must hold at least {least} distinct candidate indices in '
                         f'[0, {c - 1}], got {list(initial)}')
    if not len(order) <= n <= c:
        raise ValueError(f'n must be in [{len(order)}, {c}] (initial poses to pool size), got '
                         f'{n}')
    if rule not in RULES:
        raise ValueError(f'rule must be one of {RULES}, got {rule!r}')
    seen = [observe(k) for k in order]
    taken = np.zeros(c, dtype=bool)
    taken[order] = True
    for step in range(n - len(order)):
        X = np.stack([np.asarray(x, dtype=float).ravel() for x, _ in seen])
        Y = np.stack([np.asarray(y, dtype=float).ravel() for _, y in seen])
        k = next_pose(X, Y, P, taken, rule, model, members, seed + step, **options)
        order.append(k)
        taken[k] = True
        seen.append(observe(k))
    X = np.stack([np.asarray(x, dtype=float).ravel() for x, _ in seen])
    Y = np.stack([np.asarray(y, dtype=float).ravel() for _, y in seen])
    return order, X, Y
