"""A client of the running apprentice graph: services, state and parameters, with timeouts.

Used by the scenario (main job), the bringup's progress display and the system tests. It
owns one rclpy node in its own context and spins it only while it waits.
"""
from __future__ import annotations

from collections.abc import Callable
import json
import time

from apprentice_msgs.msg import ImitationDone, LearningProgress, TinmanState
from apprentice_msgs.srv import Evaluate, SetBehaviour, TrainModel
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from eye_arm_nodes.report.person import PostureLog


def progress_dict(msg: LearningProgress) -> dict:
    """A LearningProgress message as plain JSON data (CV RMSE rows in normalised units)."""
    width = max(len(msg.joints), 1)
    rmse = list(msg.cv_rmse)
    return {'n_examples': int(msg.n_examples), 'cv_folds': int(msg.cv_folds),
            'joints': list(msg.joints), 'kinds': list(msg.model_kinds),
            'n_fitted': [int(v) for v in msg.n_fitted],
            'current': [bool(v) for v in msg.current],
            'cv_rmse': [[float(v) for v in rmse[i:i + width]]
                        for i in range(0, len(rmse), width)],
            'serving': msg.serving}


class GraphTimeout(RuntimeError):
    """Something the graph should have done did not happen in time."""


class GraphClient:
    """Talk to the apprentice graph from a script or a test.

    Parameters
    ----------
    name : str
        Node name of the client.
    use_sim_time : bool
        Take the time from the graph's ``/clock`` (a graph on the simulated clock): then
        :meth:`now` and :meth:`spin_for` are in simulated seconds; the timeouts of the waits
        stay in wall seconds.
    """

    def __init__(self, name: str = 'apprentice_client', use_sim_time: bool = False) -> None:
        self.context = Context()
        rclpy.init(context=self.context)
        # on the graph's clock: the stamps it compares with the graph's are of one clock
        self.node = rclpy.create_node(name, context=self.context, parameter_overrides=[
            Parameter('use_sim_time', Parameter.Type.BOOL, bool(use_sim_time))])
        self.use_sim_time = bool(use_sim_time)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.state: TinmanState | None = None
        self.master_status: dict = {}
        self.driver_status: dict = {}
        self.node.create_subscription(TinmanState, '/tinman/state', self._on_state, 10)
        self.node.create_subscription(String, '/master/status', self._on_master, 10)
        self.node.create_subscription(String, '/apprentice/driver_status', self._on_driver, 10)
        #: the eye-arm neuron's learning progress messages, as dicts, while recording
        self.learning: list[dict] = []
        self.record_learning = False
        self.node.create_subscription(LearningProgress, '/eye_arm/learning_progress',
                                      self._on_learning, 100)
        #: the master's joint state at each of its readies (the person's posture at each
        #: example of a watch), between :meth:`record_postures` True and False
        self.postures = PostureLog()
        self._posture_subs: list = []
        self._clients: dict = {}

    def record_postures(self, on: bool) -> None:
        """Start (True) or stop keeping the master's posture at each of its readies.

        The subscriptions exist only meanwhile: the master's joint states come at 100 Hz.
        Stopping resolves the readies still waiting (:meth:`PostureLog.finish`).
        """
        if on and not self._posture_subs:
            self._posture_subs = [
                self.node.create_subscription(JointState, '/master/joint_states',
                                              self._on_master_joints, 50),
                self.node.create_subscription(ImitationDone, '/master/imitation_done',
                                              self._on_imitation_done, 10)]
        elif not on and self._posture_subs:
            for sub in self._posture_subs:
                self.node.destroy_subscription(sub)
            self._posture_subs = []
            self.postures.finish()

    def _on_master_joints(self, msg: JointState) -> None:
        self.postures.joints(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec,
                             msg.name, msg.position)

    def _on_imitation_done(self, msg: ImitationDone) -> None:
        self.postures.ready(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec,
                            msg.copied)

    def _on_state(self, msg: TinmanState) -> None:
        self.state = msg

    def _on_master(self, msg: String) -> None:
        self.master_status = json.loads(msg.data)

    def _on_learning(self, msg: LearningProgress) -> None:
        if self.record_learning:
            self.learning.append(progress_dict(msg))

    def _on_driver(self, msg: String) -> None:
        self.driver_status = json.loads(msg.data)

    def close(self) -> None:
        """Destroy the node and shut the context down."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> GraphClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ waiting
    def now(self) -> float:
        """The client's clock (the graph's, simulated with ``use_sim_time``) in seconds."""
        return self.node.get_clock().now().nanoseconds * 1e-9

    def spin_for(self, seconds: float) -> None:
        """Process callbacks for ``seconds`` of the client's clock.

        On the simulated clock the wait also ends after ``10 * seconds + 10`` wall seconds,
        so that a clock that stops does not hold the client for ever.
        """
        if self.use_sim_time:
            end, wall_end = self.now() + seconds, time.monotonic() + 10.0 * seconds + 10.0
            while self.now() < end and time.monotonic() < wall_end:
                self.executor.spin_once(timeout_sec=0.02)
            return
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(end - time.monotonic(), 0.0)))

    def wait_for(self, predicate: Callable[[], bool], timeout: float, what: str,
                 on_tick: Callable[[], None] | None = None) -> None:
        """Spin until ``predicate()`` holds; ``GraphTimeout`` naming ``what`` otherwise."""
        end = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > end:
                raise GraphTimeout(f'timed out after {timeout:.0f} s waiting for {what}')
            self.executor.spin_once(timeout_sec=0.05)
            if on_tick is not None:
                on_tick()

    def client(self, srv_type, name: str):
        """A cached service client."""
        key = (srv_type, name)
        if key not in self._clients:
            self._clients[key] = self.node.create_client(srv_type, name)
        return self._clients[key]

    def wait_for_services(self, services: list[tuple[type, str]], timeout: float) -> None:
        """Wait until every (type, name) service is available."""
        pending = [self.client(t, n) for t, n in services]
        self.wait_for(lambda: all(c.service_is_ready() for c in pending), timeout,
                      'services ' + ', '.join(n for _, n in services))

    def call(self, srv_type, name: str, request, timeout: float = 30.0,
             on_tick: Callable[[], None] | None = None):
        """Call a service and return its response (``on_tick`` runs while it is awaited)."""
        client = self.client(srv_type, name)
        self.wait_for(client.service_is_ready, timeout, f'service {name}')
        future = client.call_async(request)
        self.wait_for(future.done, timeout, f'the answer of {name}', on_tick)
        return future.result()

    # ------------------------------------------------------------------ the apprentice
    def set_behaviour(self, behaviour: str, mode: str = '', timeout: float = 30.0):
        """Ask TINMAN for a behaviour; return the response."""
        return self.call(SetBehaviour, '/tinman/set_behaviour',
                         SetBehaviour.Request(behaviour=behaviour, mode=mode), timeout)

    def set_master_mode(self, mode: str, demo: str = '', timeout: float = 30.0):
        """Switch the master arm's mode (imitate, demonstrate, teleop, hold)."""
        return self.call(SetBehaviour, '/master/set_mode',
                         SetBehaviour.Request(behaviour=mode, mode=demo), timeout)

    def train(self, kind: str, options: dict | None = None, timeout: float = 600.0,
              cv_folds: int = 0, on_tick: Callable[[], None] | None = None):
        """Train a model kind on the neuron's training examples.

        With ``cv_folds`` > 0 the neuron cross-validates it on them first; ``on_tick`` runs
        while the training is awaited (e.g. to show that it goes on).
        """
        options = options or {}
        return self.call(TrainModel, '/eye_arm/train', TrainModel.Request(
            model_kind=kind, option_names=list(options),
            option_values=[float(v) for v in options.values()], cv_folds=cv_folds), timeout,
            on_tick)

    def evaluate(self, which: str = 'test', timeout: float = 60.0):
        """Evaluate the active model on a set."""
        return self.call(Evaluate, '/eye_arm/evaluate', Evaluate.Request(set=which), timeout)

    def set_string_parameter(self, node: str, name: str, value: str,
                             timeout: float = 30.0) -> tuple[bool, str]:
        """Set a string parameter of a node; return (successful, reason)."""
        return self.set_parameters(node, {name: value}, timeout)

    def set_parameters(self, node: str, values: dict[str, str | int | float | bool],
                       timeout: float = 30.0) -> tuple[bool, str]:
        """Set parameters of a node (str, int, float or bool values) in one call.

        Returns (all successful, the reasons of those refused, joined).
        """
        params = []
        for name, value in values.items():
            if isinstance(value, bool):
                v = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
            elif isinstance(value, int):
                v = ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
            elif isinstance(value, float):
                v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
            elif isinstance(value, str):
                v = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
            else:
                raise TypeError(f'parameter {name}: a str, int, float or bool, got '
                                f'{type(value).__name__}')
            params.append(ParameterMsg(name=name, value=v))
        result = self.call(SetParameters, f'{node}/set_parameters',
                           SetParameters.Request(parameters=params), timeout)
        refused = [f'{p.name}: {r.reason}' for p, r in zip(params, result.results, strict=True)
                   if not r.successful]
        return not refused, '; '.join(refused)

    def wait_behaviour(self, behaviour: str, timeout: float,
                       on_tick: Callable[[], None] | None = None) -> TinmanState:
        """Wait until TINMAN reports ``behaviour``; return that state."""
        self.wait_for(lambda: self.state is not None and self.state.behaviour == behaviour,
                      timeout, f'TINMAN to be {behaviour}', on_tick)
        return self.state
