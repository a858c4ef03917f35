"""arm_state_publisher: each arm's robot description, and the arms drawn from the joint states.

What it publishes, per arm of the scene (2d: ``apprentice``, ``human``; 3d: ``apprentice``,
``master``):

* ``/<arm>/robot_description`` (std_msgs/String, transient local, reliable, depth 1): the
  arm's URDF, generated at start-up from the compiled MuJoCo scene by
  :func:`rtx_sim.urdf.arm_urdf`, so the MJCF stays the one source of the dimensions; the
  apprentice's also on ``/robot_description``, where RViz and robot_state_publisher look;
* ``/<arm>/arm_markers`` (visualization_msgs/MarkerArray): one marker per visual of the URDF
  (a box, cylinder or sphere; a capsule is a cylinder and two spheres), namespace the arm,
  in the frame ``frame_id`` (``world``), posed by forward kinematics of the newest joint
  state, at most ``rate`` times a second and only after a new joint state;
* ``/tf`` (tf2_msgs/TFMessage), only where ``tf2_msgs`` can be imported (a system ROS 2) and
  ``publish_tf`` is true: a TransformStamped from the parent link to each link of each arm,
  from the same kinematics.

It reads ``/apprentice/joint_states`` for the apprentice and ``/master/joint_states`` for the
master arm of the scenario (the person, ``human_*`` joints, in 2d; the second RTX in 3d). A
joint state that names a joint the arm does not have, lacks one of its joints, has a
position count unlike its name count, or holds NaN or inf is dropped with a warning (at most
one each 5 s); it never stops the node.

What was chosen for wheel mode, and why: the ROS 2 wheels have no ``tf2_msgs``, so no /tf
can be published and the distro's robot_state_publisher is not there either. A MarkerArray
of the arm's shapes, all in one fixed frame, is drawn by RViz (Marker display, fixed frame
``world``) and by Foxglove's 3D panel (through a foxglove_bridge, or from a recorded bag)
without any transform tree, on this machine or on another one on the same DDS domain; the
shapes are the URDF's own, posed by the URDF's own kinematics, so the markers show what a
RobotModel display of ``/robot_description`` would show with TF. With a system ROS 2 the
same node also publishes /tf, or the distro's robot_state_publisher (``robot_description``
from this node's topic, joint states remapped) does it instead, with ``publish_tf`` false.
``visualization_msgs`` is a wheel of its own (``ros-jazzy-visualization-msgs``); without
it the node publishes the descriptions only and says so at start-up.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import TransformStamped
import numpy as np
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.nodes.params import declare
from eye_arm_nodes.nodes.spin import run_node
from rtx_sim.scene import APPEARANCES, SceneOptions
from rtx_sim.urdf import ArmDescription, describe_arm, matrix_to_quaternion, scene_arms, to_urdf

try:
    from visualization_msgs.msg import Marker, MarkerArray
except ImportError:   # the wheel ros-jazzy-visualization-msgs is not installed
    Marker = MarkerArray = None
try:
    from tf2_msgs.msg import TFMessage
except ImportError:   # wheel mode: the ROS 2 wheels have no tf2_msgs
    TFMessage = None

#: QoS of the descriptions: a late subscriber still gets the one message (latched).
DESCRIPTION_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
_MARKER_TYPES = {'box': 1, 'sphere': 2, 'cylinder': 3}   # visualization_msgs/Marker types


def parse_joint_state(msg, names: tuple[str, ...]) -> dict[str, float]:
    """Return ``{name: position}`` of a JointState that names exactly an arm's joints.

    Parameters
    ----------
    msg : sensor_msgs.msg.JointState
    names : tuple of str
        The arm's joints.

    Raises
    ------
    ValueError
        Saying what was wrong (name and position counts, duplicate, unknown or missing
        names, non-finite values) and which names are accepted.
    """
    if len(msg.position) != len(msg.name):
        raise ValueError(f'{len(msg.name)} names but {len(msg.position)} positions; '
                         'they must match')
    if len(set(msg.name)) != len(msg.name):
        raise ValueError(f'duplicate joint names in {list(msg.name)}')
    unknown = [n for n in msg.name if n not in names]
    missing = [n for n in names if n not in msg.name]
    if unknown or missing:
        raise ValueError(f'unknown joints {unknown}, missing {missing}; accepted: '
                         f'{list(names)}')
    positions = {n: float(p) for n, p in zip(msg.name, msg.position, strict=True)}
    bad = [n for n, p in positions.items() if not math.isfinite(p)]
    if bad:
        raise ValueError(f'positions of {bad} are not finite: '
                         f'{[positions[n] for n in bad]}')
    return positions


def _pose(msg_pose, t: np.ndarray) -> None:
    msg_pose.position.x, msg_pose.position.y, msg_pose.position.z = (float(v) for v in t[:3, 3])
    o = msg_pose.orientation
    o.x, o.y, o.z, o.w = matrix_to_quaternion(t[:3, :3])


def arm_markers(description: ArmDescription, positions: dict[str, float], frame_id: str,
                stamp) -> list:
    """Return one visualization_msgs/Marker per visual of the arm, posed in ``frame_id``.

    Parameters
    ----------
    description : ArmDescription
    positions : dict of str to float
        The arm's joint positions (rad, m).
    frame_id : str
        The frame of the arm's ``world`` link.
    stamp : builtin_interfaces.msg.Time

    Returns
    -------
    list of visualization_msgs.msg.Marker
        Namespace the arm, ids 0, 1, ... in the order of ``description.visuals``.
    """
    markers = []
    for i, (shape, t) in enumerate(zip(description.visuals,
                                       description.shape_poses(positions), strict=True)):
        m = Marker()
        m.header.frame_id = frame_id
        m.header.stamp = stamp
        m.ns = description.name
        m.id = i
        m.type = _MARKER_TYPES[shape.kind]
        m.action = Marker.ADD
        _pose(m.pose, t)
        if shape.kind == 'box':
            m.scale.x, m.scale.y, m.scale.z = shape.size
        elif shape.kind == 'cylinder':
            m.scale.x = m.scale.y = 2.0 * shape.size[0]
            m.scale.z = shape.size[1]
        else:
            m.scale.x = m.scale.y = m.scale.z = 2.0 * shape.size[0]
        m.color.r, m.color.g, m.color.b, m.color.a = shape.rgba
        m.text = shape.name
        markers.append(m)
    return markers


def link_transforms(description: ArmDescription, positions: dict[str, float], frame_id: str,
                    stamp) -> list[TransformStamped]:
    """Return a TransformStamped from the parent link to each link (``world`` = ``frame_id``).

    Parameters
    ----------
    description : ArmDescription
    positions : dict of str to float
        The arm's joint positions (rad, m).
    frame_id : str
        The name of the URDF's ``world`` link in /tf.
    stamp : builtin_interfaces.msg.Time

    Returns
    -------
    list of geometry_msgs.msg.TransformStamped
    """
    poses = description.link_poses(positions)
    out = []
    for joint in description.joints:
        rel = np.linalg.solve(poses[joint.parent], poses[joint.child])
        msg = TransformStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = frame_id if joint.parent == 'world' else joint.parent
        msg.child_frame_id = joint.child
        tr = msg.transform.translation
        tr.x, tr.y, tr.z = (float(v) for v in rel[:3, 3])
        r = msg.transform.rotation
        r.x, r.y, r.z, r.w = matrix_to_quaternion(rel[:3, :3])
        out.append(msg)
    return out


class ArmStatePublisher(Node):
    """Publishes each arm's URDF (latched) and its markers (and /tf) from the joint states."""

    def __init__(self, **kwargs) -> None:
        super().__init__('arm_state_publisher', **kwargs)
        self.scenario = get_scenario(declare(
            self, 'scene', '2d', 'Scenario whose scene the arms are read from: 2d (apprentice '
            'RTX and the person\'s arm) or 3d (apprentice and master RTX).',
            choices=SCENARIO_NAMES, read_only=True))
        known = scene_arms(self.scenario.scene)
        arms = declare(self, 'arms', list(known),
                       'The arms to describe and draw; default every arm of the scene (2d: '
                       'apprentice, human; 3d: apprentice, master).', read_only=True)
        bad = [a for a in arms if a not in known]
        if bad or not arms or len(set(arms)) != len(arms):
            raise ValueError(f'parameter arms={list(arms)!r} is not accepted; distinct arms '
                             f'of the {self.scenario.name} scene: {", ".join(known)}')
        rate = declare(self, 'rate', 10.0, 'Largest rate of the markers and /tf (Hz); they '
                       'go out only after a new joint state.', (0.1, 100.0), read_only=True)
        self.frame_id = declare(self, 'frame_id', 'world', 'Frame of the markers and the '
                                'root of /tf (the URDF link world).', read_only=True)
        if not self.frame_id:
            raise ValueError('parameter frame_id must not be empty')
        appearance = declare(self, 'appearance', 'skin', 'Appearance of the person\'s arm '
                             '(2d): its colours and, for arm2, its lengths.',
                             choices=APPEARANCES, read_only=True)
        options = SceneOptions(appearance=appearance)
        self.descriptions: dict[str, ArmDescription] = {}
        self.dropped = dict.fromkeys(arms, 0)
        self.received = dict.fromkeys(arms, 0)
        self.marker_count = dict.fromkeys(arms, 0)
        self._newest: dict[str, tuple[dict[str, float], object] | None] = dict.fromkeys(arms)
        self._description_pubs = []
        self._marker_pubs = {}
        for arm in arms:
            description = describe_arm(self.scenario.scene, arm, options)
            self.descriptions[arm] = description
            urdf = String(data=to_urdf(description))
            topics = [f'/{arm}/robot_description']
            if arm == 'apprentice':
                topics.append('/robot_description')
            for topic in topics:
                pub = self.create_publisher(String, topic, DESCRIPTION_QOS)
                pub.publish(urdf)
                self._description_pubs.append(pub)
            if MarkerArray is not None:
                self._marker_pubs[arm] = self.create_publisher(
                    MarkerArray, f'/{arm}/arm_markers', 10)
            source = 'apprentice' if arm == 'apprentice' else 'master'
            self.create_subscription(JointState, f'/{source}/joint_states',
                                     lambda msg, arm=arm: self.on_joint_state(arm, msg), 10)
        publish_tf = declare(self, 'publish_tf', True, 'Publish /tf of every link where '
                             'tf2_msgs exists (false when robot_state_publisher does it).',
                             read_only=True)
        self._tf_pub = (self.create_publisher(TFMessage, '/tf', 100)
                        if TFMessage is not None and publish_tf else None)
        self.create_timer(1.0 / rate, self.on_tick)
        if MarkerArray is None:
            self.get_logger().warning(
                'visualization_msgs cannot be imported (install the wheel '
                'ros-jazzy-visualization-msgs): publishing the descriptions only, no markers')
        self.get_logger().info(
            f'arm state publisher up: {", ".join(arms)} ({self.scenario.name}); markers '
            f'{"on" if MarkerArray else "off"}, /tf '
            f'{"on" if self._tf_pub else "off" if TFMessage else "off (no tf2_msgs)"}')

    def on_joint_state(self, arm: str, msg: JointState) -> None:
        """Keep the newest valid joint state of an arm; drop a malformed one with a warning."""
        try:
            positions = parse_joint_state(msg, self.descriptions[arm].joint_names)
        except ValueError as exc:
            self.dropped[arm] += 1
            self.get_logger().warning(f'dropped a joint state of {arm}: {exc}',
                                      throttle_duration_sec=5.0)
            return
        self.received[arm] += 1
        stamp = msg.header.stamp
        if stamp.sec == 0 and stamp.nanosec == 0:
            stamp = self.get_clock().now().to_msg()
        self._newest[arm] = (positions, stamp)

    def on_tick(self) -> None:
        """Publish the markers (and /tf) of each arm that has a new joint state."""
        transforms = []
        for arm, newest in self._newest.items():
            if newest is None:
                continue
            self._newest[arm] = None
            positions, stamp = newest
            description = self.descriptions[arm]
            pub = self._marker_pubs.get(arm)
            if pub is not None:
                pub.publish(MarkerArray(markers=arm_markers(description, positions,
                                                            self.frame_id, stamp)))
                self.marker_count[arm] += 1
            if self._tf_pub is not None:
                transforms.extend(link_transforms(description, positions, self.frame_id,
                                                  stamp))
        if transforms:
            self._tf_pub.publish(TFMessage(transforms=transforms))


def main(args=None) -> None:
    """Run the arm_state_publisher node."""
    run_node(ArmStatePublisher, args)
