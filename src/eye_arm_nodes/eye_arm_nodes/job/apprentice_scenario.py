"""apprentice_scenario: the main job - the whole apprentice scenario in simulation.

Brings the node graph up as separate processes, then drives it over its services as a user
would: the apprentice watches the master imitate it over the teaching poses (the human
imitates the robot), trains the classic and the fuzzy eye-arm models and evaluates them,
follows a demonstrated task live, repeats it, and goes to sleep (saving its memories). The
run is recorded into the rosbag2 bag ``follow/`` of the run directory (joint states, commands,
TINMAN's state, the cameras' images and the neuron's eyes). Finally it writes a report
(Markdown and PNG) and prints its path and the follow errors per joint. With
``--repeat-from BAG`` the repeat replays the follow recorded in another run's bag instead of
the one just followed.

    ros2 run eye_arm_nodes apprentice_scenario [--scenario 3d] [--poses 97] [--out DIR]
"""
from __future__ import annotations

import argparse
from datetime import datetime, timezone
import os
from pathlib import Path
import resource
import sys
import time

from eye_arm_nodes.cores.brain import counted, si_text
from eye_arm_nodes.cores.demonstration import LEAD_IN
from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.cores.tinman.follow import REPLAYING
from eye_arm_nodes.job.faults import (
    FaultInjector,
    fault_schedule,
    parse_interval,
    subscribe,
    surviving,
)
from eye_arm_nodes.report.run_report import (
    RunRecord,
    Segment,
    load_record,
    save_record,
    write_report,
)
from eye_arm_nodes.supervision.graph_spec import (
    RECORDED_TOPICS,
    GraphOptions,
    apprentice_graph,
    split_ros_args,
)
from eye_arm_nodes.supervision.process_graph import (
    GraphDied,
    ProcessGraph,
    install_signal_handlers,
)

#: Models trained by default: the classic neuron, every fuzzy one and (beyond the thesis) the
#: RBF network.
DEFAULT_MODELS = ('maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0', 'mbms', 'maxt_frank',
                  'classic', 'rbf', 'maxmin_mbms')


#: The bag the run is recorded into, in the run directory (older runs: ``follow.mcap``).
RECORDING_NAME = 'follow'
#: The neuron's eyes, recorded besides the graph's default topics and the cameras' images.
EYE_TOPICS = ('/eye_arm/master_eye', '/eye_arm/own_eye')


def model_options(kind: str, epochs: int) -> dict:
    """The options the main job trains ``kind`` with.

    Parameters
    ----------
    kind : str
        A model kind of :data:`fuzzy_core.eye_arm.MODEL_KINDS`.
    epochs : int
        Epochs of the classic neuron (``--epochs``).

    Returns
    -------
    dict
        ``{'epochs': epochs}`` for the classic neuron; for the RBF network
        ``{'select_by_cv': 1}``: each joint's blur of the eye, width and ridge chosen by
        5-fold cross-validation on the training examples (experiment 11 of EXPERIMENTS.md:
        on the raw eye, a one-pixel-wide arm gives nearly the same distance between any two
        postures whose forearms do not overlap; blurred, the network interpolates; nested CV
        picked this variant of the RBF network in all 27 of that experiment's sessions);
        no options for the others.
    """
    if kind == 'classic':
        return {'epochs': int(epochs)}
    if kind == 'rbf':
        return {'select_by_cv': 1}
    return {}

def recorded_topics(scenario: str) -> list[str]:
    """The topics the main job records: the graph's defaults, every camera's image, the eyes.

    Examples
    --------
    >>> [t for t in recorded_topics('2d') if 'image' in t]
    ['/human_overhead/image_raw', '/apprentice_overhead/image_raw']
    """
    sc = get_scenario(scenario)
    cameras = [sc.master_camera, getattr(sc, 'master_second_camera', ''), sc.own_camera,
               getattr(sc, 'own_second_camera', '')]
    return [*RECORDED_TOPICS, *(f'/{cam}/image_raw' for cam in cameras if cam), *EYE_TOPICS]


def check_repeat_bag(path: str, scenario: str) -> Path:
    """Refuse a ``--repeat-from`` bag that is missing, unfinished, corrupt or holds no follow.

    Parameters
    ----------
    path : str
        A rosbag2 bag directory of an earlier run (or an older run's MCAP file).
    scenario : str
        ``2d`` or ``3d``: the follow must have been recorded in this scenario (as TINMAN's
        recorded state says), its commands read with that many joints.

    Returns
    -------
    pathlib.Path
        The absolute path, as TINMAN is to be given it.

    Raises
    ------
    ValueError
        Saying what is wrong with the bag.
    """
    from eye_arm_nodes.recording.mcap_io import read_messages
    from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
    bag = Path(path).expanduser().absolute()
    buffer = repeat_buffer_from_recording(bag, get_scenario(scenario).n_commands)
    if not len(buffer.times):
        raise ValueError(f'{bag} holds no command of a follow')
    recorded = {msg.scenario for _, _, _, msg in read_messages(bag, ['/tinman/state'])
                if msg.scenario}
    if recorded - {scenario}:
        raise ValueError(f'{bag} was recorded in the {", ".join(sorted(recorded))} scenario; '
                         f'this run is {scenario} (--scenario)')
    return bag


def stamp_seconds(stamp) -> float:
    """A builtin_interfaces/Time as seconds."""
    return stamp.sec + 1e-9 * stamp.nanosec


def progress_bar(fraction: float, width: int = 30) -> str:
    """A text progress bar, e.g. ``[#######.......]  47%``."""
    fraction = min(max(fraction, 0.0), 1.0)
    filled = int(round(fraction * width))
    return '[' + '#' * filled + '.' * (width - filled) + f'] {100 * fraction:3.0f}%'


def say(text: str) -> None:
    """Print a progress line of the scenario."""
    print(f'[scenario] {text}', flush=True)


class Heartbeat:
    """Say every ``every`` seconds that a long step goes on - on a terminal only.

    Parameters
    ----------
    what : str
        The step, e.g. ``training classic``.
    every : float
        Seconds between two lines.
    terminal : bool, optional
        Whether the output is a terminal (default: whether stdout is one); elsewhere (a
        log file) the heartbeat is quiet.
    """

    def __init__(self, what: str, every: float = 5.0, terminal: bool | None = None) -> None:
        self.what, self.every = what, every
        self.start = self.last = time.monotonic()
        self.terminal = sys.stdout.isatty() if terminal is None else terminal

    def __call__(self) -> None:
        """Print the line if ``every`` seconds have passed since the last one."""
        now = time.monotonic()
        if self.terminal and now - self.last >= self.every:
            say(f'{self.what}: {now - self.start:.0f} s so far')
            self.last = now


def parse_args(argv):
    """Command-line options of the scenario."""
    parser = argparse.ArgumentParser(prog='apprentice_scenario', description=__doc__.split(
        '\n\n')[0])
    parser.add_argument('--scenario', choices=('2d', '3d'), default='2d')
    parser.add_argument('--poses', type=int, default=None,
                        help='teaching poses (default: 97 in 2d, 190 in 3d)')
    parser.add_argument('--test-poses', type=int, default=None,
                        help='poses held out for test (default: 9 in 2d, 15 in 3d)')
    parser.add_argument('--pose-plan', choices=('thesis', 'covering', 'active'),
                        default='thesis',
                        help='teaching plan of the watch: the thesis\' serpentine, poses '
                        'that cover what the camera sees, or each next pose where the poses '
                        'taught so far leave most doubt (TINMAN\'s pose_plan)')
    parser.add_argument('--self-taught', type=int, default=0, metavar='N',
                        help='before the watch, learn from N poses of the robot\'s own arm '
                        'on its own cameras (TINMAN\'s learn: exact labels, no person); the '
                        'examples join the training set (default 0: none)')
    parser.add_argument('--models', default=','.join(DEFAULT_MODELS),
                        help='comma-separated model kinds to train')
    parser.add_argument('--follow-model', default='',
                        help='model used to follow (default: the lowest cross-validated '
                        'error on the training examples)')
    parser.add_argument('--cv-folds', type=int, default=5,
                        help='folds of the cross-validation each model gets on the training '
                        'examples, to choose the follow model by (0: none, then the lowest '
                        'test error chooses)')
    parser.add_argument('--follow-mode', choices=('open_loop', 'closed_loop'),
                        default='open_loop')
    parser.add_argument('--demo', default='wave', help='demonstration: wave, reach, circle')
    parser.add_argument('--epochs', type=int, default=3000, help='epochs of the classic model')
    parser.add_argument('--appearance', default='skin', help='the person\'s arm appearance')
    parser.add_argument('--out', default='', help='run directory (default: reports/run-<time>)')
    parser.add_argument('--no-record', action='store_true',
                        help='do not record the run (no follow/ bag)')
    parser.add_argument('--repeat-from', default='', metavar='BAG',
                        help='repeat the follow recorded in this rosbag2 bag (an earlier '
                        'run\'s follow/ directory) instead of the one just followed; the '
                        'report then scores no repeat (it scores a repeat against this '
                        'run\'s follow)')
    parser.add_argument('--report-only', default='', metavar='RUN_DIR',
                        help='only write the report again from a finished run directory')
    parser.add_argument('--clock', choices=('sim', 'wall'), default='sim',
                        help='sim (default): the graph runs on the simulated clock (/clock), '
                        'as fast as it keeps up, nobody watching live; wall: in real time')
    parser.add_argument('--real-time-factor', type=float, default=0.0, metavar='F',
                        help='with --clock sim: at most F simulated seconds per wall second '
                        '(default 0: as fast as the graph keeps up; 1: real time)')
    parser.add_argument('--live-real-time-factor', type=float, default=1.0, metavar='F',
                        help='with --clock sim: the follow and the repeat at most F times real '
                        'time (default 1: the loop from camera to arm, and from TINMAN\'s '
                        'replayed commands to the arm, has the latency in simulated time it '
                        'has in real time; 0: no limit)')
    parser.add_argument('--train-real-time-factor', type=float, default=0.05, metavar='F',
                        help='with --clock sim: the clock at most F times real time while the '
                        'neuron trains (default 0.05: no simulated time needs to pass then, '
                        'and the cameras, the arms and the eyes, which work per simulated '
                        'frame, leave the CPU to the training; 0: no limit)')
    parser.add_argument('--faults', action='store_true',
                        help='kill (SIGKILL) a random node (driver, master, a camera, neuron, '
                        'TINMAN) every --fault-interval s of wall time for the whole run; the '
                        'graph respawns it, the job goes on and checks that every example '
                        'was stored; the report lists each fault (job/faults.py)')
    parser.add_argument('--fault-interval', default='10,20', metavar='LOW,HIGH',
                        help='with --faults: seconds between kills, uniform (default 10,20)')
    parser.add_argument('--fault-seed', type=int, default=0, metavar='S',
                        help='with --faults: seed of the faults\' times and nodes')
    parser.add_argument('--quiet-nodes', action='store_true',
                        help='do not copy the nodes\' output to the console (logs only)')
    own, _ros_args = split_ros_args(list(argv))   # ros2 run may append --ros-args ...
    args = parser.parse_args(own)                 # a mistyped option is refused
    try:
        args.fault_interval = parse_interval(args.fault_interval)
    except ValueError as exc:
        parser.error(f'--fault-interval: {exc}')
    if args.cv_folds < 0 or args.cv_folds == 1:
        parser.error(f'--cv-folds must be 0 (none) or at least 2, got {args.cv_folds}')
    if args.self_taught < 0 or args.self_taught == 1:
        parser.error(f'--self-taught must be 0 (none) or at least 2 poses, got '
                     f'{args.self_taught}')
    if args.repeat_from and not args.report_only:
        try:   # refused before the graph starts, not minutes later at the repeat
            args.repeat_from = str(check_repeat_bag(args.repeat_from, args.scenario))
        except ValueError as exc:
            parser.error(f'--repeat-from: {exc}')
    return args


def default_out() -> Path:
    """``reports/run-<UTC time>`` under the workspace (APPRENTICE_ROOT) or the cwd."""
    root = Path(os.environ.get('APPRENTICE_ROOT', '.'))
    return root / 'reports' / datetime.now(timezone.utc).strftime('run-%Y%m%d-%H%M%S')


def run(args) -> int:
    """Run the scenario; return the exit status."""
    from apprentice_msgs.srv import SetBehaviour, TrainModel
    from std_srvs.srv import Trigger

    from eye_arm_nodes.job.graph_client import GraphClient, GraphTimeout
    from eye_arm_nodes.job.self_taught import learn_own_arm

    t_start = time.monotonic()
    out = Path(args.out) if args.out else default_out()
    out.mkdir(parents=True, exist_ok=True)
    out = out.resolve()
    memory_dir = out / 'memory'
    recording = None if args.no_record else out / RECORDING_NAME
    n_poses = args.poses or (97 if args.scenario == '2d' else 190)
    n_test = args.test_poses if args.test_poses is not None else (
        9 if args.scenario == '2d' else 15)
    overrides = {'tinman': {'n_poses': n_poses, 'n_test': n_test, 'model_kind': 'maxmin_mbms',
                            'auto_train': False, 'follow_mode': args.follow_mode,
                            'pose_plan': args.pose_plan, 'wake_on_start': False}}
    # the neuron's background refits of the classic model use the epochs trained here, and
    # its running CV the folds used here, so the training takes the online models
    overrides['eye_arm_neuron'] = {'online_classic_epochs': args.epochs,
                                   'online_cv_folds': args.cv_folds or 5}
    if recording is not None:
        overrides['recorder'] = {'topics': recorded_topics(args.scenario)}
    if args.faults:
        # a killed neuron replays its journal of examples; TINMAN sends an unanswered one
        # again, and keeps its place in the watch in its memory directory
        overrides['eye_arm_neuron']['example_journal'] = str(out / 'journal' / 'examples.jsonl')
        overrides['tinman']['survive_restarts'] = True
    if args.scenario == '2d':
        overrides['master_arm'] = {'appearance': args.appearance}
        overrides['human_overhead'] = {'appearance': args.appearance}
    sim = args.clock == 'sim'
    specs = apprentice_graph(GraphOptions(args.scenario, str(memory_dir),
                                          str(recording) if recording else '', overrides,
                                          respawn=args.faults, use_sim_time=sim,
                                          real_time_factor=args.real_time_factor), out)
    models = [m for m in args.models.split(',') if m]
    timings: dict[str, float] = {}
    sim_timings: dict[str, float] = {}
    record = RunRecord(args.scenario, out, memory_dir, recording, demo=args.demo,
                       timings=timings, pose_plan=args.pose_plan, clock=args.clock,
                       sim_timings=sim_timings, faults=[] if args.faults else None,
                       poses_asked=n_poses)
    say(f'run directory {out}')
    # --quiet-nodes: the nodes' output goes to their logs only (it was echoed unprefixed)
    graph = ProcessGraph(specs, log_dir=out / 'logs', echo=not args.quiet_nodes)
    install_signal_handlers(graph)
    client = injector = None
    phase = ['start-up']
    dead_since: dict[str, float] = {}
    try:
        graph.start()
        say('graph started: ' + ', '.join(s.name for s in specs))
        client = GraphClient('apprentice_scenario', use_sim_time=sim)
        step = time.monotonic()
        sim_step = [client.now()]

        def live_factor(factor: float) -> None:
            # the simulated clock's speed limit (sim_clock's real_time_factor)
            if sim:
                ok, reason = client.set_parameters('/sim_clock',
                                                   {'real_time_factor': float(factor)})
                if not ok:
                    raise RuntimeError(f'cannot set the clock\'s real-time factor: {reason}')

        def timed(name: str, wall_start: float) -> None:
            # the wall time of a step, and on the simulated clock its simulated time
            timings[name] = time.monotonic() - wall_start
            now = client.now()
            if sim:
                sim_timings[name] = now - sim_step[0]
            sim_step[0] = now

        def guard():
            dead = graph.dead()
            # the nodes the job needs: those that end the launch when they die, and with
            # --faults (respawn) those that are started again
            required = [s.name for s in specs if s.required or s.respawn]
            if args.faults:   # respawned: dead only between a kill and its respawn
                now = time.monotonic()
                for name in list(dead_since):
                    if name not in dead:
                        del dead_since[name]
                for name in dead:
                    dead_since.setdefault(name, now)
                dead = [n for n in dead if now - dead_since[n] > 30.0]
            if any(name in required for name in dead):
                raise GraphDied(dead[0], graph.poll()[dead[0]], graph.output(dead[0])[-20:])

        def settle():
            # after a kill: until the graph hears every killed node again
            if injector is not None:
                try:
                    client.wait_for(injector.settled, 60.0, 'the graph to resume', guard)
                except GraphTimeout as exc:
                    say(f'faults: {exc}; going on')
                client.spin_for(0.5)

        def survive(call, nodes, what):
            # without faults: call once; with them, again when a node it needs was killed
            if injector is None:
                return call(lambda: None)
            return surviving(call, injector, nodes, settle, say, (GraphTimeout,), what)

        def killed_since(nodes):
            # a predicate: has a node of nodes been killed since now
            before = injector.respawns(nodes) if injector is not None else None
            return lambda: injector is not None and injector.respawns(nodes) != before

        def until_done(ask, started, done, nodes, timeout, what, on_tick=guard):
            # with faults: ask, wait for it to start and be done; asked again when TINMAN
            # left it undone (stopped, or killed and respawned)
            for attempt in range(1, 41):
                killed = killed_since(nodes)
                survive(lambda tick: ask(), ('tinman',), f'{what} request')
                try:
                    client.wait_for(lambda k=killed: started() or done() or k(), 30.0,
                                    f'{what} to start', on_tick)
                    client.wait_for(lambda k=killed: done() or k() or not started(), timeout,
                                    what, on_tick)
                except GraphTimeout as exc:
                    say(f'{what}: {exc}')
                if done():
                    return
                say(f'{what} interrupted ({client.state.status}); asked again once the '
                    f'graph has resumed (attempt {attempt + 1})')
                settle()
            raise RuntimeError(f'{what} could not be completed')

        client.wait_for_services([(SetBehaviour, '/tinman/set_behaviour'),
                                  (SetBehaviour, '/master/set_mode'),
                                  (TrainModel, '/eye_arm/train')], timeout=120.0)
        client.wait_for(lambda: client.state is not None, 60.0, 'TINMAN state')
        timings['start-up'] = time.monotonic() - step
        if sim:   # simulated time counts from the clock the graph is on once it is up
            client.wait_for(lambda: client.now() > 0.0, 30.0, 'the simulated clock', guard)
        sim_step[0] = client.now()
        if args.faults:
            cameras = [s.name for s in specs if s.executable == 'camera']
            injector = FaultInjector(graph, fault_schedule(args.fault_seed, args.fault_interval,
                                                           cameras), t_start, say,
                                     lambda: phase[0])
            fault_subs = subscribe(client.node, injector, cameras)
            injector.start()
            say(f'faults: a node killed every {args.fault_interval[0]:g}-'
                f'{args.fault_interval[1]:g} s (seed {args.fault_seed}), '
                f'{len(fault_subs)} topics watched')

        if args.self_taught:   # 0. the robot teaches itself on its own arm
            step = time.monotonic()
            taught = learn_own_arm(client, args.self_taught, 0, {
                'n_poses': n_poses, 'n_test': n_test, 'pose_seed': 0,
                'pose_plan': args.pose_plan}, say, guard)
            record.self_taught = taught.n_examples
            timed('learn (self-taught)', step)

        # 1. watch: the human imitates the robot over the teaching poses (the neuron learns
        # each example online; its progress is recorded until the trainings are done)
        step = time.monotonic()
        phase[0] = 'watch'
        client.record_learning = True
        client.record_postures(True)   # the person's posture at each example
        if not args.faults:
            response = client.set_behaviour('watch')
            if not response.success:
                raise RuntimeError(f'watch refused: {response.message}')
        say(f'watch: {n_poses} poses ({n_test} held out, {args.pose_plan} plan); the master '
            'imitates the apprentice')
        last = [-1.0, time.monotonic()]
        terminal = sys.stdout.isatty()

        def show_progress():
            guard()
            s = client.state
            # until TINMAN's state is the watch's, it is the last step's (after the
            # self-taught learn: progress 1.0, 'learn done'): nothing to show yet
            if s is None or not (s.behaviour == 'watch' or s.status.startswith('watch')):
                return
            p = s.progress
            # a line per tenth; on a terminal also one every 3 s that the watch moves on
            if p - last[0] >= 0.1 or (p >= 1.0 and last[0] < 1.0) or (
                    terminal and p > last[0] and time.monotonic() - last[1] >= 3.0):
                say('watch ' + progress_bar(p) + f'  {s.status}')
                last[:] = [p, time.monotonic()]

        if not args.faults:
            client.wait_for(lambda: client.state.behaviour == 'watch', 30.0,
                            'watch to start', show_progress)
            client.wait_behaviour('idle', timeout=30.0 * n_poses, on_tick=show_progress)
        else:
            def ask_watch():
                response = client.set_behaviour('watch', timeout=10.0)
                if not response.success:
                    raise RuntimeError(f'watch refused: {response.message}')
            until_done(ask_watch, lambda: client.state.behaviour == 'watch',
                       lambda: client.state.behaviour == 'idle'
                       and client.state.status.startswith('watch done'), ('tinman',),
                       30.0 * n_poses, 'watch', show_progress)
        state = client.state
        client.spin_for(0.2)   # the joint states after the last ready
        client.record_postures(False)
        record.readies = client.postures.records
        timed('watch', step)
        say(f'watch done: {state.n_train} train + {state.n_test} test examples '
            f'in {timings["watch"]:.0f} s')

        # 2. train and evaluate every model kind (the clock slowed meanwhile: see
        # --train-real-time-factor)
        survive(lambda tick: live_factor(args.train_real_time_factor), (), 'the clock')
        results, cv_choice = {}, {}
        train_timeout = 120.0 if args.faults else 1800.0
        for kind in models:
            step = time.monotonic()
            phase[0] = f'train {kind}'
            options = model_options(kind, args.epochs)
            say(f'{kind}: training' + (f' after a {args.cv_folds}-fold cross-validation'
                                       if args.cv_folds else ''))
            beat = Heartbeat(f'{kind}: training')

            def train_and_test(tick, kind=kind, options=options, beat=beat):
                # with faults: a request sent as the neuron was restarting may be lost, so
                # it is sent again after train_timeout
                trained = client.train(kind, options, timeout=train_timeout,
                                       cv_folds=args.cv_folds,
                                       on_tick=lambda: (tick(), guard(), beat()))
                guard()
                if not trained.success:
                    return trained, None
                test = client.evaluate('test', timeout=20.0 if args.faults else 60.0)
                tick()    # a neuron killed meanwhile took the model with it: again
                return trained, test

            trained, test = survive(train_and_test, ('eye_arm_neuron',), f'{kind}: training')
            if not trained.success:
                say(f'{kind}: training failed: {trained.message}')
                continue
            results[kind] = test
            record.trained[kind] = {'epochs': int(trained.epochs),
                                    'duration': float(trained.duration)}
            if len(trained.cv_rmse):
                record.trained[kind].update(cv_folds=args.cv_folds,
                                            cv_rmse=[float(v) for v in trained.cv_rmse])
                cv_choice[kind] = float(sum(trained.cv_rmse))
            timed(f'train {kind}', step)
            cv_text = f'; CV RMSE {si_text(test.joints, trained.cv_rmse_si)}' \
                if len(trained.cv_rmse_si) else ''
            say(f'{kind}: {trained.message}{cv_text}; test RMSE '
                f'{si_text(test.joints, test.rmse_si)}')
        client.spin_for(0.5)    # the last progress messages
        client.record_learning = False
        record.learning = client.learning
        if not results:
            raise RuntimeError('no model could be trained')
        # choose by the training examples alone: the test set only reports
        record.follow_by_cv = not args.follow_model and len(cv_choice) == len(results)
        follow_model = args.follow_model or (
            min(cv_choice, key=cv_choice.get) if record.follow_by_cv
            else min(results, key=lambda k: sum(results[k].rmse)))
        def select(tick):
            ok, reason = client.set_string_parameter('/eye_arm/eye_arm_neuron',
                                                     'active_model', follow_model,
                                                     timeout=10.0 if args.faults else 30.0)
            if not ok and args.faults:   # a respawned neuron lost it: train it again
                say(f'{follow_model}: {reason}; trained again')
                options = model_options(follow_model, args.epochs)
                trained = client.train(follow_model, options, timeout=train_timeout,
                                       on_tick=lambda: (tick(), guard()))
                ok, reason = trained.success, trained.message
            return ok, reason

        ok, reason = survive(select, ('eye_arm_neuron',), f'selecting {follow_model}')
        if not ok:
            raise RuntimeError(f'cannot select {follow_model}: {reason}')
        record.follow_model = follow_model
        say(f'following with {follow_model}' + (
            '' if args.follow_model else ' (lowest CV error on the training examples)'
            if record.follow_by_cv else ' (lowest test error)'))

        # 3. follow a demonstration live, then repeat it (on the simulated clock, at most
        # --live-real-time-factor times real time: the camera-to-arm loop's latency in
        # simulated time is its wall latency times the factor; so is that of the repeat's
        # commands: one run with a free clock repeated 0.30 s late)
        phase[0] = 'follow'
        survive(lambda tick: live_factor(args.live_real_time_factor), (), 'the clock')
        step = time.monotonic()

        def ask_follow(tick):
            client.set_behaviour('follow', args.follow_mode, timeout=10.0 if args.faults
                                 else 30.0)
            return client.wait_behaviour('follow', 30.0, lambda: (tick(), guard()))

        survive(ask_follow, ('tinman',), 'follow')
        master_killed = killed_since(('master_arm',))
        demo = survive(lambda tick: client.set_master_mode('demonstrate', args.demo,
                                                            timeout=10.0 if args.faults
                                                            else 30.0),
                       ('master_arm',), 'the demonstration')
        if not demo.success:
            raise RuntimeError(f'demonstration refused: {demo.message}')
        # the master first brings its arm to the task's start (the lead-in); the follow is
        # judged from there on
        t_follow = client.node.get_clock().now().nanoseconds * 1e-9 + LEAD_IN
        say(f'follow: {demo.message}')
        while True:   # with faults: a killed master ends the demonstration; a killed
            # TINMAN is asked to follow again
            tinman_killed = killed_since(('tinman',))
            client.wait_for(lambda k=tinman_killed: client.master_status.get('mode') ==
                            'hold' or master_killed() or k(), 600.0,
                            'the demonstration to end', guard)
            if client.master_status.get('mode') == 'hold' or master_killed():
                break
            settle()
            survive(ask_follow, ('tinman',), 'follow')
        if master_killed():
            say('follow: the master was killed during the demonstration, which ends there')
        client.spin_for(1.5)  # let the apprentice catch up
        t_follow_end = client.node.get_clock().now().nanoseconds * 1e-9
        record.segments.append(Segment('follow', t_follow, t_follow_end))
        def ask_idle(tick):
            client.set_behaviour('idle', timeout=10.0 if args.faults else 30.0)
            return client.wait_behaviour('idle', 30.0, lambda: (tick(), guard()))

        # the state TINMAN publishes when it stops following holds the final count (the one
        # before it may be a frame or two short)
        n_repeat = survive(ask_idle, ('tinman',), 'idle').n_repeat
        timed('follow', step)
        say(f'follow done: {counted(n_repeat, "command")} buffered')

        step = time.monotonic()
        phase[0] = 'repeat'
        survive(lambda tick: client.set_master_mode('hold', timeout=10.0 if args.faults
                                                    else 30.0), ('master_arm',), 'hold')
        # --repeat-from: TINMAN loads the follow recorded in that bag (mode names it)
        tinman_killed = killed_since(('tinman',))
        response = survive(lambda tick: client.set_behaviour(
            'repeat', args.repeat_from, timeout=10.0 if args.faults else 30.0), ('tinman',),
            'repeat')
        if args.repeat_from:
            say(f'repeat from {args.repeat_from}: {response.message}')
        if response.success:
            # TINMAN first brings the arm to the first command; the replayed time begins
            # with the state that says so (stamped by TINMAN in the recording's clock)
            t_repeat = client.node.get_clock().now().nanoseconds * 1e-9
            client.wait_for(lambda: client.state.status.startswith(
                (REPLAYING, 'repeat done', 'repeat stopped')) or tinman_killed(), 60.0,
                'the repeat to reach its first command', guard)
            if client.state.status.startswith(REPLAYING):
                t_repeat = stamp_seconds(client.state.header.stamp)
            client.wait_behaviour('idle', 600.0, guard)
            if tinman_killed():
                say('repeat: TINMAN was killed during the repeat, which ends there')
            if not args.repeat_from:   # the report scores a repeat of this run's follow
                record.segments.append(Segment(
                    'repeat', t_repeat, client.node.get_clock().now().nanoseconds * 1e-9))
            say('repeat done')
        else:
            say(f'repeat refused: {response.message}')
        timed('repeat', step)

        survive(lambda tick: live_factor(args.real_time_factor), (), 'the clock')
        # 4. sleep: save the memories
        step = time.monotonic()
        phase[0] = 'sleep'
        if not args.faults:
            client.set_behaviour('sleep')
            client.wait_for(lambda: client.state.behaviour == 'sleep'
                            and client.state.status.startswith('asleep'), 120.0, 'sleep',
                            guard)
        else:
            def ask_sleep():
                # a neuron killed after the trainings lost its models: the memory saved
                # holds at least the follow model
                survive(select, ('eye_arm_neuron',), f'selecting {follow_model}')
                client.set_behaviour('sleep', timeout=10.0)

            until_done(ask_sleep,
                       lambda: client.state.behaviour == 'sleep',
                       lambda: client.state.behaviour == 'sleep'
                       and client.state.status.startswith('asleep'),
                       ('tinman', 'eye_arm_neuron'), 120.0, 'sleep')
        say(client.state.status)
        timed('sleep', step)
        if injector is not None:
            injector.stop()
            settle()
            record.faults = injector.report()
        if recording is not None:
            client.call(Trigger, '/recorder/stop', Trigger.Request(), 30.0)
        own = resource.getrusage(resource.RUSAGE_SELF)
        record.cpu_seconds = {**graph.cpu_seconds(),
                              'apprentice_scenario': own.ru_utime + own.ru_stime}
    except (GraphTimeout, GraphDied, RuntimeError) as exc:
        say(f'FAILED: {exc}')
        return 1
    finally:
        if injector is not None:
            injector.stop()
        if client is not None:
            client.close()
        graph.stop()

    from eye_arm_nodes.cores.memory import MemoryStore
    record.memory_gen = MemoryStore(memory_dir).current()
    timings['total'] = time.monotonic() - t_start
    save_record(record)
    status = summarise(record)
    if record.faults is not None:
        return status or check_examples(record)
    return status


def check_examples(record: RunRecord) -> int:
    """``--faults``: print the faults and whether every example asked was stored (0 if so)."""
    from eye_arm_nodes.cores.memory import ExampleMemory
    memory = ExampleMemory.load(Path(record.memory_gen) / 'examples.npz')
    n_train, n_test = memory.count('train'), memory.count('test')
    for k, f in enumerate(record.faults, 1):
        times = ', '.join(f'{name} {f[name]:.1f} s' if f[name] is not None else f'{name} -'
                          for name in ('respawned', 'resumed', 'moved'))
        say(f'fault {k}: {f["node"]} killed at {f["t"]:.1f} s during {f["phase"]}: {times}')
    stored = n_train + n_test
    say(f'faults: {len(record.faults)} nodes killed; examples stored: {n_train} train + '
        f'{n_test} test = {stored} of {record.poses_asked} poses asked'
        + ('' if stored == record.poses_asked else ' - EXAMPLES LOST'))
    return 0 if stored == record.poses_asked else 1


def summarise(record: RunRecord) -> int:
    """Write the report of a run and print its path and the follow errors."""
    report, figures = write_report(record)
    say(f'report: {report}')
    for name, err in figures.get('tracking', {}).items():
        if 'rmse' in err:
            joints = ('shoulder', 'elbow', 'z')
            text = ', '.join(f'{j} {v:.2f} {"mm" if j == "z" else "deg"}'
                             for j, v in zip(joints, err['rmse'], strict=False))
            aligned = ', '.join(f'{v:.2f}' for v in err['rmse_aligned'])
            say(f'{name} errors per joint (RMSE): {text}; after the {err["lag"]:.2f} s '
                f'delay: {aligned}')
    if 'total' in record.timings:
        cpu = sum(record.cpu_seconds.values())
        say(f'total {record.timings["total"]:.0f} s' + (
            f'; {cpu:.0f} s of CPU in its processes ({cpu / record.timings["total"]:.2f} '
            'cores on average; the report gives each one\'s)'
            if cpu > 0 and record.timings['total'] > 0 else ''))
    return 0


def main(argv=None) -> None:
    """Run the main job."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.report_only:
        try:
            record = load_record(Path(args.report_only))
        except ValueError as exc:
            say(str(exc))
            sys.exit(2)
        sys.exit(summarise(record))
    sys.exit(run(args))
