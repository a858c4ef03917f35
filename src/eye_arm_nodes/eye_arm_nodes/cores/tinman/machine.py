"""TINMAN's behaviours as a state machine without ROS (thesis Appendix I).

:class:`TinmanMachine` holds what TINMAN does: the behaviours ``learn``, ``watch``,
``follow``, ``repeat``, ``test`` (offline and live), ``sleep``, ``wake`` and ``idle``, each
with its phases as an enum and its work in a dataclass (``tasks``). It takes events with
explicit times (the apprentice's and the master's joint states, the eyes, the master's
"ready", the neuron's readings, service replies, a tick) and returns actions (``events``:
:class:`~eye_arm_nodes.cores.tinman.events.Command`, ``MasterCommand``, ``Call``, ``Log``,
``PublishState``, ``FollowModeChosen``) that the ``tinman`` node turns into ROS messages
and calls. Which services are there is a query the node answers (``available``); the
memories on disk are read and written through
:class:`~eye_arm_nodes.cores.memory.MemoryStore`, which needs no ROS either. So every
behaviour runs in a test with a fake clock and fake replies.

This module takes the events, switches behaviour and dispatches the tick; each behaviour's
phases are advanced in its own module: ``teach`` (learn, watch), ``follow`` (follow,
repeat), ``evaluate`` (test) and ``sleep_wake``, over the state of ``base``; ``goals`` runs a
behaviour as a goal of the Behave action (feedback, cancel, result).
"""
from __future__ import annotations

import numpy as np

from eye_arm_nodes.cores.brain import counted
from eye_arm_nodes.cores.tinman.evaluate import TestBehaviour
from eye_arm_nodes.cores.tinman.events import (
    FOLLOW_MODES,
    TEACH_MODES,
    TEST_MODES,
    Action,
    Answer,
    Behaviour,
    Eye,
    Log,
    PublishState,
    Reply,
)
from eye_arm_nodes.cores.tinman.follow import FollowBehaviour
from eye_arm_nodes.cores.tinman.goals import GoalBehaviour
from eye_arm_nodes.cores.tinman.memories import RepeatBuffer
from eye_arm_nodes.cores.tinman.plans import POSE_PLANS, ActivePlanner, teaching_plan
from eye_arm_nodes.cores.tinman.progress_file import PROGRESS_FILE, load_progress
from eye_arm_nodes.cores.tinman.sleep_wake import SleepWakeBehaviour
from eye_arm_nodes.cores.tinman.tasks import (
    LiveTestTask,
    RepeatTask,
    SleepPhase,
    SleepTask,
    TeachPhase,
    TeachTask,
    TestTask,
    WakeTask,
)
from eye_arm_nodes.cores.tinman.teach import TeachBehaviour

__all__ = ['TinmanMachine']


class TinmanMachine(GoalBehaviour, TeachBehaviour, FollowBehaviour, TestBehaviour,
                    SleepWakeBehaviour):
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
    >>> from eye_arm_nodes.cores.tinman.settings import TinmanSettings
    >>> machine = TinmanMachine(get_scenario('2d'), TinmanSettings(), lambda service: True)
    >>> machine.request(0.0, 'dance').message[:26]
    "unknown behaviour 'dance';"
    >>> answer = machine.request(0.0, 'follow', 'closed_loop')
    >>> answer.success, machine.behaviour, machine.settings.follow_mode
    (True, <Behaviour.FOLLOW: 'follow'>, 'closed_loop')
    """

    # ------------------------------------------------------------------ inputs
    def start(self, now: float, wake: bool) -> list[Action]:
        """Start up: wake with the saved memories when ``wake`` and there are any."""
        if wake and self.store is not None and self.store.candidates()[0]:
            self._start(now, Behaviour.WAKE)
        return self._take()

    def joints(self, now: float, q: np.ndarray, speed: np.ndarray,
               stamp: float | None = None) -> list[Action]:
        """The apprentice's posture: positions and speeds of shoulder, elbow[, zed].

        ``speed`` may be empty (a joint state without velocities); ``stamp`` is the joint
        state's (``now`` when None).
        """
        self._q = np.asarray(q, dtype=float)
        self._qd = np.asarray(speed, dtype=float)
        self._q_history.append((now if stamp is None else float(stamp), self._q))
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

    def own_command(self, command: np.ndarray | None, stamp: float | None = None) -> None:
        """The model's command for the own arm's image (closed-loop follow); None: none.

        ``stamp`` is the image's: the follow then steps from the posture that image showed.
        """
        self._own_pred = None if command is None else np.asarray(command, dtype=float)
        self._own_stamp = None if command is None or stamp is None else float(stamp)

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
            self._live_reading(stamp, master)
        elif self.behaviour is Behaviour.FOLLOW:
            self._follow_step(now, master)
        return self._take()

    def reply(self, now: float, call_id: int, reply: Reply | None) -> list[Action]:
        """A service answered call ``call_id`` (``reply`` None: no answer).

        An answer to a call no longer waited for (a stopped behaviour) is ignored; of a load
        asked again, the first answer to any of its asks is taken.
        """
        task = self.task
        if isinstance(task, TeachTask):
            for _i, _which, pending in task.adding:
                if pending.call_id == call_id:
                    pending.answered, pending.reply = True, reply
                    return self._kick(now, TeachPhase.MOVE)
        paused = self._paused[1] if self._paused is not None else None
        for _i, _which, pending in getattr(paused, 'adding', ()):
            if pending.call_id == call_id:
                # stored after its session was interrupted (a cancel, a follow): counted
                # in the state now, in the session's examples when it resumes
                pending.answered, pending.reply = True, reply
                if reply is not None and reply.success:
                    self.counts = (reply.n_train, reply.n_test)
                    self._state_changed = True
                return self._take()
        pending = getattr(task, 'pending', None)
        if pending is not None and pending.call_id == call_id:
            pending.answered, pending.reply = True, reply
        for earlier in getattr(task, 'asked', ()):
            if earlier.call_id == call_id and not task.pending.answered:
                # a load asked again: the neuron was slow, not deaf; its first answer counts
                earlier.answered, earlier.reply = True, reply
                task.pending = earlier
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
        teach_mode = ''
        if behaviour in (Behaviour.LEARN, Behaviour.WATCH) and mode not in FOLLOW_MODES:
            # a follow mode (for the follow after it) or how to begin: resume or anew
            teach_mode, mode = mode, ''
            if teach_mode and teach_mode not in TEACH_MODES:
                return refused(f'unknown {behaviour} mode {teach_mode!r}; accepted: '
                               + ', '.join(TEACH_MODES + FOLLOW_MODES) + " (or '': resume "
                               'when there is an interrupted session of the same plan)')
            if teach_mode == 'resume' and self._resumable(Behaviour(behaviour)) is None:
                return refused(f'no interrupted {behaviour} of the same plan to resume '
                               f'({self._paused_text()}); ask {behaviour} or {behaviour} anew')
        if mode and mode not in FOLLOW_MODES:
            return refused(f'unknown follow mode {mode!r}; accepted: ' + ', '.join(FOLLOW_MODES))
        if mode:
            self._choose_follow_mode(mode)
        try:
            if recorded is not None:
                name, self.repeat = recorded
                self._out.append(Log(f'loaded {len(self.repeat)} commands of the follow '
                                     f'recorded in {name}'))
            self._start(now, Behaviour(behaviour), test_mode=test_mode,
                        teach_mode=teach_mode)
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

    def _plan_key(self, behaviour: Behaviour) -> tuple:
        s = self.settings
        return (str(behaviour), s.n_poses, s.n_test, s.pose_seed, s.pose_plan)

    def _resumable(self, behaviour: Behaviour) -> TeachTask | None:
        """The unfinished session of ``behaviour`` with today's plan settings, if any.

        The one running (asked again) or the one another behaviour interrupted.
        """
        task = self.task
        if self.behaviour is behaviour and isinstance(task, TeachTask) and \
                task.phase is not TeachPhase.TRAIN and task.i < len(task.plan) and \
                self._running_key == self._plan_key(behaviour):
            return task
        if self._paused is not None and self._paused[0] == self._plan_key(behaviour):
            return self._paused[1]
        return None

    def _paused_text(self) -> str:
        if self._paused is None:
            return 'none was interrupted'
        (name, n, t, seed, plan), task = self._paused
        return (f'the interrupted one is {name} of {n} poses, {t} held out, seed {seed}, '
                f'{plan} plan, at pose {task.i + 1}')

    def _pause_teaching(self, behaviour: Behaviour) -> None:
        """Keep a learn/watch that ``behaviour`` interrupts, to be resumed later."""
        task = self.task
        if self.behaviour in (Behaviour.LEARN, Behaviour.WATCH) and \
                behaviour is not self.behaviour and isinstance(task, TeachTask) and \
                task.phase is not TeachPhase.TRAIN and task.i < len(task.plan):
            self._paused = (self._running_key, task)
            self._log(f'{self.behaviour} interrupted by {behaviour} at pose {task.i + 1} of '
                      f'{len(task.plan)} ({task.added} examples stored): it resumes at that '
                      f'pose when {self.behaviour} is asked again with the same plan')

    def _start(self, now: float, behaviour: Behaviour, move_home: bool = True,
               test_mode: str = 'offline', teach_mode: str = '') -> None:
        s = self.settings
        if behaviour in (Behaviour.SLEEP, Behaviour.WAKE) and self.store is None:
            raise ValueError(f'{behaviour} needs the memory_dir parameter to name a directory')
        if behaviour is Behaviour.SLEEP and self.unloaded is not None and \
                not self._taught_since:
            raise ValueError(f'sleep refused: the memories of {self.unloaded} on disk were '
                             'never loaded (the neuron did not answer the wake); saving now '
                             'would put these newborn memories over them. Wake first '
                             '(behaviour wake); the memories on disk are kept')
        live = teach = resumed = None
        if behaviour in (Behaviour.LEARN, Behaviour.WATCH):
            teach = self._teach_task(now)   # refuses an unknown plan before anything changes
            if teach_mode != 'anew':
                resumed = self._resumable(behaviour) or self._restored(behaviour, teach)
        if behaviour is Behaviour.TEST and test_mode == 'live':
            live = self._live_test_plan()   # refuses before anything changes
        if behaviour is Behaviour.REPEAT and not len(self.repeat):
            raise ValueError('nothing to repeat: follow something first')
        if behaviour in (Behaviour.LEARN, Behaviour.WATCH):
            self._taught_since = True
        self._goal_switched(now, behaviour)    # a goal that runs ends (goals)
        if self.behaviour is Behaviour.FOLLOW and behaviour is not Behaviour.FOLLOW:
            self._log(f'follow ended: {counted(len(self.repeat), "command")} to repeat')
        if resumed is not None or behaviour is Behaviour.WAKE:
            self._paused = None      # it runs again, or the memories are replaced
        else:
            if self._paused is not None and self._paused[0][0] == str(behaviour):
                self._paused = None  # started anew: the interrupted one is given up
            self._pause_teaching(behaviour)
        self._give_master_back()
        self.task = None
        self.progress = 0.0
        self.behaviour = behaviour
        if behaviour in (Behaviour.LEARN, Behaviour.WATCH) and resumed is not None:
            # the pose it was at begins again: move there, then the master's copy, then look
            resumed.phase, resumed.t = TeachPhase.MOVE, now
            resumed.look_from = resumed.moved_at = resumed.settled_at = None
            resumed.still_since = resumed.mismatch = None
            resumed.waits = 0
            self.task = resumed
            self._running_key = self._plan_key(behaviour)
            self.progress = resumed.i / len(resumed.plan)
            self._log(f'{behaviour} resumed at pose {resumed.i + 1} of {len(resumed.plan)} '
                      f'({resumed.added} examples stored before)')
        elif behaviour in (Behaviour.LEARN, Behaviour.WATCH):
            self.task = teach
            self._running_key = self._plan_key(behaviour)
            plan = '' if s.pose_plan == 'thesis' else f' ({s.pose_plan} plan)'
            self._log(f'{behaviour}: {s.n_poses} poses, {s.n_test} held out{plan}')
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

    def _restored(self, behaviour: Behaviour, teach: TeachTask) -> TeachTask | None:
        """``teach`` at the place a killed TINMAN wrote for this plan (progress_file), or None.

        The poses whose example was not acknowledged are taught again at the end.
        """
        if self.store is None or teach.active is not None:
            return None
        entry = load_progress(self.store.root, self._plan_key(behaviour))
        if entry is None:
            return None
        teach.plan.extend((np.asarray(pose, dtype=float), which)
                          for pose, which in entry['appended'] + entry['unacknowledged'])
        teach.i, teach.added = min(int(entry['i']), len(teach.plan)), int(entry['added'])
        if teach.i < len(teach.plan):
            # the arm may rest at the pose already: the master copies only a move
            teach.detour = self._detour_pose(teach)
        self._log(f'{behaviour}: the place of an interrupted session read from '
                  f'{PROGRESS_FILE}: pose {teach.i + 1} of {len(teach.plan)}, '
                  f'{len(entry["unacknowledged"])} unacknowledged example(s) taught again at '
                  'the end')
        return teach

    def _teach_task(self, now: float) -> TeachTask:
        """The task of ``learn``/``watch`` for the ``pose_plan`` setting.

        The held-out poses are the same for every plan (those of the thesis plan's split,
        :func:`~eye_arm_nodes.cores.tinman.plans.held_out_poses`, which a live test takes too).
        """
        s = self.settings
        if s.pose_plan not in POSE_PLANS:
            raise ValueError(f'unknown pose_plan {s.pose_plan!r}; accepted: '
                             + ', '.join(POSE_PLANS))
        n_test = min(s.n_test, s.n_poses - 2)
        plan = teaching_plan(self.scenario.name, s.pose_plan, s.n_poses, n_test, s.pose_seed)
        active = ActivePlanner(self.scenario.name, s.n_poses - n_test, seed=s.pose_seed) \
            if s.pose_plan == 'active' else None
        return TeachTask(plan=plan, t=now, active=active)

    # ------------------------------------------------------------------ the tick
    def tick(self, now: float) -> list[Action]:
        """Advance the current behaviour; repeat a held command; publish a changed state."""
        self._goal_now = now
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
            self._stop(now)
        self._goal_tick(now)
        held = self.behaviour in (Behaviour.LEARN, Behaviour.WATCH, Behaviour.REPEAT,
                                  Behaviour.SLEEP)
        if held and self.current_cmd is not None and \
                now - self._last_sent >= self.settings.command_period:
            self._send(now, self.current_cmd)
        if self._state_changed:
            self._out.append(PublishState())
        return self._take()
