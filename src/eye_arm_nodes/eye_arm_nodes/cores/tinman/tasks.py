"""What each of TINMAN's behaviours keeps while it runs: its phases and its work.

A behaviour that takes several steps holds a task (a dataclass) whose ``phase`` (an enum)
says what it waits for; a service call it waits for is a :class:`Pending`. The logic that
advances each task is in the behaviour's module (``teach``, ``follow``, ``evaluate``,
``sleep_wake``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import enum
from pathlib import Path

import numpy as np

from eye_arm_nodes.cores.tinman.events import Reply
from eye_arm_nodes.cores.tinman.memories import RepeatBuffer, TinmanMemory
from eye_arm_nodes.cores.tinman.plans import ActivePlanner


@dataclass
class Pending:
    """A service call TINMAN waits for."""

    call_id: int
    since: float
    answered: bool = False
    reply: Reply | None = None


class TeachPhase(enum.Enum):
    """Phases of one pose of ``learn``/``watch``, then the training."""

    MOVE = 'move'         # command the pose, wait until the arm rests in it
    IMITATE = 'imitate'   # watch: wait for the master's ready naming the pose
    LOOK = 'look'         # wait for an eye taken at rest in the pose; store it
    TRAIN = 'train'       # all poses done: train model_kind


@dataclass
class TeachTask:
    """``learn``/``watch``: the plan of (pose, set) and where it is.

    With the active plan the training poses are ``None`` until ``active`` chooses them, as
    the session reaches them.
    """

    plan: list[tuple[np.ndarray | None, str]]
    t: float
    i: int = 0
    phase: TeachPhase = TeachPhase.MOVE
    added: int = 0
    adding: list[tuple[int, str, Pending]] = field(default_factory=list)
    still_since: float | None = None
    moved_at: float | None = None
    settled_at: float | None = None
    look_from: float | None = None
    mismatch: float | None = None
    waits: int = 0                   # timeouts of the present pose so far
    pending: Pending | None = None   # the training
    active: ActivePlanner | None = None   # the active plan's chooser of the training poses
    #: poses of the plan as it was made; a skipped one of them is taught again at the end
    originals: int = -1
    #: the Add request of each call in ``adding`` (by call id), to send it again
    requests: dict = field(default_factory=dict)
    #: the place last written to the memory directory (progress_file)
    saved: tuple | None = None
    #: a pose to move to first, without a look (so that the master sees a move to copy)
    detour: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.originals < 0:
            self.originals = len(self.plan)


@dataclass
class RepeatTask:
    """``repeat``: when the replay began."""

    t0: float


class TestPhase(enum.Enum):
    """Phases of an offline test."""

    EVALUATE = 'evaluate'
    WAIT = 'wait'


@dataclass
class TestTask:
    """``test offline``: the neuron scores the held-out examples."""

    phase: TestPhase = TestPhase.EVALUATE
    pending: Pending | None = None


class LivePhase(enum.Enum):
    """Phases of a live test."""

    MASTER_MODE = 'master_mode'     # switch the master to teleop
    MASTER_MODING = 'master_moding'
    POSE = 'pose'                   # send the master the pose, wait until it rests in it
    READ = 'read'                   # wait for a reading of an image of it at rest
    RESTORE = 'restore'             # give the master its mode back
    RESTORING = 'restoring'


@dataclass
class LiveTestTask:
    """``test live``: the poses the master takes and what was read of them."""

    plan: np.ndarray
    phase: LivePhase = LivePhase.MASTER_MODE
    i: int = 0
    t: float = 0.0
    readings: list[np.ndarray] = field(default_factory=list)
    actual: list[np.ndarray] = field(default_factory=list)
    skipped: int = 0
    still_since: float | None = None
    look_from: float = 0.0
    reading: tuple[float, np.ndarray] | None = None
    master_previous: str = ''
    pending: Pending | None = None


class SleepPhase(enum.Enum):
    """Phases of ``sleep``."""

    HOME = 'home'
    HOMING = 'homing'
    SAVE = 'save'
    SAVING = 'saving'
    ASLEEP = 'asleep'


@dataclass
class SleepTask:
    """``sleep``: move home, have the neuron save, save TINMAN's own files, commit."""

    phase: SleepPhase
    pending: Pending | None = None
    staging: Path | None = None


class WakePhase(enum.Enum):
    """Phases of ``wake``."""

    LOAD = 'load'
    LOADING = 'loading'


@dataclass
class WakeTask:
    """``wake``: try the generations on disk, newest first."""

    phase: WakePhase = WakePhase.LOAD
    started: float | None = None
    candidates: list[Path] | None = None
    path: Path | None = None
    memory: TinmanMemory | None = None
    repeat: RepeatBuffer | None = None
    pending: Pending | None = None
    #: earlier asks of the same load, not answered yet: the first answer of any counts
    asked: list[Pending] = field(default_factory=list)


Task = TeachTask | RepeatTask | TestTask | LiveTestTask | SleepTask | WakeTask
