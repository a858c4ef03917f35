"""What TINMAN itself remembers across sleeps: its repeat buffer and its own memory file.

A generation of memories (:class:`~eye_arm_nodes.cores.memory.MemoryStore`) holds the
neuron's files and TINMAN's two: :data:`TINMAN_FILE` (:class:`TinmanMemory`: age, epochs,
model, follow mode) and :data:`REPEAT_FILE` (:class:`RepeatBuffer`: the commands it gave
while following, with their times). Both are written atomically in open formats and
checked when read.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from eye_arm_nodes.cores.memory import (
    CHECKSUM_FIELD,
    atomic_write_json,
    atomic_write_npz,
    check_npz_int,
    load_json_object,
    load_npz,
    read_version,
    verify_json_checksum,
)
from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES
from eye_arm_nodes.cores.tinman.events import FOLLOW_MODES
from fuzzy_core.eye_arm import MODEL_KINDS

TINMAN_FILE = 'tinman.json'
REPEAT_FILE = 'repeat.npz'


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
        check_npz_int(path, 'format_version', data['format_version'])
        read_version(Path(path), data['format_version'])
        t, c = data['times'], data['commands']
        if t.ndim != 1 or c.ndim != 2:
            raise ValueError(f'{path}: times must have shape (p,) and commands (p, k), got '
                             f'{t.shape} and {c.shape}; it is refused')
        if t.dtype != np.float64 or c.dtype != np.float64:
            raise ValueError(f'{path}: times and commands must be float64 (as saved), got '
                             f'{t.dtype} and {c.dtype}; it is refused')
        if len(t) != len(c) or (len(t) and (not np.all(np.isfinite(c)) or
                                             not np.all(np.isfinite(t)) or
                                             np.any(np.diff(t) < 0))):
            raise ValueError(f'{path}: times and commands do not match; it is refused')
        if len(t) and (c.shape[1] not in (2, 3) or c.min() < 0.0 or c.max() > 1.0):
            raise ValueError(f'{path}: commands must hold 2 or 3 normalised values in [0, 1] '
                             f'each, got shape {c.shape}, range [{c.min():g}, {c.max():g}]; '
                             'it is refused')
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
        atomic_write_json(path, asdict(self), checksum=True)

    @classmethod
    def load(cls, path: Path) -> TinmanMemory:
        """Read and check a JSON memory; ``ValueError`` for a refused file."""
        path = Path(path)
        data = load_json_object(path)
        unknown = set(data) - set(cls.__dataclass_fields__) - {CHECKSUM_FIELD}
        if unknown:
            raise ValueError(f'{path} has unknown fields {sorted(unknown)}; it is refused')
        memory = cls(**{k: v for k, v in data.items() if k != CHECKSUM_FIELD})
        for name in ('age', 'epoch'):  # they go into uint32 fields of TinmanState
            value = getattr(memory, name)
            if isinstance(value, bool) or not isinstance(value, int) or \
                    not 0 <= value < 2**32:
                raise ValueError(f'{path}: {name} must be an int in [0, 2**32), got '
                                 f'{value!r}; it is refused')
        for name, accepted in (('model_kind', ('', *MODEL_KINDS)),
                               ('scenario', SCENARIO_NAMES)):
            if not isinstance(getattr(memory, name), str):
                raise ValueError(f'{path}: {name} must be a string, got '
                                 f'{getattr(memory, name)!r}; it is refused')
            if getattr(memory, name) not in accepted:
                raise ValueError(f'{path}: {name} {getattr(memory, name)!r} is not one of '
                                 f'{accepted}; it is refused')
        if memory.follow_mode not in FOLLOW_MODES:
            raise ValueError(f'{path}: follow_mode {memory.follow_mode!r} is not one of '
                             f'{FOLLOW_MODES}')
        verify_json_checksum(path, data)
        return memory
