"""rtx_driver: the apprentice UMI RTX, simulated in MuJoCo, behind a safety gate.

Subscribes ``command`` (apprentice_msgs/ArmCommand, normalised), refuses commands that are
not finite, have the wrong size, or leave the safe envelope (as the original TINMAN did),
holds the arm when commands stop for longer than the watchdog timeout, steps the physics in
real time and publishes ``joint_states`` (sensor_msgs/JointState, rad and m). Joint limits
and speed limits are enforced by the simulated drives. Run it in the ``/apprentice``
namespace (the bringup does).
"""
from __future__ import annotations

import json
import os

from apprentice_msgs.msg import ArmCommand
from apprentice_msgs.srv import MoveHome
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from eye_arm_nodes.cores.safety import CommandGate, MotionShaper, Watchdog
from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.cores.sim_clock import ClockStepper, node_seconds
from eye_arm_nodes.nodes.conversions import command_to_array, joint_state
from eye_arm_nodes.nodes.params import apply_changes, declare
from eye_arm_nodes.nodes.spin import run_node
from rtx_sim import World, commands


class RtxDriver(Node):
    """The apprentice arm driver node."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rtx_driver', **kwargs)
        scenario = get_scenario(declare(
            self, 'scenario', '2d', 'Scenario: 2d (shoulder, elbow) or 3d (with z).',
            choices=SCENARIO_NAMES, read_only=True))
        self.arm = declare(self, 'arm', 'apprentice', 'Arm of the scene this driver owns.',
                           read_only=True)
        rate = declare(self, 'rate', 100.0, 'Control and joint_states rate (Hz).', (1.0, 500.0),
                       read_only=True)
        status_rate = declare(self, 'status_rate', 1.0,
                              'Rate of the driver_status counters (Hz).', (0.1, 100.0),
                              read_only=True)
        timeout = declare(self, 'watchdog_timeout', 0.5,
                          'Hold the arm when no valid command came for this long (s).',
                          (0.05, 60.0))
        default_env = commands.command_range(scenario.name)
        # the safe envelope is fixed for the driver's life: restart it to change the envelope
        low = declare(self, 'envelope_low', [float(v) for v in default_env[:, 0]],
                      'Lowest accepted normalised command (shoulder, elbow[, z]).',
                      read_only=True)
        high = declare(self, 'envelope_high', [float(v) for v in default_env[:, 1]],
                       'Highest accepted normalised command (shoulder, elbow[, z]).',
                       read_only=True)
        self.scenario = scenario
        self.world = World(scenario.scene)
        self.joint_names = self.world.joint_names(self.arm)
        self.gate = CommandGate(np.column_stack([low, high])[:scenario.n_commands])
        self.watchdog = Watchdog(timeout)
        apply_changes(self, {'watchdog_timeout': lambda v: setattr(self.watchdog, 'timeout',
                                                                   float(v))})
        self.shaper = MotionShaper(
            self.world.velocity_limits(self.arm), self.world.joint_limits(self.arm),
            declare(self, 'speed_fraction', 0.9,
                    'Fraction of the joints\' speed limits the reference moves at.',
                    (0.05, 1.0), read_only=True),
            declare(self, 'accel_time', 0.05,
                    'Seconds from rest to full speed of the reference (0 = no limit).',
                    (0.0, 5.0), read_only=True))
        self.shaper.reset(self.world.joint_positions(self.arm))
        self._commanded = [self.joint_names.index(f'{self.arm}_{j}')
                           for j in ('shoulder', 'elbow', 'zed')[:scenario.n_commands]]
        self.stepper = ClockStepper(_ShapedWorld(self.world, self.arm, self.shaper),
                                    now=node_seconds(self))
        self._last_refusal_log: dict[str, float] = {}

        self.state_pub = self.create_publisher(JointState, 'joint_states', 10)
        self.status_pub = self.create_publisher(String, 'driver_status', 10)
        # A deep queue: every command is checked and counted even when a physics step holds
        # the executor for a while; checking is instantaneous and the newest one wins.
        self.create_subscription(ArmCommand, 'command', self.on_command, 200)
        self.create_service(MoveHome, 'move_home', self.on_move_home)
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(1.0 / status_rate, self.on_status)
        self.get_logger().info(
            f'{self.arm} RTX driver up ({scenario.name}, joints {", ".join(self.joint_names)}); '
            f'safe envelope {self.gate.envelope.tolist()}')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_command(self, msg: ArmCommand) -> None:
        """Check a command and, when accepted, make it the arm's target."""
        try:
            cmd = command_to_array(msg, use_z=self.scenario.n_commands == 3)
        except ValueError as exc:
            self.gate.counters.refused_non_finite += 1
            self._refuse(str(exc), 'malformed')
            return
        ok, reason = self.gate.check(cmd)
        if not ok:
            self._refuse(reason, reason.split(':')[0])
            return
        try:
            self.world.set_command(self.arm, cmd)   # checks the joint ranges
            goal = self.shaper.goal.copy()
            goal[self._commanded] = self.world.targets(self.arm)[self._commanded]
            self.shaper.set_goal(goal)
        except ValueError as exc:  # inside the envelope but outside a joint range
            self.gate.counters.accepted -= 1
            self.gate.counters.refused_envelope += 1
            self._refuse(str(exc), 'joint range')
            return
        self.watchdog.kick(self._now())
        if self.gate.counters.accepted == 1:  # say so at once: a restarted driver has rejoined
            self.get_logger().info('first command accepted: following commands')
            self.on_status()

    def _refuse(self, reason: str, kind: str) -> None:
        # count every refusal, log each kind at most once a second (so a flood of one kind
        # neither fills the log nor hides the other kinds)
        now = self._now()
        if now - self._last_refusal_log.get(kind, -1e9) > 1.0:
            self.get_logger().warning(
                f'refused command ({self.gate.counters.refused} refused so far): {reason}')
            self._last_refusal_log[kind] = now

    def on_tick(self) -> None:
        """Step the physics in real time and publish the joint states."""
        if self.watchdog.check(self._now()):
            self.shaper.hold()
            self.get_logger().info('watchdog: no command for '
                                   f'{self.watchdog.timeout:.2f} s, holding the arm')
        self.stepper()
        self.state_pub.publish(joint_state(
            JointState, self.joint_names, self.world.joint_positions(self.arm),
            self.world.joint_velocities(self.arm), self.get_clock().now().to_msg()))

    def on_status(self) -> None:
        """Publish the gate's counters as JSON."""
        c = self.gate.counters
        self.status_pub.publish(String(data=json.dumps({
            'accepted': c.accepted, 'refused': c.refused,
            'refused_non_finite': c.refused_non_finite, 'refused_shape': c.refused_shape,
            'refused_envelope': c.refused_envelope,
            'watchdog_expirations': self.watchdog.expirations,
            'sim_time': self.world.time, 'pid': os.getpid()})))

    def on_move_home(self, request: MoveHome.Request, response: MoveHome.Response):
        """Move to the home or park keyframe posture (at the drives' speed limits)."""
        pose = request.pose or 'home'
        if pose not in ('home', 'park'):
            response.success = False
            response.message = f'unknown pose {pose!r}; accepted: home, park'
            return response
        self.shaper.set_goal(self.world.keyframe_positions(self.arm, pose))
        self.watchdog.kick(self._now())
        response.success, response.message = True, f'moving to {pose}'
        return response

    def destroy_node(self) -> None:
        """Free the MuJoCo world with the node."""
        self.world.close()
        super().destroy_node()


class _ShapedWorld:
    """The world as the real-time stepper sees it.

    Each control period, the drives get the shaper's next reference, then the physics steps.
    """

    def __init__(self, world: World, arm: str, shaper: MotionShaper) -> None:
        self.world, self.arm, self.shaper = world, arm, shaper
        self.control_period = world.control_period

    def step(self, duration: float) -> None:
        for _ in range(round(duration / self.control_period)):
            self.world.set_targets(self.arm, self.shaper.step(self.control_period))
            self.world.step()


def main(args=None) -> None:
    """Run the rtx_driver node."""
    run_node(RtxDriver, args)
