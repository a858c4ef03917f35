"""Every apprentice_msgs interface round-trips through rclpy over DDS.

Messages are published and received by a subscription of the same node (through the
middleware, serialised); services are served and called in one executor. The values
sent are compared field by field with what arrives.
"""
from __future__ import annotations

import array
import math

from apprentice_msgs import msg as amsg
from apprentice_msgs import srv as asrv
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

TIMEOUT_S = 10.0


def spin_until(node, done, timeout=TIMEOUT_S):
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = node.get_clock().now().nanoseconds + int(timeout * 1e9)
    try:
        while not done() and node.get_clock().now().nanoseconds < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.remove_node(node)
    return done()


def make_eye(rows=12, cols=16):
    eye = amsg.EyeImage(camera='human_overhead', rows=rows, cols=cols)
    eye.data = array.array('f', [(i % 17) / 16.0 for i in range(rows * cols)])
    return eye


def make_command():
    return amsg.ArmCommand(shoulder=0.25, elbow=0.75, z=0.5, use_z=True)


def sample_messages():
    state = amsg.TinmanState(behaviour='follow', scenario='2d', follow_mode='closed_loop',
                             model_kind='maxmin_mbms', age=3, epoch=8000, n_train=88, n_test=9,
                             n_repeat=120, progress=0.5, status='following the human')
    example = amsg.TrainingExample(eye=make_eye(), command=make_command(), arm='human',
                                   camera='human_overhead')
    done = amsg.ImitationDone(count=12, copied=[0.25, 0.75, 0.5])
    return [make_command(), make_eye(24, 32), example, state, done]


def assert_same(a, b):
    assert type(a) is type(b)
    for name in a.get_fields_and_field_types():
        va, vb = getattr(a, name), getattr(b, name)
        if hasattr(va, 'get_fields_and_field_types'):
            assert_same(va, vb)
        elif isinstance(va, float):
            assert math.isclose(va, vb, rel_tol=0, abs_tol=1e-12), name
        else:
            assert list(va) == list(vb) if hasattr(va, '__len__') and not isinstance(
                va, str) else va == vb, name


@pytest.mark.parametrize('message', sample_messages(), ids=lambda m: type(m).__name__)
def test_message_round_trip(ros_node, message):
    received = []
    msg_type = type(message)
    ros_node.create_subscription(msg_type, 'round_trip', received.append, 10)
    publisher = ros_node.create_publisher(msg_type, 'round_trip', 10)
    assert spin_until(ros_node, lambda: publisher.get_subscription_count() > 0)
    publisher.publish(message)
    assert spin_until(ros_node, lambda: bool(received))
    assert_same(message, received[0])


def _requests():
    """One filled request per service, and a handler that echoes it into the response."""
    example = sample_messages()[2]

    def set_behaviour(req, res):
        res.success, res.message, res.previous = True, req.behaviour + '/' + req.mode, 'idle'
        return res

    def add_example(req, res):
        res.success = req.example.arm == 'human' and len(req.example.eye.data) == 192
        res.message, res.n_train, res.n_test = req.set, 89, 9
        return res

    def clear(req, res):
        res.success, res.message, res.n_train, res.n_test = True, req.set, 0, 0
        return res

    def train(req, res):
        res.success, res.message = True, req.model_kind
        res.epochs = int(dict(zip(req.option_names, req.option_values, strict=True))['epochs'])
        res.duration, res.joints = 1.5, ['shoulder', 'elbow']
        res.rmse, res.rmse_si = [0.01, 0.02], [0.0314, 0.0628]
        return res

    def evaluate(req, res):
        res.success, res.message, res.n_examples = True, req.set, 9
        res.joints, res.rmse, res.max_error, res.rmse_si = ['shoulder'], [0.1], [0.2], [0.3]
        return res

    def save(req, res):
        res.success, res.message, res.path, res.age = True, 'saved', req.path, 4
        return res

    def load(req, res):
        res.success, res.message, res.path, res.age, res.n_train, res.n_test = (
            True, 'loaded', req.path, 4, 88, 9)
        return res

    def home(req, res):
        res.success, res.message = True, req.pose
        return res

    return [
        (asrv.SetBehaviour, asrv.SetBehaviour.Request(behaviour='follow', mode='open_loop'),
         set_behaviour, {'success': True, 'message': 'follow/open_loop', 'previous': 'idle'}),
        (asrv.AddExample, asrv.AddExample.Request(example=example, set='train'), add_example,
         {'success': True, 'message': 'train', 'n_train': 89, 'n_test': 9}),
        (asrv.ClearExamples, asrv.ClearExamples.Request(set='all'), clear,
         {'success': True, 'message': 'all', 'n_train': 0}),
        (asrv.TrainModel, asrv.TrainModel.Request(model_kind='classic', option_names=['epochs'],
                                                  option_values=[80.0]), train,
         {'epochs': 80, 'message': 'classic', 'joints': ['shoulder', 'elbow']}),
        (asrv.Evaluate, asrv.Evaluate.Request(set='test'), evaluate,
         {'n_examples': 9, 'message': 'test'}),
        (asrv.SaveMemory, asrv.SaveMemory.Request(path='/tmp/memory'), save,
         {'path': '/tmp/memory', 'age': 4}),
        (asrv.LoadMemory, asrv.LoadMemory.Request(path='/tmp/memory'), load,
         {'path': '/tmp/memory', 'n_train': 88}),
        (asrv.MoveHome, asrv.MoveHome.Request(pose='park'), home, {'message': 'park'}),
    ]


@pytest.mark.parametrize('srv_type,request_msg,handler,expected', _requests(),
                         ids=lambda v: v.__name__ if isinstance(v, type) else '')
def test_service_round_trip(ros_node, srv_type, request_msg, handler, expected):
    ros_node.create_service(srv_type, 'round_trip_srv', handler)
    client = ros_node.create_client(srv_type, 'round_trip_srv')
    assert spin_until(ros_node, client.service_is_ready)
    future = client.call_async(request_msg)
    assert spin_until(ros_node, future.done)
    response = future.result()
    for field, value in expected.items():
        got = getattr(response, field)
        assert (list(got) if isinstance(value, list) else got) == value, field


def test_interface_comments_give_units_and_ranges():
    """The .msg/.srv files document units and ranges (read back from the install space)."""
    from pathlib import Path

    from ament_index_python.packages import get_package_share_directory
    share = Path(get_package_share_directory('apprentice_msgs'))
    text = (share / 'msg' / 'ArmCommand.msg').read_text()
    assert '0..180 degrees' in text and '[0, 1]' in (share / 'msg' / 'EyeImage.msg').read_text()
    assert 'radians' in (share / 'srv' / 'TrainModel.srv').read_text()


def test_rclpy_uses_a_real_middleware():
    assert rclpy.get_rmw_implementation_identifier().startswith('rmw_')
