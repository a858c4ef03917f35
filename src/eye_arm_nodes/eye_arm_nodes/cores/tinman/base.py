"""The state and the helpers every behaviour of TINMAN's machine shares.

:class:`MachineBase` holds what the machine knows (the settings, the memories, the current
behaviour and task, the newest postures and eyes) and the helpers by which a behaviour acts:
log, send a command, call a service, end. The behaviours are its subclasses (``teach``,
``follow``, ``evaluate``, ``sleep_wake``), put together by
:class:`~eye_arm_nodes.cores.tinman.machine.TinmanMachine`.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Callable

import numpy as np

from eye_arm_nodes.cores.memory import MemoryStore
from eye_arm_nodes.cores.scenarios import Scenario
from eye_arm_nodes.cores.tinman.events import (
    FOLLOW_MODES,
    SERVICE_NAMES,
    Action,
    Behaviour,
    Call,
    Command,
    Eye,
    FollowModeChosen,
    Log,
    Reply,
    Request,
    Service,
    Snapshot,
)
from eye_arm_nodes.cores.tinman.memories import RepeatBuffer, TinmanMemory
from eye_arm_nodes.cores.tinman.settings import TinmanSettings
from eye_arm_nodes.cores.tinman.tasks import Pending, Task
from rtx_sim import commands


def message_of(reply: Reply | None) -> str:
    """The message of a service's answer; ``'no answer'`` for none."""
    return reply.message if reply is not None else 'no answer'


class MachineBase:
    """TINMAN's state, and the helpers its behaviours act through.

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
        #: the neuron's answer to the last training a learn or watch asked for
        self.last_train: Reply | None = None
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
        #: the model's command for the own arm's image and that image's stamp (None: unknown)
        self._own_pred: np.ndarray | None = None
        self._own_stamp: float | None = None
        #: the apprentice's recent postures (stamp s, positions), for the posture an own image
        #: showed (closed-loop follow)
        self._q_history: deque[tuple[float, np.ndarray]] = deque(maxlen=400)
        self._follow_since = 0.0
        #: an unfinished learn/watch another behaviour interrupted: (plan key, task)
        self._paused: tuple[tuple, object] | None = None
        #: the plan key of the running learn/watch (behaviour, n_poses, n_test, seed, plan)
        self._running_key: tuple = ()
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

    def _end(self, success: bool = True) -> None:
        """The behaviour ends: idle. ``success`` False: it failed (a goal that ran it aborts)."""
        self.behaviour, self.task = Behaviour.IDLE, None

    def _choose_follow_mode(self, mode: str) -> None:
        """A follow mode chosen by a behaviour request or a memory: the parameter says it too."""
        if mode in FOLLOW_MODES:
            self._out.append(FollowModeChosen(mode))
            self.set_follow_mode(mode)

    def _waited_too_long(self, now: float, pending: Pending, what: str) -> bool:
        """Whether a pending service answer has taken longer than ``phase_timeout``."""
        if now - pending.since <= self.settings.phase_timeout:
            return False
        self._log(f'{self.behaviour}: no answer to {what} in '
                  f'{self.settings.phase_timeout:.0f} s; memories unchanged', warn=True)
        self._stop(now)
        return True

    def _stop(self, now: float) -> None:
        """End the behaviour after a failure (the memory behaviours clean up first)."""
        self._end(success=False)

    def _start(self, now: float, behaviour: Behaviour, move_home: bool = True,
               test_mode: str = 'offline') -> None:
        """Switch to ``behaviour`` (:class:`~eye_arm_nodes.cores.tinman.machine.TinmanMachine`)."""
        raise NotImplementedError

    def posture_at(self, stamp: float, tolerance: float = 0.1) -> np.ndarray | None:
        """The apprentice's posture (normalised command) nearest ``stamp``, within ``tolerance`` s.

        None when no joint state of the recent history is that close.
        """
        if not self._q_history:
            return None
        t, q = min(self._q_history, key=lambda item: abs(item[0] - stamp))
        if abs(t - stamp) > tolerance:
            return None
        return commands.to_normalized('rtx', q)
