"""A behaviour run as a goal: its start, its feedback, its cancel and its result (no ROS).

The ``tinman`` node serves ``apprentice_msgs/action/Behave`` over these methods
(:mod:`eye_arm_nodes.nodes.behave_action`). A goal runs one of :data:`GOAL_BEHAVIOURS`
through the same request as the ``set_behaviour`` service, so it is refused for the same
reasons; ``poses`` sets ``n_poses`` for a learn or watch, and ``duration`` ends a follow.
One goal runs at a time. It ends

* ``succeeded`` when its behaviour reaches its end (a learn or watch has stored its poses
  and trained, a follow has lasted its duration, a repeat has replayed, a test has scored);
* ``aborted`` when the behaviour fails, or another behaviour is asked for meanwhile (a
  ``set_behaviour`` call, a memory service): the goal's behaviour is interrupted as that
  call would interrupt it (a learn or watch is kept, to be resumed);
* ``canceled`` by :meth:`GoalBehaviour.cancel_goal`: TINMAN goes idle at once, as if
  ``idle`` were asked: the arm holds where it is, the examples stored are kept, a learn or
  watch can be resumed at the pose it was at, a live test gives the master its mode back.

Feedback (:meth:`GoalBehaviour.goal_feedback`) says the phase (the
:data:`PHASES`), the pose under way of the plan, the examples acknowledged, the progress.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from eye_arm_nodes.cores.tinman.base import MachineBase
from eye_arm_nodes.cores.tinman.events import (
    Action,
    Answer,
    Behaviour,
    PublishState,
    Reply,
    SettingChosen,
)
from eye_arm_nodes.cores.tinman.memories import RepeatBuffer
from eye_arm_nodes.cores.tinman.settings import parameters
from eye_arm_nodes.cores.tinman.tasks import (
    LivePhase,
    LiveTestTask,
    RepeatTask,
    TeachPhase,
    TeachTask,
    TestTask,
)

#: The behaviours a goal runs (the others are instant or memory operations: services).
GOAL_BEHAVIOURS = (Behaviour.LEARN, Behaviour.WATCH, Behaviour.FOLLOW, Behaviour.REPEAT,
                   Behaviour.TEST)
#: The phases a goal's feedback names (Behave.action's ``PHASE_*`` constants).
PHASES = ('move', 'imitate', 'look', 'store', 'train', 'follow', 'approach', 'replay',
          'evaluate', 'master_mode', 'pose', 'read', 'restore')
#: How a goal ends.
SUCCEEDED, ABORTED, CANCELED = 'succeeded', 'aborted', 'canceled'
#: Fewest teaching poses a goal may ask for (two training poses and one held out).
MIN_GOAL_POSES = 3

_LIVE_PHASES = {LivePhase.MASTER_MODE: 'master_mode', LivePhase.MASTER_MODING: 'master_mode',
                LivePhase.POSE: 'pose', LivePhase.READ: 'read',
                LivePhase.RESTORE: 'restore', LivePhase.RESTORING: 'restore'}


@dataclass
class GoalFeedback:
    """Where a goal is (Behave.action's feedback; ``elapsed`` in s)."""

    phase: str
    pose: int
    poses: int
    examples_added: int
    n_train: int
    n_test: int
    n_repeat: int
    progress: float
    status: str
    elapsed: float


@dataclass
class GoalResult:
    """How a goal ended (Behave.action's result).

    ``outcome`` is one of succeeded, aborted, canceled; ``elapsed`` is in s.
    """

    outcome: str
    message: str
    behaviour: str
    poses_done: int = 0
    poses: int = 0
    examples_added: int = 0
    n_train: int = 0
    n_test: int = 0
    model_kind: str = ''
    epochs: int = 0
    joints: tuple[str, ...] = ()
    rmse_si: tuple[float, ...] = ()
    n_repeat: int = 0
    elapsed: float = 0.0

    @property
    def success(self) -> bool:
        """Whether the behaviour ran to its end."""
        return self.outcome == SUCCEEDED


@dataclass
class Goal:
    """The goal that runs: what it asked and what it has done so far."""

    behaviour: Behaviour
    started: float
    duration: float = 0.0
    #: the teaching task's acknowledged examples when the goal began (a resumed session)
    added_before: int = 0
    added: int = 0
    pose: int = 0
    poses: int = 0
    #: the last training and test answers before the goal (a newer one is the goal's)
    train_before: Reply | None = None
    eval_before: Reply | None = None
    live_before: dict | None = None
    #: set by the goal's own end of its behaviour (a follow's duration, a cancel)
    stopping: str = ''
    result: GoalResult | None = None
    figures: dict = field(default_factory=dict)


class GoalBehaviour(MachineBase):
    """A behaviour run as a goal, over the machine's requests (see the module)."""

    #: the goal that runs or has ended and was not yet taken (:meth:`take_goal_result`)
    goal: Goal | None = None

    @property
    def goal_running(self) -> bool:
        """Whether a goal runs (or has ended and its result was not taken yet)."""
        return self.goal is not None

    def begin_goal(self, now: float, behaviour: str, mode: str = '', poses: int = 0,
                   duration: float = 0.0,
                   recorded: tuple[str, RepeatBuffer] | None = None) -> Answer:
        """Start a goal: ``behaviour`` (one of :data:`GOAL_BEHAVIOURS`) with ``mode``.

        Parameters
        ----------
        now : float
        behaviour, mode : str
            As for :meth:`~eye_arm_nodes.cores.tinman.machine.TinmanMachine.request`.
        poses : int
            learn/watch: teaching poses (sets the ``n_poses`` setting; the node's parameter
            is told by a :class:`~eye_arm_nodes.cores.tinman.events.SettingChosen`); 0
            keeps it.
        duration : float
            follow: seconds to follow, then the goal succeeds; 0 until cancelled.
        recorded : (str, RepeatBuffer), optional
            repeat: a recorded follow to replay.

        Returns
        -------
        Answer
            Refused (and nothing changed) when a goal runs, the behaviour is not one a
            goal runs, ``poses`` or ``duration`` is out of range, or the request is refused.
        """
        previous = str(self.behaviour)

        def refused(message: str) -> Answer:
            return Answer(False, message, previous, self._take())

        if self.goal is not None:
            return refused(f'a {self.goal.behaviour} goal runs: cancel it first (one goal '
                           'at a time)')
        if behaviour not in GOAL_BEHAVIOURS:
            return refused(f'behaviour {behaviour!r} is not run as a goal; accepted: '
                           + ', '.join(GOAL_BEHAVIOURS)
                           + ' (idle, sleep and wake: the set_behaviour service)')
        teaching = behaviour in (Behaviour.LEARN, Behaviour.WATCH)
        most = int(next(p.value_range[1] for p in parameters(self.scenario.name)
                        if p.name == 'n_poses'))
        if teaching and poses and not MIN_GOAL_POSES <= poses <= most:
            return refused(f'a {behaviour} goal needs {MIN_GOAL_POSES} to {most} poses (or 0 '
                           f'for the n_poses parameter, {self.settings.n_poses}); got {poses}')
        if not duration >= 0.0:
            return refused(f'the duration must be zero or positive, got {duration}')
        n_poses = self.settings.n_poses
        if teaching and poses:
            self.settings.n_poses = int(poses)
        answer = self.request(now, behaviour, mode, recorded)
        if not answer.success:
            self.settings.n_poses = n_poses
            return answer
        actions = list(answer.actions)
        if self.settings.n_poses != n_poses:
            actions.insert(0, SettingChosen('n_poses', self.settings.n_poses))
        task = self.task
        added = task.added if isinstance(task, TeachTask) else 0
        self.goal = Goal(behaviour=Behaviour(behaviour), started=now,
                         duration=float(duration) if behaviour == Behaviour.FOLLOW else 0.0,
                         added_before=added, added=added, train_before=self.last_train,
                         eval_before=self.last_eval, live_before=self.last_live)
        self._goal_note()
        return Answer(True, answer.message, previous, actions)

    def cancel_goal(self, now: float) -> list[Action]:
        """Cancel the running goal: TINMAN goes idle at once (see the module)."""
        goal = self.goal
        if goal is not None and goal.result is None:
            goal.stopping = CANCELED
            self._start(now, Behaviour.IDLE)
            self._out.append(PublishState())
        return self._take()

    def goal_feedback(self, now: float) -> GoalFeedback | None:
        """Where the running goal is; None when none runs or it has ended."""
        goal = self.goal
        if goal is None or goal.result is not None:
            return None
        self._goal_note()
        task = self.task
        phase, progress = '', float(min(self.progress, 1.0))
        if isinstance(task, TeachTask):
            if task.phase is TeachPhase.TRAIN:
                phase = 'train'
            elif task.i >= len(task.plan):
                phase = 'store'
            else:
                phase = task.phase.value
        elif self.behaviour is Behaviour.FOLLOW:
            phase = 'follow'
            if goal.duration > 0:
                progress = min((now - goal.started) / goal.duration, 1.0)
        elif isinstance(task, RepeatTask):
            phase = 'replay' if getattr(self, '_replaying', None) is task else 'approach'
        elif isinstance(task, LiveTestTask):
            phase = _LIVE_PHASES[task.phase]
        elif isinstance(task, TestTask):
            phase = 'evaluate'
        return GoalFeedback(phase=phase, pose=goal.pose, poses=goal.poses,
                            examples_added=goal.added - goal.added_before,
                            n_train=self.counts[0], n_test=self.counts[1],
                            n_repeat=len(self.repeat), progress=progress, status=self.status,
                            elapsed=now - goal.started)

    def take_goal_result(self) -> GoalResult | None:
        """The result of a goal that has ended (then no goal runs); None while it runs."""
        goal = self.goal
        if goal is None or goal.result is None:
            return None
        self.goal = None
        return goal.result

    # ------------------------------------------------------------------ hooks
    def _goal_tick(self, now: float) -> None:
        """End a follow goal whose duration has passed (from the machine's tick)."""
        goal = self.goal
        if goal is not None and goal.result is None and goal.duration > 0 and \
                self.behaviour is Behaviour.FOLLOW and now - goal.started >= goal.duration:
            goal.stopping = SUCCEEDED
            goal.figures['message'] = (f'followed the master for {goal.duration:g} s: '
                                       f'{len(self.repeat)} commands to repeat')
            self._start(now, Behaviour.IDLE)

    def _goal_switched(self, now: float, behaviour: Behaviour) -> None:
        """A behaviour starts (the machine's ``_start``): the running goal ends.

        The goal's own start comes before the goal exists, so it does not end it.
        """
        goal = self.goal
        if goal is None or goal.result is not None:
            return
        outcome = goal.stopping or ABORTED
        what = f'{goal.behaviour}'
        if isinstance(self.task, TeachTask) and self.task.phase is TeachPhase.TRAIN:
            what += (f' during the training of {self.settings.model_kind} after its '
                     f'{len(self.task.plan)} poses (the neuron finishes that training)')
        elif isinstance(self.task, TeachTask) and self.task.i < len(self.task.plan):
            what += (f' at pose {self.task.i + 1} of {len(self.task.plan)} (resumes there '
                     f'with {goal.behaviour} of the same plan)')
        if outcome == CANCELED:
            message = (f'{what} cancelled; {self.counts[0]}+{self.counts[1]} examples held, '
                       'TINMAN idle')
        elif outcome == ABORTED:
            message = f'{what} interrupted by {behaviour}'
        else:
            message = goal.figures.get('message', self.status)
        self._goal_finish(now, outcome, message)

    def _end(self, success: bool = True) -> None:
        goal = self.goal
        if goal is not None and goal.result is None:
            self._goal_finish(None, SUCCEEDED if success else ABORTED, self.status)
        super()._end(success)

    def _goal_note(self) -> None:
        """Keep what the goal's task has done (the task is gone once it ends)."""
        goal, task = self.goal, self.task
        if isinstance(task, TeachTask):
            goal.added = task.added
            goal.poses = len(task.plan)
            goal.pose = min(task.i + 1, goal.poses)
        elif isinstance(task, LiveTestTask):
            goal.poses = len(task.plan)
            goal.pose = min(task.i + 1, goal.poses)

    def _goal_finish(self, now: float | None, outcome: str, message: str) -> None:
        goal = self.goal
        self._goal_note()
        task = self.task
        done = goal.pose - 1 if isinstance(task, (TeachTask, LiveTestTask)) and \
            task.i < goal.poses else goal.poses
        result = GoalResult(outcome=outcome, message=message, behaviour=str(goal.behaviour),
                            poses_done=max(done, 0), poses=goal.poses,
                            examples_added=goal.added - goal.added_before,
                            n_train=self.counts[0], n_test=self.counts[1],
                            n_repeat=len(self.repeat),
                            elapsed=(now if now is not None else self._goal_now) - goal.started)
        if goal.behaviour in (Behaviour.LEARN, Behaviour.WATCH) and \
                self.last_train is not goal.train_before and self.last_train is not None:
            result.model_kind, result.epochs = self.settings.model_kind, self.last_train.epochs
            result.joints, result.rmse_si = self.last_train.joints, self.last_train.rmse_si
        elif goal.behaviour is Behaviour.TEST:
            result.model_kind = self.memory.model_kind
            if self.last_eval is not goal.eval_before and self.last_eval is not None:
                result.joints, result.rmse_si = self.last_eval.joints, self.last_eval.rmse_si
            elif self.last_live is not goal.live_before and self.last_live is not None:
                result.joints = tuple(self.scenario.joints)
                result.rmse_si = tuple(float(v) for v in self.last_live['rmse'])
        goal.result = result
        self._state_changed = True

    #: the time of the newest event (an end inside a tick has no ``now`` of its own)
    _goal_now: float = 0.0

