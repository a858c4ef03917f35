"""TINMAN's plans and the tests on them: which poses it teaches and tests, when an arm rests.

:func:`split_poses` assigns the teaching poses to the train and test sets,
:func:`live_test_poses` gives the poses a live test has the master take,
:func:`arm_settled` says when an arm rests in its pose and :func:`reading_errors` scores the
readings of a live test in SI units.
"""
from __future__ import annotations

import numpy as np

from rtx_sim.commands import COMMAND_JOINTS, joint_span

#: Normalised command unit -> SI: shoulder and elbow span 180 degrees, z the column stroke
#: (from :func:`rtx_sim.commands.joint_span`, the one source of spans).
SI_SPANS = {j: joint_span(j, 'si') for j in COMMAND_JOINTS}


def split_poses(poses: np.ndarray, n_test: int) -> list[tuple[np.ndarray, str]]:
    """Assign teaching poses to the train and test sets.

    The test poses are spread evenly through the (serpentine-ordered) pose list, so that
    they sample the whole workspace as the thesis' 9 test pairs of 97 did (sec. 6.1.4).

    Parameters
    ----------
    poses : numpy.ndarray, shape (p, k)
    n_test : int
        Poses kept for the test set, 0 <= n_test < p.

    Returns
    -------
    list of (pose, set)
    """
    p = len(poses)
    if not 0 <= n_test < p:
        raise ValueError(f'n_test must be in [0, {p - 1}] for {p} poses, got {n_test}')
    test = set()
    if n_test:
        test = {int(round(v)) for v in np.linspace(p / (2 * n_test), p - p / (2 * n_test),
                                                    n_test)}
    return [(np.asarray(pose, dtype=float), 'test' if i in test else 'train')
            for i, pose in enumerate(poses)]


def live_test_poses(teaching: np.ndarray, n_test: int, n_live: int,
               fresh: np.ndarray | None = None) -> np.ndarray:
    """The poses the master takes in a live test.

    Parameters
    ----------
    teaching : numpy.ndarray, shape (p, k)
        The teaching poses (as :func:`split_poses` splits them).
    n_test : int
        Teaching poses held out for test.
    n_live : int
        0: the held-out poses of the teaching plan (the ones no training example shows);
        N > 0: the first N poses of ``fresh``, a plan of its own.
    fresh : numpy.ndarray, shape (q, k), optional
        The poses of a test plan (needed when ``n_live`` > 0, at least ``n_live`` of them).

    Returns
    -------
    numpy.ndarray, shape (n, k)

    Examples
    --------
    >>> live_test_poses(np.arange(10.0).reshape(5, 2), 2, 0).tolist()
    [[2.0, 3.0], [8.0, 9.0]]
    """
    if n_live < 0:
        raise ValueError(f'the number of live test poses must be >= 0, got {n_live}')
    if n_live == 0:
        held_out = [pose for pose, which in split_poses(teaching, n_test) if which == 'test']
        if not held_out:
            raise ValueError('no teaching pose is held out (n_test is 0): set n_test, or '
                             'live_test_poses to take poses of a test plan')
        return np.array(held_out)
    if fresh is None or len(fresh) < n_live:
        raise ValueError(f'a test plan of at least {n_live} poses is needed, got '
                         f'{0 if fresh is None else len(fresh)}')
    return np.asarray(fresh[:n_live], dtype=float)


def reading_errors(joints, readings, actual) -> dict[str, list[float]]:
    """Errors of the apprentice's readings of postures, per joint, in SI units.

    Parameters
    ----------
    joints : sequence of str
        ``shoulder``, ``elbow`` and ``z`` (normalised commands; :data:`SI_SPANS`).
    readings : array_like, shape (n, k)
        What the apprentice read from its camera (normalised commands).
    actual : array_like, shape (n, k)
        The postures the master actually held (normalised commands).

    Returns
    -------
    dict
        ``rmse``, ``max`` (largest absolute error) and ``mean`` (signed mean, reading minus
        actual) per joint, in rad for the angles and m for z; ``n``, the number of postures.

    Examples
    --------
    >>> import math
    >>> e = reading_errors(['shoulder'], [[0.5], [0.5]], [[0.5], [0.25]])
    >>> round(e['rmse'][0] / math.pi, 4), round(e['max'][0] / math.pi, 4), e['n']
    (0.1768, 0.25, 2)
    """
    readings = np.asarray(readings, dtype=float)
    actual = np.asarray(actual, dtype=float)
    if readings.shape != actual.shape or readings.ndim != 2 or \
            readings.shape[1] != len(joints) or not len(readings):
        raise ValueError(f'readings {readings.shape} and postures {actual.shape} must both be '
                         f'(n >= 1, {len(joints)})')
    unknown = [j for j in joints if j not in SI_SPANS]
    if unknown:
        raise ValueError(f'unknown joints {unknown}; known: {", ".join(SI_SPANS)}')
    err = (readings - actual) * np.array([SI_SPANS[j] for j in joints])
    return {'rmse': np.sqrt(np.mean(err ** 2, axis=0)).tolist(),
            'max': np.abs(err).max(axis=0).tolist(), 'mean': err.mean(axis=0).tolist(),
            'n': len(err)}


def arm_settled(q: np.ndarray, target: np.ndarray, velocity: np.ndarray, pos_tol: float,
                vel_tol: float) -> bool:
    """Whether an arm is at rest at its target."""
    return bool(np.abs(np.asarray(q) - target).max() <= pos_tol
                and (len(velocity) == 0 or np.abs(velocity).max() <= vel_tol))
