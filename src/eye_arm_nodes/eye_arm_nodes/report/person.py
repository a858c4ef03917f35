"""The person's actual posture at each stored example, and the errors against it.

In "the human imitates the robot" the person copies the robot's posture with an imitation
error (:mod:`rtx_sim.imitation`): an example pairs the eye image of the person's arm with the
command the robot held, not with the posture the image shows. The main job keeps, for every
"ready" of the master (``/master/imitation_done``), the posture it named as copied and the
master's joint state at that moment (at rest in its copy). This module matches those
readies to the stored examples by the copied command, and scores predictions against the
person's posture: the errors the experiments report (:mod:`eye_arm_nodes.experiments.scoring`),
and the floor the imitation error sets (the commands themselves scored against the postures).

Everything here is plain numpy on normalised thesis commands (ROS-free).
"""
from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

from rtx_sim import commands

#: A ready names the posture it copied; an example's command matches it within this
#: (normalised, per joint: 0.02 = 3.6 deg). TINMAN takes a ready for a pose within 0.01.
MATCH_TOLERANCE = 0.02


class PostureLog:
    """The master's joint state at each of its "ready"s, as the main job's client sees them.

    Joint states and readies arrive on two topics, in either order: a ready is resolved
    once a joint state stamped at or after it has arrived (or at :meth:`finish`), with the
    joint state nearest to its stamp among the newest ``keep``.

    Parameters
    ----------
    keep : int
        Joint states kept (at 100 Hz, 400 are 4 s).

    Attributes
    ----------
    records : list of dict
        Per resolved ready: ``stamp`` (s), ``copied`` (normalised), ``names``, ``positions``
        (the joint state's, SI) and ``offset`` (its stamp minus the ready's, s).

    Examples
    --------
    >>> log = PostureLog()
    >>> log.joints(1.0, ['s'], [0.1])
    >>> log.ready(1.04, [0.5])
    >>> log.records
    []
    >>> log.joints(1.05, ['s'], [0.2])
    >>> [(r['positions'], round(r['offset'], 2)) for r in log.records]
    [([0.2], 0.01)]
    """

    def __init__(self, keep: int = 400) -> None:
        if keep < 1:
            raise ValueError(f'keep must be >= 1, got {keep}')
        self._states: deque = deque(maxlen=keep)
        self._pending: list[tuple[float, list[float]]] = []
        self.records: list[dict] = []

    def joints(self, stamp: float, names: Sequence[str], positions: Sequence[float]) -> None:
        """A joint state of the master, stamped ``stamp`` (s)."""
        self._states.append((float(stamp), list(names), [float(v) for v in positions]))
        self._resolve(final=False)

    def ready(self, stamp: float, copied: Sequence[float]) -> None:
        """The master said "ready" at ``stamp`` (s), having copied ``copied``."""
        self._pending.append((float(stamp), [float(v) for v in copied]))
        self._resolve(final=False)

    def finish(self) -> list[dict]:
        """Resolve the readies still waiting with the joint states there are; the records."""
        self._resolve(final=True)
        return self.records

    def _resolve(self, final: bool) -> None:
        if not self._states:
            return
        newest = self._states[-1][0]
        waiting = []
        for stamp, copied in self._pending:
            if newest < stamp and not final:
                waiting.append((stamp, copied))
                continue
            t, names, positions = min(self._states, key=lambda s: abs(s[0] - stamp))
            self.records.append({'stamp': stamp, 'copied': copied, 'names': names,
                                 'positions': positions, 'offset': t - stamp})
        self._pending = waiting


def master_posture(names: Sequence[str], positions: Sequence[float], arm: str, kind: str,
                   n_commands: int) -> np.ndarray:
    """A joint state of the master arm as normalised thesis commands.

    Parameters
    ----------
    names, positions : sequence
        The joint state's names and positions (rad; m for the zed).
    arm : str
        The master's arm name in the scene (joints ``<arm>_shoulder``, ``<arm>_elbow``,
        ``<arm>_zed``).
    kind : {'human', 'rtx'}
        Which arm it is (:func:`rtx_sim.commands.to_normalized`).
    n_commands : int
        2 (shoulder, elbow) or 3 (with z).

    Returns
    -------
    numpy.ndarray, shape (n_commands,)

    Raises
    ------
    ValueError
        When a joint is missing from ``names``.

    Examples
    --------
    >>> master_posture(['human_elbow', 'human_shoulder'], [np.pi / 2, 0.0], 'human',
    ...                'human', 2).tolist()
    [0.5, 0.5]
    """
    wanted = [f'{arm}_shoulder', f'{arm}_elbow'] + ([f'{arm}_zed'] if n_commands == 3 else [])
    names = list(names)
    missing = [n for n in wanted if n not in names]
    if missing:
        raise ValueError(f'the joint state lacks {missing}; it names {names}')
    q = np.array([positions[names.index(n)] for n in wanted], dtype=float)
    return commands.to_normalized(kind, q)


def match_postures(targets: np.ndarray, copied: np.ndarray, postures: np.ndarray,
                   tolerance: float = MATCH_TOLERANCE) -> np.ndarray:
    """The person's posture for each example, by the ready whose copied command matches.

    Parameters
    ----------
    targets : numpy.ndarray, shape (p, k)
        The examples' commands (normalised).
    copied : numpy.ndarray, shape (r, k)
        What each ready named as copied (normalised).
    postures : numpy.ndarray, shape (r, k)
        The master's posture at each ready (normalised).
    tolerance : float
        Largest per-joint difference between a command and a copied posture that matches.

    Returns
    -------
    numpy.ndarray, shape (p, k)
        The posture of the nearest matching ready (the later one of equally near), NaN rows
        for an example no ready matches.

    Examples
    --------
    >>> match_postures(np.array([[0.5, 0.5], [0.1, 0.9]]),
    ...                np.array([[0.505, 0.5], [0.3, 0.3]]),
    ...                np.array([[0.52, 0.47], [0.31, 0.3]])).tolist()
    [[0.52, 0.47], [nan, nan]]
    """
    targets = np.asarray(targets, dtype=float)
    copied = np.asarray(copied, dtype=float).reshape(-1, targets.shape[1])
    postures = np.asarray(postures, dtype=float).reshape(copied.shape)
    out = np.full(targets.shape, np.nan)
    if not len(copied):
        return out
    for i, target in enumerate(targets):
        dist = np.abs(copied - target).max(axis=1)
        best = len(dist) - 1 - int(np.argmin(dist[::-1]))   # the later of equals
        if dist[best] <= tolerance:
            out[i] = postures[best]
    return out


def scored(pred: np.ndarray, reference: np.ndarray, spans: np.ndarray) -> dict:
    """RMSE and maximum error of ``pred`` against ``reference`` per joint, in report units.

    Rows where ``reference`` is unknown (NaN) are left out.

    Parameters
    ----------
    pred, reference : numpy.ndarray, shape (p, k)
        Normalised commands.
    spans : numpy.ndarray, shape (k,)
        Report units per normalised unit (180 deg; z: the stroke in mm).

    Returns
    -------
    dict
        ``n`` (rows scored), ``rmse`` and ``max_error`` (lists of k; NaN when n is 0).

    Examples
    --------
    >>> s = scored(np.array([[0.5, 0.5], [0.5, 0.5], [0.0, 0.0]]),
    ...            np.array([[0.5, 0.6], [0.4, 0.5], [np.nan, np.nan]]), np.array([180., 180.]))
    >>> s['n'], [round(v, 4) for v in s['rmse']], [round(v, 4) for v in s['max_error']]
    (2, [12.7279, 12.7279], [18.0, 18.0])
    """
    pred = np.asarray(pred, dtype=float)
    reference = np.asarray(reference, dtype=float)
    if pred.shape != reference.shape:
        raise ValueError(f'pred and reference must have the same shape, got {pred.shape} and '
                         f'{reference.shape}')
    known = np.all(np.isfinite(reference), axis=1)
    k = pred.shape[1]
    if not known.any():
        return {'n': 0, 'rmse': [float('nan')] * k, 'max_error': [float('nan')] * k}
    err = (pred[known] - reference[known]) * np.asarray(spans, dtype=float)
    return {'n': int(known.sum()), 'rmse': np.sqrt(np.mean(err ** 2, axis=0)).tolist(),
            'max_error': np.abs(err).max(axis=0).tolist()}


def worst_pose(pred: np.ndarray, reference: np.ndarray, spans: np.ndarray) -> int:
    """Index of the example with the largest error (Euclidean over joints, report units).

    Rows where ``reference`` is unknown (NaN) are never chosen; -1 when none is known.

    Examples
    --------
    >>> worst_pose(np.array([[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]]),
    ...            np.array([[0.6, 0.5], [0.42, 0.42], [np.nan, np.nan]]),
    ...            np.array([180., 180.]))
    1
    """
    err = (np.asarray(pred, dtype=float) - np.asarray(reference, dtype=float)) * \
        np.asarray(spans, dtype=float)
    norm = np.sqrt(np.sum(err ** 2, axis=1))
    norm[~np.isfinite(norm)] = -1.0
    return int(np.argmax(norm)) if len(norm) and norm.max() >= 0 else -1
