"""TINMAN's logic without ROS: behaviours, teaching plans, follow laws, memories.

TINMAN (thesis Appendix I) learns eye-arm coordination by associating the images it sees
with the commands it gives its own arm, then imitates a master arm and repeats what it did.
The node ``tinman`` drives the graph with these pieces.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
import math
from pathlib import Path

import numpy as np

from eye_arm_nodes.cores.memory import (
    atomic_write_json,
    atomic_write_npz,
    load_json_object,
    load_npz,
    read_version,
)
from rtx_sim.commands import ZED_STROKE_3D

#: Behaviours a user can ask for (``wake`` loads memories and returns to idle).
BEHAVIOURS = ('idle', 'learn', 'watch', 'follow', 'repeat', 'test', 'sleep', 'wake')
FOLLOW_MODES = ('open_loop', 'closed_loop')
#: ``test`` modes: ``offline`` scores the stored held-out examples; ``live`` has the master
#: take test poses and scores the apprentice's reading of each, seen live (the listing's
#: human test, Appendix I).
TEST_MODES = ('offline', 'live')
#: Normalised command unit -> SI: shoulder and elbow span 180 degrees, z the column stroke.
SI_SPANS = {'shoulder': math.pi, 'elbow': math.pi, 'z': ZED_STROKE_3D[1] - ZED_STROKE_3D[0]}
TINMAN_FILE = 'tinman.json'
REPEAT_FILE = 'repeat.npz'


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


def closed_loop_command(current: np.ndarray, master_pred: np.ndarray, own_pred: np.ndarray,
                        gain: float, envelope: np.ndarray) -> np.ndarray:
    """Visual servoing step of TINMAN's two-camera follow (Appendix I, behaviour 'f').

    The robot moves by the difference between the model's command for the master's image
    and the model's command for its own arm's image: ``c + gain * (m - o)``, kept inside the
    safe envelope. The model's own errors cancel where both arms look alike.
    """
    step = np.asarray(current) + gain * (np.asarray(master_pred) - np.asarray(own_pred))
    return np.clip(step, envelope[:, 0], envelope[:, 1])


def arm_settled(q: np.ndarray, target: np.ndarray, velocity: np.ndarray, pos_tol: float,
                vel_tol: float) -> bool:
    """Whether an arm is at rest at its target."""
    return bool(np.abs(np.asarray(q) - target).max() <= pos_tol
                and (len(velocity) == 0 or np.abs(velocity).max() <= vel_tol))


class RepeatBuffer:
    """Commands TINMAN gave while following, with their times, for repeat."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.commands: list[np.ndarray] = []

    def __len__(self) -> int:
        return len(self.times)

    def clear(self) -> None:
        """Forget the buffer (a new follow starts one)."""
        self.times, self.commands = [], []

    def append(self, t: float, command: np.ndarray) -> None:
        """Record a command given at time ``t`` (s)."""
        self.times.append(float(t))
        self.commands.append(np.asarray(command, dtype=float).copy())

    def trim(self, max_len: int) -> None:
        """Keep only the newest ``max_len`` (>= 1) commands.

        Examples
        --------
        >>> buffer = RepeatBuffer()
        >>> for t in range(5):
        ...     buffer.append(float(t), np.zeros(2))
        >>> buffer.trim(2)
        >>> buffer.times
        [3.0, 4.0]
        """
        if max_len < 1:
            raise ValueError(f'max_len must be >= 1, got {max_len}')
        if len(self.times) > max_len:
            del self.times[:-max_len]
            del self.commands[:-max_len]

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(times from the start (s), commands (p, k))."""
        if not self.times:
            return np.zeros(0), np.zeros((0, 0))
        t = np.asarray(self.times)
        return t - t[0], np.stack(self.commands)

    def command_at(self, elapsed: float) -> np.ndarray | None:
        """The command recorded at ``elapsed`` seconds after the start; None past the end."""
        t, c = self.arrays()
        if not len(t) or elapsed > t[-1]:
            return None
        return c[max(int(np.searchsorted(t, elapsed, side='right')) - 1, 0)]

    def save(self, path: Path) -> None:
        """Write the buffer as npz atomically."""
        t, c = self.arrays()
        atomic_write_npz(path, format_version=np.array(1), times=t, commands=c)

    @classmethod
    def load(cls, path: Path) -> RepeatBuffer:
        """Read a buffer written by :meth:`save`."""
        data = load_npz(path, ('format_version', 'times', 'commands'))
        read_version(Path(path), data['format_version'])
        t, c = data['times'], data['commands']
        if t.ndim != 1 or c.ndim != 2 or t.dtype.kind not in 'fiu' or \
                c.dtype.kind not in 'fiu':
            raise ValueError(f'{path}: times must have shape (p,) and commands (p, k), got '
                             f'{t.shape} and {c.shape}; it is refused')
        if len(t) != len(c) or (len(t) and (not np.all(np.isfinite(c)) or
                                             not np.all(np.isfinite(t)) or
                                             np.any(np.diff(t) < 0))):
            raise ValueError(f'{path}: times and commands do not match; it is refused')
        buffer = cls()
        for ti, ci in zip(t, c, strict=True):
            buffer.append(float(ti), ci)
        return buffer


@dataclass
class TinmanMemory:
    """What TINMAN itself remembers across sleeps."""

    age: int = 0
    epoch: int = 0
    model_kind: str = ''
    follow_mode: str = 'open_loop'
    scenario: str = '2d'
    format_version: int = 1

    def save(self, path: Path) -> None:
        """Write as JSON atomically."""
        atomic_write_json(path, asdict(self))

    @classmethod
    def load(cls, path: Path) -> TinmanMemory:
        """Read and check a JSON memory; ``ValueError`` for a refused file."""
        path = Path(path)
        data = load_json_object(path)
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f'{path} has unknown fields {sorted(unknown)}; it is refused')
        memory = cls(**data)
        for name in ('age', 'epoch'):  # they go into uint32 fields of TinmanState
            value = getattr(memory, name)
            if isinstance(value, bool) or not isinstance(value, int) or \
                    not 0 <= value < 2**32:
                raise ValueError(f'{path}: {name} must be an int in [0, 2**32), got '
                                 f'{value!r}; it is refused')
        for name in ('model_kind', 'scenario'):
            if not isinstance(getattr(memory, name), str):
                raise ValueError(f'{path}: {name} must be a string, got '
                                 f'{getattr(memory, name)!r}; it is refused')
        if memory.follow_mode not in FOLLOW_MODES:
            raise ValueError(f'{path}: follow_mode {memory.follow_mode!r} is not one of '
                             f'{FOLLOW_MODES}')
        return memory
