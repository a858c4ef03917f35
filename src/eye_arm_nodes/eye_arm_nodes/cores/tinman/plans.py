"""TINMAN's plans and the tests on them: which poses it teaches and tests, when an arm rests.

:func:`split_poses` assigns the teaching poses to the train and test sets,
:func:`live_test_poses` gives the poses a live test has the master take,
:func:`arm_settled` says when an arm rests in its pose and :func:`reading_errors` scores the
readings of a live test in SI units.
"""
from __future__ import annotations

import numpy as np

from eye_arm_nodes.cores import pose_planning
from rtx_sim import poses
from rtx_sim.commands import COMMAND_JOINTS, command_range, joint_span

#: Normalised command unit -> SI: shoulder and elbow span 180 degrees, z the column stroke
#: (from :func:`rtx_sim.commands.joint_span`, the one source of spans).
SI_SPANS = {j: joint_span(j, 'si') for j in COMMAND_JOINTS}

#: Teaching plans of ``learn``/``watch`` (the ``pose_plan`` parameter): the thesis' jittered
#: serpentine, the covering plan of :func:`rtx_sim.poses.teaching_poses`, or active.
POSE_PLANS = ('thesis', 'covering', 'active')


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


def held_out_poses(scenario: str, n_poses: int, n_test: int,
                   seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The held-out poses of a session and where in it they are taught, whatever the plan.

    They are the test poses of the thesis plan's :func:`split_poses` (``n_test`` of
    ``n_poses`` jittered serpentine poses of ``seed``, spread evenly through it), so that
    every plan is scored on the same poses, spread over the envelope, and the thesis plan is
    the thesis' session unchanged.

    Returns
    -------
    poses : numpy.ndarray, shape (n_test, k)
    places : numpy.ndarray of int, shape (n_test,)
        Their indices in the session of ``n_poses`` (those of the thesis plan).

    Examples
    --------
    >>> held_out_poses('2d', 4, 1, 0)[1].tolist()
    [2]
    """
    plan = split_poses(poses.teaching_poses(scenario, n_poses, seed=seed), n_test)
    places = np.array([i for i, (_, which) in enumerate(plan) if which == 'test'], dtype=int)
    k = len(plan[0][0])
    return np.array([plan[i][0] for i in places], dtype=float).reshape(len(places), k), places


def teaching_plan(scenario: str, plan: str, n_poses: int, n_test: int,
                  seed: int) -> list[tuple[np.ndarray | None, str]]:
    """The session of ``learn``/``watch``: ``n_poses`` (pose, set), ``n_test`` of them test.

    Parameters
    ----------
    scenario : {'2d', '3d'}
    plan : {'thesis', 'covering', 'active'}
        ``thesis``: :func:`split_poses` of the thesis' serpentine (thesis sec. 6.1.4);
        ``covering``: the ``n_poses - n_test`` poses of
        ``teaching_poses(plan='covering')`` (uniform in what the camera sees, the corners of
        the range included) as the training poses; ``active``: the training poses are
        chosen while teaching (:class:`ActivePlanner`), their places hold ``None``.
    n_poses, n_test : int
        Poses of the session and poses held out, ``0 <= n_test < n_poses``.
    seed : int
        Seed of the poses (``pose_seed``).

    Returns
    -------
    list of (pose or None, set)
        The held-out poses are those of :func:`held_out_poses`, at the same places for every
        plan: the plans are compared on the same test poses, chosen independently of the
        training poses (for ``thesis`` they are its own split).

    Examples
    --------
    >>> [(pose is None, which) for pose, which in teaching_plan('2d', 'active', 4, 1, 0)]
    [(True, 'train'), (True, 'train'), (False, 'test'), (True, 'train')]
    """
    if plan not in POSE_PLANS:
        raise ValueError(f'unknown pose plan {plan!r}; accepted: {", ".join(POSE_PLANS)}')
    if plan == 'thesis':
        return split_poses(poses.teaching_poses(scenario, n_poses, seed=seed), n_test)
    test, places = held_out_poses(scenario, n_poses, n_test, seed)
    out: list[tuple[np.ndarray | None, str]] = [(None, 'train')] * n_poses
    if plan == 'covering':
        train = poses.teaching_poses(scenario, n_poses - n_test, seed=seed, plan='covering')
        out = [(np.asarray(pose, dtype=float), 'train') for pose in train]
        for pose, place in zip(test, places, strict=True):
            out.insert(int(place), (pose, 'test'))
        return out
    for pose, place in zip(test, places, strict=True):
        out[int(place)] = (pose, 'test')
    return out


class ActivePlanner:
    """The active plan's choice of each next training pose while TINMAN teaches.

    What TINMAN knows without asking the neuron: the poses it taught. The candidates are a
    covering start (``teaching_poses(initial, plan='covering')``: the corners of the range
    first) and ``pool`` uniform random commands of the teaching range (seed ``seed``). The
    first poses are the covering start; each later one is
    :func:`eye_arm_nodes.cores.pose_planning.next_pose` (``rule='combined'``: bootstrap
    disagreement of an RBF ensemble plus eye-space novelty) over the candidates not yet
    chosen, given the poses taught so far.

    Parameters
    ----------
    scenario : {'2d', '3d'}
    n_train : int
        Training poses of the session (the pool holds at least ``4 n_train`` candidates).
    seed : int
        Seed of the pool; the ensemble of choice ``s`` resamples with ``seed + s``.
    pool, initial, members : int
        Random candidates (at least), covering start, bootstrap replicas (those of the
        experiment ``pose_plans``).
    width : float
        Width of the ensemble's RBF models (times the median distance of their centres).

    Notes
    -----
    TINMAN has no renderer, so the eye it expects of a candidate (and of a taught pose) is
    :func:`rtx_sim.poses.image_features`: where the overhead camera sees the elbow and the
    wrist at that command (metres of the arm plane, scaled by one factor into [0, 1], which
    keeps distances as the camera sees them). Novelty is thus the distance in what the camera
    sees to the nearest taught pose, and the ensemble (fitted from these features to the
    commands taught) disagrees where the taught poses leave the map from what is seen to the
    command least determined: gaps and the edges of the envelope. It does not see the
    person's imitation error nor the neuron's own uncertainty on real images (the experiment
    ``pose_plans`` ranks by the rendered person's image instead). Poses chosen but never taught
    (skipped) are not chosen again and do not count as seen.

    Examples
    --------
    >>> planner = ActivePlanner('2d', 10, seed=0, pool=40, initial=4, members=3)
    >>> first = planner.next_pose()
    >>> planner.taught(first)
    >>> planner.next_pose().shape
    (2,)
    """

    def __init__(self, scenario: str, n_train: int, seed: int = 0, pool: int = 400,
                 initial: int = 8, members: int = 8, width: float = 1.0) -> None:
        if n_train < 1:
            raise ValueError(f'the active plan needs at least 1 training pose, got {n_train}')
        limits = command_range(scenario)
        self.initial = int(min(initial, n_train))
        start = poses.teaching_poses(scenario, self.initial, seed=seed, plan='covering')
        rng = np.random.default_rng(seed)
        extra = rng.uniform(limits[:, 0], limits[:, 1],
                            (max(int(pool), 4 * n_train), len(limits)))
        #: candidate commands, the covering start first
        self.pool = np.vstack([start, extra])
        feats = poses.image_features(scenario, self.pool)
        low, high = float(feats.min()), float(feats.max())
        #: expected eyes of the candidates (image features scaled into [0, 1])
        self.eyes = (feats - low) / (high - low)
        self.taken = np.zeros(len(self.pool), dtype=bool)
        self.seen: list[int] = []
        self.members, self.width, self.seed = int(members), float(width), int(seed)
        self._chosen: list[int] = []

    def choose(self) -> int:
        """Index of the candidate to teach next (and mark it chosen)."""
        step = len(self._chosen)
        if step < self.initial:
            k = step
        elif len(self.seen) >= 2:
            X, Y = self.eyes[self.seen], self.pool[self.seen]
            k = pose_planning.next_pose(X, Y, self.eyes, self.taken, rule='combined',
                                        model='rbf', members=self.members,
                                        seed=self.seed + step, width=self.width)
        elif self.seen:
            k = pose_planning.next_pose(self.eyes[self.seen], self.pool[self.seen], self.eyes,
                                        self.taken, rule='novelty')
        else:
            k = int(np.flatnonzero(~self.taken)[0])
        self.taken[k] = True
        self._chosen.append(k)
        return k

    def next_pose(self) -> np.ndarray:
        """The command to teach next."""
        return self.pool[self.choose()].copy()

    def taught(self, pose: np.ndarray) -> None:
        """The look at ``pose`` (the last one chosen) was taken: it is an example now."""
        k = self._chosen[-1] if self._chosen else -1
        if k < 0 or not np.array_equal(self.pool[k], pose):
            raise ValueError(f'the pose taught {np.asarray(pose).tolist()} is not the last one '
                             'the active plan chose')
        if k not in self.seen:
            self.seen.append(k)
