"""TINMAN's long behaviours as an action (apprentice_msgs/action/Behave at ``/tinman/behave``).

:class:`BehaveActionServer` is mixed into :class:`~eye_arm_nodes.nodes.tinman.Tinman`. A goal
runs learn, watch, follow, repeat or test through the machine's goal methods
(:mod:`eye_arm_nodes.cores.tinman.goals`, where the rules are): one goal at a time (a goal
that comes while one runs is rejected, and the reason logged); a goal the machine refuses is
aborted with the reason. A timer of the node's thread (:data:`POLL_PERIOD_S`) carries out a
requested cancel, publishes the feedback (when the phase or the pose changes, and at most
every :data:`FEEDBACK_PERIOD_S` otherwise) and ends the goal once its result is there. The
node provides ``machine``, ``scenario``, ``_apply`` and ``_now``.
"""
from __future__ import annotations

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.task import Future

from eye_arm_nodes.cores import tinman as tm
from eye_arm_nodes.nodes.train_action import FEEDBACK_PERIOD_S, seconds_to_duration

#: Period of the timer that cancels, publishes feedback and ends the goal (s).
POLL_PERIOD_S = 0.05


def duration_to_seconds(duration) -> float:
    """Seconds of a builtin_interfaces/Duration.

    Examples
    --------
    >>> from builtin_interfaces.msg import Duration
    >>> duration_to_seconds(Duration(sec=2, nanosec=500000000))
    2.5
    """
    return duration.sec + duration.nanosec * 1e-9


class BehaveActionServer:
    """The Behave action of the TINMAN node (see the module)."""

    def _start_behave_action(self, action_type) -> None:
        """Serve ``action_type`` (apprentice_msgs/action/Behave) as ``behave``."""
        self._behave_type = action_type
        #: the goal accepted and not yet ended, and the future its execute awaits
        self._behave_handle = None
        self._behave_done: Future | None = None
        self._behave_cancelled = False
        self._behave_sent: tuple | None = None
        self._behave_sent_at = float('-inf')
        self.behave_action = ActionServer(
            self, action_type, 'behave', execute_callback=self._execute_behave,
            goal_callback=self._on_behave_goal, handle_accepted_callback=self._on_behave_accepted,
            cancel_callback=self._on_behave_cancel)
        self.create_timer(POLL_PERIOD_S, self._poll_behave)

    def destroy_node(self) -> None:
        """Destroy the behave action server too (rclpy's destroy_node leaves waitables)."""
        self.behave_action.destroy()
        super().destroy_node()

    def _on_behave_goal(self, goal) -> GoalResponse:
        """Accept a goal unless one runs (rejected, with the reason logged)."""
        if self._behave_handle is not None or self.machine.goal_running:
            running = self.machine.goal.behaviour if self.machine.goal is not None else 'a'
            self.get_logger().warning(
                f'behave goal {goal.behaviour!r} rejected: a {running} goal runs and TINMAN '
                'runs one behaviour goal at a time; cancel it first')
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_behave_accepted(self, goal_handle) -> None:
        """Hold the one goal slot from the acceptance on."""
        self._behave_handle = goal_handle
        goal_handle.execute()

    def _on_behave_cancel(self, goal_handle) -> CancelResponse:
        """Accept every cancel; the poll carries it out (in the node's thread)."""
        self.get_logger().info(f'behave goal {goal_handle.request.behaviour!r}: cancel '
                               'requested')
        return CancelResponse.ACCEPT

    async def _execute_behave(self, goal_handle):
        """Start the goal's behaviour; end as the machine says (succeed, abort, cancel)."""
        goal = goal_handle.request
        result = self._behave_type.Result(behaviour=goal.behaviour)
        try:
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                result.message = 'cancelled before it started'
                return result
            recorded, mode = None, goal.mode
            if goal.behaviour == self._behave_type.Goal.BEHAVIOUR_REPEAT and mode:
                from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
                try:
                    recorded = (mode, repeat_buffer_from_recording(
                        mode, self.scenario.n_commands))
                except (RuntimeError, ValueError) as exc:
                    return self._abort_behave(goal_handle, result, str(exc))
                mode = ''
            answer = self.machine.begin_goal(self._now(), goal.behaviour, mode, int(goal.poses),
                                             duration_to_seconds(goal.duration), recorded)
            self._apply(answer.actions)
            if not answer.success:
                return self._abort_behave(goal_handle, result, answer.message)
            self.get_logger().info(f'behave goal {goal.behaviour!r} started: {answer.message}')
            self._behave_done = Future()
            self._behave_cancelled, self._behave_sent = False, None
            self._poll_behave()
            ended: tm.GoalResult = await self._behave_done
        finally:
            self._behave_handle = self._behave_done = None
        _fill_result(result, ended)
        if ended.outcome == tm.SUCCEEDED:
            goal_handle.succeed()
        elif ended.outcome == tm.CANCELED and goal_handle.is_cancel_requested:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        said = f'behave goal {goal.behaviour!r} {ended.outcome}: {ended.message}'
        if ended.success:      # (one call site per severity: rclpy's loggers insist)
            self.get_logger().info(said)
        else:
            self.get_logger().warning(said)
        return result

    def _abort_behave(self, goal_handle, result, message: str):
        goal_handle.abort()
        result.message = message
        self.get_logger().warning(f'behave goal {result.behaviour!r} aborted: {message}')
        return result

    def _poll_behave(self) -> None:
        """Cancel when asked, publish feedback, and end the goal once its result is there."""
        handle, done = self._behave_handle, self._behave_done
        if handle is None or done is None or done.done():
            return
        now = self._now()
        if handle.is_cancel_requested and not self._behave_cancelled:
            self._behave_cancelled = True
            self._apply(self.machine.cancel_goal(now))
        feedback = self.machine.goal_feedback(now)
        if feedback is not None:
            key = (feedback.phase, feedback.pose, feedback.poses)
            if key != self._behave_sent or now - self._behave_sent_at >= FEEDBACK_PERIOD_S:
                handle.publish_feedback(_feedback(self._behave_type.Feedback(), feedback))
                self._behave_sent, self._behave_sent_at = key, now
        ended = self.machine.take_goal_result()
        if ended is not None:
            done.set_result(ended)


def _feedback(msg, feedback: tm.GoalFeedback):
    """Fill a Behave feedback message from the machine's :class:`GoalFeedback`."""
    msg.phase, msg.pose, msg.poses = feedback.phase, feedback.pose, feedback.poses
    msg.examples_added = feedback.examples_added
    msg.n_train, msg.n_test, msg.n_repeat = feedback.n_train, feedback.n_test, feedback.n_repeat
    msg.progress, msg.status = feedback.progress, feedback.status
    msg.elapsed = seconds_to_duration(feedback.elapsed)
    return msg


def _fill_result(msg, ended: tm.GoalResult) -> None:
    """Fill a Behave result message from the machine's :class:`GoalResult`."""
    msg.success, msg.message, msg.behaviour = ended.success, ended.message, ended.behaviour
    msg.poses_done, msg.poses, msg.examples_added = ended.poses_done, ended.poses, \
        ended.examples_added
    msg.n_train, msg.n_test, msg.n_repeat = ended.n_train, ended.n_test, ended.n_repeat
    msg.model_kind, msg.epochs = ended.model_kind, int(ended.epochs)
    msg.joints = list(ended.joints)
    msg.rmse_si = [float(v) for v in ended.rmse_si]
    msg.elapsed = seconds_to_duration(ended.elapsed)
