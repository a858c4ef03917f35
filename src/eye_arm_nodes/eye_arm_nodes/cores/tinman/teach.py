"""``learn`` and ``watch``: pose by pose through the teaching plan, then train (Appendix I).

The plan is the ``pose_plan`` setting's
(:func:`~eye_arm_nodes.cores.tinman.plans.teaching_plan`: the thesis' serpentine, the
covering plan, or active, whose training poses are chosen as the session reaches them from
the poses taught so far). For each pose TINMAN commands its arm and waits until it rests in
the pose (``MOVE``); in ``watch`` it then waits for the master's ready naming the pose
(``IMITATE``); it takes the first eye stamped once the arm (its own in ``learn``, the
master's in ``watch``) was at rest in the pose (``LOOK``) and has the neuron store it while
it moves on. When every pose is done it trains ``model_kind`` (``TRAIN``) if ``auto_train``.
"""
from __future__ import annotations

import numpy as np

from eye_arm_nodes.cores.brain import si_text
from eye_arm_nodes.cores.tinman.base import MachineBase, message_of
from eye_arm_nodes.cores.tinman.events import Add, Behaviour, Eye, Log, Train
from eye_arm_nodes.cores.tinman.plans import arm_settled
from eye_arm_nodes.cores.tinman.progress_file import clear_progress, save_progress
from eye_arm_nodes.cores.tinman.tasks import TeachPhase, TeachTask
from rtx_sim import commands


class TeachBehaviour(MachineBase):
    """The ticks of ``learn`` and ``watch``."""

    def _tick_teach(self, now: float, task: TeachTask) -> None:
        s = self.settings
        if task.phase is TeachPhase.TRAIN:
            self._tick_train(now, task)
            return
        self._collect_added(task, now)
        self._save_place(task)
        plan, i = task.plan, task.i
        if i >= len(plan):
            ack_wait = s.phase_timeout * (1 + s.pose_retries)
            if task.adding and now - task.t <= ack_wait:
                return          # the last examples are still being stored
            if task.adding:
                self._log(f'{len(task.adding)} example(s) not acknowledged in '
                          f'{ack_wait:.0f} s', warn=True)
            if self.store is not None:
                clear_progress(self.store.root)
            self.progress = 1.0
            self._log(f'{self.behaviour} done: {task.added} examples stored')
            if s.auto_train:
                task.phase = TeachPhase.TRAIN
            else:
                self._end()
            return
        if plan[i][0] is None:
            # the active plan: the next training pose, chosen from what was taught so far
            if task.active is None:
                raise RuntimeError(f'pose {i + 1} of the plan has no pose and no active plan '
                                   'to choose it')
            plan[i] = (task.active.next_pose(), plan[i][1])
        pose, which = plan[i]
        self.progress = i / len(plan)
        if now - task.t > s.phase_timeout:
            if task.waits < s.pose_retries:
                # slow, not lost: wait again, the command sent again in case it was lost (the
                # times the move and the master's ready are judged by stay those of the pose)
                task.waits += 1
                task.t = now
                self._log(f'pose {i + 1}: no progress in {task.phase.value} for '
                          f'{s.phase_timeout:.0f} s, waiting again ({task.waits} of '
                          f'{s.pose_retries})', warn=True)
                if task.phase is TeachPhase.MOVE:
                    self._send(now, pose if task.detour is None else task.detour)
                elif task.phase is TeachPhase.IMITATE and s.survive_restarts:
                    # a restarted master copies only a posture the arm moves to
                    task.detour = self._detour_pose(task)
                    if task.detour is not None:
                        task.phase = TeachPhase.MOVE
                return
            times = f', {1 + s.pose_retries} times;' if s.pose_retries else ','
            # once more at the end: moving elsewhere and back starts the master's copy of it
            # afresh (a pose whose copy never came to rest is not lost for that)
            again = i < task.originals
            if again:
                plan.append((pose, which))
            self._log(f'pose {i + 1}: no progress in {task.phase.value} for '
                      f'{s.phase_timeout:.0f} s{times} skipped'
                      + (f', taught again as pose {len(plan)}' if again else ' for good'),
                      warn=True)
            self._next_pose(now, task)
            return
        if task.phase is TeachPhase.MOVE:
            self._teach_move(now, task, pose)
        elif task.phase is TeachPhase.IMITATE:
            self._teach_imitate(now, task, pose)
        else:
            self._teach_look(now, task, pose, which)

    def _detour_pose(self, task: TeachTask) -> np.ndarray | None:
        """The pose before the present one (after it for the first), to move by; or None."""
        for k in (task.i - 1, task.i + 1):
            if 0 <= k < len(task.plan) and task.plan[k][0] is not None and \
                    not np.array_equal(task.plan[k][0], task.plan[task.i][0]):
                return np.array(task.plan[k][0])
        return None

    def _teach_move(self, now: float, task: TeachTask, pose: np.ndarray) -> None:
        s = self.settings
        detour = task.detour is not None
        if detour:
            pose = task.detour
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
            if now - task.still_since >= s.settle_time and detour:
                task.detour, task.still_since = None, None   # now to the pose itself
            elif now - task.still_since >= s.settle_time:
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
        matches = copied.size == len(pose) and \
            np.abs(copied - pose).max() <= self.settings.imitation_match_tolerance
        # an arm that was already commanded to the pose (a session resumed where it was
        # cancelled or interrupted, the arm not moved since) gives the master no move to
        # copy: its last ready naming the pose counts, whenever it came
        if stamp <= moved_at and not (task.moved_at is None and matches):
            return
        if matches:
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
        request = Add(pose=np.array(pose), set=which, eye=seen[1], which=which_eye)
        pending = self._call(now, request)
        task.adding.append((task.i, which, pending))
        task.requests[pending.call_id] = request
        if task.active is not None and which == 'train':
            task.active.taught(pose)
        self._next_pose(now, task)

    def _collect_added(self, task: TeachTask, now: float | None = None) -> None:
        """Count the examples the neuron has acknowledged, in the order they were sent.

        With ``survive_restarts``, an example unanswered for ``phase_timeout`` (the neuron was
        killed or restarted) is sent again, once the neuron's service is there; a neuron that
        stored the first one answers as already stored (its example journal).
        """
        if now is not None and self.settings.survive_restarts:
            for k, (i, which, pending) in enumerate(task.adding):
                request = task.requests.get(pending.call_id)
                if pending.answered or request is None or \
                        now - pending.since <= self.settings.phase_timeout or \
                        not self.available(request.SERVICE):
                    continue
                self._log(f'pose {i + 1}: example not acknowledged in '
                          f'{self.settings.phase_timeout:.0f} s; sent again', warn=True)
                again = self._call(now, request)
                task.requests[again.call_id] = task.requests.pop(pending.call_id)
                task.adding[k] = (i, which, again)
        while task.adding and task.adding[0][2].answered:
            i, _which, pending = task.adding.pop(0)
            task.requests.pop(pending.call_id, None)
            result = pending.reply
            if result is not None and result.success:
                task.added += 1
                self.counts = (result.n_train, result.n_test)
                self.status = (f'{self.behaviour}: pose {i + 1}/{len(task.plan)} stored, '
                               f'{result.n_train}+{result.n_test} examples')
            else:
                self._log(f'pose {i + 1}: example refused: {message_of(result)}', warn=True)

    def _save_place(self, task: TeachTask) -> None:
        """Write where the session is to the memory directory when it changed (progress_file)."""
        if self.store is None or task.active is not None:
            return
        unacknowledged = [(task.plan[i][0], which) for i, which, _p in task.adding]
        place = (task.i, task.added, len(task.plan), tuple(i for i, _w, _p in task.adding))
        if place == task.saved:
            return
        save_progress(self.store.root, self._running_key, task.i, task.added,
                      task.plan[task.originals:], unacknowledged)
        task.saved = place

    def _next_pose(self, now: float, task: TeachTask) -> None:
        task.i += 1
        task.phase, task.t = TeachPhase.MOVE, now
        task.look_from = task.moved_at = None
        task.waits = 0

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
                self.last_train = result
                self._log(f'{result.message}; train RMSE '
                          f'{si_text(result.joints, result.rmse_si)}')
                self._end()
            else:
                self._log(f'training failed: {message_of(result)}', warn=True)
                self._end(success=False)
