"""tinman: the apprentice's behaviour state machine (thesis Appendix I).

Behaviours, switched by the ``set_behaviour`` service (apprentice_msgs/SetBehaviour):

* ``learn`` - poses itself through the teaching poses and watches its own arm;
* ``watch`` - poses; the master (a person in 2D) imitates; stores the master's eye images
  with the commands ("the human imitates the robot"), then trains ``model_kind``. The look
  for a pose is the first eye of the master stamped at or after the ``still_since`` of the
  master's ready for that pose; the next pose is commanded while the neuron stores it;
* ``follow`` - imitates the master live at the camera rate, ``open_loop`` (master camera
  alone) or ``closed_loop`` (moving by the difference between the model's command for the
  master's image and for its own arm's image);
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
(no ROS); this node declares the parameters, turns each message, answer and timer tick into an
event of the machine, and each action it returns into a publish, a call or a log line.
"""
from __future__ import annotations

from functools import partial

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
from eye_arm_nodes.cores.tinman import FOLLOW_MODES
from eye_arm_nodes.nodes.conversions import (
    array_to_command,
    command_to_array,
    joint_state_positions,
    stamp_to_seconds,
)
from eye_arm_nodes.nodes.params import apply_changes, declare, enforce_choices
from eye_arm_nodes.nodes.spin import run_node
from fuzzy_core.eye_arm import MODEL_KINDS

#: The eye-arm neuron, whose ``active_model`` parameter TINMAN reports as ``model_kind``.
NEURON_NODE = '/eye_arm/eye_arm_neuron'
#: The service type of each service TINMAN calls.
SERVICE_TYPES = {tm.Service.ADD: AddExample, tm.Service.TRAIN: TrainModel,
                 tm.Service.EVALUATE: Evaluate, tm.Service.SAVE: SaveMemory,
                 tm.Service.LOAD: LoadMemory, tm.Service.HOME: MoveHome,
                 tm.Service.MASTER_MODE: SetBehaviour}
#: Parameters changeable at run time that set the machine's setting of the same name.
CHANGEABLE = ('model_kind', 'train_epochs', 'n_poses', 'n_test', 'pose_seed', 'auto_train',
              'follow_gain', 'settle_tolerance', 'settle_speed', 'settle_time',
              'imitation_match_tolerance', 'phase_timeout', 'repeat_max', 'service_wait',
              'live_test_poses')


class Tinman(Node):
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
        enforce_choices(self, {'model_kind': MODEL_KINDS, 'follow_mode': FOLLOW_MODES})
        apply_changes(self, {**{name: partial(setattr, settings, name) for name in CHANGEABLE},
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
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(0.2, self.publish_state)
        self.get_logger().info(f'TINMAN awake ({self.scenario.name}, model '
                               f'{settings.model_kind}, memory {memory_dir or "none"})')
        self._apply(self.machine.start(self._now(), wake_on_start))

    def _declare_settings(self) -> tm.TinmanSettings:
        """Declare the parameters the machine acts on; their values at start-up."""
        return tm.TinmanSettings(
            model_kind=declare(self, 'model_kind', 'maxmin_mbms',
                               'Model trained after watch/learn and used to follow.',
                               choices=MODEL_KINDS),
            train_epochs=declare(self, 'train_epochs', 3000,
                                 'Epochs for the classic model (the thesis ran 8000).',
                                 (1, 100000)),
            n_poses=declare(self, 'n_poses', 97 if self.scenario.name == '2d' else 175,
                            'Teaching poses (97 in 2D, 175 in 3D in the thesis).', (2, 10000)),
            n_test=declare(self, 'n_test', 9, 'Teaching poses held out for test.', (0, 9999)),
            pose_seed=declare(self, 'pose_seed', 0, 'Seed of the teaching poses\' jitter.',
                              (0, 2**31 - 1)),
            auto_train=declare(self, 'auto_train', True,
                               'Train model_kind when learn/watch ends.'),
            follow_mode=declare(self, 'follow_mode', 'open_loop', 'Follow mode.',
                                choices=FOLLOW_MODES),
            follow_gain=declare(self, 'follow_gain', 0.5,
                                'Closed-loop gain on the command difference.', (0.01, 1.0)),
            settle_tolerance=declare(self, 'settle_tolerance', 0.01,
                                     'Joint error under which a pose is reached (rad, m).',
                                     (1e-4, 0.5)),
            settle_speed=declare(self, 'settle_speed', 0.03,
                                 'Joint speed under which the arm is at rest (rad/s).',
                                 (1e-4, 1.0)),
            settle_time=declare(self, 'settle_time', 0.1,
                                'Time at rest before a pose counts as reached (s).',
                                (0.0, 5.0)),
            imitation_match_tolerance=declare(
                self, 'imitation_match_tolerance', 0.01,
                'Watch: a ready from the master counts for a pose only when the posture it '
                'copied is this close to the pose (normalised command units; 0.01 = 1.8 deg).',
                (1e-4, 0.2)),
            phase_timeout=declare(self, 'phase_timeout', 15.0,
                                  'Give up a pose step after this long (s).', (0.5, 600.0)),
            live_test_poses=declare(self, 'live_test_poses', 0,
                                    'Live test: poses the master takes; 0 = the held-out '
                                    'poses of the teaching plan, N = N poses of a test plan '
                                    '(seed pose_seed + 1).', (0, 10000)),
            repeat_max=declare(self, 'repeat_max', 12000,
                               'Most commands the repeat buffer keeps (the newest; 10 min at '
                               '20 Hz).', (1, 10**7)),
            service_wait=declare(self, 'service_wait', 30.0,
                                 'How long wake waits for the neuron\'s load service to '
                                 'appear (a restarted TINMAN or graph) (s).', (0.0, 600.0)),
            command_period=1.0 / declare(self, 'command_rate', 10.0,
                                         'Rate at which a held command is repeated (Hz).',
                                         (1.0, 100.0), read_only=True))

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
            self._now(), call.call_id, _reply(f.result()))))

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
        self._apply(self.machine.joints(self._now(), q, _speeds(msg, self.joint_names)))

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
            self.machine.own_command(command_to_array(msg, use_z=self.scenario.n_commands == 3))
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
        if behaviour == 'repeat' and mode:   # repeat a recorded follow: mode names the file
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
        return self._memory_service(request, response, 'sleep')

    def on_load_memory(self, request, response):
        """Same as the wake behaviour."""
        return self._memory_service(request, response, 'wake')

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


def _reply(result) -> tm.Reply | None:
    """A service response as the machine reads it; None for no answer."""
    if result is None:
        return None
    return tm.Reply(success=bool(result.success), message=str(getattr(result, 'message', '')),
                    n_train=int(getattr(result, 'n_train', 0)),
                    n_test=int(getattr(result, 'n_test', 0)),
                    epochs=int(getattr(result, 'epochs', 0)),
                    joints=tuple(getattr(result, 'joints', ())),
                    rmse_si=tuple(getattr(result, 'rmse_si', ())),
                    previous=str(getattr(result, 'previous', '')))


def main(args=None) -> None:
    """Run the tinman node."""
    run_node(Tinman, args)
