"""The apprentice's safety gate: the safe envelope of commands and a watchdog.

ROS-free, so that it is tested with many random commands without a graph. The original
TINMAN refused any command outside a safe envelope of normalised commands (shoulder in
(0.25, 0.75), elbow in (0.27, 0.51), z in (0.12, 0.53) on its bench); here the envelope is a
parameter whose default is the teaching range of the scenario. Joint limits and speed
limits are enforced below the gate, by the simulated drives (:class:`rtx_sim.World` clips
targets into the joint ranges and moves each actuator set-point at most at its speed limit).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np


@dataclass
class GateCounters:
    """How many commands the gate accepted and refused, by reason."""

    accepted: int = 0
    refused_non_finite: int = 0
    refused_shape: int = 0
    refused_envelope: int = 0

    @property
    def refused(self) -> int:
        """All refusals."""
        return self.refused_non_finite + self.refused_shape + self.refused_envelope


@dataclass
class CommandGate:
    """Check normalised commands against the safe envelope before they become targets.

    Parameters
    ----------
    envelope : numpy.ndarray, shape (k, 2)
        Inclusive (low, high) of each normalised command (shoulder, elbow[, z]).
    """

    envelope: np.ndarray
    counters: GateCounters = field(default_factory=GateCounters)

    def __post_init__(self) -> None:
        self.envelope = np.asarray(self.envelope, dtype=np.float64)
        if self.envelope.ndim != 2 or self.envelope.shape[1] != 2:
            raise ValueError(f'envelope must have shape (k, 2), got {self.envelope.shape}')
        if np.any(self.envelope[:, 0] > self.envelope[:, 1]) or np.any(
                (self.envelope < 0) | (self.envelope > 1)):
            raise ValueError(f'envelope rows must be (low, high) within [0, 1], got '
                             f'{self.envelope.tolist()}')

    def check(self, cmd) -> tuple[bool, str]:
        """Return (accepted, reason) for a normalised command; count the outcome."""
        values = np.asarray(cmd, dtype=np.float64).ravel()
        k = self.envelope.shape[0]
        if values.size != k:
            self.counters.refused_shape += 1
            return False, f'command has {values.size} values; this arm takes {k}'
        if not np.all(np.isfinite(values)):
            self.counters.refused_non_finite += 1
            return False, f'command holds NaN or inf: {values.tolist()}'
        low, high = self.envelope[:, 0], self.envelope[:, 1]
        outside = (values < low) | (values > high)
        if np.any(outside):
            self.counters.refused_envelope += 1
            names = ('shoulder', 'elbow', 'z')
            bad = ', '.join(f'{names[i]}={values[i]:.4g} not in [{low[i]:.4g}, {high[i]:.4g}]'
                            for i in np.flatnonzero(outside))
            return False, 'command outside the safe envelope: ' + bad
        self.counters.accepted += 1
        return True, ''


class Watchdog:
    """Expire when no valid command has come for ``timeout`` seconds."""

    def __init__(self, timeout: float) -> None:
        if not timeout > 0:
            raise ValueError(f'watchdog timeout must be > 0 s, got {timeout}')
        self.timeout = float(timeout)
        self.last_kick: float | None = None
        self.expirations = 0
        self._expired = True

    def kick(self, now: float) -> None:
        """A valid command arrived at ``now``."""
        self.last_kick = now
        self._expired = False

    def check(self, now: float) -> bool:
        """Return True exactly once per silence longer than the timeout."""
        if self._expired or self.last_kick is None:
            return False
        if now - self.last_kick > self.timeout:
            self._expired = True
            self.expirations += 1
            return True
        return False


@dataclass
class MotionShaper:
    """A speed- and acceleration-limited reference that the drives can follow.

    The simulated drives move their set-points at most at the joints' speed limits, but the
    joints follow the set-points through a position servo that overshoots a set-point ramp
    that starts or reverses at once (up to about 1.3 times the limit under a flood of
    reversing commands). The driver therefore feeds the drives a reference that moves at
    most at ``speed_fraction`` of each limit and changes speed at most at
    ``limit / accel_time``, so that the joints themselves stay under their limits.

    Parameters
    ----------
    vmax : numpy.ndarray, shape (n,)
        Speed limit of each joint (rad/s or m/s), > 0.
    limits : numpy.ndarray, shape (n, 2)
        Range of each joint (rad or m); the reference never leaves it.
    speed_fraction : float
        Fraction of the limit the reference moves at, in (0, 1].
    accel_time : float
        Seconds the reference takes to reach full speed from rest, >= 0 (0: no limit).

    Notes
    -----
    Per control period ``dt``, with ``e = goal - position``, ``v_max = speed_fraction *
    vmax`` and ``a = v_max / accel_time``: the wanted speed is ``sign(e) * min(v_max,
    sqrt(2 a |e|))`` (the speed from which it can still stop at the goal), the speed moves
    toward it by at most ``a dt``, and a step that would reach or pass the goal at a speed of
    at most ``2 a dt`` ends on it, at rest (a faster one passes it and comes back). So
    ``|speed| <= v_max`` at every period, and ``|change of speed| <= a dt`` except for two
    stops: the last step onto the goal (it moves at most ``2 a dt`` from a speed of at most
    ``3 a dt``, so the speed changes by at most ``3 a dt`` there) and a stop at the end of a
    joint's range, which a goal changed while the reference sped toward that end can make
    (the reference is then at rest there; only the speed bound holds). The stopping
    speed is the discrete form of ``sqrt(2 a |e|)``: the largest ``v`` with
    ``v dt + (v - a dt) dt + ... <= |e|``, i.e. ``a dt (sqrt(1/4 + 2 |e| / (a dt^2)) - 1/2)``.

    Examples
    --------
    >>> shaper = MotionShaper(np.array([1.0]), np.array([[-2.0, 2.0]]))
    >>> shaper.reset(np.array([0.0]))
    >>> shaper.set_goal(np.array([1.0]))
    >>> float(shaper.step(0.01)[0]) <= 0.9 * 0.01
    True
    """

    vmax: np.ndarray
    limits: np.ndarray
    speed_fraction: float = 0.9
    accel_time: float = 0.05

    def __post_init__(self) -> None:
        self.vmax = np.asarray(self.vmax, dtype=np.float64).ravel()
        self.limits = np.asarray(self.limits, dtype=np.float64)
        n = self.vmax.size
        if n == 0 or not np.all(np.isfinite(self.vmax)) or np.any(self.vmax <= 0):
            raise ValueError(f'vmax must hold finite speeds > 0, got {self.vmax.tolist()}')
        if self.limits.shape != (n, 2) or not np.all(self.limits[:, 0] <= self.limits[:, 1]):
            raise ValueError(f'limits must have shape ({n}, 2) with low <= high, got '
                             f'{self.limits.tolist()}')
        if not 0 < self.speed_fraction <= 1:
            raise ValueError(f'speed_fraction must be in (0, 1], got {self.speed_fraction}')
        if not (self.accel_time == 0 or 1e-3 <= self.accel_time < math.inf):
            raise ValueError(f'accel_time must be 0 or in [0.001, inf) s, got '
                             f'{self.accel_time}')
        self.position = np.clip(np.zeros(n), self.limits[:, 0], self.limits[:, 1])
        self.velocity = np.zeros(n)
        self.goal = self.position.copy()

    def _checked(self, q, what: str) -> np.ndarray:
        q = np.asarray(q, dtype=np.float64).ravel()
        if q.shape != self.vmax.shape or not np.all(np.isfinite(q)):
            raise ValueError(f'{what} must be {self.vmax.size} finite values, got {q.tolist()}')
        return np.clip(q, self.limits[:, 0], self.limits[:, 1])

    def reset(self, q) -> None:
        """Start at rest at ``q`` (clipped into the ranges), with ``q`` as the goal."""
        self.position = self._checked(q, 'q')
        self.velocity = np.zeros_like(self.position)
        self.goal = self.position.copy()

    def set_goal(self, goal) -> None:
        """Move toward ``goal`` (clipped into the ranges)."""
        self.goal = self._checked(goal, 'goal')

    def hold(self) -> None:
        """Stop where the reference is (it decelerates at the acceleration limit)."""
        self.goal = self.position.copy()

    def step(self, dt: float) -> np.ndarray:
        """Advance the reference by ``dt`` seconds (> 0); return the new position."""
        if not dt > 0:
            raise ValueError(f'dt must be > 0 s, got {dt}')
        v_max = self.speed_fraction * self.vmax
        error = self.goal - self.position
        if self.accel_time > 0:
            accel = v_max / self.accel_time
            dv = accel * dt   # fastest speed that still stops within |error| in steps of dv
            stop = dv * (np.sqrt(0.25 + 2.0 * np.abs(error) / (accel * dt * dt)) - 0.5)
            wanted = np.sign(error) * np.minimum(v_max, stop)
            self.velocity = self.velocity + np.clip(wanted - self.velocity, -accel * dt,
                                                    accel * dt)
        else:
            self.velocity = np.sign(error) * v_max
        move = self.velocity * dt
        arrive = (np.abs(move) >= np.abs(error)) & (move * error >= 0)
        if self.accel_time > 0:   # too fast to stop on it: pass it and come back
            arrive &= np.abs(self.velocity) <= 2.0 * v_max / self.accel_time * dt
        new = np.where(arrive, self.goal, self.position + move)
        # a goal that changed while the reference sped toward the end of a range can carry
        # it there: it stops at the end (as the drive would), at rest, not moving on
        at_end = (new < self.limits[:, 0]) | (new > self.limits[:, 1])
        self.position = np.clip(new, self.limits[:, 0], self.limits[:, 1])
        self.velocity = np.where(arrive | at_end, 0.0, self.velocity)
        return self.position.copy()
