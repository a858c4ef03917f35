"""camera: one camera of the scene (or a real one), publishing grey images.

One executable, one instance per camera (the parameter ``camera`` names it). The simulated
backend loads the scene, follows ``/apprentice/joint_states`` and ``/master/joint_states``,
and renders its camera offscreen; the ``opencv`` backend reads a webcam or a video file.
Publishes ``image_raw`` (sensor_msgs/Image, mono8) and ``camera_info`` with sensor-data QoS.
Run it in a namespace named after the camera (the bringup does: ``/human_overhead/image_raw``).

The frame timer does not render: it triggers a guard condition whose callback renders. rclpy's
executor runs a node's ready timers before its ready subscriptions, and ready guard conditions
after both, so a frame is rendered after the joint states that arrived by its time have been
taken in. Rendering in the timer's callback showed, after a stall of the process, the scene as
it was before the stall (the joint states waiting behind the timer came in only after it).
A simulated scene in which no joint moved by more than
:attr:`~eye_arm_nodes.cores.camera_backends.SimCamera.STILL` since the last render is not
rendered again: its frame is published again, with the new stamp (most of a teaching
session's frames show arms at rest).
"""
from __future__ import annotations

import math

from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, Image, JointState

from eye_arm_nodes.cores.camera_backends import BACKENDS, CameraConfig, make_camera
from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.nodes.conversions import grey_to_image, joint_state_positions
from eye_arm_nodes.nodes.params import declare
from eye_arm_nodes.nodes.spin import run_node

APPEARANCES = ('skin', 'grey', 'black', 'arm2')


class Camera(Node):
    """A camera node (simulated or OpenCV)."""

    def __init__(self, **kwargs) -> None:
        super().__init__('camera', **kwargs)
        scenario = get_scenario(declare(self, 'scenario', '2d', 'Scenario of the scene.',
                                        choices=SCENARIO_NAMES, read_only=True))
        backend = declare(self, 'backend', 'sim', 'Image source.', choices=BACKENDS,
                          read_only=True)
        config = CameraConfig(
            name=declare(self, 'camera', scenario.master_camera,
                         'Camera of the scene to render (sim) or a label (opencv).',
                         read_only=True),
            width=declare(self, 'width', 256, 'Image width (pixels).', (16, 4096),
                          read_only=True),
            height=declare(self, 'height', 192, 'Image height (pixels).', (16, 4096),
                           read_only=True),
            scene=scenario.scene,
            appearance=declare(self, 'appearance', 'skin', 'Appearance of the person\'s arm.',
                               choices=APPEARANCES, read_only=True),
            distractors=declare(self, 'distractors', 'none',
                                'Distractor objects in the workspace.',
                                choices=('none', 'outside', 'inside'), read_only=True),
            lighting=declare(self, 'lighting', 'normal', 'Lighting of the scene.',
                             choices=('normal', 'dim', 'bright'), read_only=True),
            noisy_background=declare(self, 'noisy_background', False,
                                     'Textured, noisy background.', read_only=True),
            antialias=declare(self, 'antialias', False,
                              'Multisample antialiasing of the rendered image (sim; about '
                              'twice the render time on a CPU renderer).', read_only=True),
            device=declare(self, 'device', '0', 'OpenCV device index or video file path.',
                           read_only=True),
            loop=declare(self, 'loop', True, 'Loop a video file.', read_only=True),
        )
        rate = declare(self, 'rate', 20.0, 'Frame rate (Hz).', (0.5, 120.0), read_only=True)
        self.frame_id = declare(self, 'frame_id', config.name + '_optical_frame',
                                'frame_id of the images.', read_only=True)
        self.config = config
        self.camera = make_camera(backend, config)
        self.frames = 0
        self._arm_names = {}
        # sim: the image shows the watched arm as its newest joint state said; that state's
        # stamp is the image's (the time of the scene it shows), as a real camera's is
        self._watched = {scenario.master_camera: scenario.master_arm,
                         scenario.master_second_camera: scenario.master_arm,
                         scenario.own_camera: 'apprentice'}.get(config.name)
        self._scene_stamp = None
        if backend == 'sim':
            world = self.camera.world
            self._arm_names = {arm: world.joint_names(arm) for arm in world.arms}
            master = scenario.master_arm
            # depth 1: the scene is the newest state; a backlog would render the past
            self.create_subscription(JointState, '/apprentice/joint_states',
                                     lambda m: self.on_joints('apprentice', m), 1)
            self.create_subscription(JointState, '/master/joint_states',
                                     lambda m: self.on_joints(master, m), 1)
        self.image_pub = self.create_publisher(Image, 'image_raw', qos_profile_sensor_data)
        self.info_pub = self.create_publisher(CameraInfo, 'camera_info',
                                              qos_profile_sensor_data)
        self.info = self._camera_info()
        self._render = self.create_guard_condition(self.on_frame)
        self.create_timer(1.0 / rate, self._render.trigger)
        self.get_logger().info(f'camera {config.name} up ({backend}, {config.width}x'
                               f'{config.height} at {rate:g} Hz)')

    def _camera_info(self) -> CameraInfo:
        info = CameraInfo()
        info.header.frame_id = self.frame_id
        info.width, info.height = self.config.width, self.config.height
        fovy = 45.0
        if hasattr(self.camera, 'world'):
            world = self.camera.world
            fovy = float(world.model.cam_fovy[world.model.camera(self.config.name).id])
        f = 0.5 * self.config.height / math.tan(math.radians(fovy) / 2.0)
        cx, cy = (self.config.width - 1) / 2.0, (self.config.height - 1) / 2.0
        info.distortion_model = 'plumb_bob'
        info.d = [0.0] * 5
        info.k = [f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0]
        info.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        info.p = [f, 0.0, cx, 0.0, 0.0, f, cy, 0.0, 0.0, 0.0, 1.0, 0.0]
        return info

    def on_joints(self, arm: str, msg: JointState) -> None:
        """Pose an arm of the rendered scene as its joint states say."""
        try:
            q = joint_state_positions(msg, self._arm_names[arm])
            self.camera.set_arm(arm, q)
            if arm == self._watched:
                self._scene_stamp = msg.header.stamp
        except ValueError as exc:
            self.get_logger().warning(f'dropped {arm} joint state: {exc}',
                                      throttle_duration_sec=5.0)

    def on_frame(self) -> None:
        """Render or grab a frame and publish it with its camera_info."""
        # the time of the scene: capture time for a real camera; for the simulated one the
        # stamp of the joint state it shows the watched arm in (never later than now)
        stamp = self.get_clock().now().to_msg()
        if self._scene_stamp is not None and (self._scene_stamp.sec, self._scene_stamp.nanosec) \
                < (stamp.sec, stamp.nanosec):
            stamp = self._scene_stamp
        grey = self.camera.read()
        if grey is None:
            self.get_logger().warning('no frame from the camera source',
                                      throttle_duration_sec=5.0)
            return
        self.image_pub.publish(grey_to_image(Image, grey, stamp, self.frame_id))
        self.info.header.stamp = stamp
        self.info_pub.publish(self.info)
        self.frames += 1

    def destroy_node(self) -> None:
        """Release the camera with the node (saying how many frames had to be rendered)."""
        renders = getattr(self.camera, 'renders', None)
        if renders is not None and self.frames:
            self.get_logger().info(
                f'{self.frames} frames published, {renders} rendered '
                f'({100.0 * renders / self.frames:.0f} %; the others showed a scene at rest)')
        self.camera.close()
        super().destroy_node()


def main(args=None) -> None:
    """Run a camera node."""
    run_node(Camera, args)
