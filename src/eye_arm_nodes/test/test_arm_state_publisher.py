"""arm_state_publisher in-process: latched descriptions, markers where MuJoCo puts the geoms.

The expected geom poses come from MuJoCo (rtx_sim.World.set_joint_positions, data.geom_xpos
and geom_xmat), not from the URDF kinematics the node uses.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

pytest.importorskip('visualization_msgs.msg',
                    reason='needs the wheel ros-jazzy-visualization-msgs')
from visualization_msgs.msg import MarkerArray  # noqa: E402

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _quat_matrix(q):
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_descriptions_are_latched_and_markers_follow_the_joint_states(graph):
    from eye_arm_nodes.nodes.arm_state_publisher import ArmStatePublisher
    from rtx_sim import World

    node = graph.add(ArmStatePublisher)
    # late subscribers, created after the node published: transient local brings the text
    got = {}
    for topic in ('/robot_description', '/apprentice/robot_description',
                  '/human/robot_description'):
        graph.probe.create_subscription(String, topic,
                                        lambda m, t=topic: got.__setitem__(t, m.data), LATCHED)
    assert graph.spin_until(lambda: len(got) == 3)
    assert ET.fromstring(got['/robot_description']).get('name') == 'apprentice'
    assert got['/robot_description'] == got['/apprentice/robot_description']
    human = ET.fromstring(got['/human/robot_description'])
    assert [j.get('name') for j in human.findall('joint') if j.get('type') != 'fixed'] == [
        'human_shoulder', 'human_elbow', 'human_wrist']

    markers = {}
    for arm in ('apprentice', 'human'):
        graph.probe.create_subscription(
            MarkerArray, f'/{arm}/arm_markers',
            lambda m, a=arm: markers.setdefault(a, []).append(m), 10)
    app_pub = graph.probe.create_publisher(JointState, '/apprentice/joint_states', 10)
    master_pub = graph.probe.create_publisher(JointState, '/master/joint_states', 10)
    assert graph.spin_until(lambda: app_pub.get_subscription_count() > 0
                            and master_pub.get_subscription_count() > 0)
    assert graph.spin_until(lambda: len(graph.probe.get_publishers_info_by_topic(
        '/human/arm_markers')) > 0)
    # no joint state yet: no markers
    graph.spin_until(lambda: False, timeout=0.3)
    assert markers == {}

    world = World('scene_2d')
    try:
        q_app = [0.6, 0.7, -1.2, 0.5, 0.04]   # zed, shoulder, elbow, yaw, gripper
        q_human = [1.1, 0.9, -0.3]
        # the joints in another order than World's: the node matches them by name
        app = JointState(name=['apprentice_elbow', 'apprentice_zed', 'apprentice_shoulder',
                               'apprentice_gripper', 'apprentice_yaw'],
                         position=[-1.2, 0.6, 0.7, 0.04, 0.5])
        hum = JointState(name=list(world.joint_names('human')), position=q_human)
        app_pub.publish(app)
        master_pub.publish(hum)
        assert graph.spin_until(lambda: 'apprentice' in markers and 'human' in markers)
        world.set_joint_positions('apprentice', q_app)
        world.set_joint_positions('human', q_human)
        m = world.model
        for arm in ('apprentice', 'human'):
            array = markers[arm][-1]
            primary = {mk.text: mk for mk in array.markers
                       if not mk.text.endswith(('_end_a', '_end_b'))}
            rendered = [g for g in range(m.ngeom) if m.geom(g).name.startswith(arm + '/')
                        and m.geom_group[g] <= 2]
            assert sorted(primary) == sorted(m.geom(g).name.split('/', 1)[1]
                                             for g in rendered)
            assert {mk.ns for mk in array.markers} == {arm}
            assert {mk.header.frame_id for mk in array.markers} == {'world'}
            assert len({mk.id for mk in array.markers}) == len(array.markers)
            for g in rendered:
                mk = primary[m.geom(g).name.split('/', 1)[1]]
                p = mk.pose.position
                np.testing.assert_allclose([p.x, p.y, p.z], world.data.geom_xpos[g],
                                           atol=1e-9)
                np.testing.assert_allclose(_quat_matrix(mk.pose.orientation),
                                           world.data.geom_xmat[g].reshape(3, 3), atol=1e-9)
        # a box's scale is its full size: the column, 0.13 x 0.13 x 1.34 m
        column = next(mk for mk in markers['apprentice'][-1].markers
                      if mk.text == 'column_visual')
        assert (column.type, column.scale.x, column.scale.y, column.scale.z) == (
            1, pytest.approx(0.13), pytest.approx(0.13), pytest.approx(1.34))
    finally:
        world.close()

    # malformed joint states are dropped; the node goes on and takes the next good one
    n_before = len(markers['human'])
    for bad in (JointState(name=['human_shoulder', 'human_elbow', 'human_knee'],
                           position=[0.0, 0.0, 0.0]),
                JointState(name=['human_shoulder', 'human_elbow', 'human_wrist'],
                           position=[0.0, math.nan, 0.0]),
                JointState(name=['human_shoulder', 'human_elbow', 'human_wrist'],
                           position=[0.0, 0.1])):
        master_pub.publish(bad)
    assert graph.spin_until(lambda: node.dropped['human'] == 3)
    graph.spin_until(lambda: False, timeout=0.3)
    assert len(markers['human']) == n_before   # nothing published for the dropped ones
    master_pub.publish(JointState(name=['human_shoulder', 'human_elbow', 'human_wrist'],
                                  position=[0.0, 0.0, 0.0]))
    assert graph.spin_until(lambda: len(markers['human']) > n_before)
    # straight arm along +x: the palm's centre at the shoulder (0, 2, 0.85) + 0.29 + 0.25 +
    # 0.05 m along x
    palm = next(mk for mk in markers['human'][-1].markers if mk.text == 'palm')
    assert [palm.pose.position.x, palm.pose.position.y, palm.pose.position.z] == \
        pytest.approx([0.59, 2.0, 0.85], abs=1e-12)
    assert node.dropped['apprentice'] == 0


def test_bad_parameters_are_refused_with_the_accepted_values(graph):
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.arm_state_publisher import ArmStatePublisher
    with pytest.raises(ValueError, match='distinct arms of the 3d scene: apprentice, master'):
        graph.add(ArmStatePublisher, parameter_overrides=[
            Parameter('scene', value='3d'), Parameter('arms', value=['human'])])
    with pytest.raises(ValueError, match="scene='4d' is not accepted; one of: 2d, 3d"):
        graph.add(ArmStatePublisher, parameter_overrides=[Parameter('scene', value='4d')])


def test_link_transforms_chain_to_the_link_poses():
    from builtin_interfaces.msg import Time

    from eye_arm_nodes.nodes.arm_state_publisher import link_transforms
    from rtx_sim.urdf import describe_arm

    d = describe_arm('3d', 'master')
    q = {'master_zed': 0.4, 'master_shoulder': -0.5, 'master_elbow': 1.0, 'master_yaw': 0.2,
         'master_gripper': 0.01}
    tfs = link_transforms(d, q, 'map', Time())
    assert tfs[0].header.frame_id == 'map' and tfs[0].child_frame_id == 'master_base'
    poses = {'map': np.eye(4)}
    for tf in tfs:
        t = np.eye(4)
        t[:3, :3] = _quat_matrix(tf.transform.rotation)
        tr = tf.transform.translation
        t[:3, 3] = [tr.x, tr.y, tr.z]
        poses[tf.child_frame_id] = poses[tf.header.frame_id] @ t
    expected = d.link_poses(q)
    assert set(poses) - {'map'} == set(expected) - {'world'}
    for link, t in poses.items():
        if link != 'map':
            np.testing.assert_allclose(t, expected[link], atol=1e-12)


def _layout_panels(node, found):
    """Panel ids of a Foxglove layout tree (a panel id, or a split of first and second)."""
    if isinstance(node, str):
        found.append(node)
    else:
        assert set(node) >= {'first', 'second', 'direction'}, node
        assert node['direction'] in ('row', 'column')
        _layout_panels(node['first'], found)
        _layout_panels(node['second'], found)
    return found


def test_foxglove_layout_names_only_graph_topics():
    import json
    from pathlib import Path
    import re

    from eye_arm_nodes.cores.scenarios import SCENARIOS
    from rtx_sim.urdf import describe_arm, scene_arms

    path = Path(__file__).resolve().parents[1] / 'config' / 'foxglove_layout.json'
    layout = json.loads(path.read_text())
    configs = layout['configById']
    # the tree: the root is a Tab panel whose tabs hold split trees; every panel is placed
    placed = _layout_panels(layout['layout'], [])
    for panel in list(placed):
        if panel.startswith('Tab!'):
            for tab in configs[panel]['tabs']:
                placed += _layout_panels(tab['layout'], [])
    assert sorted(placed) == sorted(configs)
    assert all(re.fullmatch(r'[A-Za-z0-9]+![A-Za-z0-9_]+', p) for p in placed)

    allowed = {'/apprentice/joint_states', '/master/joint_states', '/tinman/state',
               '/eye_arm/master_eye_image', '/eye_arm/own_eye_image'}
    cameras, markers = set(), set()
    for s in SCENARIOS.values():
        cameras |= {f'/{c}/image_raw' for c in (s.master_camera, s.own_camera,
                                                s.master_second_camera, s.own_second_camera)
                    if c}
        markers |= {f'/{arm}/arm_markers' for arm in scene_arms(s.scene)}
    allowed |= cameras | markers
    used = set()
    for panel, config in configs.items():
        kind = panel.split('!')[0]
        if kind == 'Image':
            used.add(config['imageMode']['imageTopic'])
        elif kind == '3D':
            assert config['followTf'] == 'world'   # the node's frame_id
            used |= set(config['topics'])
        elif kind == 'RawMessages':
            used.add(config['topicPath'])
        elif kind == 'Plot':
            for p in config['paths']:
                topic, field = p['value'].split('.', 1)
                used.add(topic)
                # the label names the joint the index picks, in the publishers' order
                index = int(re.fullmatch(r'position\[(\d)\]', field).group(1))
                scenario = '3d' if panel.endswith('3d') else '2d'
                arm = 'apprentice' if topic == '/apprentice/joint_states' else \
                    SCENARIOS[scenario].master_arm
                assert describe_arm(scenario, arm).joint_names[index] == p['label']
        else:
            assert kind == 'Tab', panel
    assert used <= allowed, used - allowed
    # and it shows every camera, both eyes, both arms' joint states and every arm
    assert used == allowed
