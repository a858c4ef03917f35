"""``test``: offline, the neuron scores the held-out examples; live, the master takes poses.

In a live test (the listing's human test, Appendix I) TINMAN switches the master to
teleoperation, sends it each test pose, waits until it rests in it, takes the first reading
of an image of it at rest, compares the reading with the master's actual posture and gives
the master its mode back; the errors are summed up per joint.
"""
from __future__ import annotations

import numpy as np

from eye_arm_nodes.cores.brain import counted, si_text
from eye_arm_nodes.cores.tinman.base import MachineBase, message_of
from eye_arm_nodes.cores.tinman.events import (
    SERVICE_NAMES,
    Call,
    Evaluate,
    Log,
    MasterCommand,
    MasterMode,
    Service,
)
from eye_arm_nodes.cores.tinman.plans import arm_settled, live_test_poses, reading_errors
from eye_arm_nodes.cores.tinman.tasks import LivePhase, LiveTestTask, TestPhase, TestTask
from rtx_sim import commands, poses

#: Master modes a live test may hand back to after its teleoperation (a demonstration, which
#: would start again from its beginning, is not given back: the master holds instead).
RESTORABLE_MASTER_MODES = ('imitate', 'teleop', 'hold')


class TestBehaviour(MachineBase):
    """The ticks of ``test``, offline and live, and the live test's readings."""

    def _live_reading(self, stamp: float, master: np.ndarray) -> None:
        """Keep a reading of the master's image for the pose a live test reads."""
        # a live test takes the first reading of an image taken once the master was at
        # rest in its pose: checked as each arrives (the newest may be a late, older one)
        task = self.task
        if isinstance(task, LiveTestTask) and task.phase is LivePhase.READ and \
                task.reading is None and stamp >= task.look_from:
            task.reading = (float(stamp), np.asarray(master, dtype=float))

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
                self._log(f'test failed: {message_of(result)}', warn=True)
            self._end(success=bool(result is not None and result.success))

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
                self._log(f'live test refused by the master: {message_of(result)}', warn=True)
                self._end(success=False)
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
        self._end(success=bool(task.readings))
