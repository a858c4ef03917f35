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
and the master are polled from a timer.
"""
from __future__ import annotations

from pathlib import Path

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

from eye_arm_nodes.cores.brain import counted, si_text
from eye_arm_nodes.cores.memory import MemoryStore
from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.cores.tinman_core import (
    BEHAVIOURS,
    FOLLOW_MODES,
    REPEAT_FILE,
    TEST_MODES,
    TINMAN_FILE,
    RepeatBuffer,
    TinmanMemory,
    arm_settled,
    closed_loop_command,
    live_test_poses,
    reading_errors,
    split_poses,
)
from eye_arm_nodes.nodes.conversions import (
    array_to_command,
    command_to_array,
    joint_state_positions,
    stamp_to_seconds,
)
from eye_arm_nodes.nodes.params import apply_changes, declare, enforce_choices
from eye_arm_nodes.nodes.spin import run_node
from fuzzy_core.eye_arm import MODEL_KINDS
from rtx_sim import commands, poses

#: The eye-arm neuron, whose ``active_model`` parameter TINMAN reports as ``model_kind``.
NEURON_NODE = '/eye_arm/eye_arm_neuron'
#: Master modes a live test may hand back to after its teleoperation (a demonstration, which
#: would start again from its beginning, is not given back: the master holds instead).
RESTORABLE_MASTER_MODES = ('imitate', 'teleop', 'hold')


class Tinman(Node):
    """The TINMAN node."""

    #: Seconds after an unanswered wake before TINMAN tries it again (see ``_retry_wake``).
    RETRY_WAKE_AFTER = 5.0

    @property
    def behaviour(self) -> str:
        """The current behaviour; a change is published on ``state`` at the next tick."""
        return self._behaviour

    @behaviour.setter
    def behaviour(self, value: str) -> None:
        if value != getattr(self, '_behaviour', None):
            self._state_changed = True
        self._behaviour = value

    def __init__(self, **kwargs) -> None:
        super().__init__('tinman', **kwargs)
        self.scenario = get_scenario(declare(self, 'scenario', '2d', 'Scenario.',
                                             choices=SCENARIO_NAMES, read_only=True))
        self.model_kind = declare(self, 'model_kind', 'maxmin_mbms',
                                  'Model trained after watch/learn and used to follow.',
                                  choices=MODEL_KINDS)
        self.train_epochs = declare(self, 'train_epochs', 3000,
                                    'Epochs for the classic model (the thesis ran 8000).',
                                    (1, 100000))
        self.n_poses = declare(self, 'n_poses', 97 if self.scenario.name == '2d' else 175,
                               'Teaching poses (97 in 2D, 175 in 3D in the thesis).',
                               (2, 10000))
        self.n_test = declare(self, 'n_test', 9, 'Teaching poses held out for test.',
                              (0, 9999))
        self.pose_seed = declare(self, 'pose_seed', 0, 'Seed of the teaching poses\' jitter.',
                                 (0, 2**31 - 1))
        self.auto_train = declare(self, 'auto_train', True,
                                  'Train model_kind when learn/watch ends.')
        self.follow_mode = declare(self, 'follow_mode', 'open_loop', 'Follow mode.',
                                   choices=FOLLOW_MODES)
        self.follow_gain = declare(self, 'follow_gain', 0.5,
                                   'Closed-loop gain on the command difference.', (0.01, 1.0))
        self.memory_dir = declare(self, 'memory_dir', '',
                                  'Directory of the memories (sleep writes, wake reads).',
                                  read_only=True)
        wake_on_start = declare(self, 'wake_on_start', True,
                                'Wake with the saved memories at start-up, if any.',
                                read_only=True)
        self.pos_tol = declare(self, 'settle_tolerance', 0.01,
                               'Joint error under which a pose is reached (rad, m).',
                               (1e-4, 0.5))
        self.vel_tol = declare(self, 'settle_speed', 0.03,
                               'Joint speed under which the arm is at rest (rad/s).',
                               (1e-4, 1.0))
        self.settle_time = declare(self, 'settle_time', 0.1,
                                   'Time at rest before a pose counts as reached (s).',
                                   (0.0, 5.0))
        self.match_tol = declare(
            self, 'imitation_match_tolerance', 0.01,
            'Watch: a ready from the master counts for a pose only when the posture it copied '
            'is this close to the pose (normalised command units; 0.01 = 1.8 deg).',
            (1e-4, 0.2))
        self.phase_timeout = declare(self, 'phase_timeout', 15.0,
                                     'Give up a pose step after this long (s).', (0.5, 600.0))
        self.live_n = declare(self, 'live_test_poses', 0,
                              'Live test: poses the master takes; 0 = the held-out poses of '
                              'the teaching plan, N = N poses of a test plan (seed '
                              'pose_seed + 1).', (0, 10000))
        self.repeat_max = declare(self, 'repeat_max', 12000,
                                  'Most commands the repeat buffer keeps (the newest; 10 min '
                                  'at 20 Hz).', (1, 10**7))
        self.service_wait = declare(self, 'service_wait', 30.0,
                                    'How long wake waits for the neuron\'s load service to '
                                    'appear (a restarted TINMAN or graph) (s).', (0.0, 600.0))
        rate = declare(self, 'rate', 50.0, 'State machine rate (Hz).', (1.0, 500.0),
                       read_only=True)
        self.heartbeat = 1.0 / declare(self, 'command_rate', 10.0,
                                       'Rate at which a held command is repeated (Hz).',
                                       (1.0, 100.0), read_only=True)
        enforce_choices(self, {'model_kind': MODEL_KINDS, 'follow_mode': FOLLOW_MODES})
        apply_changes(self, {
            'model_kind': 'model_kind', 'train_epochs': 'train_epochs', 'n_poses': 'n_poses',
            'n_test': 'n_test', 'pose_seed': 'pose_seed', 'auto_train': 'auto_train',
            'follow_mode': self._set_follow_mode, 'follow_gain': 'follow_gain',
            'settle_tolerance': 'pos_tol', 'settle_speed': 'vel_tol',
            'settle_time': 'settle_time', 'imitation_match_tolerance': 'match_tol',
            'phase_timeout': 'phase_timeout', 'repeat_max': 'repeat_max',
            'service_wait': 'service_wait', 'live_test_poses': 'live_n'})

        self.envelope = commands.command_range(self.scenario.name)
        self.apprentice_names = None
        self._behaviour = 'idle'
        self.memory = TinmanMemory(scenario=self.scenario.name, follow_mode=self.follow_mode)
        self.repeat = RepeatBuffer()
        self.store = MemoryStore(self.memory_dir) if self.memory_dir else None
        self.status = 'idle'
        self.progress = 0.0
        self.counts = (0, 0)
        # a wake the neuron did not answer (it was restarting, or not yet discovered): the
        # generation it could not load, and when. Until a wake succeeds, and unless it has
        # been taught since, TINMAN refuses to sleep (its newborn memories would become the
        # newest generation, and the learned ones would be pruned after two more saves) and
        # tries the wake again once the neuron's load service is there.
        self._unloaded: str | None = None
        self._unloaded_at = 0.0
        self._taught_since = False
        self.last_eval = None
        self.current_cmd: np.ndarray | None = None
        self._last_sent = 0.0
        self._q = None
        self._qd = None
        #: the master's last "ready": (stamp, copied posture, still_since) in s
        self._imitation_done: tuple[float, np.ndarray, float] = (0.0, np.zeros(0), 0.0)
        self._eyes: dict[str, EyeImage | None] = {'master': None, 'own': None}
        self._own_pred: np.ndarray | None = None
        self._follow_since = 0.0
        self._pending = None
        self._task = None
        self._state_changed = True
        #: the master's newest posture: (positions, speeds) of shoulder, elbow[, zed]
        self._master_q: tuple[np.ndarray, np.ndarray] | None = None
        self._master_sent: tuple[float, np.ndarray] | None = None
        self.master_names = tuple(f'{self.scenario.master_arm}_{j}'
                                  for j in ('shoulder', 'elbow', 'zed')[
                                      :self.scenario.n_commands])
        #: errors of the last live test (:func:`~eye_arm_nodes.cores.tinman_core.reading_errors`)
        self.last_live: dict | None = None

        self.cmd_pub = self.create_publisher(ArmCommand, '/apprentice/command', 10)
        self.master_cmd_pub = self.create_publisher(ArmCommand, '/master/command', 10)
        self.state_pub = self.create_publisher(TinmanState, 'state', 10)
        self.create_subscription(JointState, '/apprentice/joint_states', self.on_joints,
                                 1)   # the newest posture: settle tests need no backlog
        self.create_subscription(ImitationDone, '/master/imitation_done',
                                 self.on_imitation_done, 10)
        self.create_subscription(EyeImage, '/eye_arm/master_eye',
                                 lambda m: self._on_eye('master', m), 10)
        self.create_subscription(EyeImage, '/eye_arm/own_eye',
                                 lambda m: self._on_eye('own', m), 10)
        self.create_subscription(ArmCommand, '/eye_arm/master_command', self.on_master_command,
                                 10)
        self.create_subscription(ArmCommand, '/eye_arm/own_command', self.on_own_command, 10)
        self.create_subscription(JointState, '/master/joint_states', self.on_master_joints, 1)
        self.create_subscription(ParameterEvent, '/parameter_events', self.on_parameter_event,
                                 qos_profile_parameter_events)
        self.srv_clients = {
            'add': self.create_client(AddExample, '/eye_arm/add_example'),
            'train': self.create_client(TrainModel, '/eye_arm/train'),
            'evaluate': self.create_client(Evaluate, '/eye_arm/evaluate'),
            'save': self.create_client(SaveMemory, '/eye_arm/save'),
            'load': self.create_client(LoadMemory, '/eye_arm/load'),
            'home': self.create_client(MoveHome, '/apprentice/move_home'),
            'master_mode': self.create_client(SetBehaviour, '/master/set_mode'),
        }
        self.create_service(SetBehaviour, 'set_behaviour', self.on_set_behaviour)
        self.create_service(SaveMemory, 'save_memory', self.on_save_memory)
        self.create_service(LoadMemory, 'load_memory', self.on_load_memory)
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(0.2, self.publish_state)
        self.get_logger().info(f'TINMAN awake ({self.scenario.name}, model {self.model_kind}, '
                               f'memory {self.memory_dir or "none"})')
        if wake_on_start and self.store is not None and self.store.candidates()[0]:
            self._start('wake')

    # ------------------------------------------------------------------ helpers
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _send(self, cmd: np.ndarray) -> None:
        self.current_cmd = np.asarray(cmd, dtype=float)
        self.cmd_pub.publish(array_to_command(ArmCommand, self.current_cmd,
                                              self.get_clock().now().to_msg()))
        self._last_sent = self._now()

    def _call(self, name: str, request):
        client = self.srv_clients[name]
        if not client.service_is_ready():
            raise RuntimeError(f'service {client.srv_name} is not available')
        return client.call_async(request)

    def _log(self, text: str, warn: bool = False) -> None:
        self.status = text
        # two call sites: rclpy refuses one call site that logs at two severities
        if warn:
            self.get_logger().warning(text)
        else:
            self.get_logger().info(text)

    # ------------------------------------------------------------------ inputs
    def on_joints(self, msg: JointState) -> None:
        """Keep the apprentice's latest joint positions and speeds."""
        names = self.apprentice_names or tuple(
            n for n in msg.name if n.startswith('apprentice_'))
        try:
            if not names:
                raise ValueError(f'joint state names no apprentice_ joint: {list(msg.name)}')
            self._q = joint_state_positions(msg, names)
            self._qd = np.asarray(msg.velocity, dtype=float)
            self.apprentice_names = names
        except ValueError as exc:
            self.get_logger().warning(f'dropped joint state: {exc}', throttle_duration_sec=5.0)
            return
        self._kick('move')

    def on_imitation_done(self, msg: ImitationDone) -> None:
        """The master says it has copied a posture (the one it names)."""
        copied = np.asarray(msg.copied, dtype=float)
        if copied.size not in (2, 3) or not np.all(np.isfinite(copied)):
            self.get_logger().warning(
                f'dropped imitation_done: copied must hold 2 or 3 finite normalised values, '
                f'got {copied.tolist()}', throttle_duration_sec=5.0)
            return
        self._imitation_done = (stamp_to_seconds(msg.header.stamp), copied,
                                stamp_to_seconds(msg.still_since))
        self._kick('imitate')

    def _on_eye(self, which: str, msg: EyeImage) -> None:
        self._eyes[which] = msg
        self._kick('look')

    def _kick(self, phase: str) -> None:
        """Advance teaching now when the event its current phase waits for arrives.

        The timer alone would add up to one period to every phase of every pose.
        """
        task = self._task
        if self.behaviour in ('learn', 'watch') and task is not None and \
                task.get('phase') == phase:
            self.on_tick()

    def on_own_command(self, msg: ArmCommand) -> None:
        """Model's command for the robot's own arm image (closed-loop follow)."""
        try:
            self._own_pred = command_to_array(msg, use_z=self.scenario.n_commands == 3)
        except ValueError:
            self._own_pred = None

    def on_master_joints(self, msg: JointState) -> None:
        """Keep the master's newest posture (a live test compares the readings with it)."""
        try:
            q = joint_state_positions(msg, self.master_names)
        except ValueError as exc:
            self.get_logger().warning(f'dropped master joint state: {exc}',
                                      throttle_duration_sec=5.0)
            return
        index = {name: k for k, name in enumerate(msg.name)}
        speed = np.array([msg.velocity[index[n]] for n in self.master_names], dtype=float) \
            if len(msg.velocity) == len(msg.name) else np.zeros(0)
        self._master_q = (q, speed)

    def on_parameter_event(self, msg: ParameterEvent) -> None:
        """The neuron's ``active_model`` changed (a training, a ``ros2 param set``, a load)."""
        if msg.node != NEURON_NODE:
            return
        for parameter in (*msg.new_parameters, *msg.changed_parameters):
            if parameter.name == 'active_model':
                kind = parameter.value.string_value
                if kind != self.memory.model_kind:
                    self.memory.model_kind = kind
                    self._state_changed = True
                    self.get_logger().info(f'the neuron\'s active model is now '
                                           f'{kind or "none"}')

    def on_master_command(self, msg: ArmCommand) -> None:
        """Follow: one step per master image, at the camera rate. Test: keep the reading."""
        if self.behaviour not in ('follow', 'test'):
            return
        try:
            master = command_to_array(msg, use_z=self.scenario.n_commands == 3)
        except ValueError as exc:
            self.get_logger().warning(f'dropped master command: {exc}',
                                      throttle_duration_sec=5.0)
            return
        if self.behaviour == 'test':
            # a live test takes the first reading of an image taken once the master was at
            # rest in its pose: checked as each arrives (the newest may be a late, older one)
            task, stamp = self._task or {}, stamp_to_seconds(msg.header.stamp)
            if task.get('phase') == 'read' and 'reading' not in task and \
                    stamp >= task['look_from']:
                task['reading'] = (stamp, master)
            return
        env = self.envelope
        mode = self.follow_mode
        if mode == 'closed_loop' and self._own_pred is not None \
                and self.current_cmd is not None:
            cmd = closed_loop_command(self.current_cmd, master, self._own_pred,
                                      self.follow_gain, env)
        else:
            cmd = np.clip(master, env[:, 0], env[:, 1])
            if mode == 'closed_loop' and \
                    self._now() - self._follow_since > 1.0:   # not just its first frames
                mode = 'open_loop: no own_command'   # e.g. two master views, one own view
                self.get_logger().warning(
                    'closed_loop follow without an own_command from the neuron (it gives '
                    'none when the own camera\'s eye does not fit the model): following '
                    'open-loop', throttle_duration_sec=10.0)
        self._send(cmd)
        self.repeat.append(self._now(), cmd)
        self.repeat.trim(self.repeat_max)   # a long follow keeps its last repeat_max commands
        self.status = f'following ({mode}), {counted(len(self.repeat), "command")}'

    # ------------------------------------------------------------------ services
    def _set_follow_mode(self, mode: str) -> None:
        """Follow open- or closed-loop from now on (and remember it in the memories)."""
        self.follow_mode = mode
        self.memory.follow_mode = mode

    def _choose_follow_mode(self, mode: str) -> None:
        """A follow mode chosen by a behaviour request or a memory: the parameter says it too."""
        if mode in FOLLOW_MODES and mode != self.get_parameter('follow_mode').value:
            self.set_parameters([Parameter('follow_mode', value=mode)])  # applies it
        self._set_follow_mode(mode)

    def on_set_behaviour(self, request, response):
        """Switch behaviour (the work itself happens in the timer)."""
        response.previous = self.behaviour
        behaviour, mode = request.behaviour, request.mode
        if behaviour not in BEHAVIOURS:
            response.success = False
            response.message = f'unknown behaviour {behaviour!r}; accepted: ' + ', '.join(
                BEHAVIOURS)
            return response
        recording = test_mode = ''
        if behaviour == 'repeat' and mode:
            recording, mode = mode, ''  # repeat a recorded follow: mode names the MCAP file
        elif behaviour == 'test':
            test_mode, mode = mode or 'offline', ''
            if test_mode not in TEST_MODES:
                response.success = False
                response.message = f'unknown test mode {test_mode!r}; accepted: ' + \
                    ', '.join(TEST_MODES)
                return response
        if mode and mode not in FOLLOW_MODES:
            response.success = False
            response.message = f'unknown follow mode {mode!r}; accepted: ' + ', '.join(
                FOLLOW_MODES)
            return response
        if mode:
            self._choose_follow_mode(mode)
        try:
            if recording:
                from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
                self.repeat = repeat_buffer_from_recording(recording,
                                                           self.scenario.n_commands)
                self.get_logger().info(f'loaded {len(self.repeat)} commands of the follow '
                                       f'recorded in {recording}')
            self._start(behaviour, test_mode=test_mode)
        except (RuntimeError, ValueError) as exc:
            response.success, response.message = False, str(exc)
            return response
        self.publish_state()   # at once: a recording sees the change before its commands
        response.success, response.message = True, self.status
        return response

    def on_save_memory(self, request, response):
        """Same as the sleep behaviour, without moving (path must be empty: memory_dir)."""
        return self._memory_service(request, response, 'sleep')

    def on_load_memory(self, request, response):
        """Same as the wake behaviour."""
        return self._memory_service(request, response, 'wake')

    def _memory_service(self, request, response, behaviour):
        if request.path and request.path != self.memory_dir:
            response.success = False
            response.message = f'memories live in memory_dir ({self.memory_dir!r}); leave ' \
                               'path empty or set memory_dir'
            return response
        try:
            self._start(behaviour, move_home=False)
            response.success, response.message = True, self.status
        except (RuntimeError, ValueError) as exc:
            response.success, response.message = False, str(exc)
        response.path = self.memory_dir
        response.age = self.memory.age
        return response

    # ------------------------------------------------------------------ behaviours
    def _start(self, behaviour: str, move_home: bool = True, test_mode: str = 'offline') -> None:
        if behaviour in ('sleep', 'wake') and self.store is None:
            raise ValueError(f'{behaviour} needs the memory_dir parameter to name a directory')
        if behaviour == 'sleep' and self._unloaded is not None and not self._taught_since:
            raise ValueError(f'sleep refused: the memories of {self._unloaded} on disk were '
                             'never loaded (the neuron did not answer the wake); saving now '
                             'would put these newborn memories over them. Wake first '
                             '(behaviour wake); the memories on disk are kept')
        live = None
        if behaviour == 'test' and test_mode == 'live':
            live = self._live_test_plan()   # refuses before anything changes
        if behaviour in ('learn', 'watch'):
            self._taught_since = True
        if self.behaviour == 'follow' and behaviour != 'follow':
            self._log(f'follow ended: {counted(len(self.repeat), "command")} to repeat')
        self._give_master_back()
        self._task = None
        self._pending = None
        self.progress = 0.0
        if behaviour in ('learn', 'watch'):
            pose_list = poses.teaching_poses(self.scenario.name, self.n_poses,
                                             seed=self.pose_seed)
            self._task = {'plan': split_poses(pose_list, min(self.n_test, self.n_poses - 2)),
                          'i': 0, 'phase': 'move', 't': self._now(), 'added': 0,
                          'adding': []}
            self.behaviour = behaviour
            self._log(f'{behaviour}: {self.n_poses} poses, {self.n_test} held out')
        elif behaviour == 'follow':
            self.repeat.clear()
            self.behaviour = 'follow'
            self._follow_since = self._now()
            self._log(f'following the master ({self.follow_mode})')
        elif behaviour == 'repeat':
            if not len(self.repeat):
                raise ValueError('nothing to repeat: follow something first')
            self._task = {'t0': self._now()}
            self.behaviour = 'repeat'
            self._log(f'repeating {counted(len(self.repeat), "command")}')
        elif behaviour == 'test' and live is not None:
            self._task = {'live': True, 'plan': live, 'i': 0, 'phase': 'master_mode',
                          'readings': [], 'actual': [], 'skipped': 0}
            self.behaviour = 'test'
            self._log(f'live test: the master takes {counted(len(live), "pose")}, the '
                      f'apprentice reads each with {self.memory.model_kind}')
        elif behaviour == 'test':
            self._task = {'phase': 'evaluate'}
            self.behaviour = 'test'
            self._log('testing on the held-out examples (offline)')
        elif behaviour == 'sleep':
            self._task = {'phase': 'home' if move_home else 'save'}
            self.behaviour = 'sleep'
            self._log('going to sleep')
        elif behaviour == 'wake':
            self._task = {'phase': 'load'}
            self.behaviour = 'wake'
            self._log('waking up')
        else:
            self.behaviour = 'idle'
            self._log('idle')

    def on_tick(self) -> None:
        """Advance the current behaviour."""
        try:
            if self.behaviour in ('learn', 'watch'):
                self._tick_teach()
            elif self.behaviour == 'repeat':
                self._tick_repeat()
            elif self.behaviour == 'test' and self._task.get('live'):
                self._tick_live_test()
            elif self.behaviour == 'test':
                self._tick_test()
            elif self.behaviour == 'sleep':
                self._tick_sleep()
            elif self.behaviour == 'wake':
                self._tick_wake()
            elif self.behaviour == 'idle' and self._unloaded is not None:
                self._retry_wake()
        except (RuntimeError, OSError, ValueError) as exc:  # a neighbour is missing, a
            # file cannot be written, a value is refused: report, go idle, stay alive
            self._log(f'{self.behaviour} stopped: {exc}', warn=True)
            if self.behaviour == 'wake':
                self._wake_unanswered()
            if self._task and self._task.get('staging') is not None and self.store:
                self.store.abort(self._task['staging'])
            self.behaviour, self._task = 'idle', None
        held = self.behaviour in ('learn', 'watch', 'repeat', 'sleep')
        if held and self.current_cmd is not None and \
                self._now() - self._last_sent >= self.heartbeat:
            self._send(self.current_cmd)
        if self._state_changed:
            self.publish_state()

    def _tick_teach(self) -> None:
        task = self._task
        plan, i = task['plan'], task['i']
        now = self._now()
        if task['phase'] == 'train':
            self._tick_train(task)
            return
        self._collect_added(task)
        if i >= len(plan):
            if task['adding'] and now - task['t'] <= self.phase_timeout:
                return          # the last examples are still being stored
            if task['adding']:
                self._log(f'{len(task["adding"])} example(s) not acknowledged in '
                          f'{self.phase_timeout:.0f} s', warn=True)
            self.progress = 1.0
            self._log(f'{self.behaviour} done: {task["added"]} examples stored')
            if self.auto_train:
                task['phase'] = 'train'
                task['future'] = None
            else:
                self.behaviour, self._task = 'idle', None
            return
        pose, which = plan[i]
        self.progress = i / len(plan)
        if now - task['t'] > self.phase_timeout:
            self._log(f'pose {i + 1}: no progress in {task["phase"]} for '
                      f'{self.phase_timeout:.0f} s, skipped', warn=True)
            self._next_pose(task)
            return
        if task['phase'] == 'move':
            if self.current_cmd is None or not np.array_equal(self.current_cmd, pose):
                self._send(pose)
                task['still_since'] = None
                task['moved_at'] = now
            if self._q is None or self.apprentice_names is None:
                return
            idx = [self.apprentice_names.index(f'apprentice_{j}')
                   for j in ('shoulder', 'elbow', 'zed')[:len(pose)]]
            target = commands.to_joint('rtx', pose)
            qd = self._qd[idx] if self._qd is not None and len(self._qd) == len(self._q) \
                else np.zeros(0)
            if arm_settled(self._q[idx], target, qd, self.pos_tol, self.vel_tol):
                task['still_since'] = task.get('still_since') or now
                if now - task['still_since'] >= self.settle_time:
                    task['settled_at'] = now
                    # learning on its own arm: an image of it at rest at the pose will do
                    task['look_from'] = task['still_since']
                    task['phase'] = 'imitate' if self.behaviour == 'watch' else 'look'
                    task['t'] = now
            else:
                task['still_since'] = None
        elif task['phase'] == 'imitate':
            # the master's "ready" for this pose: said after the move began and naming this
            # posture (it may come before TINMAN judged its own arm settled: the person
            # watches the arm too; a late ready for the previous posture must not count)
            stamp, copied, still_since = self._imitation_done
            moved_at = task.get('moved_at', task['settled_at'])
            if stamp > moved_at:
                if copied.size == len(pose) and np.abs(copied - pose).max() <= self.match_tol:
                    # an image of the master at rest in its copy will do: stamped at or after
                    # the still_since it names (after the ready when it names none)
                    task['look_from'] = max(still_since, moved_at) if 0.0 < still_since <= \
                        stamp else float(np.nextafter(stamp, np.inf))
                    task['phase'], task['t'] = 'look', now
                elif task.get('mismatch') != stamp:
                    task['mismatch'] = stamp
                    self.get_logger().warning(
                        f'pose {i + 1}: the master copied {np.round(copied, 4).tolist()}, not '
                        f'the pose {np.round(pose, 4).tolist()}; waiting for its ready')
        elif task['phase'] == 'look':
            which_eye = 'master' if self.behaviour == 'watch' else 'own'
            eye = self._eyes[which_eye]
            if eye is not None and stamp_to_seconds(eye.header.stamp) >= task['look_from']:
                example = TrainingExample(
                    eye=eye, command=array_to_command(ArmCommand, pose),
                    arm=self.scenario.master_arm if which_eye == 'master' else 'apprentice',
                    camera=self.scenario.master_camera if which_eye == 'master'
                    else self.scenario.own_camera)
                example.header.stamp = eye.header.stamp
                # the look is taken: move on to the next pose while the neuron stores it
                future = self._call('add', AddExample.Request(example=example, set=which))
                task['adding'].append((i, which, future))
                future.add_done_callback(lambda _f: self._kick('move'))
                self._next_pose(task)

    def _collect_added(self, task) -> None:
        """Count the examples the neuron has acknowledged, in the order they were sent."""
        while task['adding'] and task['adding'][0][2].done():
            i, which, future = task['adding'].pop(0)
            result = future.result()
            if result is not None and result.success:
                task['added'] += 1
                self.counts = (result.n_train, result.n_test)
                self.status = (f'{self.behaviour}: pose {i + 1}/{len(task["plan"])} stored, '
                               f'{result.n_train}+{result.n_test} examples')
            else:
                self._log(f'pose {i + 1}: example refused: '
                          f'{getattr(result, "message", "no answer")}', warn=True)

    def _next_pose(self, task) -> None:
        task['i'] += 1
        task['phase'], task['t'] = 'move', self._now()
        task.pop('look_from', None)
        task.pop('moved_at', None)

    def _tick_train(self, task) -> None:
        if task['future'] is None:
            request = TrainModel.Request(model_kind=self.model_kind)
            if self.model_kind == 'classic':
                request.option_names, request.option_values = ['epochs'], [
                    float(self.train_epochs)]
            task['future'] = self._call('train', request)
            self._log(f'training {self.model_kind}')
            return
        if task['future'].done():
            result = task['future'].result()
            if result is not None and result.success:
                self.memory.epoch += int(result.epochs)
                self.memory.model_kind = self.model_kind
                self._log(f'{result.message}; train RMSE '
                          f'{si_text(result.joints, result.rmse_si)}')
            else:
                self._log(f'training failed: {getattr(result, "message", "no answer")}',
                          warn=True)
            self.behaviour, self._task = 'idle', None

    def _tick_repeat(self) -> None:
        cmd = self.repeat.command_at(self._now() - self._task['t0'])
        if cmd is None:
            self._log(f'repeat done ({counted(len(self.repeat), "command")})')
            self.behaviour, self._task = 'idle', None
            return
        self.progress = (self._now() - self._task['t0']) / max(self.repeat.arrays()[0][-1],
                                                               1e-9)
        if self.current_cmd is None or not np.array_equal(cmd, self.current_cmd):
            self._send(cmd)

    def _tick_test(self) -> None:
        task = self._task
        if task['phase'] == 'evaluate':
            task['future'] = self._call('evaluate', Evaluate.Request(set='test'))
            task['phase'] = 'wait'
        elif task['future'].done():
            result = task['future'].result()
            if result is not None and result.success:
                self.last_eval = result
                self._log(f'test (offline): {result.message}; RMSE '
                          f'{si_text(result.joints, result.rmse_si)}')
            else:
                self._log(f'test failed: {getattr(result, "message", "no answer")}', warn=True)
            self.behaviour, self._task = 'idle', None

    def _waited_too_long(self, task, what: str) -> bool:
        """Whether a pending service answer has taken longer than ``phase_timeout``."""
        if self._now() - task.setdefault('since', self._now()) <= self.phase_timeout:
            return False
        self._log(f'{self.behaviour}: no answer to {what} in {self.phase_timeout:.0f} s; '
                  'memories unchanged', warn=True)
        if self.behaviour == 'wake':
            self._wake_unanswered()
        if task.get('staging') is not None:
            self.store.abort(task['staging'])
        self.behaviour, self._task = 'idle', None
        return True

    def _wake_unanswered(self) -> None:
        """A wake ends because the neuron did not answer: remember what stays unloaded."""
        path = (self._task or {}).get('path')
        if path is None and self.store is not None:
            candidates = self.store.candidates()[0]
            path = candidates[0] if candidates else None
        if path is not None:
            self._unloaded, self._unloaded_at = Path(path).name, self._now()
            self._taught_since = False

    def _retry_wake(self) -> None:
        """Idle after an unanswered wake: wake again once the neuron's load is there."""
        if self._taught_since or self._now() - self._unloaded_at < self.RETRY_WAKE_AFTER:
            return
        if self.srv_clients['load'].service_is_ready():
            self._log(f'the neuron\'s load service is there: waking again for '
                      f'{self._unloaded}')
            self._start('wake')

    def _tick_sleep(self) -> None:
        task = self._task
        phase = task['phase']
        if phase == 'home':
            task['future'] = self._call('home', MoveHome.Request(pose='home'))
            task['phase'], task['since'] = 'homing', self._now()
        elif phase == 'homing':
            if task['future'].done():
                self.current_cmd = None
                task['phase'] = 'save'
            elif self._waited_too_long(task, 'move_home'):
                return
        elif phase == 'save':
            task['staging'] = self.store.begin()
            task['future'] = self._call('save', SaveMemory.Request(path=str(task['staging'])))
            task['phase'], task['since'] = 'saving', self._now()
        elif phase == 'saving' and not task['future'].done():
            self._waited_too_long(task, 'the neuron\'s save')
        elif phase == 'saving':
            result = task['future'].result()
            if result is None or not result.success:
                self.store.abort(task['staging'])
                self._log(f'sleep: the neuron could not save: '
                          f'{getattr(result, "message", "no answer")}; memories unchanged',
                          warn=True)
                self.behaviour, self._task = 'idle', None
                return
            memory = TinmanMemory(**{**self.memory.__dict__, 'age': self.memory.age + 1})
            memory.save(task['staging'] / TINMAN_FILE)
            self.repeat.save(task['staging'] / REPEAT_FILE)
            path = self.store.commit(task['staging'])
            task['staging'] = None
            self.memory = memory
            self._log(f'asleep: memories saved in {path.name}, age {memory.age}')
            self.behaviour = 'sleep'
            task['phase'] = 'asleep'

    def _tick_wake(self) -> None:
        """Load the newest generation that loads completely (CURRENT, then older ones)."""
        task = self._task
        if task['phase'] == 'load':
            waited = self._now() - task.setdefault('started', self._now())
            if not self.srv_clients['load'].service_is_ready() and waited < self.service_wait:
                self.status = 'waking up: waiting for the neuron'
                return   # just started, or the neuron restarts: discovery takes a moment
            if 'candidates' not in task:
                task['candidates'], problems = self.store.candidates()
                for problem in problems:
                    self._log(f'wake: {problem}; trying the generations on disk', warn=True)
                if not task['candidates']:
                    self._unloaded = None
                    self._log('wake: no memories yet; starting newborn (age 0)'
                              if not problems else
                              'wake refused: no generation on disk; keeping the present '
                              'memories', warn=bool(problems))
                    self.behaviour, self._task = 'idle', None
                    return
            if not task['candidates']:
                self._unloaded = None
                self._log('wake refused: no generation loads completely; keeping the '
                          'present memories', warn=True)
                self.behaviour, self._task = 'idle', None
                return
            current = task['candidates'].pop(0)
            try:  # read our own files first: refuse before touching the neuron
                task['memory'] = TinmanMemory.load(current / TINMAN_FILE)
                task['repeat'] = RepeatBuffer.load(current / REPEAT_FILE)
            except ValueError as exc:
                self._log(f'wake refused {current.name}: {exc}', warn=True)
                return  # next tick tries the previous generation
            task['future'] = self._call('load', LoadMemory.Request(path=str(current)))
            task['phase'], task['path'], task['since'] = 'loading', current, self._now()
        elif task['phase'] == 'loading' and not task['future'].done():
            now = self._now()
            if now - task['since'] > self.phase_timeout and \
                    now - task['started'] < self.service_wait:
                # a neuron that has just (re)started may miss a request: ask again
                self.get_logger().warning(
                    f'wake: no answer to the neuron\'s load in {self.phase_timeout:.0f} s; '
                    'asking again')
                task['future'] = self._call('load', LoadMemory.Request(path=str(task['path'])))
                task['since'] = now
            else:
                self._waited_too_long(task, 'the neuron\'s load')
        elif task['phase'] == 'loading':
            result = task['future'].result()
            if result is not None and result.success:
                self.memory, self.repeat = task['memory'], task['repeat']
                self._choose_follow_mode(self.memory.follow_mode)
                self.counts = (result.n_train, result.n_test)
                self._unloaded = None
                self._log(f'awake with memories of {task["path"].name}: age '
                          f'{self.memory.age}, {result.n_train}+{result.n_test} examples, '
                          f'{len(self.repeat)} commands to repeat')
                self.behaviour, self._task = 'idle', None
            else:
                self._log(f'wake refused {task["path"].name} by the neuron: '
                          f'{getattr(result, "message", "no answer")}', warn=True)
                task['phase'] = 'load'  # next tick tries the previous generation

    # ------------------------------------------------------------------ live test
    def _live_test_plan(self) -> np.ndarray:
        """The poses of a live test; ``ValueError`` when one cannot be run now."""
        if not self.memory.model_kind:
            raise ValueError('a live test needs a trained model: watch or learn first, or '
                             'train one with the /eye_arm/train service')
        if not self.srv_clients['master_mode'].service_is_ready():
            raise ValueError('a live test needs the master: its set_mode service '
                             '(/master/set_mode) is not available')
        teaching = poses.teaching_poses(self.scenario.name, self.n_poses, seed=self.pose_seed)
        fresh = poses.teaching_poses(self.scenario.name, self.live_n,
                                     seed=self.pose_seed + 1) if self.live_n else None
        return live_test_poses(teaching, min(self.n_test, self.n_poses - 2), self.live_n,
                               fresh)

    def _give_master_back(self) -> None:
        """A live test that ends early gives the master back its mode (not waiting)."""
        task = self._task
        if task and task.get('live') and task.get('master_previous') and \
                self.srv_clients['master_mode'].service_is_ready():
            self.srv_clients['master_mode'].call_async(
                SetBehaviour.Request(behaviour=task['master_previous']))

    def _tick_live_test(self) -> None:
        """The master takes each test pose; the apprentice reads it live (Appendix I, 'h')."""
        task = self._task
        now = self._now()
        phase = task['phase']
        if phase == 'master_mode':
            task['future'] = self._call('master_mode', SetBehaviour.Request(behaviour='teleop'))
            task['phase'], task['since'] = 'master_moding', now
        elif phase == 'master_moding':
            if not task['future'].done():
                self._waited_too_long(task, 'the master\'s set_mode')
                return
            result = task['future'].result()
            if result is None or not result.success:
                self._log(f'live test refused by the master: '
                          f'{getattr(result, "message", "no answer")}', warn=True)
                self.behaviour, self._task = 'idle', None
                return
            previous = result.previous
            task['master_previous'] = previous if previous in RESTORABLE_MASTER_MODES \
                else 'hold'
            task['phase'], task['t'] = 'pose', now
        elif phase in ('pose', 'read'):
            self._tick_live_pose(task, now)
        elif phase == 'restore':
            task['future'] = self._call('master_mode', SetBehaviour.Request(
                behaviour=task['master_previous']))
            task['phase'], task['since'] = 'restoring', now
        elif phase == 'restoring':
            if not task['future'].done():
                self._waited_too_long(task, 'the master\'s set_mode')
                return
            self._end_live_test(task)

    def _tick_live_pose(self, task, now: float) -> None:
        plan, i = task['plan'], task['i']
        if i >= len(plan):
            task['phase'] = 'restore'
            return
        pose = plan[i]
        self.progress = i / len(plan)
        if now - task['t'] > self.phase_timeout:
            waiting = 'rest in it' if task['phase'] == 'pose' else 'reading'
            self._log(f'live test pose {i + 1}: no {waiting} in {self.phase_timeout:.0f} s, '
                      'skipped', warn=True)
            task['skipped'] += 1
            self._next_live_pose(task, now)
            return
        if task['phase'] == 'pose':
            sent = self._master_sent
            if sent is None or not np.array_equal(sent[1], pose) or \
                    now - sent[0] >= self.heartbeat:
                self.master_cmd_pub.publish(array_to_command(
                    ArmCommand, pose, self.get_clock().now().to_msg()))
                self._master_sent = (now, np.array(pose))
            if self._master_q is None:
                return
            q, speed = self._master_q
            target = commands.to_joint(self.scenario.master_kind, pose)
            if arm_settled(q, target, speed, self.pos_tol, self.vel_tol):
                task['still_since'] = task.get('still_since') or now
                if now - task['still_since'] >= self.settle_time:
                    task['look_from'], task['phase'] = task['still_since'], 'read'
            else:
                task['still_since'] = None
        else:
            reading = task.get('reading')
            if reading is None:
                return   # a reading of an image of the master at rest in the pose is needed
            actual = commands.to_normalized(self.scenario.master_kind, self._master_q[0])
            task['readings'].append(reading[1])
            task['actual'].append(actual)
            error = reading_errors(self.scenario.joints, [reading[1]], [actual])['mean']
            self.status = (f'live test: pose {i + 1}/{len(plan)} read, error '
                           f'{si_text(self.scenario.joints, error)}')
            self.get_logger().info(
                f'live test pose {i + 1}/{len(plan)}: the master holds '
                f'{np.round(actual, 3).tolist()}, the apprentice reads '
                f'{np.round(reading[1], 3).tolist()} (error '
                f'{si_text(self.scenario.joints, error)})')
            self._next_live_pose(task, now)

    def _next_live_pose(self, task, now: float) -> None:
        task['i'] += 1
        task['phase'], task['t'] = 'pose', now
        for key in ('still_since', 'look_from', 'reading'):
            task.pop(key, None)

    def _end_live_test(self, task) -> None:
        """Sum the readings up per joint; log them and say them in the status."""
        self.progress = 1.0
        skipped = f', {task["skipped"]} skipped' if task['skipped'] else ''
        if not task['readings']:
            self._log(f'live test: no pose read{skipped}', warn=True)
        else:
            errors = reading_errors(self.scenario.joints, task['readings'], task['actual'])
            self.last_live = errors
            self._log(f'live test ({self.memory.model_kind}, '
                      f'{counted(errors["n"], "pose")} read{skipped}): RMSE '
                      f'{si_text(self.scenario.joints, errors["rmse"])}; max '
                      f'{si_text(self.scenario.joints, errors["max"])}')
        self.behaviour, self._task = 'idle', None

    def publish_state(self) -> None:
        """Publish TINMAN's state."""
        self._state_changed = False
        msg = TinmanState(behaviour=self.behaviour, scenario=self.scenario.name,
                          follow_mode=self.follow_mode, model_kind=self.memory.model_kind,
                          age=self.memory.age, epoch=self.memory.epoch,
                          n_train=self.counts[0], n_test=self.counts[1],
                          n_repeat=len(self.repeat), progress=float(min(self.progress, 1.0)),
                          status=self.status)
        msg.header.stamp = self.get_clock().now().to_msg()
        self.state_pub.publish(msg)


def main(args=None) -> None:
    """Run the tinman node."""
    run_node(Tinman, args)

