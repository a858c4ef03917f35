"""System test: ``ros2 run eye_arm_nodes arm_state_publisher`` as a real process over DDS.

The test process publishes the 3D master's and apprentice's joint states; it reads the
latched robot descriptions (subscribing late, after the process published them) and the
markers, and checks the markers against MuJoCo's own kinematics of the scene.
"""
from __future__ import annotations

import os
from pathlib import Path
import shutil
import signal
import subprocess
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]
pytest.importorskip('visualization_msgs.msg',
                    reason='needs the wheel ros-jazzy-visualization-msgs')


def spin_until(node, predicate, timeout=60.0, proc=None, log: Path | None = None):
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        end = time.monotonic() + timeout
        while not predicate():
            if proc is not None and proc.poll() is not None:
                raise AssertionError(f'arm_state_publisher exited ({proc.returncode}):\n'
                                     + (log.read_text()[-3000:] if log else ''))
            if time.monotonic() > end:
                return False
            executor.spin_once(timeout_sec=0.05)
        return True
    finally:
        executor.remove_node(node)


@pytest.fixture
def publisher_process(tmp_path):
    log = tmp_path / 'arm_state_publisher.log'
    env = dict(os.environ, PYTHONUNBUFFERED='1', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with open(log, 'w') as out:
        proc = subprocess.Popen(
            [ROS2, 'run', 'eye_arm_nodes', 'arm_state_publisher', '--ros-args',
             '-p', 'scene:=3d', '-p', 'rate:=20.0'],
            env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        yield proc, log
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


def test_descriptions_and_markers_over_dds(publisher_process, ros_node):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String
    from visualization_msgs.msg import MarkerArray

    from rtx_sim.scene import SceneOptions, build_spec

    proc, log = publisher_process
    # wait until the process runs (its log line), then subscribe: a late subscriber
    deadline = time.monotonic() + 120
    while 'arm state publisher up' not in log.read_text():
        assert proc.poll() is None, log.read_text()[-3000:]
        assert time.monotonic() < deadline, 'the process never came up'
        time.sleep(0.2)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    texts = {}
    for topic in ('/robot_description', '/master/robot_description'):
        ros_node.create_subscription(String, topic,
                                     lambda m, t=topic: texts.__setitem__(t, m.data), latched)
    markers = []
    ros_node.create_subscription(MarkerArray, '/master/arm_markers', markers.append, 10)
    pub = ros_node.create_publisher(JointState, '/master/joint_states', 10)
    assert spin_until(ros_node, lambda: len(texts) == 2, proc=proc, log=log), texts.keys()
    apprentice = ET.fromstring(texts['/robot_description'])
    master = ET.fromstring(texts['/master/robot_description'])
    assert (apprentice.get('name'), master.get('name')) == ('apprentice', 'master')
    assert [j.get('name') for j in master.findall('joint') if j.get('type') != 'fixed'] == [
        'master_zed', 'master_shoulder', 'master_elbow', 'master_yaw', 'master_gripper']

    q = [0.3, -0.8, 1.4, -0.6, 0.07]
    msg = JointState(name=['master_zed', 'master_shoulder', 'master_elbow', 'master_yaw',
                           'master_gripper'], position=q)

    def got_markers():
        pub.publish(msg)
        return bool(markers)

    assert spin_until(ros_node, got_markers, proc=proc, log=log)
    model = build_spec('scene_3d', SceneOptions()).compile()
    data = mujoco.MjData(model)
    for name, value in zip(msg.name, q, strict=True):
        data.qpos[model.joint(name.replace('master_', 'master/')).qposadr[0]] = value
    mujoco.mj_kinematics(model, data)
    by_name = {mk.text: mk for mk in markers[-1].markers}
    for geom in ('upper_arm_visual', 'palm_visual', 'moving_jaw_visual', 'column_visual'):
        p = by_name[geom].pose.position
        np.testing.assert_allclose([p.x, p.y, p.z],
                                   data.geom_xpos[model.geom('master/' + geom).id], atol=1e-9)

    # a malformed joint state: dropped with a warning that says why; the process goes on
    bad = JointState(name=['master_zed', 'master_shoulder'], position=[0.3, float('nan')])
    n = len(markers)

    def warned():
        pub.publish(bad)
        return 'dropped a joint state of master' in log.read_text()

    assert spin_until(ros_node, warned, proc=proc, log=log)
    assert 'missing' in log.read_text()

    def more_markers():
        pub.publish(msg)
        return len(markers) > n

    assert spin_until(ros_node, more_markers, proc=proc, log=log)
    assert proc.poll() is None
