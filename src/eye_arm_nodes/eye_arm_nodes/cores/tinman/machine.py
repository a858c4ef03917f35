"""TINMAN's behaviours as a state machine without ROS (thesis Appendix I).

:class:`TinmanMachine` holds what TINMAN does: the behaviours ``learn``, ``watch``,
``follow``, ``repeat``, ``test`` (offline and live), ``sleep``, ``wake`` and ``idle``, each
with its phases as an enum and its work in a dataclass. It takes events with explicit times
(the apprentice's and the master's joint states, the eyes, the master's "ready", the neuron's
readings, service replies, a tick) and returns actions (:class:`Command`,
:class:`MasterCommand`, :class:`Call`, :class:`Log`, :class:`PublishState`,
:class:`FollowModeChosen`) that the ``tinman`` node turns into ROS messages and calls. Which
services are there is a query the node answers (``available``); the memories on disk are
read and written through :class:`~eye_arm_nodes.cores.memory.MemoryStore`, which needs no ROS
either. So every behaviour runs in a test with a fake clock and fake replies.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
import enum
from pathlib import Path
from typing import ClassVar

import numpy as np

from eye_arm_nodes.cores.brain import counted, si_text
from eye_arm_nodes.cores.memory import MemoryStore
from eye_arm_nodes.cores.scenarios import Scenario
from eye_arm_nodes.cores.tinman.plans import (
    FOLLOW_MODES,
    REPEAT_FILE,
    TEST_MODES,
    TINMAN_FILE,
    RepeatBuffer,
    TinmanMemory,
    arm_settled,
    closed_loop_command,
    live_test_poses,
    reading_errors,
    split_poses,
)
from rtx_sim import commands, poses

__all__ = [
    'RESTORABLE_MASTER_MODES',
    'SERVICE_NAMES',
    'Add',
    'Answer',
    'Behaviour',
    'Call',
    'Command',
    'Evaluate',
    'Eye',
    'FollowModeChosen',
    'Home',
    'Load',
    'Log',
    'MasterCommand',
    'MasterMode',
    'PublishState',
    'Reply',
    'Save',
    'Service',
    'Snapshot',
    'TinmanMachine',
    'TinmanSettings',
    'Train',
]

#: Master modes a live test may hand back to after its teleoperation (a demonstration, which
#: would start again from its beginning, is not given back: the master holds instead).
RESTORABLE_MASTER_MODES = ('imitate', 'teleop', 'hold')


class Behaviour(enum.StrEnum):
    """What TINMAN is doing (the ``behaviour`` of its state)."""

    IDLE = 'idle'
    LEARN = 'learn'
    WATCH = 'watch'
    FOLLOW = 'follow'
    REPEAT = 'repeat'
    TEST = 'test'
    SLEEP = 'sleep'
    WAKE = 'wake'


class Eye(enum.StrEnum):
    """Whose image an eye is: the master's arm or the apprentice's own."""

    MASTER = 'master'
    OWN = 'own'


class Service(enum.StrEnum):
    """The services TINMAN calls (their ROS names in :data:`SERVICE_NAMES`)."""

    ADD = 'add'
    TRAIN = 'train'
    EVALUATE = 'evaluate'
    SAVE = 'save'
    LOAD = 'load'
    HOME = 'home'
    MASTER_MODE = 'master_mode'


#: The ROS name of each service TINMAN calls.
SERVICE_NAMES = {
    Service.ADD: '/eye_arm/add_example', Service.TRAIN: '/eye_arm/train',
    Service.EVALUATE: '/eye_arm/evaluate', Service.SAVE: '/eye_arm/save',
    Service.LOAD: '/eye_arm/load', Service.HOME: '/apprentice/move_home',
    Service.MASTER_MODE: '/master/set_mode',
}


# ---------------------------------------------------------------------------- requests
@dataclass(frozen=True)
class Add:
    """Store a training example: the ``eye`` (as received) with the command ``pose``."""

    SERVICE: ClassVar[Service] = Service.ADD
    pose: np.ndarray
    set: str
    eye: object
    which: Eye


@dataclass(frozen=True)
class Train:
    """Train ``model_kind`` (``epochs`` for the classic model, else None)."""

    SERVICE: ClassVar[Service] = Service.TRAIN
    model_kind: str
    epochs: float | None = None


@dataclass(frozen=True)
class Evaluate:
    """Score the active model on a stored set."""

    SERVICE: ClassVar[Service] = Service.EVALUATE
    set: str = 'test'


@dataclass(frozen=True)
class Save:
    """Have the neuron write its memories into the directory ``path``."""

    SERVICE: ClassVar[Service] = Service.SAVE
    path: str


@dataclass(frozen=True)
class Load:
    """Have the neuron read its memories from the directory ``path``."""

    SERVICE: ClassVar[Service] = Service.LOAD
    path: str


@dataclass(frozen=True)
class Home:
    """Move the apprentice to a named pose."""

    SERVICE: ClassVar[Service] = Service.HOME
    pose: str = 'home'


@dataclass(frozen=True)
class MasterMode:
    """Switch the master's mode."""

    SERVICE: ClassVar[Service] = Service.MASTER_MODE
    behaviour: str


Request = Add | Train | Evaluate | Save | Load | Home | MasterMode


@dataclass(frozen=True)
class Reply:
    """A service's answer, the fields TINMAN reads (those a service lacks keep defaults)."""

    success: bool
    message: str = ''
    n_train: int = 0
    n_test: int = 0
    epochs: int = 0
    joints: tuple[str, ...] = ()
    rmse_si: tuple[float, ...] = ()
    previous: str = ''


# ---------------------------------------------------------------------------- actions
@dataclass(frozen=True)
class Command:
    """Publish a normalised command to the apprentice."""

    values: np.ndarray


@dataclass(frozen=True)
class MasterCommand:
    """Publish a normalised command to the master (a live test teleoperates it)."""

    values: np.ndarray


@dataclass(frozen=True)
class Call:
    """Call a service; its answer comes back as :meth:`TinmanMachine.reply` of ``call_id``."""

    call_id: int
    request: Request


@dataclass(frozen=True)
class Log:
    """Write a log line (a warning when ``warn``)."""

    text: str
    warn: bool = False


@dataclass(frozen=True)
class PublishState:
    """Publish TINMAN's state now (:meth:`TinmanMachine.snapshot`)."""


@dataclass(frozen=True)
class FollowModeChosen:
    """A behaviour request or a memory chose a follow mode: the parameter should say it."""

    mode: str


Action = Command | MasterCommand | Call | Log | PublishState | FollowModeChosen


@dataclass(frozen=True)
class Answer:
    """The answer to a behaviour or memory request."""

    success: bool
    message: str
    previous: str
    actions: list[Action]


@dataclass(frozen=True)
class Snapshot:
    """What TINMAN's state message says."""

    behaviour: str
    scenario: str
    follow_mode: str
    model_kind: str
    age: int
    epoch: int
    n_train: int
    n_test: int
    n_repeat: int
    progress: float
    status: str


@dataclass
class TinmanSettings:
    """TINMAN's settings (the node's parameters of the same names; see the node's docs)."""

    model_kind: str = 'maxmin_mbms'
    train_epochs: int = 3000
    n_poses: int = 97
    n_test: int = 9
    pose_seed: int = 0
    auto_train: bool = True
    follow_mode: str = 'open_loop'
    follow_gain: float = 0.5
    settle_tolerance: float = 0.01
    settle_speed: float = 0.03
    settle_time: float = 0.1
    imitation_match_tolerance: float = 0.01
    phase_timeout: float = 15.0
    live_test_poses: int = 0
    repeat_max: int = 12000
    service_wait: float = 30.0
    #: seconds between repeats of a held command
    command_period: float = 0.1
    #: seconds after an unanswered wake before TINMAN tries it again
    retry_wake_after: float = 5.0


# ---------------------------------------------------------------------------- tasks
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
    """``learn``/``watch``: the plan of (pose, set) and where it is."""

    plan: list[tuple[np.ndarray, str]]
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
    pending: Pending | None = None   # the training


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


Task = TeachTask | RepeatTask | TestTask | LiveTestTask | SleepTask | WakeTask


def _message(reply: Reply | None) -> str:
    return reply.message if reply is not None else 'no answer'


class TinmanMachine:
    """TINMAN's behaviours over plain numbers and explicit times.

    Parameters
    ----------
    scenario : Scenario
        The scenario (arms, cameras, joints).
    settings : TinmanSettings
        The settings; the node changes them when its parameters change.
    available : callable
        ``available(service)``: whether a :class:`Service` answers calls now.
    store : MemoryStore, optional
        The memory directory (``sleep`` writes, ``wake`` reads); None: no memories.

    Notes
    -----
    Every event method takes ``now`` (s) and returns the actions to take, in order. The
    node calls :meth:`tick` at its rate; the events a teaching phase waits for (the arm at
    rest, the ready, the eye, an example stored) advance it at once, as a tick would.

    Examples
    --------
    >>> from eye_arm_nodes.cores.scenarios import get_scenario
    >>> machine = TinmanMachine(get_scenario('2d'), TinmanSettings(), lambda service: True)
    >>> machine.request(0.0, 'dance').message[:26]
    "unknown behaviour 'dance';"
    >>> answer = machine.request(0.0, 'follow', 'closed_loop')
    >>> answer.success, machine.behaviour, machine.settings.follow_mode
    (True, <Behaviour.FOLLOW: 'follow'>, 'closed_loop')
    """

    def __init__(self, scenario: Scenario, settings: TinmanSettings,
                 available: Callable[[Service], bool], store: MemoryStore | None = None) -> None:
        self.scenario = scenario
        self.settings = settings
        self.available = available
        self.store = store
        self.envelope = commands.command_range(scenario.name)
        self.memory = TinmanMemory(scenario=scenario.name, follow_mode=settings.follow_mode)
        self.repeat = RepeatBuffer()
        self.status = 'idle'
        self.progress = 0.0
        self.counts = (0, 0)
        self.task: Task | None = None
        #: errors of the last live test (:func:`~eye_arm_nodes.cores.tinman.plans.reading_errors`)
        self.last_live: dict | None = None
        self.last_eval: Reply | None = None
        self.current_cmd: np.ndarray | None = None
        # a wake the neuron did not answer (it was restarting, or not yet discovered): the
        # generation it could not load, and when. Until a wake succeeds, and unless it has
        # been taught since, TINMAN refuses to sleep (its newborn memories would become the
        # newest generation, and the learned ones would be pruned after two more saves) and
        # tries the wake again once the neuron's load service is there.
        self.unloaded: str | None = None
        self._unloaded_at = 0.0
        self._taught_since = False
        self._behaviour = Behaviour.IDLE
        self._state_changed = True
        self._last_sent = 0.0
        self._q: np.ndarray | None = None
        self._qd = np.zeros(0)
        #: the master's last "ready": (stamp, copied posture, still_since) in s
        self._ready: tuple[float, np.ndarray, float] = (0.0, np.zeros(0), 0.0)
        self._eyes: dict[Eye, tuple[float, object] | None] = {Eye.MASTER: None, Eye.OWN: None}
        self._own_pred: np.ndarray | None = None
        self._follow_since = 0.0
        #: the master's newest posture: (positions, speeds) of shoulder, elbow[, zed]
        self._master_q: tuple[np.ndarray, np.ndarray] | None = None
        self._master_sent: tuple[float, np.ndarray] | None = None
        self._next_call = 0
        self._throttled: dict[str, float] = {}
        self._out: list[Action] = []

    # ------------------------------------------------------------------ state
    @property
    def behaviour(self) -> Behaviour:
        """The current behaviour; a change is published at the next tick."""
        return self._behaviour

    @behaviour.setter
    def behaviour(self, value: Behaviour) -> None:
        if value != self._behaviour:
            self._state_changed = True
        self._behaviour = Behaviour(value)

    def snapshot(self) -> Snapshot:
        """TINMAN's state to publish now (a pending change counts as published)."""
        self._state_changed = False
        return Snapshot(behaviour=str(self.behaviour), scenario=self.scenario.name,
                        follow_mode=self.settings.follow_mode,
                        model_kind=self.memory.model_kind, age=self.memory.age,
                        epoch=self.memory.epoch, n_train=self.counts[0],
                        n_test=self.counts[1], n_repeat=len(self.repeat),
                        progress=float(min(self.progress, 1.0)), status=self.status)

    @property
    def reads_master(self) -> bool:
        """Whether the readings of the master's image are used now (follow, test)."""
        return self.behaviour in (Behaviour.FOLLOW, Behaviour.TEST)

    def set_follow_mode(self, mode: str) -> None:
        """Follow open- or closed-loop from now on (and remember it in the memories)."""
        if mode not in FOLLOW_MODES:
            raise ValueError(f'unknown follow mode {mode!r}; accepted: '
                             + ', '.join(FOLLOW_MODES))
        self.settings.follow_mode = mode
        self.memory.follow_mode = mode

    # ------------------------------------------------------------------ output helpers
    def _take(self) -> list[Action]:
        out, self._out = self._out, []
        return out

    def _log(self, text: str, warn: bool = False) -> None:
        """Say ``text`` in the status and the log."""
        self.status = text
        self._out.append(Log(text, warn))

    def _warn_every(self, key: str, period: float, now: float, text: str) -> None:
        """A warning at most once per ``period`` seconds for ``key``."""
        last = self._throttled.get(key)
        if last is None or now - last >= period:
            self._throttled[key] = now
            self._out.append(Log(text, warn=True))

    def _send(self, now: float, cmd: np.ndarray) -> None:
        self.current_cmd = np.array(cmd, dtype=float)
        self._out.append(Command(self.current_cmd.copy()))
        self._last_sent = now

    def _call(self, now: float, request: Request) -> Pending:
        """Call a service; ``RuntimeError`` when it is not there."""
        if not self.available(request.SERVICE):
            raise RuntimeError(f'service {SERVICE_NAMES[request.SERVICE]} is not available')
        self._next_call += 1
        self._out.append(Call(self._next_call, request))
        return Pending(self._next_call, now)

    def _end(self) -> None:
        self.behaviour, self.task = Behaviour.IDLE, None

    # ------------------------------------------------------------------ inputs
    def start(self, now: float, wake: bool) -> list[Action]:
        """Start up: wake with the saved memories when ``wake`` and there are any."""
        if wake and self.store is not None and self.store.candidates()[0]:
            self._start(now, Behaviour.WAKE)
        return self._take()

    def joints(self, now: float, q: np.ndarray, speed: np.ndarray) -> list[Action]:
        """The apprentice's posture: positions and speeds of shoulder, elbow[, zed].

        ``speed`` may be empty (a joint state without velocities).
        """
        self._q = np.asarray(q, dtype=float)
        self._qd = np.asarray(speed, dtype=float)
        return self._kick(now, TeachPhase.MOVE)

    def master_joints(self, q: np.ndarray, speed: np.ndarray) -> None:
        """The master's posture (a live test compares the readings with it)."""
        self._master_q = (np.asarray(q, dtype=float), np.asarray(speed, dtype=float))

    def ready(self, now: float, stamp: float, copied: np.ndarray,
              still_since: float) -> list[Action]:
        """The master says it has copied a posture (the one it names), at rest since then."""
        copied = np.asarray(copied, dtype=float)
        if copied.size not in (2, 3) or not np.all(np.isfinite(copied)):
            raise ValueError(f'copied must hold 2 or 3 finite normalised values, got '
                             f'{copied.tolist()}')
        self._ready = (float(stamp), copied, float(still_since))
        return self._kick(now, TeachPhase.IMITATE)

    def eye(self, now: float, which: Eye, stamp: float, image: object) -> list[Action]:
        """An eye of the master's arm or of the apprentice's own, stamped ``stamp``."""
        self._eyes[Eye(which)] = (float(stamp), image)
        return self._kick(now, TeachPhase.LOOK)

    def own_command(self, command: np.ndarray | None) -> None:
        """The model's command for the own arm's image (closed-loop follow); None: none."""
        self._own_pred = None if command is None else np.asarray(command, dtype=float)

    def active_model(self, kind: str) -> list[Action]:
        """The neuron's active model changed (a training, a parameter set, a load)."""
        if kind != self.memory.model_kind:
            self.memory.model_kind = kind
            self._state_changed = True
            self._out.append(Log(f'the neuron\'s active model is now {kind or "none"}'))
        return self._take()

    def master_command(self, now: float, stamp: float, master: np.ndarray) -> list[Action]:
        """The model's reading of the master's image: follow a step, or keep it (live test)."""
        if self.behaviour is Behaviour.TEST:
            # a live test takes the first reading of an image taken once the master was at
            # rest in its pose: checked as each arrives (the newest may be a late, older one)
            task = self.task
            if isinstance(task, LiveTestTask) and task.phase is LivePhase.READ and \
                    task.reading is None and stamp >= task.look_from:
                task.reading = (float(stamp), np.asarray(master, dtype=float))
            return self._take()
        if self.behaviour is not Behaviour.FOLLOW:
            return self._take()
        env = self.envelope
        mode = self.settings.follow_mode
        if mode == 'closed_loop' and self._own_pred is not None \
                and self.current_cmd is not None:
            cmd = closed_loop_command(self.current_cmd, master, self._own_pred,
                                      self.settings.follow_gain, env)
        else:
            cmd = np.clip(master, env[:, 0], env[:, 1])
            if mode == 'closed_loop' and now - self._follow_since > 1.0:  # not its first frames
                mode = 'open_loop: no own_command'   # e.g. two master views, one own view
                self._warn_every('open-loop', 10.0, now,
                                 'closed_loop follow without an own_command from the neuron (it '
                                 'gives none when the own camera\'s eye does not fit the model): '
                                 'following open-loop')
        self._send(now, cmd)
        self.repeat.append(now, cmd)
        self.repeat.trim(self.settings.repeat_max)   # a long follow keeps its newest commands
        self.status = f'following ({mode}), {counted(len(self.repeat), "command")}'
        return self._take()

    def reply(self, now: float, call_id: int, reply: Reply | None) -> list[Action]:
        """A service answered call ``call_id`` (``reply`` None: no answer).

        An answer to a call no longer waited for (a stopped behaviour, a load asked again)
        is ignored.
        """
        task = self.task
        if isinstance(task, TeachTask):
            for _i, _which, pending in task.adding:
                if pending.call_id == call_id:
                    pending.answered, pending.reply = True, reply
                    return self._kick(now, TeachPhase.MOVE)
        pending = getattr(task, 'pending', None)
        if pending is not None and pending.call_id == call_id:
            pending.answered, pending.reply = True, reply
        return self._take()

    def _kick(self, now: float, phase: TeachPhase) -> list[Action]:
        """Advance teaching now when the event its current phase waits for arrives.

        The timer alone would add up to one period to every phase of every pose.
        """
        if isinstance(self.task, TeachTask) and self.task.phase is phase:
            return self.tick(now)
        return self._take()

    # ------------------------------------------------------------------ requests
    def request(self, now: float, behaviour: str, mode: str = '',
                recorded: tuple[str, RepeatBuffer] | None = None) -> Answer:
        """Switch behaviour (the work happens in the ticks).

        Parameters
        ----------
        now : float
        behaviour : str
            One of :class:`Behaviour`.
        mode : str
            A follow mode; for ``test`` the test mode (``offline`` when empty).
        recorded : (str, RepeatBuffer), optional
            For ``repeat``: a recorded follow to repeat (its file and its commands).
        """
        previous = str(self.behaviour)

        def refused(message: str) -> Answer:
            return Answer(False, message, previous, self._take())

        if behaviour not in tuple(Behaviour):
            return refused(f'unknown behaviour {behaviour!r}; accepted: '
                           + ', '.join(Behaviour))
        test_mode = ''
        if behaviour == Behaviour.TEST:
            test_mode, mode = mode or 'offline', ''
            if test_mode not in TEST_MODES:
                return refused(f'unknown test mode {test_mode!r}; accepted: '
                               + ', '.join(TEST_MODES))
        if mode and mode not in FOLLOW_MODES:
            return refused(f'unknown follow mode {mode!r}; accepted: ' + ', '.join(FOLLOW_MODES))
        if mode:
            self._choose_follow_mode(mode)
        try:
            if recorded is not None:
                name, self.repeat = recorded
                self._out.append(Log(f'loaded {len(self.repeat)} commands of the follow '
                                     f'recorded in {name}'))
            self._start(now, Behaviour(behaviour), test_mode=test_mode)
        except (RuntimeError, ValueError) as exc:
            return refused(str(exc))
        # at once: a recording sees the change before its commands
        self._out.append(PublishState())
        return Answer(True, self.status, previous, self._take())

    def memory_request(self, now: float, behaviour: str) -> Answer:
        """``sleep`` without moving home, or ``wake`` (the memory services)."""
        previous = str(self.behaviour)
        try:
            self._start(now, Behaviour(behaviour), move_home=False)
        except (RuntimeError, ValueError) as exc:
            return Answer(False, str(exc), previous, self._take())
        return Answer(True, self.status, previous, self._take())

    def _choose_follow_mode(self, mode: str) -> None:
        """A follow mode chosen by a behaviour request or a memory: the parameter says it too."""
        if mode in FOLLOW_MODES:
            self._out.append(FollowModeChosen(mode))
            self.set_follow_mode(mode)

    def _start(self, now: float, behaviour: Behaviour, move_home: bool = True,
               test_mode: str = 'offline') -> None:
        s = self.settings
        if behaviour in (Behaviour.SLEEP, Behaviour.WAKE) and self.store is None:
            raise ValueError(f'{behaviour} needs the memory_dir parameter to name a directory')
        if behaviour is Behaviour.SLEEP and self.unloaded is not None and \
                not self._taught_since:
            raise ValueError(f'sleep refused: the memories of {self.unloaded} on disk were '
                             'never loaded (the neuron did not answer the wake); saving now '
                             'would put these newborn memories over them. Wake first '
                             '(behaviour wake); the memories on disk are kept')
        live = None
        if behaviour is Behaviour.TEST and test_mode == 'live':
            live = self._live_test_plan()   # refuses before anything changes
        if behaviour is Behaviour.REPEAT and not len(self.repeat):
            raise ValueError('nothing to repeat: follow something first')
        if behaviour in (Behaviour.LEARN, Behaviour.WATCH):
            self._taught_since = True
        if self.behaviour is Behaviour.FOLLOW and behaviour is not Behaviour.FOLLOW:
            self._log(f'follow ended: {counted(len(self.repeat), "command")} to repeat')
        self._give_master_back()
        self.task = None
        self.progress = 0.0
        self.behaviour = behaviour
        if behaviour in (Behaviour.LEARN, Behaviour.WATCH):
            pose_list = poses.teaching_poses(self.scenario.name, s.n_poses, seed=s.pose_seed)
            self.task = TeachTask(plan=split_poses(pose_list, min(s.n_test, s.n_poses - 2)),
                                  t=now)
            self._log(f'{behaviour}: {s.n_poses} poses, {s.n_test} held out')
        elif behaviour is Behaviour.FOLLOW:
            self.repeat.clear()
            self._follow_since = now
            self._log(f'following the master ({s.follow_mode})')
        elif behaviour is Behaviour.REPEAT:
            self.task = RepeatTask(t0=now)
            self._log(f'repeating {counted(len(self.repeat), "command")}')
        elif behaviour is Behaviour.TEST and live is not None:
            self.task = LiveTestTask(plan=live)
            self._log(f'live test: the master takes {counted(len(live), "pose")}, the '
                      f'apprentice reads each with {self.memory.model_kind}')
        elif behaviour is Behaviour.TEST:
            self.task = TestTask()
            self._log('testing on the held-out examples (offline)')
        elif behaviour is Behaviour.SLEEP:
            self.task = SleepTask(phase=SleepPhase.HOME if move_home else SleepPhase.SAVE)
            self._log('going to sleep')
        elif behaviour is Behaviour.WAKE:
            self.task = WakeTask()
            self._log('waking up')
        else:
            self._log('idle')

    # ------------------------------------------------------------------ the tick
    def tick(self, now: float) -> list[Action]:
        """Advance the current behaviour; repeat a held command; publish a changed state."""
        try:
            task = self.task
            if isinstance(task, TeachTask):
                self._tick_teach(now, task)
            elif isinstance(task, RepeatTask):
                self._tick_repeat(now, task)
            elif isinstance(task, LiveTestTask):
                self._tick_live_test(now, task)
            elif isinstance(task, TestTask):
                self._tick_test(now, task)
            elif isinstance(task, SleepTask):
                self._tick_sleep(now, task)
            elif isinstance(task, WakeTask):
                self._tick_wake(now, task)
            elif self.behaviour is Behaviour.IDLE and self.unloaded is not None:
                self._retry_wake(now)
        except (RuntimeError, OSError, ValueError) as exc:  # a neighbour is missing, a
            # file cannot be written, a value is refused: report, go idle, stay alive
            self._log(f'{self.behaviour} stopped: {exc}', warn=True)
            if self.behaviour is Behaviour.WAKE:
                self._wake_unanswered(now)
            self._abort_staging()
            self._end()
        held = self.behaviour in (Behaviour.LEARN, Behaviour.WATCH, Behaviour.REPEAT,
                                  Behaviour.SLEEP)
        if held and self.current_cmd is not None and \
                now - self._last_sent >= self.settings.command_period:
            self._send(now, self.current_cmd)
        if self._state_changed:
            self._out.append(PublishState())
        return self._take()

    def _abort_staging(self) -> None:
        task = self.task
        if isinstance(task, SleepTask) and task.staging is not None and self.store:
            self.store.abort(task.staging)
            task.staging = None

    def _waited_too_long(self, now: float, pending: Pending, what: str) -> bool:
        """Whether a pending service answer has taken longer than ``phase_timeout``."""
        if now - pending.since <= self.settings.phase_timeout:
            return False
        self._log(f'{self.behaviour}: no answer to {what} in '
                  f'{self.settings.phase_timeout:.0f} s; memories unchanged', warn=True)
        if self.behaviour is Behaviour.WAKE:
            self._wake_unanswered(now)
        self._abort_staging()
        self._end()
        return True

    # ------------------------------------------------------------------ learn, watch
    def _tick_teach(self, now: float, task: TeachTask) -> None:
        s = self.settings
        if task.phase is TeachPhase.TRAIN:
            self._tick_train(now, task)
            return
        self._collect_added(task)
        plan, i = task.plan, task.i
        if i >= len(plan):
            if task.adding and now - task.t <= s.phase_timeout:
                return          # the last examples are still being stored
            if task.adding:
                self._log(f'{len(task.adding)} example(s) not acknowledged in '
                          f'{s.phase_timeout:.0f} s', warn=True)
            self.progress = 1.0
            self._log(f'{self.behaviour} done: {task.added} examples stored')
            if s.auto_train:
                task.phase = TeachPhase.TRAIN
            else:
                self._end()
            return
        pose, which = plan[i]
        self.progress = i / len(plan)
        if now - task.t > s.phase_timeout:
            self._log(f'pose {i + 1}: no progress in {task.phase.value} for '
                      f'{s.phase_timeout:.0f} s, skipped', warn=True)
            self._next_pose(now, task)
            return
        if task.phase is TeachPhase.MOVE:
            self._teach_move(now, task, pose)
        elif task.phase is TeachPhase.IMITATE:
            self._teach_imitate(now, task, pose)
        else:
            self._teach_look(now, task, pose, which)

    def _teach_move(self, now: float, task: TeachTask, pose: np.ndarray) -> None:
        s = self.settings
        if self.current_cmd is None or not np.array_equal(self.current_cmd, pose):
            self._send(now, pose)
            task.still_since = None
            task.moved_at = now
        if self._q is None:
            return
        if len(self._q) != len(pose):
            raise ValueError(f'the apprentice\'s posture has {len(self._q)} joints, the pose '
                             f'{len(pose)}')
        target = commands.to_joint('rtx', pose)
        qd = self._qd if len(self._qd) == len(self._q) else np.zeros(0)
        if arm_settled(self._q, target, qd, s.settle_tolerance, s.settle_speed):
            task.still_since = task.still_since or now
            if now - task.still_since >= s.settle_time:
                task.settled_at = now
                # learning on its own arm: an image of it at rest at the pose will do
                task.look_from = task.still_since
                task.phase = TeachPhase.IMITATE if self.behaviour is Behaviour.WATCH \
                    else TeachPhase.LOOK
                task.t = now
        else:
            task.still_since = None

    def _teach_imitate(self, now: float, task: TeachTask, pose: np.ndarray) -> None:
        # the master's "ready" for this pose: said after the move began and naming this
        # posture (it may come before TINMAN judged its own arm settled: the person watches
        # the arm too; a late ready for the previous posture must not count)
        stamp, copied, still_since = self._ready
        moved_at = task.moved_at if task.moved_at is not None else task.settled_at
        if stamp <= moved_at:
            return
        if copied.size == len(pose) and \
                np.abs(copied - pose).max() <= self.settings.imitation_match_tolerance:
            # an image of the master at rest in its copy will do: stamped at or after the
            # still_since it names (after the ready when it names none)
            task.look_from = max(still_since, moved_at) if 0.0 < still_since <= stamp \
                else float(np.nextafter(stamp, np.inf))
            task.phase, task.t = TeachPhase.LOOK, now
        elif task.mismatch != stamp:
            task.mismatch = stamp
            self._out.append(Log(
                f'pose {task.i + 1}: the master copied {np.round(copied, 4).tolist()}, not the '
                f'pose {np.round(pose, 4).tolist()}; waiting for its ready', warn=True))

    def _teach_look(self, now: float, task: TeachTask, pose: np.ndarray, which: str) -> None:
        which_eye = Eye.MASTER if self.behaviour is Behaviour.WATCH else Eye.OWN
        seen = self._eyes[which_eye]
        if seen is None or seen[0] < task.look_from:
            return
        # the look is taken: move on to the next pose while the neuron stores it
        pending = self._call(now, Add(pose=np.array(pose), set=which, eye=seen[1],
                                      which=which_eye))
        task.adding.append((task.i, which, pending))
        self._next_pose(now, task)

    def _collect_added(self, task: TeachTask) -> None:
        """Count the examples the neuron has acknowledged, in the order they were sent."""
        while task.adding and task.adding[0][2].answered:
            i, _which, pending = task.adding.pop(0)
            result = pending.reply
            if result is not None and result.success:
                task.added += 1
                self.counts = (result.n_train, result.n_test)
                self.status = (f'{self.behaviour}: pose {i + 1}/{len(task.plan)} stored, '
                               f'{result.n_train}+{result.n_test} examples')
            else:
                self._log(f'pose {i + 1}: example refused: {_message(result)}', warn=True)

    def _next_pose(self, now: float, task: TeachTask) -> None:
        task.i += 1
        task.phase, task.t = TeachPhase.MOVE, now
        task.look_from = task.moved_at = None

    def _tick_train(self, now: float, task: TeachTask) -> None:
        s = self.settings
        if task.pending is None:
            epochs = float(s.train_epochs) if s.model_kind == 'classic' else None
            task.pending = self._call(now, Train(model_kind=s.model_kind, epochs=epochs))
            self._log(f'training {s.model_kind}')
            return
        if task.pending.answered:
            result = task.pending.reply
            if result is not None and result.success:
                self.memory.epoch += int(result.epochs)
                self.memory.model_kind = s.model_kind
                self._log(f'{result.message}; train RMSE '
                          f'{si_text(result.joints, result.rmse_si)}')
            else:
                self._log(f'training failed: {_message(result)}', warn=True)
            self._end()

    # ------------------------------------------------------------------ repeat, test
    def _tick_repeat(self, now: float, task: RepeatTask) -> None:
        cmd = self.repeat.command_at(now - task.t0)
        if cmd is None:
            self._log(f'repeat done ({counted(len(self.repeat), "command")})')
            self._end()
            return
        self.progress = (now - task.t0) / max(self.repeat.arrays()[0][-1], 1e-9)
        if self.current_cmd is None or not np.array_equal(cmd, self.current_cmd):
            self._send(now, cmd)

    def _tick_test(self, now: float, task: TestTask) -> None:
        if task.phase is TestPhase.EVALUATE:
            task.pending = self._call(now, Evaluate(set='test'))   # waits as long as it takes
            task.phase = TestPhase.WAIT
        elif task.pending is not None and task.pending.answered:
            result = task.pending.reply
            if result is not None and result.success:
                self.last_eval = result
                self._log(f'test (offline): {result.message}; RMSE '
                          f'{si_text(result.joints, result.rmse_si)}')
            else:
                self._log(f'test failed: {_message(result)}', warn=True)
            self._end()

    # ------------------------------------------------------------------ live test
    def _live_test_plan(self) -> np.ndarray:
        """The poses of a live test; ``ValueError`` when one cannot be run now."""
        s = self.settings
        if not self.memory.model_kind:
            raise ValueError('a live test needs a trained model: watch or learn first, or '
                             'train one with the /eye_arm/train service')
        if not self.available(Service.MASTER_MODE):
            raise ValueError('a live test needs the master: its set_mode service '
                             f'({SERVICE_NAMES[Service.MASTER_MODE]}) is not available')
        teaching = poses.teaching_poses(self.scenario.name, s.n_poses, seed=s.pose_seed)
        fresh = poses.teaching_poses(self.scenario.name, s.live_test_poses,
                                     seed=s.pose_seed + 1) if s.live_test_poses else None
        return live_test_poses(teaching, min(s.n_test, s.n_poses - 2), s.live_test_poses,
                               fresh)

    def _give_master_back(self) -> None:
        """A live test that ends early gives the master back its mode (not waiting)."""
        task = self.task
        if isinstance(task, LiveTestTask) and task.master_previous and \
                self.available(Service.MASTER_MODE):
            self._next_call += 1
            self._out.append(Call(self._next_call, MasterMode(task.master_previous)))

    def _tick_live_test(self, now: float, task: LiveTestTask) -> None:
        """The master takes each test pose; the apprentice reads it live (Appendix I, 'h')."""
        phase = task.phase
        if phase is LivePhase.MASTER_MODE:
            task.pending = self._call(now, MasterMode('teleop'))
            task.phase = LivePhase.MASTER_MODING
        elif phase is LivePhase.MASTER_MODING:
            if not task.pending.answered:
                self._waited_too_long(now, task.pending, 'the master\'s set_mode')
                return
            result = task.pending.reply
            if result is None or not result.success:
                self._log(f'live test refused by the master: {_message(result)}', warn=True)
                self._end()
                return
            task.master_previous = result.previous if result.previous in \
                RESTORABLE_MASTER_MODES else 'hold'
            task.phase, task.t = LivePhase.POSE, now
        elif phase in (LivePhase.POSE, LivePhase.READ):
            self._tick_live_pose(now, task)
        elif phase is LivePhase.RESTORE:
            task.pending = self._call(now, MasterMode(task.master_previous))
            task.phase = LivePhase.RESTORING
        elif not task.pending.answered:
            self._waited_too_long(now, task.pending, 'the master\'s set_mode')
        else:
            self._end_live_test(task)

    def _tick_live_pose(self, now: float, task: LiveTestTask) -> None:
        s = self.settings
        plan, i = task.plan, task.i
        if i >= len(plan):
            task.phase = LivePhase.RESTORE
            return
        pose = plan[i]
        self.progress = i / len(plan)
        if now - task.t > s.phase_timeout:
            waiting = 'rest in it' if task.phase is LivePhase.POSE else 'reading'
            self._log(f'live test pose {i + 1}: no {waiting} in {s.phase_timeout:.0f} s, '
                      'skipped', warn=True)
            task.skipped += 1
            self._next_live_pose(now, task)
            return
        if task.phase is LivePhase.POSE:
            sent = self._master_sent
            if sent is None or not np.array_equal(sent[1], pose) or \
                    now - sent[0] >= s.command_period:
                self._out.append(MasterCommand(np.array(pose)))
                self._master_sent = (now, np.array(pose))
            if self._master_q is None:
                return
            q, speed = self._master_q
            target = commands.to_joint(self.scenario.master_kind, pose)
            if arm_settled(q, target, speed, s.settle_tolerance, s.settle_speed):
                task.still_since = task.still_since or now
                if now - task.still_since >= s.settle_time:
                    task.look_from, task.phase = task.still_since, LivePhase.READ
            else:
                task.still_since = None
            return
        if task.reading is None:
            return   # a reading of an image of the master at rest in the pose is needed
        reading = task.reading[1]
        joints = self.scenario.joints
        actual = commands.to_normalized(self.scenario.master_kind, self._master_q[0])
        task.readings.append(reading)
        task.actual.append(actual)
        error = reading_errors(joints, [reading], [actual])['mean']
        self.status = (f'live test: pose {i + 1}/{len(plan)} read, error '
                       f'{si_text(joints, error)}')
        self._out.append(Log(
            f'live test pose {i + 1}/{len(plan)}: the master holds '
            f'{np.round(actual, 3).tolist()}, the apprentice reads '
            f'{np.round(reading, 3).tolist()} (error {si_text(joints, error)})'))
        self._next_live_pose(now, task)

    def _next_live_pose(self, now: float, task: LiveTestTask) -> None:
        task.i += 1
        task.phase, task.t = LivePhase.POSE, now
        task.still_since, task.look_from, task.reading = None, 0.0, None

    def _end_live_test(self, task: LiveTestTask) -> None:
        """Sum the readings up per joint; log them and say them in the status."""
        joints = self.scenario.joints
        self.progress = 1.0
        skipped = f', {task.skipped} skipped' if task.skipped else ''
        if not task.readings:
            self._log(f'live test: no pose read{skipped}', warn=True)
        else:
            errors = reading_errors(joints, task.readings, task.actual)
            self.last_live = errors
            self._log(f'live test ({self.memory.model_kind}, '
                      f'{counted(errors["n"], "pose")} read{skipped}): RMSE '
                      f'{si_text(joints, errors["rmse"])}; max {si_text(joints, errors["max"])}')
        self._end()

    # ------------------------------------------------------------------ sleep, wake
    def _tick_sleep(self, now: float, task: SleepTask) -> None:
        phase = task.phase
        if phase is SleepPhase.HOME:
            task.pending = self._call(now, Home('home'))
            task.phase = SleepPhase.HOMING
        elif phase is SleepPhase.HOMING:
            if task.pending.answered:
                self.current_cmd = None
                task.phase = SleepPhase.SAVE
            else:
                self._waited_too_long(now, task.pending, 'move_home')
        elif phase is SleepPhase.SAVE:
            task.staging = self.store.begin()
            task.pending = self._call(now, Save(path=str(task.staging)))
            task.phase = SleepPhase.SAVING
        elif phase is SleepPhase.SAVING and not task.pending.answered:
            self._waited_too_long(now, task.pending, 'the neuron\'s save')
        elif phase is SleepPhase.SAVING:
            result = task.pending.reply
            if result is None or not result.success:
                self._abort_staging()
                self._log(f'sleep: the neuron could not save: {_message(result)}; memories '
                          'unchanged', warn=True)
                self._end()
                return
            memory = TinmanMemory(**{**self.memory.__dict__, 'age': self.memory.age + 1})
            memory.save(task.staging / TINMAN_FILE)
            self.repeat.save(task.staging / REPEAT_FILE)
            path = self.store.commit(task.staging)
            task.staging = None
            self.memory = memory
            self._log(f'asleep: memories saved in {path.name}, age {memory.age}')
            task.phase = SleepPhase.ASLEEP

    def _wake_unanswered(self, now: float) -> None:
        """A wake ends because the neuron did not answer: remember what stays unloaded."""
        path = self.task.path if isinstance(self.task, WakeTask) else None
        if path is None and self.store is not None:
            candidates = self.store.candidates()[0]
            path = candidates[0] if candidates else None
        if path is not None:
            self.unloaded, self._unloaded_at = Path(path).name, now
            self._taught_since = False

    def _retry_wake(self, now: float) -> None:
        """Idle after an unanswered wake: wake again once the neuron's load is there."""
        if self._taught_since or now - self._unloaded_at < self.settings.retry_wake_after:
            return
        if self.available(Service.LOAD):
            self._log(f'the neuron\'s load service is there: waking again for '
                      f'{self.unloaded}')
            self._start(now, Behaviour.WAKE)

    def _tick_wake(self, now: float, task: WakeTask) -> None:
        """Load the newest generation that loads completely (CURRENT, then older ones)."""
        s = self.settings
        if task.phase is WakePhase.LOAD:
            if task.started is None:
                task.started = now
            if not self.available(Service.LOAD) and now - task.started < s.service_wait:
                self.status = 'waking up: waiting for the neuron'
                return   # just started, or the neuron restarts: discovery takes a moment
            if task.candidates is None:
                task.candidates, problems = self.store.candidates()
                for problem in problems:
                    self._log(f'wake: {problem}; trying the generations on disk', warn=True)
                if not task.candidates:
                    self.unloaded = None
                    self._log('wake: no memories yet; starting newborn (age 0)'
                              if not problems else
                              'wake refused: no generation on disk; keeping the present '
                              'memories', warn=bool(problems))
                    self._end()
                    return
            if not task.candidates:
                self.unloaded = None
                self._log('wake refused: no generation loads completely; keeping the '
                          'present memories', warn=True)
                self._end()
                return
            current = task.candidates.pop(0)
            try:  # read our own files first: refuse before touching the neuron
                task.memory = TinmanMemory.load(current / TINMAN_FILE)
                task.repeat = RepeatBuffer.load(current / REPEAT_FILE)
            except ValueError as exc:
                self._log(f'wake refused {current.name}: {exc}', warn=True)
                return  # the next tick tries the previous generation
            task.pending = self._call(now, Load(path=str(current)))
            task.phase, task.path = WakePhase.LOADING, current
        elif not task.pending.answered:
            if now - task.pending.since > s.phase_timeout and \
                    now - task.started < s.service_wait:
                # a neuron that has just (re)started may miss a request: ask again
                self._out.append(Log(
                    f'wake: no answer to the neuron\'s load in {s.phase_timeout:.0f} s; '
                    'asking again', warn=True))
                task.pending = self._call(now, Load(path=str(task.path)))
            else:
                self._waited_too_long(now, task.pending, 'the neuron\'s load')
        else:
            result = task.pending.reply
            if result is not None and result.success:
                self.memory, self.repeat = task.memory, task.repeat
                self._choose_follow_mode(self.memory.follow_mode)
                self.counts = (result.n_train, result.n_test)
                self.unloaded = None
                self._log(f'awake with memories of {task.path.name}: age '
                          f'{self.memory.age}, {result.n_train}+{result.n_test} examples, '
                          f'{len(self.repeat)} commands to repeat')
                self._end()
            else:
                self._log(f'wake refused {task.path.name} by the neuron: {_message(result)}',
                          warn=True)
                task.phase = WakePhase.LOAD  # the next tick tries the previous generation
