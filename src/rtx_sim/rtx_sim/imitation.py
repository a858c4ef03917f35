"""The simulated person of "the human imitates the robot" (thesis sec. 5.2.2, sec. 6.1.4).

The robot takes a posture; the person places their arm in the most similar posture of their
own, judged by eye. Seen from above, the most similar posture of a two-link arm is the one
whose upper arm and forearm point the same ways as the robot's, i.e. the same thesis angles
(sec. 6.1.3), clipped to the person's joint ranges. The judgement is never exact: each copy
carries an imitation error, drawn here as Gaussian noise on the thesis angles with a
configurable bias and standard deviation (degrees).

:class:`HumanImitator` is the person's judgement of one posture; :class:`ImitationProtocol`
is the protocol around it as a state machine over plain numbers with explicit times (when to
copy, when to track, when to say "ready"), which the ``master_arm`` node drives. In 3D the
master is a second RTX, which copies the column height too.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
import logging
import math

import numpy as np

from rtx_sim import commands

__all__ = [
    'HUMAN_LIMITS',
    'MASTER_KINDS',
    'HumanImitator',
    'ImitationConfig',
    'ImitationProtocol',
    'ImitationReady',
    'ImitationStep',
]

_LOG = logging.getLogger(__name__)

#: The person's joint ranges (rad) as in ``models/human_arm/human_arm.xml``:
#: shoulder, elbow, wrist.
HUMAN_LIMITS = np.array([
    [-0.6981317, 2.2689280],
    [0.0, 2.5307274],
    [-0.6108652, 0.3490659],
])


@dataclass
class HumanImitator:
    """A person who copies the robot's posture with an imitation error.

    Parameters
    ----------
    error_std_deg : float
        Standard deviation (deg) of the error on the shoulder and on the elbow angle, >= 0.
    bias_deg : tuple of float
        Mean error (deg) of (shoulder, elbow): a systematic misjudgement.
    seed : int
        Seed of the error draws.
    wrist_std_deg : float
        Standard deviation (deg) of the wrist's random deviation around straight (the hand is
        not imitated, the RTX wrist is not the person's wrist).

    Attributes
    ----------
    errors_deg : numpy.ndarray, shape (k, 2)
        Every (shoulder, elbow) error drawn so far, in thesis degrees, after clipping to the
        person's ranges (what the person actually did wrong).

    Notes
    -----
    For a robot command ``c = (c_s, c_e)`` the thesis angles are ``theta = 180 c`` deg
    (sec. 6.1.3); the person takes ``theta + b + e`` with ``e ~ N(0, s^2)`` per joint and maps
    it to their own joints with :func:`rtx_sim.commands.to_joint` (same frame as the RTX),
    clipped to :data:`HUMAN_LIMITS`.

    Examples
    --------
    >>> person = HumanImitator(error_std_deg=0.0, wrist_std_deg=0.0)
    >>> q = person.imitate([0.5, 1.0])
    >>> q.round(6).tolist()
    [0.0, 0.0, 0.0]
    """

    error_std_deg: float = 4.0
    bias_deg: tuple[float, float] = (0.0, 0.0)
    seed: int = 0
    wrist_std_deg: float = 3.0
    _rng: np.random.Generator = field(init=False, repr=False)
    _errors: list[np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ('error_std_deg', 'wrist_std_deg'):
            value = float(getattr(self, name))
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f'{name} must be a finite number >= 0, got {value}')
        bias = np.asarray(self.bias_deg, dtype=float)
        if bias.shape != (2,) or not np.all(np.isfinite(bias)):
            raise ValueError(
                f'bias_deg must be two finite numbers (shoulder, elbow) in degrees, '
                f'got {self.bias_deg!r}')
        self.bias_deg = (float(bias[0]), float(bias[1]))
        self._rng = np.random.default_rng(self.seed)
        self._errors = []

    @property
    def errors_deg(self) -> np.ndarray:
        """All (shoulder, elbow) errors so far in degrees, shape (k, 2)."""
        if not self._errors:
            return np.zeros((0, 2))
        return np.concatenate(self._errors, axis=0)

    def statistics(self) -> dict[str, np.ndarray | int]:
        """Return the sample statistics of the errors so far.

        Returns
        -------
        dict
            ``count`` (int), ``mean_deg`` and ``std_deg`` (shape (2,), shoulder and elbow,
            sample standard deviation with ddof=1), ``rms_deg`` (shape (2,)).
        """
        e = self.errors_deg
        k = e.shape[0]
        nan2 = np.full(2, np.nan)
        return {
            'count': k,
            'mean_deg': e.mean(axis=0) if k else nan2,
            'std_deg': e.std(axis=0, ddof=1) if k > 1 else nan2,
            'rms_deg': np.sqrt((e**2).mean(axis=0)) if k else nan2,
        }

    def draw_error(self) -> np.ndarray:
        """Draw one misjudgement of a posture, to hold while tracking a moving robot.

        Returns
        -------
        numpy.ndarray, shape (3,)
            (shoulder, elbow) error in thesis degrees (bias plus ``error_std_deg`` times a
            standard normal draw) and the wrist angle in radians.

        Examples
        --------
        >>> HumanImitator(error_std_deg=0.0, wrist_std_deg=0.0).draw_error().tolist()
        [0.0, 0.0, 0.0]
        """
        err = np.asarray(self.bias_deg) + self.error_std_deg * self._rng.standard_normal(2)
        wrist = np.deg2rad(self.wrist_std_deg) * self._rng.standard_normal()
        return np.array([err[0], err[1], wrist])

    def imitate(self, robot_cmd: object, error: object = None,
                record: bool = True) -> np.ndarray:
        """Return the person's joint positions that copy the robot's posture.

        Parameters
        ----------
        robot_cmd : array_like, shape (2,) or (n, 2)
            The robot's normalised (shoulder, elbow) command(s) in [0, 1] (2D scenario).
        error : array_like, shape (3,) or (n, 3), optional
            The person's misjudgement, as :meth:`draw_error` gives it; drawn afresh when
            omitted.
        record : bool, optional
            Count the error in :attr:`errors_deg` (False while tracking a moving robot, True
            for the posture the person settles in).

        Returns
        -------
        numpy.ndarray, shape (3,) or (n, 3)
            The person's (shoulder, elbow, wrist) in radians, within the person's ranges.

        Raises
        ------
        ValueError
            For a wrong shape, a non-finite value or a command outside [0, 1], or an
            ``error`` of the wrong shape or not finite.
        """
        c = np.asarray(robot_cmd, dtype=float)
        if c.ndim not in (1, 2) or c.shape[-1] != 2:
            raise ValueError(
                f'robot_cmd must have shape (2,) or (n, 2) (shoulder, elbow), got {c.shape}')
        if not np.all(np.isfinite(c)) or np.any((c < 0.0) | (c > 1.0)):
            raise ValueError(f'robot_cmd values must be finite and in [0, 1], got {c.tolist()}')
        single = c.ndim == 1
        c2 = np.atleast_2d(c)
        n = c2.shape[0]
        theta = 180.0 * c2
        if error is None:
            err = np.asarray(self.bias_deg) + self.error_std_deg * self._rng.standard_normal(
                (n, 2))
            wrist = np.deg2rad(self.wrist_std_deg) * self._rng.standard_normal(n)
        else:
            e = np.asarray(error, dtype=float)
            if e.shape not in ((3,), (n, 3)) or not np.all(np.isfinite(e)):
                raise ValueError(f'error must be finite with shape (3,) or ({n}, 3) '
                                 f'(shoulder deg, elbow deg, wrist rad), got {e.tolist()}')
            e = np.broadcast_to(e, (n, 3))
            err, wrist = e[:, :2], e[:, 2]
        # the person's thesis angles may leave [0, 180] (e.g. across the front): map directly
        theta_h = theta + err
        q = np.empty((n, 3))
        q[:, 0] = 0.5 * np.pi - np.deg2rad(theta_h[:, 0])
        q[:, 1] = np.pi - np.deg2rad(theta_h[:, 1])
        q[:, 2] = wrist
        q = np.clip(q, HUMAN_LIMITS[:, 0], HUMAN_LIMITS[:, 1])
        done = commands.to_normalized('human', q[:, :2]) * 180.0
        actual_err = done - theta
        if np.any(np.abs(actual_err - err) > 1e-9):
            _LOG.debug('imitation clipped to the person\'s ranges for %d of %d postures',
                       int(np.sum(np.any(np.abs(actual_err - err) > 1e-9, axis=1))), n)
        if record:
            self._errors.append(actual_err)
        return q[0] if single else q


#: Kinds of master the protocol drives: a person (2D) or a second RTX (3D).
MASTER_KINDS = ('human', 'rtx')


def _number(name: str, value: object, low: float, strict: bool = False) -> float:
    """Check a real number ``>= low`` (``> low`` when ``strict``) and return it as a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise TypeError(f'{name} must be a real number, got {value!r}')
    x = float(value)
    if not math.isfinite(x) or x < low or (strict and x == low):
        relation = '>' if strict else '>='
        raise ValueError(f'{name} must be a finite number {relation} {low:g}, got {x}')
    return x


@dataclass(frozen=True)
class ImitationConfig:
    """How the master of "the human imitates the robot" judges rest and copies postures.

    Parameters
    ----------
    master_kind : {'human', 'rtx'}
        A person (copies shoulder and elbow, with :class:`HumanImitator`) or a second RTX
        (copies shoulder, elbow and the column height zed).
    settle_speed : float
        Joint speed (rad/s or m/s) under which an arm counts as at rest, > 0.
    settle_time : float
        How long (s) an arm stays at rest before it counts as still, >= 0.
    settle_tolerance : float
        How close (rad or m) the master must be to its targets to be in posture, and how far
        the robot must move from the last imitated posture for a new one, > 0.
    reaction_time : float
        Delay (s) after the robot has come to rest before the person copies it, >= 0.
    track_while_moving : bool
        Follow the robot while it moves, with the misjudgement held for the move.
    error_std_deg : float
        Standard deviation of the imitation error (thesis degrees) per joint, >= 0. For a
        second RTX the copy error is this divided by 180 on each normalised command.
    wrist_std_deg : float
        The person's wrist deviation (deg), see :class:`HumanImitator`, >= 0.
    seed : int
        Seed of the error draws, >= 0.
    stuck_margin : float
        Extra rest time (s) beyond ``settle_time`` after which a master at rest but not
        within ``settle_tolerance`` of its posture (at the edge of its range, where it cannot
        get closer) says "ready" anyway, >= 0.

    Raises
    ------
    ValueError
        For an unknown ``master_kind`` or a number out of its range (or not finite).
    TypeError
        For a field of the wrong type.

    Examples
    --------
    >>> ImitationConfig(master_kind='rtx', error_std_deg=0.0).master_kind
    'rtx'
    """

    master_kind: str = 'human'
    settle_speed: float = 0.02
    settle_time: float = 0.15
    settle_tolerance: float = 0.01
    reaction_time: float = 0.1
    track_while_moving: bool = True
    error_std_deg: float = 4.0
    wrist_std_deg: float = 3.0
    seed: int = 0
    stuck_margin: float = 0.5

    def __post_init__(self) -> None:
        if self.master_kind not in MASTER_KINDS:
            raise ValueError(f'master_kind must be one of {MASTER_KINDS}, '
                             f'got {self.master_kind!r}')
        checks = {'settle_speed': True, 'settle_time': False, 'settle_tolerance': True,
                  'reaction_time': False, 'error_std_deg': False, 'wrist_std_deg': False,
                  'stuck_margin': False}
        for name, strict in checks.items():
            object.__setattr__(self, name, _number(name, getattr(self, name), 0.0, strict))
        if not isinstance(self.track_while_moving, (bool, np.bool_)):
            raise TypeError(f'track_while_moving must be a bool, got '
                            f'{self.track_while_moving!r}')
        object.__setattr__(self, 'track_while_moving', bool(self.track_while_moving))
        if isinstance(self.seed, (bool, np.bool_)) or \
                not isinstance(self.seed, (int, np.integer)):
            raise TypeError(f'seed must be an int, got {self.seed!r}')
        if self.seed < 0:
            raise ValueError(f'seed must be >= 0, got {self.seed}')
        object.__setattr__(self, 'seed', int(self.seed))


@dataclass(frozen=True, eq=False)
class ImitationReady:
    """The person's "ready": the master is in its copy of the robot's posture.

    Parameters
    ----------
    count : int
        How many postures have been imitated so far, this one included (1, 2, ...).
    copied : numpy.ndarray, shape (2,) or (3,)
        The robot's posture that was copied, as normalised commands in [0, 1]: (shoulder,
        elbow), and z for a second RTX. Read-only.
    still_since : float
        Time (s) from which the master has been at rest in this posture: still within
        ``settle_tolerance`` of its copy (or, when it cannot get closer, at rest since the
        copy or later). What the master's arm showed at or after this time is the copy, so a
        look need not wait for an image taken after the "ready".
    """

    count: int
    copied: np.ndarray
    still_since: float = 0.0


@dataclass(frozen=True, eq=False)
class ImitationStep:
    """What the master does at one tick of :meth:`ImitationProtocol.step`.

    Parameters
    ----------
    targets : numpy.ndarray of shape (m,), or None
        New joint targets (SI, in the order of the master's joints), or None to keep the
        current ones.
    ready : ImitationReady or None
        The "ready" due at this tick, if any (never together with new targets).
    """

    targets: np.ndarray | None = None
    ready: ImitationReady | None = None


class ImitationProtocol:
    """The master's side of "the human imitates the robot", as a ROS-free state machine.

    The robot (the apprentice) takes a posture; the master (a person, or a second RTX) copies
    it and says "ready", and the image of the master's arm becomes a training example paired
    with the robot's command. Feed :meth:`observe_apprentice` with the robot's joint
    positions and speed, call :meth:`step` at every tick with the master's state, and apply
    the targets and publish the "ready" it returns.

    Parameters
    ----------
    config : ImitationConfig
        Timing rules, error and kind of master.
    apprentice_joints : sequence of str, length n
        Names of the robot's joints in the order of the positions given to
        :meth:`observe_apprentice`; one must end in ``_shoulder``, one in ``_elbow`` and,
        for a second RTX as master, one in ``_zed``.
    master_joints : sequence of str, length m
        Names of the master's joints in the order of the arrays given to :meth:`step`. A
        person: exactly ``(<arm>_shoulder, <arm>_elbow, <arm>_wrist)``, in that order (as
        :meth:`HumanImitator.imitate` gives them); a second RTX: with joints ending in
        ``_shoulder``, ``_elbow`` and ``_zed``.
    master_limits : array_like, shape (m, 2)
        Lower and upper limit (rad or m) of each master joint; a second RTX's copy is
        clipped to them (a person's to :data:`HUMAN_LIMITS` by :class:`HumanImitator`).

    Raises
    ------
    ValueError
        For joint names that do not name the needed joints, or limits of the wrong shape,
        not finite or with a lower limit above the upper one.
    TypeError
        For a ``config`` that is not an :class:`ImitationConfig`.

    Notes
    -----
    Thesis sec. 5.2.2 and 6.1.4: the human positions their arm in the posture most similar
    to the robot's, with an estimation error, and the image of the arm is validated as a
    training example for the robot's command; the examples were taken with small posture
    changes between consecutive ones "so that the human could track them easier". The rules
    implemented here:

    1. The robot counts as moving while its speed exceeds ``settle_speed``; it has moved to
       a *new* posture when it moved while more than ``settle_tolerance`` away from the
       last imitated one. Only such postures are imitated, each once (not the one it starts
       in, nor one it only crept in).
    2. While it moves (and ``track_while_moving``), the master follows it, misjudging it by
       one draw of the error held for the whole move.
    3. Once the robot has been at rest for ``settle_time + reaction_time`` in a new posture,
       the master copies it with the held error (drawn now if it did not track), and the
       posture's normalised command is what its "ready" will name.
    4. "Ready" once the master has been within ``settle_tolerance`` of its targets and at
       rest for ``settle_time``, or at rest at all for ``settle_time + stuck_margin``
       (counted from the copy at the earliest) where it cannot get closer. The "ready"
       says since when the master has been at rest there (:attr:`ImitationReady.still_since`).
       The next move draws a new error.
    5. If the robot moves to a new posture before the "ready", the master tracks it again
       (with the same held error: a new one is drawn only after a "ready") and the
       abandoned posture gets no "ready".

    The person's copy is :meth:`HumanImitator.imitate`: thesis angles ``180 c + e`` deg with
    ``e = b + s z``, ``z ~ N(0, 1)`` per joint, mapped to the person's joints. A second RTX
    copies ``clip(c + e, 0, 1)`` with ``e ~ N(0, (s / 180)^2)`` on (shoulder, elbow, z) and
    keeps its other joints' targets.

    Examples
    --------
    >>> config = ImitationConfig(error_std_deg=0.0, wrist_std_deg=0.0, reaction_time=0.0,
    ...                          settle_time=0.1)
    >>> person = ImitationProtocol(
    ...     config, ('apprentice_zed', 'apprentice_shoulder', 'apprentice_elbow'),
    ...     ('human_shoulder', 'human_elbow', 'human_wrist'), HUMAN_LIMITS)
    >>> person.observe_apprentice(0.0, [0.85, 0.0, 0.0], speed=0.5)      # the robot moves
    >>> person.observe_apprentice(0.1, [0.85, 0.3, 0.5], speed=0.0)      # and stops
    >>> still = np.zeros(3)
    >>> copy = person.step(0.2, still, still, still).targets             # copies it
    >>> (copy - [0.3, 0.5, 0.0]).round(9).tolist()     # the same link directions
    [0.0, 0.0, 0.0]
    >>> person.step(0.25, copy, still, copy).ready is None               # in posture...
    True
    >>> ready = person.step(0.4, copy, still, copy).ready                # ...still 0.1 s
    >>> ready.count, ready.copied.round(4).tolist(), ready.still_since   # still from 0.25 s
    (1, [0.4045, 0.8408], 0.25)
    """

    def __init__(self, config: ImitationConfig, apprentice_joints: Sequence[str],
                 master_joints: Sequence[str], master_limits: object) -> None:
        if not isinstance(config, ImitationConfig):
            raise TypeError(f'config must be an ImitationConfig, got {type(config).__name__}')
        self._config = config
        self._apprentice_joints = _joint_names('apprentice_joints', apprentice_joints)
        self._master_joints = _joint_names('master_joints', master_joints)
        copied = ('shoulder', 'elbow') if config.master_kind == 'human' else (
            'shoulder', 'elbow', 'zed')
        #: the robot's (shoulder, elbow[, zed]) in its positions
        self._apprentice_index = [_find_joint('apprentice_joints', self._apprentice_joints, j)
                                  for j in copied]
        if config.master_kind == 'human':
            if len(self._master_joints) != 3 or not all(
                    n.endswith('_' + j) for n, j in zip(
                        self._master_joints, ('shoulder', 'elbow', 'wrist'), strict=True)):
                raise ValueError(
                    'master_joints of a human master must be (<arm>_shoulder, <arm>_elbow, '
                    f'<arm>_wrist) in that order, got {list(self._master_joints)}')
        #: the master's joints that copy the robot's posture
        self._master_index = [_find_joint('master_joints', self._master_joints, j)
                              for j in copied]
        m = len(self._master_joints)
        limits = np.asarray(master_limits, dtype=float)
        if limits.shape != (m, 2):
            raise ValueError(f'master_limits must have shape ({m}, 2) (lower, upper of each of '
                             f'{list(self._master_joints)}), got {limits.shape}')
        if not np.all(np.isfinite(limits)) or np.any(limits[:, 0] > limits[:, 1]):
            raise ValueError('master_limits must be finite with lower <= upper, got '
                             f'{limits.tolist()}')
        self._limits = limits.copy()
        self._imitator = HumanImitator(error_std_deg=config.error_std_deg,
                                       wrist_std_deg=config.wrist_std_deg, seed=config.seed)
        # the second RTX's copy errors: a generator of their own with the same seed
        self._rng = np.random.default_rng(config.seed)
        self._count = 0
        self._apprentice_q: np.ndarray | None = None
        self._apprentice_still_since: float | None = None
        # the person imitates postures the robot moves to (not the one it starts in), each
        # once: so every teaching pose gets one draw of the error, whatever the timing
        self._apprentice_moved = False
        self._imitated_at: np.ndarray | None = None
        self._copied = np.zeros(0)
        self._pending_since: float | None = None
        self._held_error: np.ndarray | None = None
        self._master_still_since: float | None = None
        self._master_rest_since: float | None = None

    # ------------------------------------------------------------------ read-only state
    @property
    def config(self) -> ImitationConfig:
        """The configuration."""
        return self._config

    @property
    def apprentice_joints(self) -> tuple[str, ...]:
        """Names of the robot's joints, in the order :meth:`observe_apprentice` takes."""
        return self._apprentice_joints

    @property
    def master_joints(self) -> tuple[str, ...]:
        """Names of the master's joints, in the order :meth:`step` takes and gives."""
        return self._master_joints

    @property
    def count(self) -> int:
        """How many "ready"s have been given."""
        return self._count

    @property
    def pending(self) -> bool:
        """Whether the master has copied a posture and not said "ready" for it yet."""
        return self._pending_since is not None

    @property
    def copied(self) -> np.ndarray:
        """The robot's posture (normalised commands) copied last; empty before the first."""
        return self._copied.copy()

    @property
    def imitator(self) -> HumanImitator:
        """The person's judgement (its :attr:`HumanImitator.errors_deg` holds the errors)."""
        return self._imitator

    # ------------------------------------------------------------------ inputs
    def observe_apprentice(self, t: float, q: object, speed: float) -> None:
        """Take in the robot's posture as the master sees it at time ``t``.

        Parameters
        ----------
        t : float
            Time (s) of the observation, on the clock that :meth:`step` uses.
        q : array_like, shape (n,)
            The robot's joint positions (rad, m) in the order of :attr:`apprentice_joints`.
        speed : float
            The robot's joint speed (the largest absolute joint velocity), >= 0.

        Raises
        ------
        ValueError
            For a time or speed that is not a finite number (or a negative speed), or
            positions of the wrong shape or not finite.

        Examples
        --------
        >>> p = ImitationProtocol(ImitationConfig(), ('a_shoulder', 'a_elbow'),
        ...                       ('h_shoulder', 'h_elbow', 'h_wrist'), HUMAN_LIMITS)
        >>> p.observe_apprentice(0.0, [0.0, 0.5], speed=0.0)
        """
        now = _time(t)
        q = _vector('q', q, self._apprentice_joints)
        speed = _number('speed', speed, 0.0)
        cfg = self._config
        self._apprentice_q = q
        if speed > cfg.settle_speed:
            self._apprentice_still_since = None
            if self._imitated_at is None or \
                    np.abs(q - self._imitated_at).max() > cfg.settle_tolerance:
                self._apprentice_moved = True   # a new posture to imitate once it rests
        elif self._apprentice_still_since is None:
            self._apprentice_still_since = now

    def step(self, t: float, master_q: object, master_velocity: object,
             master_targets: object) -> ImitationStep:
        """Advance the protocol to time ``t`` given the master's state.

        Parameters
        ----------
        t : float
            Time (s), on the clock of :meth:`observe_apprentice`.
        master_q : array_like, shape (m,)
            The master's joint positions (rad, m), in the order of :attr:`master_joints`.
        master_velocity : array_like, shape (m,)
            The master's joint velocities (rad/s, m/s).
        master_targets : array_like, shape (m,)
            The master's current joint targets (rad, m).

        Returns
        -------
        ImitationStep
            New targets for the master (or None), or the "ready" due now (or None).

        Raises
        ------
        ValueError
            For a time that is not a finite number, or master arrays of the wrong shape or
            not finite.

        Examples
        --------
        >>> p = ImitationProtocol(ImitationConfig(), ('a_shoulder', 'a_elbow'),
        ...                       ('h_shoulder', 'h_elbow', 'h_wrist'), HUMAN_LIMITS)
        >>> result = p.step(0.0, np.zeros(3), np.zeros(3), np.zeros(3))
        >>> result.targets is None and result.ready is None   # the robot has not moved
        True
        """
        now = _time(t)
        q_m = _vector('master_q', master_q, self._master_joints)
        v_m = _vector('master_velocity', master_velocity, self._master_joints)
        targets = _vector('master_targets', master_targets, self._master_joints)
        cfg = self._config
        at = self._master_index
        # is the master at rest in the posture it aims at (its targets), and since when
        speed = np.abs(v_m).max()
        reached = np.abs(q_m[at] - targets[at]).max() <= cfg.settle_tolerance
        if speed > cfg.settle_speed or not reached:
            self._master_still_since = None
        elif self._master_still_since is None:
            self._master_still_since = now
        # at rest at all (a posture at the edge of the master's range may stay a little off)
        if speed > cfg.settle_speed:
            self._master_rest_since = None
        elif self._master_rest_since is None:
            self._master_rest_since = now
        if self._pending_since is not None:
            if self._apprentice_moved:
                # the robot moved again before the "ready": track it again
                self._pending_since = None
                return ImitationStep()
            # settling in the copied posture: "ready" once there and still a while, or once
            # at rest for a long while where it cannot get closer
            there = self._master_still_since is not None and \
                now - self._master_still_since >= cfg.settle_time
            stuck = self._master_rest_since is not None and \
                now - max(self._master_rest_since, self._pending_since) >= \
                cfg.settle_time + cfg.stuck_margin
            if there or stuck:
                still_since = self._master_still_since if there else max(
                    self._master_rest_since, self._pending_since)
                self._pending_since = None
                self._held_error = None   # the next move gets its own misjudgement
                self._count += 1
                copied = self._copied.copy()
                copied.setflags(write=False)
                return ImitationStep(ready=ImitationReady(count=self._count, copied=copied,
                                                          still_since=float(still_since)))
            return ImitationStep()
        q = self._apprentice_q
        if q is None:
            return ImitationStep()
        if self._apprentice_still_since is None:
            if cfg.track_while_moving:  # follow the robot's movement as it happens
                if self._held_error is None:  # the misjudgement of this move
                    self._held_error = self._draw_error()
                return ImitationStep(targets=self._copy_target(q, targets, record=False))
            return ImitationStep()
        if now - self._apprentice_still_since < cfg.settle_time + cfg.reaction_time:
            return ImitationStep()
        if not self._apprentice_moved:
            return ImitationStep()  # this posture is imitated already (or the robot only crept)
        self._apprentice_moved = False
        self._imitated_at = q.copy()
        self._copied = self._robot_command(q)
        if self._held_error is None:  # did not track: judge the posture now
            self._held_error = self._draw_error()
        new = self._copy_target(q, targets, record=True)
        if np.abs(new - targets)[at].max() > cfg.settle_tolerance:
            self._master_still_since = None   # a new posture to reach, not the tracked one
        self._pending_since = now
        return ImitationStep(targets=new)

    # ------------------------------------------------------------------ the copy
    def _robot_command(self, apprentice_q: np.ndarray) -> np.ndarray:
        """The robot's posture as normalised commands (shoulder, elbow[, z]) in [0, 1]."""
        return np.clip(commands.to_normalized('rtx', apprentice_q[self._apprentice_index]),
                       0.0, 1.0)

    def _draw_error(self) -> np.ndarray:
        """One misjudgement: the person's (see HumanImitator), or a second RTX's copy error."""
        if self._config.master_kind == 'human':
            return self._imitator.draw_error()
        return self._rng.normal(0.0, self._imitator.error_std_deg / 180.0, 3)

    def _copy_target(self, apprentice_q: np.ndarray, targets: np.ndarray,
                     record: bool) -> np.ndarray:
        """The master's joint targets that copy the robot's posture with the held error.

        ``record`` counts the error as that of a final posture (the person's statistics).
        """
        robot_cmd = self._robot_command(apprentice_q)
        if self._config.master_kind == 'human':
            return self._imitator.imitate(robot_cmd, error=self._held_error, record=record)
        copied = np.clip(robot_cmd + self._held_error, 0.0, 1.0)
        new = targets.copy()
        new[self._master_index] = commands.to_joint('rtx', copied)
        return np.clip(new, self._limits[:, 0], self._limits[:, 1])


def _time(t: object) -> float:
    if isinstance(t, (bool, np.bool_)) or not isinstance(t, (int, float, np.number)):
        raise TypeError(f't must be a real number of seconds, got {t!r}')
    value = float(t)
    if not math.isfinite(value):
        raise ValueError(f't must be a finite number of seconds, got {value}')
    return value


def _vector(name: str, x: object, joints: tuple[str, ...]) -> np.ndarray:
    arr = np.array(x, dtype=float)
    if arr.shape != (len(joints),):
        raise ValueError(f'{name} must have shape ({len(joints)},) for joints {list(joints)}, '
                         f'got shape {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name} must be finite, got {arr.tolist()}')
    return arr


def _joint_names(name: str, names: Sequence[str]) -> tuple[str, ...]:
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise TypeError(f'{name} must be a sequence of joint names (str), got {names!r}')
    out = tuple(names)
    if not out or len(set(out)) != len(out):
        raise ValueError(f'{name} must be distinct joint names, at least one, got {list(out)}')
    return out


def _find_joint(name: str, joints: tuple[str, ...], joint: str) -> int:
    hits = [i for i, n in enumerate(joints) if n.endswith('_' + joint)]
    if len(hits) != 1:
        raise ValueError(f'{name} must hold exactly one joint named <arm>_{joint}, got '
                         f'{list(joints)}')
    return hits[0]
