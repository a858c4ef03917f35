"""Pairing the eyes of two cameras that see the same arm, by the nearest stamps.

Two cameras render on their own timers, each showing the newest joint state it has, so their
stamps rarely coincide. While the arm moves, an eye of one camera stacked with an eye the other
took 50 ms earlier describes no posture at all (at the 3D wave's peak the elbow turns 6 deg in
50 ms). :class:`ViewPairer` pairs as an approximate-time synchroniser does: each eye of the
first view waits until the second view has an eye at or after its stamp (or until the stream
has moved on by more than the tolerance) and is then paired with the second view's eye nearest
in time, within the tolerance. The cost is at most one frame of the second camera in latency.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class View:
    """One camera's eye: its time (s), the eye, and the message stamp it came with."""

    t: float
    eye: np.ndarray
    stamp: object = None


@dataclass(frozen=True)
class PairedEye:
    """Two views stacked (first over second) and the older of the two (which stamps it)."""

    eye: np.ndarray
    older: View
    skew: float          # |t_first - t_second| (s)


class ViewPairer:
    """Pair the eyes of a first and a second camera by the nearest stamps.

    Parameters
    ----------
    tolerance : float
        Largest accepted stamp difference of a pair (s), > 0.
    depth : int, optional
        How many eyes of each view are kept while waiting for a partner, >= 2.

    Examples
    --------
    >>> p = ViewPairer(0.1)
    >>> p.add('second', View(0.98, np.ones((1, 2))))
    []
    >>> p.add('first', View(1.00, np.zeros((1, 2))))   # waits: a nearer second may come
    []
    >>> [round(x.skew, 3) for x in p.add('second', View(1.01, np.ones((1, 2))))]
    [0.01]
    """

    def __init__(self, tolerance: float, depth: int = 8) -> None:
        tolerance = float(tolerance)
        if not np.isfinite(tolerance) or tolerance <= 0.0:
            raise ValueError(f'tolerance must be a finite number of seconds > 0, got {tolerance}')
        if int(depth) < 2:
            raise ValueError(f'depth must be >= 2 eyes, got {depth}')
        self.tolerance = tolerance
        self._first: deque[View] = deque(maxlen=int(depth))
        self._second: deque[View] = deque(maxlen=int(depth))
        self._newest = -np.inf
        #: First-view eyes given up on: no second view within the tolerance (or shapes differ).
        self.unpaired = 0

    @property
    def waiting(self) -> int:
        """How many first-view eyes wait for a second-view partner."""
        return len(self._first)

    def add(self, which: str, view: View) -> list[PairedEye]:
        """Take an eye of ``'first'`` or ``'second'``; return the pairs it completes, oldest first.

        ``ValueError`` for another ``which``.
        """
        if which not in ('first', 'second'):
            raise ValueError(f"which must be 'first' or 'second', got {which!r}")
        queue = self._first if which == 'first' else self._second
        if which == 'first' and len(queue) == queue.maxlen:
            self.unpaired += 1        # the oldest waiting eye falls out unpaired
        queue.append(view)
        if len(queue) > 1 and queue[-2].t > view.t:     # keep each queue in time order
            items = sorted(queue, key=lambda v: v.t)
            queue.clear()
            queue.extend(items)
        self._newest = max(self._newest, view.t)
        return self._drain()

    def _drain(self) -> list[PairedEye]:
        out = []
        while self._first:
            first = self._first[0]
            later = any(s.t >= first.t for s in self._second)
            moved_on = self._newest > first.t + self.tolerance
            if not later and not moved_on:
                break                  # a second-view eye nearer in time may still come
            self._first.popleft()
            near = [s for s in self._second if abs(s.t - first.t) <= self.tolerance
                    and s.eye.shape == first.eye.shape]
            if not near:
                self.unpaired += 1
                continue
            second = min(near, key=lambda s: abs(s.t - first.t))
            while self._second and self._second[0].t < second.t:
                self._second.popleft()       # older second-view eyes are of no more use
            older = second if second.t < first.t else first
            out.append(PairedEye(np.vstack([first.eye, second.eye]), older,
                                 abs(first.t - second.t)))
        return out
