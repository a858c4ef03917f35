"""tinman: the apprentice's behaviour state machine (thesis Appendix I).

Behaviours, switched by the ``set_behaviour`` service (apprentice_msgs/SetBehaviour), or
run as goals of the ``behave`` action (apprentice_msgs/action/Behave: learn, watch, follow,
repeat and test, with feedback and cancel; :mod:`eye_arm_nodes.nodes.behave_action`):

* ``learn`` - poses itself through the teaching poses and watches its own arm;
* ``watch`` - poses; the master (a person in 2D) imitates; stores the master's eye images
  with the commands ("the human imitates the robot"), then trains ``model_kind``. The look
  for a pose is the first eye of the master stamped at or after the ``still_since`` of the
  master's ready for that pose; the next pose is commanded while the neuron stores it.
  A ``learn`` or ``watch`` that another behaviour interrupts (a ``follow`` mid-watch, say)
  resumes at the pose it was at when it is asked again with the same plan (``mode`` empty
  or ``resume``); ``mode`` ``anew`` starts the plan again (a follow mode in ``mode`` is
  taken for the follow after it, as before);
* ``follow`` - imitates the master live at the camera rate, ``open_loop`` (master camera
  alone) or ``closed_loop`` (moving by the difference between the model's command for the
  master's image and for its own arm's image, from the posture that image showed);
* ``repeat`` - replays what it followed (or, with ``mode`` naming an MCAP file, the follow
  recorded there);
* ``test`` - ``offline`` (the default): the neuron scores the active model on the stored
  held-out examples; ``live`` (the listing's human test, Appendix I): the master takes the
  test poses one by one (the teaching plan's held-out poses, or ``live_test_poses`` poses of
  a test plan) while the apprentice stays still, and each posture, once the master is at
  rest, is read from the master camera by the active model; the error between the reading
  and the master's actual posture is logged per pose and summed up per joint (RMSE, max)
  in the status of ``state``;
* ``sleep`` - moves home and saves its memories (age, epochs, models, examples, repeat
  buffer) as a new generation, age + 1; ``wake`` - loads them; ``idle``.

Publishes ``/apprentice/command`` and ``state`` (apprentice_msgs/TinmanState, at 5 Hz and at
once when the behaviour changes); ``state.model_kind`` is the neuron's active model, followed
on ``/parameter_events``. All work is asynchronous: service calls to the neuron, the driver
and the master are answered into the machine, which a timer ticks.

The behaviours and their phases are :class:`~eye_arm_nodes.cores.tinman.TinmanMachine`
(no ROS); this node declares the parameters (those of the machine's settings are listed, with
their ranges, by :func:`~eye_arm_nodes.cores.tinman.settings.parameters`), turns each message,
answer and timer tick into an event of the machine, and each action it returns into a
publish, a call or a log line.
"""
from __future__ import annotations

from functools import partial

from apprentice_msgs.action import Behave
from apprentice_msgs.msg import ArmCommand, EyeImage, ImitationDone, TinmanState, TrainingExample
from apprentice_msgs.srv import (
    AddExample,
    Evaluate,
    LoadMemory,
    MoveHome,
    SaveMemory,
    SetBehaviour,
    TrainModel,
)
import numpy as np
from rcl_interfaces.msg import ParameterEvent
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_parameter_events
from sensor_msgs.msg import JointState

from eye_arm_nodes.cores import tinman as tm
from eye_arm_nodes.cores.memory import MemoryStore
from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.nodes.behave_action import BehaveActionServer
from eye_arm_nodes.nodes.conversions import (
    array_to_command,
    command_to_array,
    joint_state_positions,
    stamp_to_seconds,
)
from eye_arm_nodes.nodes.params import apply_changes, declare, enforce_choices
from eye_arm_nodes.nodes.spin import run_node

#: The eye-arm neuron, whose ``active_model`` parameter TINMAN reports as ``model_kind``.
NEURON_NODE = '/eye_arm/eye_arm_neuron'
#: The service type of each service TINMAN calls.
SERVICE_TYPES = {tm.Service.ADD: AddExample, tm.Service.TRAIN: TrainModel,
                 tm.Service.EVALUATE: Evaluate, tm.Service.SAVE: SaveMemory,
                 tm.Service.LOAD: LoadMemory, tm.Service.HOME: MoveHome,
                 tm.Service.MASTER_MODE: SetBehaviour}


class Tinman(BehaveActionServer, Node):
    """The TINMAN node: ROS around :class:`~eye_arm_nodes.cores.tinman.TinmanMachine`."""

    def __init__(self, **kwargs) -> None:
        super().__init__('tinman', **kwargs)
        self.scenario = get_scenario(declare(self, 'scenario', '2d', 'Scenario.',
                                             choices=SCENARIO_NAMES, read_only=True))
        settings = self._declare_settings()
        memory_dir = declare(self, 'memory_dir', '',
                             'Directory of the memories (sleep writes, wake reads).',
                             read_only=True)
        wake_on_start = declare(self, 'wake_on_start', True,
                                'Wake with the saved memories at start-up, if any.',
                                read_only=True)
        rate = declare(self, 'rate', 50.0, 'State machine rate (Hz).', (1.0, 500.0),
                       read_only=True)
        self.memory_dir = memory_dir
        self.joint_names = tuple(f'apprentice_{j}' for j in
                                 ('shoulder', 'elbow', 'zed')[:self.scenario.n_commands])
        self.master_names = tuple(f'{self.scenario.master_arm}_{j}' for j in
                                  ('shoulder', 'elbow', 'zed')[:self.scenario.n_commands])
        self.srv_clients = {service: self.create_client(SERVICE_TYPES[service], name)
                            for service, name in tm.SERVICE_NAMES.items()}
        self.machine = tm.TinmanMachine(
            self.scenario, settings, lambda s: self.srv_clients[s].service_is_ready(),
            MemoryStore(memory_dir) if memory_dir else None)
        enforce_choices(self, {p.name: p.choices for p in tm.parameters(self.scenario.name)
                               if p.choices})
        apply_changes(self, {**{name: partial(setattr, settings, name) for name in tm.CHANGEABLE},
                             'follow_mode': self.machine.set_follow_mode})

        self.cmd_pub = self.create_publisher(ArmCommand, '/apprentice/command', 10)
        self.master_cmd_pub = self.create_publisher(ArmCommand, '/master/command', 10)
        self.state_pub = self.create_publisher(TinmanState, 'state', 10)
        self.create_subscription(JointState, '/apprentice/joint_states', self.on_joints,
                                 1)   # the newest posture: settle tests need no backlog
        self.create_subscription(ImitationDone, '/master/imitation_done',
                                 self.on_imitation_done, 10)
        self.create_subscription(EyeImage, '/eye_arm/master_eye',
                                 partial(self.on_eye, tm.Eye.MASTER), 10)
        self.create_subscription(EyeImage, '/eye_arm/own_eye',
                                 partial(self.on_eye, tm.Eye.OWN), 10)
        self.create_subscription(ArmCommand, '/eye_arm/master_command', self.on_master_command,
                                 10)
        self.create_subscription(ArmCommand, '/eye_arm/own_command', self.on_own_command, 10)
        self.create_subscription(JointState, '/master/joint_states', self.on_master_joints, 1)
        self.create_subscription(ParameterEvent, '/parameter_events', self.on_parameter_event,
                                 qos_profile_parameter_events)
        self.create_service(SetBehaviour, 'set_behaviour', self.on_set_behaviour)
        self.create_service(SaveMemory, 'save_memory', self.on_save_memory)
        self.create_service(LoadMemory, 'load_memory', self.on_load_memory)
        self._start_behave_action(Behave)   # learn, watch, follow, repeat, test as goals
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(0.2, self.publish_state)
        self.get_logger().info(f'TINMAN awake ({self.scenario.name}, model '
                               f'{settings.model_kind}, memory {memory_dir or "none"})')
        self._apply(self.machine.start(self._now(), wake_on_start))

    def _declare_settings(self) -> tm.TinmanSettings:
        """Declare the parameters the machine acts on; their values at start-up."""
        return tm.settings_from({p.name: declare(self, p.name, p.default, p.description,
                                                 p.value_range, p.choices, p.read_only)
                                 for p in tm.parameters(self.scenario.name)})

    # ------------------------------------------------------------------ actions
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _apply(self, actions: list) -> None:
        """Carry out the machine's actions, in order."""
        for action in actions:
            if isinstance(action, tm.Command):
                self.cmd_pub.publish(array_to_command(ArmCommand, action.values,
                                                      self.get_clock().now().to_msg()))
            elif isinstance(action, tm.MasterCommand):
                self.master_cmd_pub.publish(array_to_command(
                    ArmCommand, action.values, self.get_clock().now().to_msg()))
            elif isinstance(action, tm.Call):
                self._call(action)
            elif isinstance(action, tm.Log) and action.warn:
                self.get_logger().warning(action.text)
            elif isinstance(action, tm.Log):
                self.get_logger().info(action.text)
            elif isinstance(action, tm.PublishState):
                self.publish_state()
            elif isinstance(action, tm.FollowModeChosen) and \
                    action.mode != self.get_parameter('follow_mode').value:
                self.set_parameters([Parameter('follow_mode', value=action.mode)])
            elif isinstance(action, tm.SettingChosen) and \
                    action.value != self.get_parameter(action.name).value:
                self.set_parameters([Parameter(action.name, value=action.value)])

    def _call(self, call: tm.Call) -> None:
        """Send a request; its answer goes back to the machine as a reply."""
        r = call.request
        srv = SERVICE_TYPES[r.SERVICE]
        if isinstance(r, tm.Add):
            master = r.which is tm.Eye.MASTER
            example = TrainingExample(
                eye=r.eye, command=array_to_command(ArmCommand, r.pose),
                arm=self.scenario.master_arm if master else 'apprentice',
                camera=self.scenario.master_camera if master else self.scenario.own_camera)
            example.header.stamp = r.eye.header.stamp
            request = srv.Request(example=example, set=r.set)
        elif isinstance(r, tm.Train):
            request = srv.Request(model_kind=r.model_kind)
            if r.epochs is not None:
                request.option_names, request.option_values = ['epochs'], [r.epochs]
        elif isinstance(r, tm.Evaluate):
            request = srv.Request(set=r.set)
        elif isinstance(r, (tm.Save, tm.Load)):
            request = srv.Request(path=r.path)
        elif isinstance(r, tm.Home):
            request = srv.Request(pose=r.pose)
        else:
            request = srv.Request(behaviour=r.behaviour)
        future = self.srv_clients[r.SERVICE].call_async(request)
        future.add_done_callback(lambda f: self._apply(self.machine.reply(
            self._now(), call.call_id, tm.Reply.of(f.result()))))

    def publish_state(self) -> None:
        """Publish TINMAN's state."""
        s = self.machine.snapshot()
        msg = TinmanState(behaviour=s.behaviour, scenario=s.scenario,
                          follow_mode=s.follow_mode, model_kind=s.model_kind, age=s.age,
                          epoch=s.epoch, n_train=s.n_train, n_test=s.n_test,
                          n_repeat=s.n_repeat, progress=s.progress, status=s.status)
        msg.header.stamp = self.get_clock().now().to_msg()
        self.state_pub.publish(msg)

    # ------------------------------------------------------------------ events
    def on_tick(self) -> None:
        """Advance the current behaviour."""
        self._apply(self.machine.tick(self._now()))

    def on_joints(self, msg: JointState) -> None:
        """The apprentice's posture (shoulder, elbow[, zed]) and speeds."""
        try:
            q = joint_state_positions(msg, self.joint_names)
        except ValueError as exc:
            self.get_logger().warning(f'dropped joint state: {exc}', throttle_duration_sec=5.0)
            return
        self._apply(self.machine.joints(self._now(), q, _speeds(msg, self.joint_names),
                                        stamp_to_seconds(msg.header.stamp)))

    def on_master_joints(self, msg: JointState) -> None:
        """The master's posture (a live test compares the readings with it)."""
        try:
            q = joint_state_positions(msg, self.master_names)
        except ValueError as exc:
            self.get_logger().warning(f'dropped master joint state: {exc}',
                                      throttle_duration_sec=5.0)
            return
        self.machine.master_joints(q, _speeds(msg, self.master_names))

    def on_imitation_done(self, msg: ImitationDone) -> None:
        """The master says it has copied a posture (the one it names)."""
        try:
            actions = self.machine.ready(self._now(), stamp_to_seconds(msg.header.stamp),
                                         np.asarray(msg.copied, dtype=float),
                                         stamp_to_seconds(msg.still_since))
        except ValueError as exc:
            self.get_logger().warning(f'dropped imitation_done: {exc}',
                                      throttle_duration_sec=5.0)
            return
        self._apply(actions)

    def on_eye(self, which: tm.Eye, msg: EyeImage) -> None:
        """An eye of the master's arm or of the own arm."""
        self._apply(self.machine.eye(self._now(), which, stamp_to_seconds(msg.header.stamp),
                                     msg))

    def on_own_command(self, msg: ArmCommand) -> None:
        """The model's command for the own arm's image (closed-loop follow)."""
        try:
            self.machine.own_command(command_to_array(msg, use_z=self.scenario.n_commands == 3),
                                     stamp_to_seconds(msg.header.stamp))
        except ValueError:
            self.machine.own_command(None)

    def on_master_command(self, msg: ArmCommand) -> None:
        """The model's reading of the master's image: follow, or a live test's reading."""
        if not self.machine.reads_master:
            return
        try:
            master = command_to_array(msg, use_z=self.scenario.n_commands == 3)
        except ValueError as exc:
            self.get_logger().warning(f'dropped master command: {exc}',
                                      throttle_duration_sec=5.0)
            return
        self._apply(self.machine.master_command(self._now(), stamp_to_seconds(msg.header.stamp),
                                                master))

    def on_parameter_event(self, msg: ParameterEvent) -> None:
        """The neuron's ``active_model`` changed (a training, a ``ros2 param set``, a load)."""
        if msg.node != NEURON_NODE:
            return
        for parameter in (*msg.new_parameters, *msg.changed_parameters):
            if parameter.name == 'active_model':
                self._apply(self.machine.active_model(parameter.value.string_value))

    # ------------------------------------------------------------------ services
    def on_set_behaviour(self, request, response):
        """Switch behaviour (the work itself happens in the timer)."""
        behaviour, mode, recorded = request.behaviour, request.mode, None
        if behaviour == SetBehaviour.Request.BEHAVIOUR_REPEAT and mode:
            # repeat a recorded follow: mode names the file
            from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
            try:
                recorded = (mode, repeat_buffer_from_recording(mode, self.scenario.n_commands))
            except (RuntimeError, ValueError) as exc:
                response.previous = str(self.machine.behaviour)
                response.success, response.message = False, str(exc)
                return response
            mode = ''
        answer = self.machine.request(self._now(), behaviour, mode, recorded)
        self._apply(answer.actions)
        response.previous, response.success, response.message = \
            answer.previous, answer.success, answer.message
        return response

    def on_save_memory(self, request, response):
        """Same as the sleep behaviour, without moving (path must be empty: memory_dir)."""
        return self._memory_service(request, response, SetBehaviour.Request.BEHAVIOUR_SLEEP)

    def on_load_memory(self, request, response):
        """Same as the wake behaviour."""
        return self._memory_service(request, response, SetBehaviour.Request.BEHAVIOUR_WAKE)

    def _memory_service(self, request, response, behaviour: str):
        if request.path and request.path != self.memory_dir:
            response.success = False
            response.message = f'memories live in memory_dir ({self.memory_dir!r}); leave ' \
                               'path empty or set memory_dir'
        else:
            answer = self.machine.memory_request(self._now(), behaviour)
            self._apply(answer.actions)
            response.success, response.message = answer.success, answer.message
        response.path = self.memory_dir
        response.age = self.machine.memory.age
        return response


def _speeds(msg: JointState, names: tuple[str, ...]) -> np.ndarray:
    """Speeds of ``names`` in a joint state; empty when it gives no speed for every joint."""
    if len(msg.velocity) != len(msg.name):
        return np.zeros(0)
    index = {name: k for k, name in enumerate(msg.name)}
    return np.array([msg.velocity[index[n]] for n in names], dtype=float)


def main(args=None) -> None:
    """Run the tinman node."""
    run_node(Tinman, args)
