"""eye_arm_neuron: the robot's eye and its eye-arm neurons.

Subscribes the master camera and the robot's own camera (sensor_msgs/Image, sensor-data QoS),
turns each image into the low-resolution eye, publishes it (``master_eye``, ``own_eye``,
apprentice_msgs/EyeImage) and, once a model is trained, the command the neurons give for it
(``master_command``, ``own_command``, apprentice_msgs/ArmCommand, stamped with the image's
time). Each eye also goes out as a standard image for any viewer (``master_eye_image``,
``own_eye_image``, sensor_msgs/Image of encoding 32FC1: rows x cols float32 cells in [0, 1],
1 = black, the cells of the EyeImage beside it, its stamp, and the frame_id of the camera's
images; of the first camera's for an eye of two stacked views). Services:
``add_example``, ``clear_examples``, ``train``, ``evaluate``, ``save``, ``load``. The
parameter ``active_model`` selects among the trained models (``train`` trains a kind and
makes it active; the parameter then says so, and every change is logged).

The training is also an action, ``train`` (apprentice_msgs/action/Train, beside the
``train`` service of the same name, which stays for its users; both run the same training).
Its goal is the TrainModel request; its feedback, at most every 0.2 s (and always the first
and the final epoch), the phase (``cross-validating fold k/K``, ``fitting``, or ``waiting for
the background refit``), the epochs done and asked of the fit that runs, its training RMSE
per joint in SI units and the time elapsed; its result the TrainModel response, with the
duration as builtin_interfaces/Duration. A cancel stops the training at its next epoch (the
classic model, maxt_frank's refinement) or cross-validation fold (the models that fit in one
pass): the goal ends CANCELED, the previously active model stays active and the examples
untouched. A goal that asks for something wrong (an unknown kind or option, epochs above
``max_epochs``, cv_folds out of range, too few examples) is accepted and ABORTED, its
result's message saying what was wrong and what is accepted. One training at a time: while
one runs (a goal's or a service call's), a new goal is rejected (the reason is logged; the
action protocol's goal response carries no text), so that a client learns at once that it
must wait or cancel rather than hold a goal that starts minutes later; a service call made
meanwhile waits for it, as service calls always waited for the training before them. With
``master_second_image_topic`` set, the master is seen by a second camera too (beyond the
thesis, e.g. ``master_side`` in 3D): each eye of the first camera waits for the second
camera's frame nearest to it in time (within ``view_sync_tolerance``; cores/view_sync.py), that
eye is stacked under the first camera's, and the pair is stamped with the older of the two
stamps. ``own_second_image_topic`` does the same for the robot's own arm (``apprentice_side``
in 3D), so that the model reads both arms alike. Run it in the ``/eye_arm`` namespace.

Online learning (``online_learning``, on by default; issue 18): every training example
added is learned at once by the one-pass fuzzy models, and the classic and RBF models
(``online_refit_kinds``) are refitted by a background worker on the newest examples, so the
neuron publishes commands before any training (the online model with the lowest
cross-validated error) and the models keep learning after it. ``learning_progress``
(apprentice_msgs/LearningProgress) publishes the running ``online_cv_folds``-fold
cross-validated RMSE per kind and joint after each example and each refit
(:mod:`eye_arm_nodes.cores.online` defines it).

One thread spins the node (rclpy's multi-threaded executor cost four times the CPU for the
same images). A training runs in a worker thread while images keep flowing; the services are
one mutually exclusive callback group, so they answer one at a time, each after the training
before it (an action goal's too); the action's feedback, made by the worker, is published
from the node's thread, all of it before the goal's result. The other services are short and
run on the node's thread (a save or a load, done while the arm rests, holds the images for
its file writes).
"""
from __future__ import annotations

import threading

from apprentice_msgs.action import Train
from apprentice_msgs.msg import ArmCommand, EyeImage, LearningProgress
from apprentice_msgs.srv import (
    AddExample,
    ClearExamples,
    Evaluate,
    LoadMemory,
    SaveMemory,
    TrainModel,
)
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rclpy.task import Future
from sensor_msgs.msg import Image

from eye_arm_nodes.cores.brain import (
    EyeArmBrain,
    counted,
    describe_known,
    parse_options,
)
from eye_arm_nodes.cores.example_journal import ExampleJournal, example_key
from eye_arm_nodes.cores.memory import MemoryStore, files_signature
from eye_arm_nodes.cores.online import ONLINE_CLASSIC_EPOCHS, REFIT_KINDS
from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
from eye_arm_nodes.cores.view_sync import View, ViewPairer
from eye_arm_nodes.nodes.conversions import (
    array_to_command,
    array_to_eye,
    command_to_array,
    eye_to_array,
    image_to_grey,
    progress_to_msg,
    stamp_to_seconds,
)
from eye_arm_nodes.nodes.params import declare
from eye_arm_nodes.nodes.spin import run_node
from eye_arm_nodes.nodes.train_action import TrainActionServer, eye_to_image
from fuzzy_core.eye_arm import MODEL_KINDS


class EyeArmNeuron(TrainActionServer, Node):
    """The eye-arm neuron node."""

    def __init__(self, **kwargs) -> None:
        super().__init__('eye_arm_neuron', **kwargs)
        self.scenario = get_scenario(declare(self, 'scenario', '2d', 'Scenario.',
                                             choices=SCENARIO_NAMES, read_only=True))
        rows = declare(self, 'eye_rows', 12, 'Eye rows (12 or 24 in the thesis).', (1, 256),
                       read_only=True)
        cols = declare(self, 'eye_cols', 16, 'Eye columns (16 or 32 in the thesis).', (1, 256),
                       read_only=True)
        offset = declare(self, 'soft_light_offset', 0.0,
                         'Background level the eye subtracts (0 = off).', (0.0, 0.99),
                         read_only=True)
        width = declare(self, 'image_width', 256, 'Accepted image width (pixels).', (1, 4096),
                        read_only=True)
        height = declare(self, 'image_height', 192, 'Accepted image height (pixels).',
                         (1, 4096), read_only=True)
        master_topic = declare(self, 'master_image_topic',
                               f'/{self.scenario.master_camera}/image_raw',
                               'Images of the master arm.', read_only=True)
        own_topic = declare(self, 'own_image_topic', f'/{self.scenario.own_camera}/image_raw',
                            'Images of the robot\'s own arm.', read_only=True)
        second_topic = declare(self, 'master_second_image_topic', '',
                               'Images of the master from a second camera, whose eye is '
                               'stacked under the first one\'s (\'\' = one camera).',
                               read_only=True)
        own_second_topic = declare(self, 'own_second_image_topic', '',
                                   'Images of the robot\'s own arm from a second camera (the '
                                   'same view as master_second_image_topic\'s of the master; '
                                   '\'\' = one camera).', read_only=True)
        self.view_sync = declare(self, 'view_sync_tolerance', 0.1,
                                 'Largest stamp difference of the two master views paired '
                                 'into one eye (s).', (0.001, 5.0), read_only=True)
        declare(self, 'active_model', '', 'Trained model used for predictions (train a kind '
                'with the train service first; empty only before any training).',
                choices=('', *MODEL_KINDS))
        self.max_epochs = declare(self, 'max_epochs', 100000,
                                  'Largest epochs / refine_epochs a train request may ask.',
                                  (1, 10**7), read_only=True)
        memory_dir = declare(self, 'memory_dir', '',
                             'TINMAN\'s memory directory: a (re)started neuron loads its '
                             'newest complete generation; empty = start empty.',
                             read_only=True)
        journal = declare(self, 'example_journal', '',
                          'File journalling every example stored (JSON lines), replayed at '
                          'start-up so that a killed neuron loses none; an example already '
                          'stored (same set and command) is not stored twice; empty = none.',
                          read_only=True)
        online = declare(self, 'online_learning', True,
                         'Learn each training example at once (one-pass fuzzy models) and '
                         'refit the online_refit_kinds in the background; false: models learn '
                         'only when trained.', read_only=True)
        refit_kinds = declare(self, 'online_refit_kinds', ','.join(REFIT_KINDS),
                              'Comma-separated batch kinds refitted in the background as '
                              'examples arrive (of: ' + ', '.join(REFIT_KINDS) + '; \'\' = '
                              'none).', read_only=True)
        cv_folds = declare(self, 'online_cv_folds', 5,
                           'Folds of the running cross-validation published on '
                           'learning_progress.', (2, 100), read_only=True)
        growth = declare(self, 'online_refit_growth', 1.25,
                         'A background refit is asked when the training examples have grown '
                         'by this factor since the last one (1: at every example; 1.25: at 2, '
                         '3, 4, 5, 7, 9, 11, 14, ... examples, a few fits\' worth of CPU over '
                         'a session instead of a fit per example).', (1.0, 100.0),
                         read_only=True)
        classic_epochs = declare(self, 'online_classic_epochs', ONLINE_CLASSIC_EPOCHS,
                                 'Epochs of the background refits of the classic model.',
                                 (1, 10**7), read_only=True)
        self.image_shape = (height, width)
        kinds = tuple(k.strip() for k in refit_kinds.split(',') if k.strip())
        unknown = [k for k in kinds if k not in REFIT_KINDS]
        if unknown:
            raise ValueError(f'online_refit_kinds: {", ".join(unknown)} cannot be refitted in '
                             'the background; accepted: ' + ', '.join(REFIT_KINDS))
        self.brain = EyeArmBrain(
            self.scenario.joints, rows, cols, offset,
            online={'refit_kinds': kinds, 'cv_folds': cv_folds, 'refit_growth': growth,
                    'options': {'classic': {'epochs': classic_epochs}},
                    'on_refit': self._refit_landed} if online else None)
        self.dropped = 0
        self._destroying = False
        #: ((directory, its files), brain revision) of the last load
        self._loaded: tuple | None = None
        # the two views of each arm, paired by stamp ('' = that arm has one camera)
        self.pairers = {arm: ViewPairer(self.view_sync)
                        for arm, topic in (('master', second_topic), ('own', own_second_topic))
                        if topic}
        self._size_warned: set[str] = set()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._on_parameters_set)

        self.pubs = {
            'master': (self.create_publisher(EyeImage, 'master_eye', 10),
                       self.create_publisher(ArmCommand, 'master_command', 10)),
            'own': (self.create_publisher(EyeImage, 'own_eye', 10),
                    self.create_publisher(ArmCommand, 'own_command', 10)),
        }
        # each eye also as a standard image (32FC1), for any image viewer
        self.image_pubs = {arm: self.create_publisher(Image, f'{arm}_eye_image', 10)
                           for arm in ('master', 'own')}
        #: the frame_id of each camera's images (the first camera's names a stacked eye)
        self._frame_ids: dict[str, str] = {}
        services = MutuallyExclusiveCallbackGroup()
        self._seen: set[str] = set()
        #: the training in progress (its worker thread completes it), or None
        self._training: Future | None = None
        self._init_train_action()   # the slot, the cancel, the feedback queue
        # wakes the executor when a training ends, so its service call answers at once
        self._trained = self.create_guard_condition(lambda: None)
        # a background refit landed (worker thread): publish the progress from the node's
        self._refitted = self.create_guard_condition(self.publish_progress)
        self.progress_pub = self.create_publisher(LearningProgress, 'learning_progress', 10)
        self.create_subscription(Image, master_topic, lambda m: self.on_image('master', m),
                                 qos_profile_sensor_data)
        self.create_subscription(Image, own_topic, lambda m: self.on_image('own', m),
                                 qos_profile_sensor_data)
        for arm, topic in (('master', second_topic), ('own', own_second_topic)):
            if topic:
                self.create_subscription(Image, topic,
                                         lambda m, arm=arm: self.on_image(arm + '_second', m),
                                         qos_profile_sensor_data)
        for srv_type, name, handler in (
                (AddExample, 'add_example', self.on_add_example),
                (ClearExamples, 'clear_examples', self.on_clear),
                (TrainModel, 'train', self.on_train),
                (Evaluate, 'evaluate', self.on_evaluate),
                (SaveMemory, 'save', self.on_save),
                (LoadMemory, 'load', self.on_load)):
            # one group: a training's call holds it (awaiting its worker) until it is done
            self.create_service(srv_type, name, handler, callback_group=services)
        self._start_train_action(Train)
        self.get_logger().info(f'eye-arm neuron up: eye {rows}x{cols}, joints '
                               f'{", ".join(self.scenario.joints)}, images {master_topic}'
                               f'{" + " + second_topic if second_topic else ""} and '
                               f'{own_topic}'
                               f'{" + " + own_second_topic if own_second_topic else ""}')
        if memory_dir:
            self._wake(MemoryStore(memory_dir))
        self.journal = ExampleJournal(journal) if journal else None
        self._journalled: set[tuple] = set()
        if self.journal is not None:
            self._replay_journal()

    def _replay_journal(self) -> None:
        """Store the examples of the journal that are not stored yet (start-up)."""
        for which in ('train', 'test'):
            for command in self.brain.memory.commands[which]:
                self._journalled.add(example_key(which, command))
        examples, problems = self.journal.replay()
        for problem in problems:
            self.get_logger().warning(f'example journal: {problem}')
        n = 0
        for which, eye, command, source in examples:
            if example_key(which, command) not in self._journalled:
                self.brain.add_example(which, eye, command, source)
                self._journalled.add(example_key(which, command))
                n += 1
        if n:
            self.get_logger().info(
                f'replayed {n} examples of the journal {self.journal.path.name}: '
                f'{self.brain.memory.count("train")} + {self.brain.memory.count("test")} '
                'examples')
            self.publish_progress()

    def _wake(self, store: MemoryStore) -> None:
        """Load the newest generation of ``store`` that loads completely (start-up)."""
        candidates, problems = store.candidates()
        for problem in problems:
            self.get_logger().warning(f'memory: {problem}')
        for path in candidates:
            try:
                self.brain.load(path)
            except (OSError, ValueError) as exc:
                self.get_logger().warning(f'memory {path.name} refused: {exc}')
                continue
            self.get_logger().info(
                f'woke with memory {path.name}: {self.brain.memory.count("train")} + '
                f'{self.brain.memory.count("test")} examples, models '
                f'{", ".join(sorted(self.brain.models)) or "none"}, active '
                f'{self.brain.active or "none"}')
            self._show_active()
            return
        if candidates:
            self.get_logger().warning('no memory generation loads completely; starting empty')

    def publish_progress(self) -> None:
        """Publish the online learner's progress (nothing with online learning off)."""
        if self.brain.learner is None:
            return
        brain = self.brain
        self.progress_pub.publish(progress_to_msg(
            LearningProgress, brain.learner.progress(), brain.joints, brain.spans_si,
            self.get_clock().now().to_msg(), brain.serving_kind()))

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        """Refuse an active model that is unknown or not trained (saying which it is)."""
        for p in parameters:
            if p.name != 'active_model':
                continue
            if not p.value:
                if self.brain.models:
                    return SetParametersResult(
                        successful=False, reason='active_model cannot be emptied once a '
                        'model is trained; trained: ' + ', '.join(sorted(self.brain.models)))
                continue
            problem = describe_known(p.value, self.brain.models)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
        return SetParametersResult(successful=True)

    def _on_parameters_set(self, parameters) -> None:
        """Apply and log accepted changes (a ``ros2 param set``, a training, a load)."""
        for p in parameters:
            if p.name == 'active_model' and p.value and p.value != self.brain.active:
                self.brain.select(p.value)
            self.get_logger().info(f'parameter {p.name} is now {p.value!r}')

    def _show_active(self) -> None:
        """Make the ``active_model`` parameter say the brain's active model (after a load)."""
        if self.get_parameter('active_model').value != self.brain.active:
            self.set_parameters([Parameter('active_model', value=self.brain.active)])

    def on_image(self, which: str, msg: Image) -> None:
        """Image -> eye -> (published) -> neurons -> (published) command."""
        try:
            grey = image_to_grey(msg, self.image_shape)
        except ValueError as exc:
            self.dropped += 1
            self.get_logger().warning(f'dropped {which} image ({self.dropped} dropped): {exc}',
                                      throttle_duration_sec=2.0)
            return
        if which not in self._seen:  # a (re)started neuron says when each camera reached it
            self._seen.add(which)
            self.get_logger().info(f'first {which} image received')
        self._frame_ids[which] = msg.header.frame_id
        eye = self.brain.see(grey)
        stamp = msg.header.stamp
        arm = which.removesuffix('_second')
        pairer = self.pairers.get(arm)
        if pairer is not None:
            lost = pairer.unpaired
            pairs = pairer.add('second' if which.endswith('_second') else 'first',
                               View(stamp_to_seconds(stamp), eye, stamp))
            if pairer.unpaired > lost:
                self.get_logger().info(
                    f'{arm} image without a second view within {self.view_sync:g} s '
                    f'({pairer.unpaired} so far); waiting for both cameras',
                    throttle_duration_sec=5.0)
            for pair in pairs:      # stamped with the older view: both show the arm by then
                self._serve(arm, pair.eye, pair.older.stamp)
            return
        self._serve(which, eye, stamp)

    def _serve(self, which: str, eye: np.ndarray, stamp) -> None:
        """Publish an eye and, when the serving model reads it, the command it predicts."""
        eye_pub, cmd_pub = self.pubs[which]
        eye_pub.publish(array_to_eye(EyeImage, eye, stamp, which))
        self.image_pubs[which].publish(eye_to_image(eye, stamp, self._frame_ids.get(which, '')))
        if not self.brain.reads(eye):
            if which not in self._size_warned:   # e.g. one own camera, two master views
                self._size_warned.add(which)
                self.get_logger().warning(
                    f'{which} eye has {eye.size} cells, the {self.brain.serving_kind()} model '
                    f'reads {self.brain.model().n_inputs}: no {which}_command from these '
                    'images')
            return
        command = self.brain.predict(eye)
        if command is not None:
            cmd_pub.publish(array_to_command(ArmCommand, command, stamp))

    def on_add_example(self, request, response):
        """Store an example from a TrainingExample."""
        try:
            eye = eye_to_array(request.example.eye)
            command = command_to_array(request.example.command,
                                       use_z=self.scenario.n_commands == 3)
            which = request.set or 'train'
            source = f'{request.example.arm}/{request.example.camera}'
            key = example_key(which, command)
            if self.journal is not None and key in self._journalled:
                # sent again (its first answer was lost): stored once
                response.success, response.message = True, 'example already stored'
                response.n_train = self.brain.memory.count('train')
                response.n_test = self.brain.memory.count('test')
                return response
            self.brain.add_example(which, eye, command, source)
            if self.journal is not None:
                self.journal.add(which, eye, command, source)
                self._journalled.add(key)
            response.success, response.message = True, 'example stored'
            if which == 'train':
                self.publish_progress()
        except ValueError as exc:
            response.success, response.message = False, str(exc)
        response.n_train = self.brain.memory.count('train')
        response.n_test = self.brain.memory.count('test')
        return response

    def _refit_landed(self, *_landed) -> None:
        """A background refit landed (refit worker): wake the executor to publish it."""
        if self._destroying:
            return
        try:
            self._refitted.trigger()
        except RuntimeError:   # rclpy's InvalidHandle: destroyed while the refit ran
            pass

    def destroy_node(self) -> None:
        """Stop the refit worker (a running refit finishes unseen) with the node."""
        self._destroying = True
        if self.brain.learner is not None:
            self.brain.learner.close(wait=False)
        super().destroy_node()

    def on_clear(self, request, response):
        """Forget examples."""
        try:
            self.brain.clear_examples(request.set or 'all')
            if self.journal is not None:
                self.journal.clear(request.set or 'all')
                self._journalled = {k for k in self._journalled
                                    if request.set not in ('', 'all', k[0])}
            response.success, response.message = True, f'cleared {request.set or "all"}'
            self.publish_progress()
        except ValueError as exc:
            response.success, response.message = False, str(exc)
        response.n_train = self.brain.memory.count('train')
        response.n_test = self.brain.memory.count('test')
        return response

    def _train_in_worker(self, kind: str, options: dict, cv_folds: int,
                         progress=None) -> Future:
        """Run ``brain.train`` in a worker thread; the returned future completes with it."""
        done = Future()

        def work() -> None:
            try:
                done.set_result(self.brain.train(kind, options, cv_folds, progress))
            except BaseException as exc:  # noqa: BLE001 - handed to the service call
                done.set_exception(exc)
            finally:
                self._trained.trigger()

        threading.Thread(target=work, name=f'train-{kind}', daemon=True).start()
        return done

    def _checked_options(self, request) -> dict:
        """The options of a TrainModel request or a Train goal; ValueError saying what is wrong."""
        options = parse_options(request.option_names, request.option_values)
        for name in ('epochs', 'refine_epochs'):
            if name in options and options[name] > self.max_epochs:
                raise ValueError(f'{name} must be <= max_epochs ({self.max_epochs}), got '
                                 f'{options[name]}')
        described = ', '.join(f'{k} {v}' for k, v in options.items())
        self.get_logger().info(
            f'training {request.model_kind} on '
            f'{counted(self.brain.memory.count("train"), "training example")}'
            + (f' ({described})' if described else '')
            + (f', after a {request.cv_folds}-fold cross-validation'
               if request.cv_folds else ''))
        return options

    async def _train(self, request, progress=None):
        """Train as a request or goal asks, in the worker; its result (brain.TrainResult)."""
        options = self._checked_options(request)
        self._training = self._train_in_worker(request.model_kind, options,
                                               int(request.cv_folds), progress)
        try:
            return await self._training
        finally:
            self._training = None

    def _summarise(self, response, result, cv_folds: int) -> None:
        """Fill a TrainModel response or a Train result (all but its duration); activate."""
        self.set_parameters([Parameter('active_model', value=result.kind)])
        response.success = True
        response.message = (f'trained {result.kind}: {counted(result.epochs, "epoch")} in '
                            f'{result.duration:.2f} s')
        response.epochs = result.epochs
        response.joints = list(self.brain.joints)
        response.rmse = [float(v) for v in result.rmse]
        response.rmse_si = [float(v) for v in self.brain.to_si(result.rmse)]
        if result.cv_rmse is not None:
            response.cv_rmse = [float(v) for v in result.cv_rmse]
            response.cv_rmse_si = [float(v) for v in self.brain.to_si(result.cv_rmse)]
            response.message += f', cross-validated over {cv_folds} folds first'
        self.get_logger().info(response.message)

    async def on_train(self, request, response):
        """Train a model kind on the stored training examples and make it active."""
        while self._slot is not None:   # an action goal trains: this call waits for it
            await self._slot
        self._take_slot(f'{request.model_kind} (a train service call)')
        try:
            result = await self._train(request)
        except (ValueError, TypeError) as exc:
            response.success, response.message = False, str(exc)
            return response
        finally:
            self._free_slot()
        self._summarise(response, result, request.cv_folds)
        response.duration = result.duration
        return response

    def on_evaluate(self, request, response):
        """Errors per joint of the active model on a set."""
        try:
            result = self.brain.evaluate(request.set or 'test')
        except ValueError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.success = True
        response.message = f'{result.kind} on {result.n} {result.which} examples'
        response.n_examples = result.n
        response.joints = list(self.brain.joints)
        response.rmse = [float(v) for v in result.rmse]
        response.max_error = [float(v) for v in result.max_error]
        response.rmse_si = [float(v) for v in self.brain.to_si(result.rmse)]
        return response

    def on_save(self, request, response):
        """Write examples and models into a directory (the caller commits generations)."""
        if not request.path:
            response.success, response.message = False, 'path must name a directory'
            return response
        try:
            self.brain.save(request.path)
            response.success, response.path = True, request.path
            response.message = (f'saved {self.brain.memory.count("train")} + '
                                f'{self.brain.memory.count("test")} examples and '
                                f'{len(self.brain.models)} models')
        except (OSError, ValueError) as exc:
            response.success, response.message = False, f'save failed: {exc}'
        return response

    def on_load(self, request, response):
        """Load examples and models from a directory; the old ones stay on failure.

        A load of the directory loaded last, with nothing changed since in the neuron or in
        the directory's files, answers at once without loading again (TINMAN asks again when
        the neuron is slow to answer, and each ask arrives).
        """
        try:
            key = (request.path, files_signature(request.path))
            again = self._loaded == (key, self.brain.revision)
            if not again:
                self.brain.load(request.path)
                self._loaded = (key, self.brain.revision)
                self._show_active()
                self.publish_progress()
            response.success, response.path = True, request.path
            response.message = (f'{"already loaded" if again else "loaded"} models '
                                f'{", ".join(sorted(self.brain.models)) or "none"}'
                                f', active {self.brain.active or "none"}')
        except (OSError, ValueError) as exc:
            response.success, response.message = False, f'load refused: {exc}'
        response.n_train = self.brain.memory.count('train')
        response.n_test = self.brain.memory.count('test')
        return response


def main(args=None) -> None:
    """Run the eye_arm_neuron node (trainings in a worker thread)."""
    run_node(EyeArmNeuron, args)
