"""Keep a MuJoCo world in step with the wall clock from a periodic timer."""
from __future__ import annotations

import time


class RealTimeStepper:
    """Step a :class:`rtx_sim.World` by the wall time elapsed since the previous call.

    Parameters
    ----------
    world : rtx_sim.World
    max_periods : int
        At most this many control periods per call, so that a stalled process catches up
        gradually instead of freezing in a long burst.
    """

    def __init__(self, world, max_periods: int = 10) -> None:
        self.world = world
        self.max_periods = max_periods
        self._last = time.monotonic()
        self._debt = 0.0
        self.skipped = 0.0

    def __call__(self) -> int:
        """Advance the world; return the number of control periods stepped."""
        now = time.monotonic()
        self._debt += now - self._last
        self._last = now
        period = self.world.control_period
        n = int(self._debt / period)
        if n > self.max_periods:
            self.skipped += (n - self.max_periods) * period
            n = self.max_periods
            self._debt = 0.0
        else:
            self._debt -= n * period
        if n:
            self.world.step(n * period)
        return n
