"""The eye-arm neuron's training as an action (apprentice_msgs/action/Train), and its 32FC1 eye.

:class:`TrainActionServer` is mixed into :class:`~eye_arm_nodes.nodes.eye_arm_neuron.EyeArmNeuron`:
it holds the neuron's one training slot (a train service call or an action goal trains at a
time; a goal that comes while one trains is rejected, a service call waits), serves the goals
with feedback made by the training's worker thread and published from the node's thread (at
most every :data:`FEEDBACK_PERIOD_S`, all of it before the goal ends), and cancels between
epochs or cross-validation folds, leaving the previous model active and the examples
untouched. The node provides ``brain``, ``_train`` and ``_summarise``.
"""
from __future__ import annotations

from collections import deque
import sys
import threading
import time

from builtin_interfaces.msg import Duration
import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.task import Future
from sensor_msgs.msg import Image

from eye_arm_nodes.cores.brain import EyeArmBrain, TrainingCancelled, TrainProgress

#: Shortest time between two feedback messages of the train action (s): at most 5 Hz.
FEEDBACK_PERIOD_S = 0.2


def seconds_to_duration(seconds: float) -> Duration:
    """A builtin_interfaces/Duration of ``seconds`` (>= 0).

    Examples
    --------
    >>> d = seconds_to_duration(2.25)
    >>> d.sec, d.nanosec
    (2, 250000000)
    """
    nanoseconds = max(0, round(float(seconds) * 1e9))
    return Duration(sec=nanoseconds // 10**9, nanosec=nanoseconds % 10**9)


def eye_to_image(eye: np.ndarray, stamp, frame_id: str) -> Image:
    """The eye as a sensor_msgs/Image of encoding 32FC1 (rows x cols float32 cells in [0, 1]).

    The cells are those of the EyeImage the neuron publishes beside it (1 = black).
    """
    cells = np.ascontiguousarray(eye, dtype=np.float32)
    msg = Image()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.height, msg.width = cells.shape
    msg.encoding = '32FC1'
    msg.is_bigendian = int(sys.byteorder == 'big')
    msg.step = 4 * msg.width
    msg.data = cells.tobytes()
    return msg


class _TrainFeedback:
    """The progress callback of an action's training (worker thread): feedback, cancel.

    Makes the goal's feedback at most every :data:`FEEDBACK_PERIOD_S` (and always for the
    first progress and the final fit's last epoch) and hands it to ``send`` (which has the
    node's thread publish it), and raises :class:`TrainingCancelled` at the first progress
    after ``cancel`` is set: between epochs, or between CV folds.
    """

    def __init__(self, send, brain: EyeArmBrain, cancel: threading.Event,
                 start: float, feedback_type) -> None:
        self.send, self.brain, self.cancel, self.start = send, brain, cancel, start
        self.feedback_type = feedback_type
        self.last: TrainProgress | None = None
        self.sent = 0
        self._sent_at = -np.inf

    def where(self) -> str:
        """Where the training was at its last progress, as text."""
        p = self.last
        if p is None:
            return 'before its first epoch'
        return f'{p.phase}' + (f', epoch {p.epoch}/{p.epochs}' if p.epochs else '')

    def __call__(self, progress: TrainProgress) -> None:
        if self.cancel.is_set():
            raise TrainingCancelled(self.where())
        self.last = progress
        now = time.monotonic()
        final = progress.phase == 'fitting' and progress.epochs and \
            progress.epoch == progress.epochs
        if self.sent and not final and now - self._sent_at < FEEDBACK_PERIOD_S:
            return
        feedback = self.feedback_type()
        feedback.phase = progress.phase
        feedback.epoch, feedback.epochs = progress.epoch, progress.epochs
        rmse = progress.train_rmse()
        if rmse is not None:
            feedback.joints = list(self.brain.joints)
            feedback.rmse_si = [float(v) for v in self.brain.to_si(rmse)]
        feedback.elapsed = seconds_to_duration(now - self.start)
        self.send(feedback)
        self.sent += 1
        self._sent_at = now


class TrainActionServer:
    """The train action and the training slot, for a node that trains (see the module)."""

    def _init_train_action(self) -> None:
        """The slot, the cancel and the feedback queue (before any service is created)."""
        #: the training that holds the one training slot (a service call's or an action
        #: goal's, from its acceptance), done when it ends; None when none runs
        self._slot: Future | None = None
        self._slot_what = ''
        #: set to cancel the action goal that trains (``_cancel_goal``)
        self._running_goal = None
        self._cancel = threading.Event()
        # feedback made by the training's worker, published from the node's thread
        self._feedback: deque = deque()
        self._feedback_ready = self.create_guard_condition(self._publish_feedback)

    def _start_train_action(self, action_type) -> None:
        """Serve ``action_type`` (apprentice_msgs/action/Train) as ``train``."""
        self._action_type = action_type
        # the training as an action (feedback, cancel); the same training as the service's
        self.train_action = ActionServer(
            self, action_type, 'train', execute_callback=self._execute_train,
            goal_callback=self._on_goal, handle_accepted_callback=self._on_accepted,
            cancel_callback=self._cancel_goal)

    def destroy_node(self) -> None:
        """Destroy the train action server too (rclpy's destroy_node leaves waitables)."""
        self.train_action.destroy()
        super().destroy_node()

    def _take_slot(self, what: str) -> None:
        self._slot, self._slot_what = Future(), what

    def _free_slot(self) -> None:
        slot, self._slot, self._slot_what = self._slot, None, ''
        if slot is not None:
            slot.set_result(None)       # a service call waiting for it goes on

    def _on_goal(self, goal) -> GoalResponse:
        """Accept a goal when no training runs; reject it (logging why) while one does."""
        if self._slot is not None:
            self.get_logger().warning(
                f'train goal for {goal.model_kind!r} rejected: the training of '
                f'{self._slot_what} runs, and the neuron trains one model at a time; send '
                'it again when that one has ended (or cancel that goal first)')
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_accepted(self, goal_handle) -> None:
        """Hold the training slot from the acceptance (no await since ``_on_goal``)."""
        self._take_slot(f'{goal_handle.request.model_kind} (a train action goal)')
        goal_handle.execute()

    def _send_feedback(self, goal_handle, feedback) -> None:
        """Queue a goal's feedback (training worker) for the node's thread to publish."""
        self._feedback.append((goal_handle, feedback))
        self._feedback_ready.trigger()

    def _publish_feedback(self) -> None:
        """Publish the queued feedback, in order (node's thread)."""
        while self._feedback:
            goal_handle, feedback = self._feedback.popleft()
            goal_handle.publish_feedback(feedback)

    def _cancel_goal(self, goal_handle) -> CancelResponse:
        """Accept every cancel: the training stops at its next epoch or fold."""
        if goal_handle is self._running_goal:
            self._cancel.set()
        self.get_logger().info(f'train goal for {goal_handle.request.model_kind!r}: cancel '
                               'requested')
        return CancelResponse.ACCEPT

    async def _execute_train(self, goal_handle):
        """Train as the goal asks, with feedback; succeed, abort (bad goal) or cancel."""
        goal = goal_handle.request
        result = self._action_type.Result()
        start = time.monotonic()
        self._cancel.clear()
        self._running_goal = goal_handle
        feedback = _TrainFeedback(lambda msg: self._send_feedback(goal_handle, msg),
                                  self.brain, self._cancel, start, self._action_type.Feedback)
        try:
            if goal_handle.is_cancel_requested:     # cancelled before it started
                raise TrainingCancelled(feedback.where())
            try:
                trained = await self._train(goal, feedback)
            finally:
                self._publish_feedback()        # all of it before the goal ends
        except TrainingCancelled as exc:
            goal_handle.canceled()
            result.message = (f'training of {goal.model_kind} cancelled ({exc}) after '
                              f'{time.monotonic() - start:.2f} s; the active model is still '
                              f'{self.brain.active or "none"} and the examples are untouched')
            self.get_logger().info(result.message)
            return result
        except (ValueError, TypeError) as exc:
            goal_handle.abort()
            result.message = str(exc)
            self.get_logger().warning(f'train goal aborted: {exc}')
            return result
        finally:
            self._running_goal = None
            self._free_slot()
        self._summarise(result, trained, goal.cv_folds)
        result.duration = seconds_to_duration(trained.duration)
        goal_handle.succeed()
        return result
