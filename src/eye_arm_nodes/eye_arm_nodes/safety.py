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
