"""The TINMAN node's Behave action, in process over real DDS (the ``graph`` fixture).

TINMAN alone (no neuron, no arms): a watch goal sets ``n_poses`` and reports pose 1 of N
while it waits for the arm, and a cancel leaves TINMAN idle; a second goal is rejected
while one runs; a follow of a duration succeeds; a set_behaviour call aborts a running goal;
a goal the machine refuses is aborted with the reason. And the interfaces' constants name
the machine's behaviours and modes.
"""
from __future__ import annotations

import pytest


@pytest.fixture
def graph(graph):
    """The package's ``graph``, whose action clients are destroyed after the test."""
    graph.action_clients = []
    yield graph
    for client in graph.action_clients:   # rclpy's destroy_node leaves waitables
        client.destroy()


def _client(graph):
    from apprentice_msgs.action import Behave
    from rclpy.action import ActionClient
    client = ActionClient(graph.probe, Behave, '/tinman/behave')
    graph.action_clients.append(client)
    assert graph.spin_until(client.server_is_ready, timeout=60.0)
    return client


def _send(graph, client, goal, feedback=None):
    future = client.send_goal_async(
        goal, feedback_callback=None if feedback is None else
        (lambda m: feedback.append(m.feedback)))
    assert graph.spin_until(future.done)
    return future.result()


def _result(graph, handle, timeout=30.0):
    future = handle.get_result_async()
    assert graph.spin_until(future.done, timeout=timeout)
    return future.result()


def test_goals_of_the_tinman_node_give_feedback_cancel_and_reject(graph):
    from action_msgs.msg import GoalStatus
    from apprentice_msgs.action import Behave
    from apprentice_msgs.srv import SetBehaviour
    from builtin_interfaces.msg import Duration

    from eye_arm_nodes.nodes.tinman import Tinman
    tinman = graph.add(Tinman, '/tinman')
    client = _client(graph)
    goal = Behave.Goal
    feedback = []
    handle = _send(graph, client, goal(behaviour=goal.BEHAVIOUR_WATCH, poses=4), feedback)
    assert handle.accepted
    assert graph.spin_until(lambda: bool(feedback))
    assert (feedback[-1].phase, feedback[-1].pose, feedback[-1].poses) == \
        (Behave.Feedback.PHASE_MOVE, 1, 4)
    assert tinman.get_parameter('n_poses').value == 4 == tinman.machine.settings.n_poses
    assert tinman.machine.behaviour == 'watch'
    # one goal at a time
    second = _send(graph, client, goal(behaviour=goal.BEHAVIOUR_FOLLOW))
    assert not second.accepted
    cancel = handle.cancel_goal_async()
    assert graph.spin_until(cancel.done) and len(cancel.result().goals_canceling) == 1
    answer = _result(graph, handle)
    assert answer.status == GoalStatus.STATUS_CANCELED
    assert not answer.result.success and answer.result.behaviour == 'watch'
    assert (answer.result.poses_done, answer.result.poses) == (0, 4)
    assert tinman.machine.behaviour == 'idle'
    # a follow of a duration succeeds, and TINMAN is idle again
    handle = _send(graph, client, goal(behaviour=goal.BEHAVIOUR_FOLLOW,
                                       mode=goal.MODE_CLOSED_LOOP,
                                       duration=Duration(sec=0, nanosec=600_000_000)))
    assert handle.accepted
    answer = _result(graph, handle)
    assert answer.status == GoalStatus.STATUS_SUCCEEDED and answer.result.success
    assert answer.result.message == 'followed the master for 0.6 s: 0 commands to repeat'
    assert answer.result.elapsed.sec * 1e9 + answer.result.elapsed.nanosec >= 0.6e9
    assert tinman.get_parameter('follow_mode').value == 'closed_loop'
    # a set_behaviour call while a goal runs switches TINMAN and aborts the goal
    handle = _send(graph, client, goal(behaviour=goal.BEHAVIOUR_FOLLOW))
    assert handle.accepted and graph.spin_until(lambda: tinman.machine.goal_running)
    switched = graph.call(SetBehaviour, '/tinman/set_behaviour', SetBehaviour.Request(
        behaviour=SetBehaviour.Request.BEHAVIOUR_IDLE))
    assert switched.success and switched.previous == 'follow'
    answer = _result(graph, handle)
    assert answer.status == GoalStatus.STATUS_ABORTED
    assert answer.result.message == 'follow interrupted by idle'
    # a goal the machine refuses is aborted with the reason
    handle = _send(graph, client, goal(behaviour='sleep'))
    answer = _result(graph, handle)
    assert answer.status == GoalStatus.STATUS_ABORTED
    assert "behaviour 'sleep' is not run as a goal" in answer.result.message


def test_the_interfaces_constants_name_the_machines_behaviours_and_modes():
    from apprentice_msgs.action import Behave
    from apprentice_msgs.msg import TinmanState
    from apprentice_msgs.srv import SetBehaviour

    from eye_arm_nodes.cores import tinman as tm

    def constants(cls, prefix):
        return {getattr(cls, name) for name in dir(cls) if name.startswith(prefix)}

    behaviours = {str(b) for b in tm.Behaviour}
    assert constants(SetBehaviour.Request, 'BEHAVIOUR_') == behaviours
    assert constants(TinmanState, 'BEHAVIOUR_') == behaviours
    assert constants(Behave.Goal, 'BEHAVIOUR_') == {str(b) for b in tm.GOAL_BEHAVIOURS}
    modes = set(tm.FOLLOW_MODES) | set(tm.TEST_MODES) | set(tm.TEACH_MODES)
    assert constants(SetBehaviour.Request, 'MODE_') == modes == constants(Behave.Goal, 'MODE_')
    assert constants(TinmanState, 'FOLLOW_MODE_') == set(tm.FOLLOW_MODES)
    assert constants(Behave.Feedback, 'PHASE_') == set(tm.PHASES)


def test_the_behave_action_module_s_docstring_examples_run():
    import doctest

    from eye_arm_nodes.nodes import behave_action
    result = doctest.testmod(behave_action)
    assert result.failed == 0 and result.attempted > 0
