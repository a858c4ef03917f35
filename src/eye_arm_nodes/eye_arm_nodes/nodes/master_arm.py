"""master_arm: the arm the apprentice learns from and imitates, simulated in MuJoCo.

2D: a person's arm. 3D: a second RTX. Modes (service ``set_mode``, apprentice_msgs/SetBehaviour
with ``behaviour`` = the mode and ``mode`` = a demonstration name):

* ``imitate`` - "the human imitates the robot": when the apprentice has come to rest in a new
  posture, the master takes the most similar posture of its own (with an imitation error),
  then publishes ``imitation_done`` (apprentice_msgs/ImitationDone, naming the posture it
  copied; the person says "ready"). The rules are :class:`rtx_sim.ImitationProtocol`'s; the
  node feeds it the apprentice's and the master's joint states and applies what it returns;
* ``demonstrate`` - plays a task trajectory (``wave``, ``reach``, ``circle``), or one
  received on ``trajectory`` (trajectory_msgs/JointTrajectory, SI units); the playback is
  :class:`~eye_arm_nodes.cores.demonstration.Demonstration`'s. Each begins with a lead-in
  (``demonstration.LEAD_IN`` s): the arm moves from where it is to the task's first sample
  and holds it, so that it never jumps there;
* ``teleop`` - follows ``command`` (apprentice_msgs/ArmCommand, normalised);
* ``hold`` - stays where it is.

Publishes ``joint_states`` (rad, m) and ``status`` (std_msgs/String, JSON). Run it in the
``/master`` namespace.
"""
from __future__ import annotations

import json

from apprentice_msgs.msg import ArmCommand, ImitationDone
from apprentice_msgs.srv import SetBehaviour
from builtin_interfaces.msg import Time as TimeMsg
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from eye_arm_nodes.cores.demonstration import (
    LEAD_IN,
    Demonstration,
    named_demonstration,
    received_demonstration,
    with_lead_in,
)
from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.cores.sim_clock import ClockStepper, node_seconds
from eye_arm_nodes.nodes.conversions import (
    command_to_array,
    joint_state,
    joint_state_positions,
    seconds_to_stamp,
    stamp_to_seconds,
)
from eye_arm_nodes.nodes.params import declare
from eye_arm_nodes.nodes.spin import run_node
from rtx_sim import ImitationConfig, ImitationProtocol, SceneOptions, World

#: The master's modes (SetBehaviour's MASTER_ constants).
MODES = (SetBehaviour.Request.MASTER_IMITATE, SetBehaviour.Request.MASTER_DEMONSTRATE,
         SetBehaviour.Request.MASTER_TELEOP, SetBehaviour.Request.MASTER_HOLD)


class MasterArm(Node):
    """The master arm node (simulated person or second RTX)."""

    def __init__(self, **kwargs) -> None:
        super().__init__('master_arm', **kwargs)
        self.scenario = get_scenario(declare(
            self, 'scenario', '2d', 'Scenario: 2d (a person\'s arm) or 3d (a second RTX).',
            choices=SCENARIO_NAMES, read_only=True))
        appearance = declare(self, 'appearance', 'skin',
                             'Appearance of the person\'s arm (2d): skin, grey, black, arm2.',
                             read_only=True)
        rate = declare(self, 'rate', 100.0, 'Physics and joint_states rate (Hz).', (1.0, 500.0),
                       read_only=True)
        self.mode = declare(self, 'mode', 'imitate', 'Initial mode (then set_mode).',
                            choices=MODES, read_only=True)
        error_std = declare(self, 'imitation_error_std', 4.0,
                            'Standard deviation of the imitation error per joint (deg).',
                            (0.0, 45.0), read_only=True)
        seed = declare(self, 'seed', 0, 'Seed of the imitation errors.', (0, 2**31 - 1),
                       read_only=True)
        settle_speed = declare(self, 'settle_speed', 0.02,
                               'Joint speed under which an arm counts as at rest (rad/s).',
                               (1e-4, 1.0), read_only=True)
        settle_time = declare(self, 'settle_time', 0.15,
                              'How long an arm stays at rest before it counts as still (s).',
                              (0.0, 5.0), read_only=True)
        settle_tolerance = declare(
            self, 'settle_tolerance', 0.01,
            'How close (rad or m) the master must be to its imitated posture to be ready.',
            (1e-4, 0.5), read_only=True)
        reaction_time = declare(self, 'reaction_time', 0.1,
                                'Delay before the person starts to imitate (s).', (0.0, 5.0),
                                read_only=True)
        track_while_moving = declare(
            self, 'track_while_moving', True,
            'Imitate: follow the robot while it moves (consecutive poses change little, so a '
            'person can track them, sec. 6.1.4), misjudging it by one draw of the imitation '
            'error held for the move, and settle in its final posture with that error.',
            read_only=True)
        self.demo_rate = declare(self, 'demo_rate', 50.0,
                                 'Sampling rate of demonstration trajectories (Hz).',
                                 (1.0, 500.0), read_only=True)
        self.world = World(self.scenario.scene, SceneOptions(appearance=appearance)
                           if self.scenario.master_kind == 'human' else None)
        self.arm = self.scenario.master_arm
        self.joint_names = self.world.joint_names(self.arm)
        self.apprentice_names = self.world.joint_names('apprentice')
        self.stepper = ClockStepper(self.world, now=node_seconds(self))
        # the person (or second RTX) who imitates the apprentice: its rules, errors and state
        self.protocol = ImitationProtocol(
            ImitationConfig(master_kind=self.scenario.master_kind, settle_speed=settle_speed,
                            settle_time=settle_time, settle_tolerance=settle_tolerance,
                            reaction_time=reaction_time, track_while_moving=track_while_moving,
                            error_std_deg=error_std, seed=seed),
            self.apprentice_names, self.joint_names, self.world.joint_limits(self.arm))
        self._demo: Demonstration | None = None

        self.state_pub = self.create_publisher(JointState, 'joint_states', 10)
        self.done_pub = self.create_publisher(ImitationDone, 'imitation_done', 10)
        self.status_pub = self.create_publisher(String, 'status', 10)
        # every joint state, at its stamp: a move that takes a few of them is seen even when
        # this process is slow to take them (on the simulated clock, running faster than
        # real time, a short move lasts a few milliseconds of wall time)
        self.create_subscription(JointState, '/apprentice/joint_states', self.on_apprentice,
                                 100)
        self.create_subscription(ArmCommand, 'command', self.on_command, 10)
        self.create_subscription(JointTrajectory, 'trajectory', self.on_trajectory, 10)
        self.create_service(SetBehaviour, 'set_mode', self.on_set_mode)
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(0.5, self.on_status)
        self.get_logger().info(f'master arm up: {self.arm} ({self.scenario.master_kind}), '
                               f'mode {self.mode}')

    # ------------------------------------------------------------------ inputs
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_apprentice(self, msg: JointState) -> None:
        """Show the imitation protocol the apprentice's posture (whether it rests, where)."""
        try:
            q = joint_state_positions(msg, self.apprentice_names)
            speed = np.abs(np.asarray(msg.velocity, dtype=float)).max() if msg.velocity else 0.0
            # the time the posture was the robot's (its stamp), not the time it is taken in
            t = stamp_to_seconds(msg.header.stamp)
            self.protocol.observe_apprentice(t if t > 0.0 else self._now(), q, speed)
        except ValueError as exc:
            self.get_logger().warning(f'dropped apprentice joint state: {exc}',
                                      throttle_duration_sec=5.0)

    def on_command(self, msg: ArmCommand) -> None:
        """Teleoperation: move to a normalised command."""
        if self.mode != 'teleop':
            return
        try:
            self.world.set_command(self.arm, command_to_array(
                msg, use_z=self.scenario.n_commands == 3))
        except ValueError as exc:
            self.get_logger().warning(f'refused teleop command: {exc}')

    def on_trajectory(self, msg: JointTrajectory) -> None:
        """Demonstrate a received joint trajectory (SI positions of this arm's joints)."""
        try:
            demo = received_demonstration(
                msg.joint_names, [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                                  for p in msg.points],
                [list(p.positions) for p in msg.points], self.joint_names,
                self.world.joint_limits(self.arm), self.world.joint_positions(self.arm),
                self.world.time)
        except ValueError as exc:
            self.get_logger().warning(f'refused trajectory: {exc}')
            return
        self._demo = with_lead_in(demo, self.world.joint_positions(self.arm), self.demo_rate)
        self.mode = 'demonstrate'

    def on_set_mode(self, request: SetBehaviour.Request, response: SetBehaviour.Response):
        """Switch mode; ``demonstrate`` takes the demonstration's name in ``mode``."""
        mode = request.behaviour
        response.previous = self.mode
        if mode not in MODES:
            response.success = False
            response.message = f'unknown mode {mode!r}; accepted: ' + ', '.join(MODES)
            return response
        if mode == 'demonstrate':
            name = request.mode or 'wave'
            try:
                self._demo = with_lead_in(
                    named_demonstration(name, self.scenario.name, self.demo_rate,
                                        self.world.time),
                    self.world.command(self.arm, self.scenario.n_commands), self.demo_rate)
            except (ValueError, TypeError) as exc:
                response.success, response.message = False, str(exc)
                return response
            response.message = (f'demonstrating {name} ({self._demo.duration - LEAD_IN:.1f} s '
                                f'after a {LEAD_IN:g} s lead-in)')
        else:
            self._demo = None
            response.message = f'mode {mode}'
        if mode == 'hold':
            self.world.set_targets(self.arm, self.world.joint_positions(self.arm))
        self.mode = mode
        response.success = True
        self.get_logger().info(response.message)
        return response

    # ------------------------------------------------------------------ behaviour
    def on_tick(self) -> None:
        """Advance the master's behaviour and physics; publish its joint states."""
        now = self._now()
        if self.mode == 'imitate':
            self._imitate(now)
        elif self.mode == 'demonstrate' and self._demo is not None:
            demo, t = self._demo, self.world.time
            if demo.joint_space:
                self.world.set_targets(self.arm, demo.target(t))
            else:
                self.world.set_command(self.arm, demo.target(t))
            if demo.done(t):
                self.get_logger().info(f'demonstration {demo.name} done')
                self._demo = None
                self.mode = 'hold'
        self.stepper()
        self.state_pub.publish(joint_state(
            JointState, self.joint_names, self.world.joint_positions(self.arm),
            self.world.joint_velocities(self.arm), self.get_clock().now().to_msg()))

    def _imitate(self, now: float) -> None:
        """One tick of "the human imitates the robot": apply the protocol's targets, say ready."""
        result = self.protocol.step(now, self.world.joint_positions(self.arm),
                                    self.world.joint_velocities(self.arm),
                                    self.world.targets(self.arm))
        if result.targets is not None:
            self.world.set_targets(self.arm, result.targets)
        if result.ready is not None:
            done = ImitationDone(count=result.ready.count, copied=result.ready.copied.tolist())
            done.header.stamp = self.get_clock().now().to_msg()
            done.still_since = seconds_to_stamp(TimeMsg, result.ready.still_since)
            self.done_pub.publish(done)

    def on_status(self) -> None:
        """Publish mode, demonstration progress and the imitation count as JSON."""
        demo = self._demo.status(self.world.time) if self._demo is not None else None
        self.status_pub.publish(String(data=json.dumps({
            'mode': self.mode, 'demo': demo, 'imitations': self.protocol.count,
            'sim_time': self.world.time})))

    def destroy_node(self) -> None:
        """Free the MuJoCo world with the node."""
        self.world.close()
        super().destroy_node()


def main(args=None) -> None:
    """Run the master_arm node."""
    run_node(MasterArm, args)
