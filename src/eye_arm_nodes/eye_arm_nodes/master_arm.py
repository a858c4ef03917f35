"""master_arm: the arm the apprentice learns from and imitates, simulated in MuJoCo.

2D: a person's arm. 3D: a second RTX. Modes (service ``set_mode``, apprentice_msgs/SetBehaviour
with ``behaviour`` = the mode and ``mode`` = a demonstration name):

* ``imitate`` - "the human imitates the robot": when the apprentice has come to rest in a new
  posture, the master takes the most similar posture of its own (with an imitation error),
  then publishes ``imitation_done`` (apprentice_msgs/ImitationDone, naming the posture it
  copied; the person says "ready");
* ``demonstrate`` - plays a task trajectory (``wave``, ``reach``, ``circle``), or one
  received on ``trajectory`` (trajectory_msgs/JointTrajectory, SI units);
* ``teleop`` - follows ``command`` (apprentice_msgs/ArmCommand, normalised);
* ``hold`` - stays where it is.

Publishes ``joint_states`` (rad, m) and ``status`` (std_msgs/String, JSON). Run it in the
``/master`` namespace.
"""
from __future__ import annotations

import json

from apprentice_msgs.msg import ArmCommand, ImitationDone
from apprentice_msgs.srv import SetBehaviour
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from eye_arm_nodes.conversions import command_to_array, joint_state, joint_state_positions
from eye_arm_nodes.params import declare
from eye_arm_nodes.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.sim_clock import RealTimeStepper
from eye_arm_nodes.spin import run_node
from rtx_sim import HumanImitator, SceneOptions, World, commands, poses

MODES = ('imitate', 'demonstrate', 'teleop', 'hold')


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
        rate = declare(self, 'rate', 50.0, 'Physics and joint_states rate (Hz).', (1.0, 500.0),
                       read_only=True)
        self.mode = declare(self, 'mode', 'imitate', 'Initial mode.', choices=MODES)
        error_std = declare(self, 'imitation_error_std', 4.0,
                            'Standard deviation of the imitation error per joint (deg).',
                            (0.0, 45.0), read_only=True)
        seed = declare(self, 'seed', 0, 'Seed of the imitation errors.', (0, 2**31 - 1),
                       read_only=True)
        self.settle_speed = declare(self, 'settle_speed', 0.02,
                                    'Joint speed under which an arm counts as at rest (rad/s).',
                                    (1e-4, 1.0))
        self.settle_time = declare(self, 'settle_time', 0.15,
                                   'How long an arm stays at rest before it counts as still '
                                   '(s).', (0.0, 5.0))
        self.settle_tolerance = declare(
            self, 'settle_tolerance', 0.01,
            'How close (rad or m) the master must be to its imitated posture to be ready.',
            (1e-4, 0.5))
        self.reaction_time = declare(self, 'reaction_time', 0.1,
                                     'Delay before the person starts to imitate (s).',
                                     (0.0, 5.0))
        self.track_while_moving = declare(
            self, 'track_while_moving', True,
            'Imitate: follow the robot while it moves (consecutive poses change little, so a '
            'person can track them, sec. 6.1.4), misjudging it by one draw of the imitation '
            'error held for the move, and settle in its final posture with that error.')
        self.demo_rate = declare(self, 'demo_rate', 50.0,
                                 'Sampling rate of demonstration trajectories (Hz).',
                                 (1.0, 500.0), read_only=True)
        self.world = World(self.scenario.scene, SceneOptions(appearance=appearance)
                           if self.scenario.master_kind == 'human' else None)
        self.arm = self.scenario.master_arm
        self.joint_names = self.world.joint_names(self.arm)
        self.apprentice_names = self.world.joint_names('apprentice')
        self.stepper = RealTimeStepper(self.world)
        self._imitated_joints = [self.joint_names.index(f'{self.arm}_{j}') for j in (
            ('shoulder', 'elbow') if self.scenario.master_kind == 'human'
            else ('shoulder', 'elbow', 'zed'))]
        self.imitator = HumanImitator(error_std_deg=error_std, seed=seed)
        self.rng = np.random.default_rng(seed)
        self.imitations = 0
        self._apprentice_q: np.ndarray | None = None
        self._apprentice_still_since: float | None = None
        # the person imitates postures the robot moves to (not the one it starts in), each
        # once: so every teaching pose gets one draw of the error, whatever the timing
        self._apprentice_moved = False
        self._imitated_at: np.ndarray | None = None
        self._copied = np.zeros(0)
        self._imitation_pending_since: float | None = None
        self._held_error: np.ndarray | None = None
        self._master_still_since: float | None = None
        self._master_rest_since: float | None = None
        self._demo: tuple[np.ndarray, np.ndarray, str] | None = None
        self._demo_start = 0.0

        self.state_pub = self.create_publisher(JointState, 'joint_states', 10)
        self.done_pub = self.create_publisher(ImitationDone, 'imitation_done', 10)
        self.status_pub = self.create_publisher(String, 'status', 10)
        self.create_subscription(JointState, '/apprentice/joint_states', self.on_apprentice,
                                 1)   # the newest posture is what the person sees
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
        """Track whether the apprentice has come to rest in a new posture."""
        try:
            q = joint_state_positions(msg, self.apprentice_names)
            speed = np.abs(np.asarray(msg.velocity, dtype=float)).max() if msg.velocity else 0.0
        except ValueError as exc:
            self.get_logger().warning(f'dropped apprentice joint state: {exc}',
                                      throttle_duration_sec=5.0)
            return
        self._apprentice_q = q
        now = self._now()
        if speed > self.settle_speed:
            self._apprentice_still_since = None
            if self._imitated_at is None or \
                    np.abs(q - self._imitated_at).max() > self.settle_tolerance:
                self._apprentice_moved = True   # a new posture to imitate once it rests
        elif self._apprentice_still_since is None:
            self._apprentice_still_since = now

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
            index = [list(msg.joint_names).index(n) for n in self.joint_names
                     if n in msg.joint_names]
            if not index or not msg.points:
                raise ValueError(f'trajectory must name some of {list(self.joint_names)} '
                                 'and hold points')
            times = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                              for p in msg.points])
            q = np.array([[p.positions[i] for i in index] for p in msg.points], dtype=float)
            if not np.all(np.isfinite(q)) or np.any(np.diff(times) <= 0):
                raise ValueError('trajectory positions must be finite and times increasing')
            named = [n for n in self.joint_names if n in msg.joint_names]
            limits = self.world.joint_limits(self.arm)[[self.joint_names.index(n)
                                                        for n in named]]
            outside = (q < limits[:, 0]) | (q > limits[:, 1])
            if np.any(outside):  # the drives would refuse them mid-demonstration
                j = int(np.flatnonzero(outside.any(axis=0))[0])
                raise ValueError(f'trajectory positions of {named[j]} leave its range '
                                 f'[{limits[j, 0]:.4g}, {limits[j, 1]:.4g}]')
        except (ValueError, IndexError) as exc:
            self.get_logger().warning(f'refused trajectory: {exc}')
            return
        names = [n for n in self.joint_names if n in msg.joint_names]
        full = np.repeat(self.world.joint_positions(self.arm)[None], len(times), axis=0)
        for j, name in enumerate(names):
            full[:, self.joint_names.index(name)] = q[:, j]
        self._start_demo(times, full, 'trajectory', joint_space=True)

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
                t, cmds = poses.demo_trajectory(name, scenario=self.scenario.name,
                                                rate=self.demo_rate)
            except (ValueError, TypeError) as exc:
                response.success, response.message = False, str(exc)
                return response
            self._start_demo(np.asarray(t), np.asarray(cmds), name, joint_space=False)
            response.message = f'demonstrating {name} ({t[-1]:.1f} s)'
        else:
            self._demo = None
            response.message = f'mode {mode}'
        if mode == 'hold':
            self.world.set_targets(self.arm, self.world.joint_positions(self.arm))
        self.mode = mode
        response.success = True
        self.get_logger().info(response.message)
        return response

    def _start_demo(self, times, values, name: str, joint_space: bool) -> None:
        self._demo = (times - times[0], values, name if not joint_space else 'trajectory')
        self._demo_joint_space = joint_space
        self._demo_start = self.world.time
        self.mode = 'demonstrate'

    # ------------------------------------------------------------------ behaviour
    def on_tick(self) -> None:
        """Advance the master's behaviour and physics; publish its joint states."""
        now = self._now()
        if self.mode == 'imitate':
            self._imitate(now)
        elif self.mode == 'demonstrate' and self._demo is not None:
            times, values, _ = self._demo
            t = self.world.time - self._demo_start
            k = min(int(np.searchsorted(times, t, side='right')) - 1, len(times) - 1)
            target = values[max(k, 0)]
            if self._demo_joint_space:
                self.world.set_targets(self.arm, target)
            else:
                self.world.set_command(self.arm, target)
            if t > times[-1] + 0.5:
                self.get_logger().info(f'demonstration {self._demo[2]} done')
                self._demo = None
                self.mode = 'hold'
        self.stepper()
        self.state_pub.publish(joint_state(
            JointState, self.joint_names, self.world.joint_positions(self.arm),
            self.world.joint_velocities(self.arm), self.get_clock().now().to_msg()))

    def _imitate(self, now: float) -> None:
        q = self._apprentice_q
        # is the master at rest in the posture it aims at (its targets), and since when
        speed = np.abs(self.world.joint_velocities(self.arm)).max()
        at = self._imitated_joints
        reached = np.abs(self.world.joint_positions(self.arm)[at]
                         - self.world.targets(self.arm)[at]).max() <= self.settle_tolerance
        if speed > self.settle_speed or not reached:
            self._master_still_since = None
        elif self._master_still_since is None:
            self._master_still_since = now
        # at rest at all (a posture at the edge of the person's range may stay a little off)
        if speed > self.settle_speed:
            self._master_rest_since = None
        elif self._master_rest_since is None:
            self._master_rest_since = now
        if self._imitation_pending_since is not None:
            if self._apprentice_moved:
                # the robot moved again before the person said "ready": track it again
                self._imitation_pending_since = None
                return
            # settling in the imitated posture: "ready" once there and still a while, or
            # once at rest for a long while where it cannot get closer
            there = self._master_still_since is not None and \
                now - self._master_still_since >= self.settle_time
            stuck = self._master_rest_since is not None and \
                now - max(self._master_rest_since, self._imitation_pending_since) >= \
                self.settle_time + 0.5
            if there or stuck:
                self._imitation_pending_since = None
                self._held_error = None   # the next move gets its own misjudgement
                self.imitations += 1
                done = ImitationDone(count=self.imitations, copied=self._copied.tolist())
                done.header.stamp = self.get_clock().now().to_msg()
                self.done_pub.publish(done)
            return
        if q is None:
            return
        if self._apprentice_still_since is None:
            if self.track_while_moving:  # follow the robot's movement as it happens
                if self._held_error is None:  # the misjudgement of this move
                    self._held_error = self._draw_error()
                self.world.set_targets(self.arm, self._imitation_target(q, record=False))
            return
        if now - self._apprentice_still_since < self.settle_time + self.reaction_time:
            return
        if not self._apprentice_moved:
            return  # this posture is imitated already (or the robot only crept)
        self._apprentice_moved = False
        self._imitated_at = q.copy()
        self._copied = self._robot_command(q)
        if self._held_error is None:  # did not track: judge the posture now
            self._held_error = self._draw_error()
        target = self._imitation_target(q, record=True)
        if np.abs(target - self.world.targets(self.arm))[at].max() > self.settle_tolerance:
            self._master_still_since = None   # a new posture to reach, not the tracked one
        self.world.set_targets(self.arm, target)
        self._imitation_pending_since = now

    def _robot_command(self, apprentice_q: np.ndarray) -> np.ndarray:
        """The apprentice's posture as normalised commands (shoulder, elbow[, z])."""
        joints = ('shoulder', 'elbow') if self.scenario.master_kind == 'human' else (
            'shoulder', 'elbow', 'zed')
        idx = [self.apprentice_names.index(f'apprentice_{j}') for j in joints]
        return np.clip(commands.to_normalized('rtx', apprentice_q[idx]), 0.0, 1.0)

    def _draw_error(self) -> np.ndarray:
        """One misjudgement: the person's (see HumanImitator), or a second RTX's copy error."""
        if self.scenario.master_kind == 'human':
            return self.imitator.draw_error()
        return self.rng.normal(0.0, self.imitator.error_std_deg / 180.0, 3)

    def _imitation_target(self, apprentice_q: np.ndarray, record: bool) -> np.ndarray:
        """The master's joint targets that copy the apprentice's posture.

        The copy carries the misjudgement held for the current move (the person tracks the
        moving robot with it and settles with it); ``record`` counts it as the error of a
        final posture.
        """
        idx = [self.apprentice_names.index(f'apprentice_{j}') for j in ('shoulder', 'elbow')]
        robot_cmd = np.clip(commands.to_normalized('rtx', apprentice_q[idx]), 0.0, 1.0)
        if self.scenario.master_kind == 'human':
            return self.imitator.imitate(robot_cmd, error=self._held_error, record=record)
        # a second RTX copies the full command, zed included
        zed = self.apprentice_names.index('apprentice_zed')
        full = np.clip(commands.to_normalized('rtx', apprentice_q[idx + [zed]]), 0.0, 1.0)
        copied = np.clip(full + self._held_error, 0.0, 1.0)
        target = self.world.targets(self.arm)
        target[self._imitated_joints] = commands.to_joint('rtx', copied)
        return np.clip(target, self.world.joint_limits(self.arm)[:, 0],
                       self.world.joint_limits(self.arm)[:, 1])

    def on_status(self) -> None:
        """Publish mode, demonstration progress and the imitation count as JSON."""
        demo = None
        if self._demo is not None:
            times = self._demo[0]
            demo = {'name': self._demo[2], 'duration': float(times[-1]),
                    'elapsed': float(self.world.time - self._demo_start)}
        self.status_pub.publish(String(data=json.dumps({
            'mode': self.mode, 'demo': demo, 'imitations': self.imitations,
            'sim_time': self.world.time})))

    def destroy_node(self) -> None:
        """Free the MuJoCo world with the node."""
        self.world.close()
        super().destroy_node()


def main(args=None) -> None:
    """Run the master_arm node."""
    run_node(MasterArm, args)
