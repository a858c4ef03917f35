"""sim_clock: the graph's simulated clock on ``/clock``, as fast as the graph keeps up.

With ``use_sim_time`` true (the ROS convention), every node of the graph takes its time from
``/clock`` (rosgraph_msgs/Clock): its timers, its stamps, and for the driver and the master
the physics (:class:`~eye_arm_nodes.cores.sim_clock.ClockStepper`). This node publishes that
clock in steps of ``step`` simulated seconds, paced by
:class:`~eye_arm_nodes.cores.sim_clock.ClockPacer`: a step is taken only while every topic
of ``pace_topics`` that publishes (the cameras' ``camera_info``, the eyes, the joint states)
has published within ``max_lead`` plus its own period of the clock, so that the slowest node
sets the pace;
``real_time_factor`` > 0 also caps the speed (1: real time). Physics, the person's movement
times and the imitation protocol are the same in simulated time; only the wall time they
take changes.

The clock starts at the wall time the node starts (so stamps and bag times look like real
ones) and the node itself runs on the wall clock (its ``use_sim_time`` is forced false).
It logs the real-time factor every ``report_period`` wall seconds and publishes it, with the
topics that hold the clock back, as JSON on ``sim_clock/status`` (std_msgs/String).
"""
from __future__ import annotations

import importlib
import json
import threading
import time

from builtin_interfaces.msg import Time as TimeMsg
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from eye_arm_nodes.cores.sim_clock import ClockPacer
from eye_arm_nodes.nodes.conversions import seconds_to_stamp
from eye_arm_nodes.nodes.params import apply_changes, declare
from eye_arm_nodes.nodes.spin import run_node

#: Message types of the topics that can pace the clock.
PACEABLE_TYPES = ('sensor_msgs/msg/CameraInfo', 'sensor_msgs/msg/Image',
                  'sensor_msgs/msg/JointState', 'apprentice_msgs/msg/EyeImage')


def message_class(type_name: str):
    """The Python class of a ``pkg/msg/Type`` name (only :data:`PACEABLE_TYPES`)."""
    if type_name not in PACEABLE_TYPES:
        raise ValueError(f'{type_name} cannot pace the clock; accepted: '
                         + ', '.join(PACEABLE_TYPES))
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class SimClock(Node):
    """Publish ``/clock``, paced by the graph's topics; see the module docstring."""

    #: Wall seconds between two messages of the same time while the clock is held back.
    REPUBLISH_S = 0.02

    def __init__(self, **kwargs) -> None:
        super().__init__('sim_clock', **kwargs)
        if self.get_parameter('use_sim_time').value:
            self.set_parameters([Parameter('use_sim_time', Parameter.Type.BOOL, False)])
            self.get_logger().info('use_sim_time forced false: the clock itself runs on the '
                                   'wall clock')
        step = declare(self, 'step', 0.01, 'Simulated seconds per /clock message (s).',
                       (1e-4, 0.1), read_only=True)
        rtf = declare(self, 'real_time_factor', 0.0,
                      'Most simulated seconds per wall second (0: as fast as the graph keeps '
                      'up; 1: real time); may change while the clock runs.', (0.0, 1000.0))
        lead = declare(self, 'max_lead', 0.02,
                       'How far the clock may run ahead of a paced topic\'s next expected '
                       'message (s).', (0.0, 1.0), read_only=True)
        stall = declare(self, 'stall_timeout', 3.0,
                        'Wall seconds after which a paced topic that holds the clock back is '
                        'no longer waited for (until it catches up).', (0.05, 60.0),
                        read_only=True)
        self.pace_topics = list(declare(
            self, 'pace_topics', [''],
            'Topics whose header stamps pace the clock (types: '
            + ', '.join(PACEABLE_TYPES) + ').', read_only=True))
        self.pace_topics = [t for t in self.pace_topics if t]
        self.stamped_topics = set(t for t in declare(
            self, 'stamped_topics', [''],
            'Those of pace_topics stamped with their publisher\'s clock at publishing (the '
            'joint states): they count as of their stamps.', read_only=True) if t)
        self.report_period = declare(self, 'report_period', 10.0,
                                     'Wall seconds between two real-time-factor log lines.',
                                     (0.5, 3600.0), read_only=True)
        wall = time.monotonic()
        self.pacer = ClockPacer(start=time.time(), wall_start=wall, step=step,
                                real_time_factor=rtf, max_lead=lead, stall_timeout=stall,
                                topics=self.pace_topics)
        self._lock = threading.Condition()
        self._subscribed: dict[str, str] = {}
        self._stalled_logged: set[str] = set()
        apply_changes(self, {'real_time_factor': self._set_factor})
        self.clock_pub = self.create_publisher(Clock, '/clock', QoSProfile(depth=10))
        self.status_pub = self.create_publisher(String, '~/status', 10)
        self.create_timer(0.5, self._discover)
        self.create_timer(self.report_period, self._report)
        self._last_report = (wall, self.pacer.time)
        self._running = True
        self._thread = threading.Thread(target=self._run, name='sim_clock', daemon=True)
        self._thread.start()
        self.get_logger().info(
            f'simulated clock up: steps of {step * 1e3:g} ms, '
            + (f'at most {rtf:g}x real time, ' if rtf > 0 else 'as fast as the graph keeps up, ')
            + f'paced by {len(self.pace_topics)} topics')

    def _set_factor(self, value) -> None:
        with self._lock:
            self.pacer.real_time_factor = float(value)
            self._lock.notify()
        self.get_logger().info('real-time factor ' + (
            f'at most {float(value):g}' if value > 0 else 'as fast as the graph keeps up'))

    # ------------------------------------------------------------------ pacing topics
    def _discover(self) -> None:
        """Subscribe to the paced topics that have appeared (of a type that has a stamp)."""
        missing = [t for t in self.pace_topics if t not in self._subscribed]
        if not missing:
            return
        types = dict(self.get_topic_names_and_types())
        for topic in missing:
            names = [t for t in types.get(topic, []) if t in PACEABLE_TYPES]
            if not names:
                if types.get(topic):
                    self.get_logger().warning(
                        f'{topic} is {types[topic]}: not paced (accepted: '
                        + ', '.join(PACEABLE_TYPES) + ')', once=True)
                continue
            self.create_subscription(message_class(names[0]), topic,
                                     lambda msg, t=topic: self._on_message(t, msg),
                                     qos_profile_sensor_data)
            self._subscribed[topic] = names[0]

    def _on_message(self, topic: str, msg) -> None:
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        with self._lock:
            self.pacer.observe(topic, time.monotonic(), stamp, topic in self.stamped_topics)
            self._lock.notify()

    # ------------------------------------------------------------------ the clock
    def _run(self) -> None:
        msg = Clock()
        published = time.monotonic()
        while self._running:
            with self._lock:
                wall = time.monotonic()
                wait = self.pacer.wait(wall)
                if wait > 0.0 and wall - published < self.REPUBLISH_S:
                    self._lock.wait(min(wait, self.REPUBLISH_S))
                    continue
                # while held back, the same time again now and then: a node whose reader
                # missed the last message (/clock is best effort to rclpy's subscribers)
                # would otherwise wait for a step that waits for it
                now = self.pacer.advance(wall) if wait <= 0.0 else self.pacer.time
                newly = self.pacer.stalled - self._stalled_logged
                self._stalled_logged = set(self.pacer.stalled)
            for topic in sorted(newly):
                self.get_logger().warning(f'{topic} has published nothing new for '
                                          f'{self.pacer.stall_timeout:g} s: no longer waited '
                                          'for until it catches up')
            msg.clock = seconds_to_stamp(TimeMsg, now)
            try:
                self.clock_pub.publish(msg)
            except Exception:   # the context is shutting down
                return
            published = time.monotonic()

    def _report(self) -> None:
        wall, sim = time.monotonic(), self.pacer.time
        last_wall, last_sim = self._last_report
        self._last_report = (wall, sim)
        factor = (sim - last_sim) / (wall - last_wall) if wall > last_wall else 0.0
        with self._lock:
            holding = self.pacer.blocking(wall)
            status = {'real_time_factor': round(factor, 3),
                      'real_time_factor_overall': round(
                          self.pacer.real_time_factor_since(wall), 3),
                      'simulated_s': round(sim - self.pacer.start, 3),
                      'paced': sorted(self._subscribed), 'holding': holding,
                      'stalled': sorted(self.pacer.stalled)}
        self.status_pub.publish(String(data=json.dumps(status)))
        self.get_logger().info(f'simulated clock at {factor:.2f}x real time '
                               f'({sim - self.pacer.start:.1f} s simulated)')

    def destroy_node(self) -> None:
        """Stop the clock's thread, then the node."""
        self._running = False
        with self._lock:
            self._lock.notify()
        self._thread.join(timeout=1.0)
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run eye_arm_nodes sim_clock``."""
    run_node(SimClock, args)


if __name__ == '__main__':
    main()
