"""The simulated person of "the human imitates the robot" (thesis sec. 5.2.2).

The robot takes a posture; the person places their arm in the most similar posture of their
own, judged by eye. Seen from above, the most similar posture of a two-link arm is the one
whose upper arm and forearm point the same ways as the robot's, i.e. the same thesis angles
(sec. 6.1.3), clipped to the person's joint ranges. The judgement is never exact: each copy
carries an imitation error, drawn here as Gaussian noise on the thesis angles with a
configurable bias and standard deviation (degrees).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import logging
import math

import numpy as np

from rtx_sim import commands

__all__ = ['HUMAN_LIMITS', 'HumanImitator']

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
