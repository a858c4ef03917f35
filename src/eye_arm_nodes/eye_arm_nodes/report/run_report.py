"""The scenario's report: weight maps, outputs against targets, tracking plots, error tables.

Everything is computed from open files the run left behind: the memory generation (examples
and models, npz and JSON) and the recording of the follow and the repeat (a rosbag2 bag
directory; older runs' single MCAP file is read too). Figures are
PNG (drawn by :mod:`eye_arm_nodes.report.plots`); the text is Markdown; every number also
goes to ``figures.json``.  Errors are in the report units of
:func:`rtx_sim.commands.joint_span` (degrees for shoulder and elbow, millimetres for z).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import json
import math
from pathlib import Path

import numpy as np

from eye_arm_nodes.cores.brain import EyeArmBrain
from eye_arm_nodes.cores.memory import atomic_write_bytes, atomic_write_json
from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.report import person, plots
from fuzzy_core.eye_arm import FUZZY_KINDS
from rtx_sim import commands


@dataclass
class Track:
    """Joint trajectories of one arm as thesis commands: times (s) and (t, k) values."""

    t: np.ndarray
    cmd: np.ndarray


@dataclass
class Segment:
    """A time window of the run (follow or repeat), in the recording's clock (s)."""

    name: str
    start: float
    end: float


@dataclass
class RunRecord:
    """What the scenario knows of its run, for the report."""

    scenario: str
    run_dir: Path
    memory_gen: Path
    recording: Path | None
    segments: list[Segment] = field(default_factory=list)
    trained: dict = field(default_factory=dict)      # kind -> train response summary
    follow_model: str = ''
    demo: str = ''
    timings: dict = field(default_factory=dict)
    follow_by_cv: bool = False   # the follow model was the one of lowest CV RMSE
    #: the neuron's learning progress messages (dicts of
    #: :func:`eye_arm_nodes.job.graph_client.progress_dict`) during the watch and training
    learning: list = field(default_factory=list)
    #: the master's joint state at each of its readies during the watch (dicts of
    #: :class:`eye_arm_nodes.report.person.PostureLog` records): the person's postures
    readies: list = field(default_factory=list)
    #: TINMAN's teaching plan of the watch (``thesis``, ``covering`` or ``active``)
    pose_plan: str = 'thesis'
    #: training examples of the robot's own arm stored before the watch (``--self-taught``)
    self_taught: int = 0
    #: the graph's clock: ``sim`` (``/clock``, as fast as the graph keeps up) or ``wall``
    clock: str = 'wall'
    #: on the simulated clock, the simulated seconds of each step of :attr:`timings`
    sim_timings: dict = field(default_factory=dict)
    #: ``--faults``: each kill (:meth:`eye_arm_nodes.job.faults.Fault.report`) and the poses
    #: asked (the examples that must all be stored); None without faults
    faults: list | None = None
    poses_asked: int = 0
    #: CPU seconds (user + system) of each node's process and of the job itself
    #: (``apprentice_scenario``) at the end of the run; empty when not measured
    cpu_seconds: dict = field(default_factory=dict)


def save_record(record: RunRecord) -> Path:
    """Write ``run.json``: what the report needs besides the memory and the recording."""
    path = Path(record.run_dir) / 'run.json'
    # unsorted: the timings keep the order of the run's steps (a report written again from
    # run.json lists them as the run did)
    atomic_write_json(path, {
        'format_version': 1, 'scenario': record.scenario,
        'memory_gen': Path(record.memory_gen).name,
        'recording': Path(record.recording).name if record.recording else '',
        'segments': [[s.name, s.start, s.end] for s in record.segments],
        'trained': record.trained, 'follow_model': record.follow_model, 'demo': record.demo,
        'timings': record.timings, 'follow_by_cv': record.follow_by_cv,
        'learning': record.learning, 'readies': record.readies,
        'pose_plan': record.pose_plan, 'self_taught': record.self_taught,
        'clock': record.clock, 'sim_timings': record.sim_timings,
        'faults': record.faults, 'poses_asked': record.poses_asked,
        'cpu_seconds': record.cpu_seconds}, sort_keys=False)
    return path


def load_record(run_dir: Path) -> RunRecord:
    """Read ``run.json`` of a run directory back into a :class:`RunRecord`."""
    run_dir = Path(run_dir)
    path = run_dir / 'run.json'
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f'{path} cannot be read ({exc}); is {run_dir} a scenario run?') from None
    return RunRecord(
        data['scenario'], run_dir, run_dir / 'memory' / data['memory_gen'],
        run_dir / data['recording'] if data.get('recording') else None,
        [Segment(n, float(a), float(b)) for n, a, b in data.get('segments', [])],
        data.get('trained', {}), data.get('follow_model', ''), data.get('demo', ''),
        data.get('timings', {}), bool(data.get('follow_by_cv', False)),
        list(data.get('learning', [])), list(data.get('readies', [])),
        str(data.get('pose_plan', 'thesis')), int(data.get('self_taught', 0)),
        str(data.get('clock', 'wall')), dict(data.get('sim_timings', {})),
        data.get('faults'), int(data.get('poses_asked', 0)),
        {str(k): float(v) for k, v in dict(data.get('cpu_seconds', {})).items()})


def faults_section(record: RunRecord, n_train: int, n_test: int) -> list[str]:
    """The report's faults section (``--faults``): each kill and the examples stored."""
    if record.faults is None:
        return []

    def sec(v) -> str:
        return '-' if v is None else f'{v:.1f}'

    stored = n_train + n_test
    lines = ['## Faults', '',
             f'{len(record.faults)} nodes killed (SIGKILL) during the run, the graph '
             'respawning each (`--faults`). Times in wall seconds after the kill: '
             '*respawned*, a new process started; *resumed*, the job heard the node\'s own '
             'topic from it again; *TINMAN moved*, TINMAN\'s state changed after that (- '
             'when it did not within 60 s). Examples stored at the end: '
             f'{n_train} train + {n_test} test = {stored} of the {record.poses_asked} poses '
             f'asked ({"none lost" if stored == record.poses_asked else "LOST SOME"}).', '',
             '| # | time (s) | node | during | respawned (s) | resumed (s) | '
             'TINMAN moved (s) |', '|---|---|---|---|---|---|---|']
    for k, f in enumerate(record.faults, 1):
        lines.append(f'| {k} | {f["t"]:.1f} | {f["node"]} | {f.get("phase", "")} | '
                     f'{sec(f.get("respawned"))} | {sec(f.get("resumed"))} | '
                     f'{sec(f.get("moved"))} |')
    return [*lines, '']


def real_time_factors(record: RunRecord) -> dict[str, float]:
    """Simulated seconds per wall second of each timed step (a run on the simulated clock)."""
    factors = {k: record.sim_timings[k] / v for k, v in record.timings.items()
               if k in record.sim_timings and v > 0}
    sim_total = sum(record.sim_timings.values())
    wall = sum(v for k, v in record.timings.items() if k in record.sim_timings)
    if record.sim_timings and wall > 0:
        factors['total'] = sim_total / wall
    return factors


def timings_table(record: RunRecord) -> list[str]:
    """The report's timings section (Markdown lines).

    Wall time per step, and on the simulated clock the simulated time and the real-time
    factor of each step.
    """
    if record.clock != 'sim' or not record.sim_timings:
        return ['## Timings', '', 'The graph ran in real time (the wall clock).', '',
                '| step | wall time (s) |', '|---|---|',
                *(f'| {k} | {v:.1f} |' for k, v in record.timings.items()), '']
    factors = real_time_factors(record)
    sim_total = sum(record.sim_timings.values())
    lines = ['## Timings', '',
             'The graph ran on the simulated clock (`/clock` from `sim_clock`, as fast as '
             f'the graph kept up): {sim_total:.1f} s of simulated time in '
             f'{sum(v for k, v in record.timings.items() if k != "total"):.1f} s of wall '
             f'time of its steps, a real-time factor of {factors.get("total", 0.0):.2f}. '
             'Physics, the person\'s movement times and the protocol are in simulated time.',
             '', '| step | wall time (s) | simulated time (s) | real-time factor |',
             '|---|---|---|---|']
    for k, v in record.timings.items():
        if k == 'total':
            lines.append(f'| total | {v:.1f} | {sim_total:.1f} | '
                         f'{sim_total / v if v > 0 else 0.0:.2f} |')
        elif k in record.sim_timings:
            lines.append(f'| {k} | {v:.1f} | {record.sim_timings[k]:.1f} | '
                         f'{factors.get(k, 0.0):.2f} |')
        else:
            lines.append(f'| {k} | {v:.1f} | | |')
    return [*lines, '']


def cpu_table(record: RunRecord) -> list[str]:
    """The report's CPU section (Markdown lines): each process's CPU time and share.

    The total against the run's wall time says how many of the machine's cores the run
    kept busy. Empty when the run measured nothing.
    """
    if not record.cpu_seconds:
        return []
    total = sum(record.cpu_seconds.values())
    wall = record.timings.get('total', 0.0)
    lines = ['## CPU time', '',
             f'The processes of the run used {total:.1f} s of CPU (user + system)'
             + (f' in {wall:.1f} s of wall time: {total / wall:.2f} cores on average'
                if wall > 0 else '') + '. Each node\'s figure is that of its last process '
             '(one started again counts from its restart).', '',
             '| process | CPU time (s) | share |', '|---|---|---|']
    for name, seconds in sorted(record.cpu_seconds.items(), key=lambda kv: -kv[1]):
        lines.append(f'| {name} | {seconds:.1f} | {100.0 * seconds / total:.0f} % |'
                     if total > 0 else f'| {name} | {seconds:.1f} | |')
    return [*lines, '']


def live_curves(learning: list[dict]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per model kind, the running CV RMSE (normalised) against the examples it learned.

    Each progress message gives, per kind, the examples its model was fitted on and the CV
    RMSE on them; a point is kept per distinct count (the newest message's, in arrival
    order), and counts without a figure yet (NaN) are left out. Points are sorted by count.

    Parameters
    ----------
    learning : list of dict
        Progress messages as :func:`eye_arm_nodes.job.graph_client.progress_dict` gives.

    Returns
    -------
    dict
        ``{kind: (n, rmse)}``, ``n`` shape (p,), ``rmse`` shape (p, joints).

    Examples
    --------
    >>> msgs = [{'kinds': ['mbms'], 'n_fitted': [n], 'cv_rmse': [[v, 2 * v]]}
    ...         for n, v in ((1, float('nan')), (2, 0.5), (2, 0.25), (3, 0.125))]
    >>> n, rmse = live_curves(msgs)['mbms']
    >>> n.tolist(), rmse.tolist()
    ([2, 3], [[0.25, 0.5], [0.125, 0.25]])
    """
    points: dict[str, dict[int, list[float]]] = {}
    for msg in learning:
        for kind, n, row in zip(msg['kinds'], msg['n_fitted'], msg['cv_rmse'], strict=True):
            if row and all(math.isfinite(v) for v in row):
                points.setdefault(kind, {})[int(n)] = [float(v) for v in row]
    return {kind: (np.array(sorted(p)), np.array([p[n] for n in sorted(p)]))
            for kind, p in points.items() if p}


def joint_tracks(recording: Path, scenario: str) -> dict[str, Track]:
    """Master and apprentice postures over time, as normalised thesis commands."""
    from eye_arm_nodes.recording.mcap_io import read_messages
    sc = get_scenario(scenario)
    wanted = {'/apprentice/joint_states': ('apprentice', 'rtx'),
              '/master/joint_states': (sc.master_arm, sc.master_kind)}
    rows: dict[str, list] = {'/apprentice/joint_states': [], '/master/joint_states': []}
    for topic, _, _, msg in read_messages(recording, list(wanted)):
        arm, kind = wanted[topic]
        names = [f'{arm}_shoulder', f'{arm}_elbow'] + ([f'{arm}_zed'] if sc.n_commands == 3
                                                        else [])
        idx = [list(msg.name).index(n) for n in names]
        q = np.array([msg.position[i] for i in idx])
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        rows[topic].append((t, commands.to_normalized('rtx' if kind == 'rtx' else 'human', q)))
    out = {}
    for topic, (arm, _) in wanted.items():
        data = rows[topic]
        out['apprentice' if arm == 'apprentice' else 'master'] = Track(
            np.array([r[0] for r in data]), np.array([r[1] for r in data]).reshape(
                len(data), sc.n_commands))
    return out


def tracking_errors(master: Track, apprentice: Track, segment: Segment,
                    max_lag: float = 1.0) -> dict:
    """RMSE between master and apprentice postures in a segment, raw and at the best lag.

    The apprentice follows with a delay (camera, eye, neuron, drive). The raw error counts
    that delay; the lag-compensated error shifts the master track by the lag (0 to
    ``max_lag`` s) that minimises the mean squared error, and reports that lag.
    """
    mask = (apprentice.t >= segment.start) & (apprentice.t <= segment.end)
    if mask.sum() < 5 or len(master.t) < 5:
        return {'n': int(mask.sum())}
    t = apprentice.t[mask]
    a = apprentice.cmd[mask]

    def master_at(times):
        return np.column_stack([np.interp(times, master.t, master.cmd[:, j])
                                for j in range(master.cmd.shape[1])])

    raw = np.sqrt(np.mean((a - master_at(t)) ** 2, axis=0))
    lags = np.arange(0.0, max_lag + 1e-9, 0.02)
    mse = [np.mean((a - master_at(t - lag)) ** 2) for lag in lags]
    best = float(lags[int(np.argmin(mse))])
    aligned = np.sqrt(np.mean((a - master_at(t - best)) ** 2, axis=0))
    reference = master_at(t)
    still = np.sqrt(np.mean((reference - reference.mean(axis=0)) ** 2, axis=0))
    return {'n': int(mask.sum()), 'duration': float(t[-1] - t[0]), 'rmse': raw.tolist(),
            'rmse_aligned': aligned.tolist(), 'lag': best, 'rmse_still': still.tolist(),
            'better_than_still': (aligned < still).tolist()}


def replay_shift(recording: Path, n_commands: int, follow: Segment, repeat: Segment) -> float:
    """Seconds from a command given in the follow to the same command replayed in the repeat.

    TINMAN's repeat buffer keeps the follow's commands with their times from the first one,
    and the replay gives each at that time after the replay began (``repeat.start``, the
    state that said so). The first command of the follow is read from the recording; when
    it holds none the follow segment's start stands in for it.
    """
    from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
    try:
        first = repeat_buffer_from_recording(recording, n_commands).times[0]
    except ValueError:
        first = follow.start
    return repeat.start - first


def shifted(track: Track, shift: float) -> Track:
    """``track`` moved ``shift`` seconds later."""
    return Track(track.t + shift, track.cmd)


def still_verdicts(tracking: dict, joints) -> list[str]:
    """Report lines naming each segment and joint not better than standing still.

    Examples
    --------
    >>> print(still_verdicts({'follow': {'rmse': [1.0, 1.0], 'better_than_still': [True, False],
    ...                                  'rmse_aligned': [1.0, 5.0], 'rmse_still': [3.0, 4.0]}},
    ...                      ('shoulder', 'elbow'))[0])
    **follow, elbow: not better than standing still** (aligned RMSE 5.00 deg, still 4.00 deg).
    """
    lines = []
    for name, err in tracking.items():
        if 'rmse' not in err:
            continue
        for c, joint in enumerate(joints):
            if not err['better_than_still'][c]:
                unit = commands.joint_unit(joint)
                lines.append(f'**{name}, {joint}: not better than standing still** '
                             f'(aligned RMSE {err["rmse_aligned"][c]:.2f} {unit}, still '
                             f'{err["rmse_still"][c]:.2f} {unit}).')
    return lines + [''] if lines else []


def _to_units(values: np.ndarray, joints) -> list[float]:
    """Normalised errors -> degrees for shoulder/elbow, millimetres for z."""
    return [float(v) * commands.joint_span(j) for v, j in zip(values, joints, strict=True)]


def person_postures(readies: list[dict], scenario: str, targets: np.ndarray) -> np.ndarray:
    """The person's posture (normalised) for each example of ``targets``; NaN rows unknown.

    ``readies`` are the main job's records of the master's readies during the watch
    (:class:`eye_arm_nodes.report.person.PostureLog`); each is matched to the example whose
    command it named as copied (:func:`eye_arm_nodes.report.person.match_postures`).
    """
    sc = get_scenario(scenario)
    targets = np.asarray(targets, dtype=float)
    rows = [(r['copied'], person.master_posture(r['names'], r['positions'], sc.master_arm,
                                                sc.master_kind, sc.n_commands))
            for r in readies if len(r['copied']) == sc.n_commands]
    if not rows:
        return np.full(targets.shape, np.nan)
    return person.match_postures(targets, np.array([c for c, _ in rows]),
                                 np.array([q for _, q in rows]))


def against_person(record: RunRecord, brain: EyeArmBrain, evals: dict, out: Path) -> dict:
    """Errors against the person's posture, the imitation floor and each model's worst pose.

    Returns the ``against_person`` entry of ``figures.json`` (empty without readies) and
    draws ``worst_poses.png``: the eye image of each model's worst held-out pose.
    """
    sc = get_scenario(record.scenario)
    spans = np.array([commands.joint_span(j) for j in sc.joints])
    if not record.readies or not evals:
        return {}
    sets = [w for w in ('train', 'test') if any(w in e for e in evals.values())]
    targets = {w: next(e[w].targets for e in evals.values() if w in e) for w in sets}
    postures = {w: person_postures(record.readies, record.scenario, targets[w]) for w in sets}
    result: dict = {
        'readies': len(record.readies),
        'matched': {w: int(np.all(np.isfinite(postures[w]), axis=1).sum()) for w in sets},
        'floor': {w: person.scored(targets[w], postures[w], spans) for w in sets},
        'models': {}, 'worst_test_pose': {}}
    maps = []
    eyes = brain.memory.arrays('test')[0] if 'test' in sets else np.zeros((0, 0))
    shape = brain.memory.eye_shape()
    for kind, res in evals.items():
        result['models'][kind] = {w: person.scored(res[w].predictions, postures[w], spans)
                                  for w in sets if w in res}
        if 'test' not in res:
            continue
        pred, cmd, truth = res['test'].predictions, targets['test'], postures['test']
        known = bool(np.all(np.isfinite(truth), axis=1).any())
        reference = truth if known else cmd
        i = person.worst_pose(pred, reference, spans)
        if i < 0:
            continue
        err = (pred[i] - reference[i]) * spans
        result['worst_test_pose'][kind] = {
            'index': i, 'against': 'person' if known else 'command',
            'command': (cmd[i] * spans).tolist(),
            'person': (truth[i] * spans).tolist() if known else None,
            'prediction': (pred[i] * spans).tolist(), 'error': err.tolist()}
        if shape is not None and len(eyes) > i:
            maps.append((f'{kind}: test pose {i}\nerror ' + ', '.join(
                f'{v:+.1f}' for v in err), eyes[i]))
    if maps:
        plots.plot_maps(maps, shape, out / 'worst_poses.png')
        result['worst_image'] = 'worst_poses.png'
    return result


def person_lines(result: dict, joints) -> list[str]:
    """The report's section on the errors against the person's posture."""
    if not result:
        return ['## Against the person\'s posture', '', 'Not available: the run did not '
                'record the master\'s posture at its readies.', '']
    units = {j: commands.joint_unit(j) for j in joints}

    def cells(scores: dict, key: str) -> list[str]:
        return [f'{v:.2f}' if math.isfinite(v) else '-' for v in scores[key]]

    test_floor = result['floor'].get('test')
    lines = ['## Against the person\'s posture', '',
             'An example pairs the image of the person\'s arm with the command the '
             'apprentice held; the person copied that posture with an imitation error. Here '
             'the predictions on the held-out poses are scored against the posture the '
             'person actually took (the master\'s joint state when it said "ready", matched '
             'to the example by the posture it copied; '
             f'{result["matched"].get("test", 0)} of the test and '
             f'{result["matched"].get("train", 0)} of the training examples matched). The '
             '"imitation floor" row scores the commands themselves against the person\'s '
             'postures on the same poses: the error the imitation puts into the examples.',
             '', '| model | ' + ' | '.join(
                 f'test RMSE {j} ({units[j]}) | test max {j}' for j in joints) + ' |',
             '|---|' + '---|' * (2 * len(joints))]
    for kind, scores in result['models'].items():
        if 'test' in scores:
            rmse, mx = cells(scores['test'], 'rmse'), cells(scores['test'], 'max_error')
            lines.append(f'| {kind} | ' + ' | '.join(
                f'{r} | {m}' for r, m in zip(rmse, mx, strict=True)) + ' |')
    if test_floor is not None:
        rmse, mx = cells(test_floor, 'rmse'), cells(test_floor, 'max_error')
        lines.append('| imitation floor (commands) | ' + ' | '.join(
            f'{r} | {m}' for r, m in zip(rmse, mx, strict=True)) + ' |')
    train_floor = result['floor'].get('train')
    if train_floor is not None and train_floor['n']:
        lines += ['', 'Imitation error on the training examples (RMSE of the commands against '
                  'the person\'s postures): ' + ', '.join(
                      f'{j} {v:.2f} {units[j]}'
                      for j, v in zip(joints, train_floor['rmse'], strict=True)) + '.']
    worst = result.get('worst_test_pose', {})
    if worst:
        lines += ['', '### Worst held-out pose of each model', '',
                  'The held-out pose with the largest error of each model (against the '
                  'person\'s posture where known, else the command), in '
                  + ', '.join(f'{units[j]} ({j})' for j in joints) + '.', '',
                  '| model | test pose | command | person | prediction | error |',
                  '|---|---|---|---|---|---|']

        def pose(values) -> str:
            return ' / '.join(f'{v:.1f}' for v in values) if values is not None else '-'

        for kind, w in worst.items():
            lines.append(f'| {kind} | {w["index"]} | {pose(w["command"])} | '
                         f'{pose(w["person"])} | {pose(w["prediction"])} | '
                         f'{" / ".join(f"{v:+.1f}" for v in w["error"])} |')
        if 'worst_image' in result:
            lines += ['', f'![eye images of the worst held-out poses]({result["worst_image"]})']
    return lines + ['']


def plot_weights(brain: EyeArmBrain, kinds, path: Path) -> None:
    """Weight maps (rows x cols per joint and model), like thesis Figs. 6.9, 6.11, 6.14."""
    rows = [(kind, np.asarray(brain.models[kind].weights), kind in FUZZY_KINDS)
            for kind in kinds if kind in brain.models]
    plots.plot_weight_grid(rows, brain.joints, brain.eye.cols, path,
                           'Weights of the eye-arm neurons (dark = high for fuzzy models)')


def plot_outputs(evals: dict, joints, path: Path) -> None:
    """Outputs against targets per model and joint, train and test (Figs. 6.6, 6.7, 6.12)."""
    panels = [(kind, {which: (res.targets, res.predictions)
                      for which in ('train', 'test')
                      if (res := evals[kind].get(which)) is not None})
              for kind in evals]
    plots.plot_outputs_against_targets(panels, joints, path)


def plot_tracking(tracks: dict[str, Track], segments: list[Segment], joints, path: Path) -> None:
    """Master versus apprentice posture over the follow and repeat segments."""
    plots.plot_tracking({name: (tr.t, tr.cmd) for name, tr in tracks.items()},
                        [(s.name, s.start, s.end) for s in segments], joints, path)


def write_report(record: RunRecord) -> tuple[Path, dict]:
    """Write ``report.md``, its PNGs and ``figures.json`` into the run directory."""
    sc = get_scenario(record.scenario)
    out = Path(record.run_dir)
    brain = EyeArmBrain(sc.joints)
    brain.load(record.memory_gen)
    kinds = sorted(brain.models)
    evals: dict = {}
    for kind in kinds:
        evals[kind] = {}
        for which in ('train', 'test'):
            if brain.memory.count(which):
                evals[kind][which] = brain.evaluate(which, kind)
    figures: dict = {'scenario': record.scenario, 'timings': record.timings,
                     'clock': record.clock, 'sim_timings': record.sim_timings,
                     'real_time_factors': real_time_factors(record),
                     'n_train': brain.memory.count('train'),
                     'n_test': brain.memory.count('test'), 'models': {},
                     'follow_model': record.follow_model, 'demo': record.demo,
                     'pose_plan': record.pose_plan, 'self_taught': record.self_taught}
    for kind in kinds:
        figures['models'][kind] = {
            which: {'rmse': _to_units(res.rmse, sc.joints),
                    'max_error': _to_units(res.max_error, sc.joints)}
            for which, res in evals[kind].items()}
        figures['models'][kind]['epochs'] = record.trained.get(kind, {}).get('epochs')
        figures['models'][kind]['train_seconds'] = record.trained.get(kind, {}).get('duration')
        cv = record.trained.get(kind, {}).get('cv_rmse')
        if cv:
            figures['models'][kind]['cv'] = {'folds': record.trained[kind].get('cv_folds'),
                                             'rmse': _to_units(np.array(cv), sc.joints)}
    figures['against_person'] = against_person(record, brain, evals, out)
    plot_weights(brain, kinds, out / 'weights.png')
    plot_outputs(evals, sc.joints, out / 'outputs.png')
    has_history = plots.plot_history(brain.histories, out / 'training.png')
    curves = live_curves(record.learning)
    folds = record.learning[-1]['cv_folds'] if record.learning else 0
    if curves:
        figures['live_learning'] = {
            'cv_folds': folds,
            'models': {kind: {'n': n.tolist(),
                              'cv_rmse': [_to_units(row, sc.joints) for row in rmse]}
                       for kind, (n, rmse) in curves.items()}}
        plots.plot_live_learning(
            {kind: (n, np.array([_to_units(row, sc.joints) for row in rmse]))
             for kind, (n, rmse) in curves.items()}, sc.joints, folds,
            out / 'live_learning.png')

    tracks = {}
    # the recording: a rosbag2 bag directory, or the single MCAP file of older runs
    if record.recording is not None and Path(record.recording).exists():
        tracks = joint_tracks(record.recording, record.scenario)
        figures['tracking'] = {}
        follow = next((seg for seg in record.segments if seg.name == 'follow'), None)
        for seg in record.segments:
            reference = tracks['master']
            reproduction = None
            if seg.name == 'repeat' and follow is not None:
                # a repeat reproduces the demonstration: compare with the master as it moved
                # during the follow, moved in time as the replay moved the follow's commands
                shift = replay_shift(record.recording, sc.n_commands, follow, seg)
                reference = shifted(reference, shift)
                # judged on the replay of the part of the demonstration the follow is judged on
                seg = Segment(seg.name, max(seg.start, follow.start + shift), seg.end)
                tracks['master (demonstration, replayed)'] = reference
                # and the apprentice's own follow: how well the repeat reproduces it
                reproduction = tracking_errors(shifted(tracks['apprentice'], shift),
                                               tracks['apprentice'], seg)
            err = tracking_errors(reference, tracks['apprentice'], seg)
            if 'rmse' in err:
                for key in ('rmse', 'rmse_aligned', 'rmse_still'):
                    err[key] = _to_units(np.array(err[key]), sc.joints)
                if reproduction is not None and 'rmse' in reproduction:
                    err['shift'] = shift
                    err['vs_follow'] = {
                        'rmse': _to_units(np.array(reproduction['rmse']), sc.joints),
                        'rmse_aligned': _to_units(np.array(reproduction['rmse_aligned']),
                                                  sc.joints),
                        'lag': reproduction['lag']}
            figures['tracking'][seg.name] = err
        if 'rmse' in figures['tracking'].get('repeat', {}) and \
                'rmse' in figures['tracking'].get('follow', {}):
            rep, fol = figures['tracking']['repeat'], figures['tracking']['follow']
            rep['minus_follow'] = [r - f for r, f in zip(rep['rmse_aligned'],
                                                          fol['rmse_aligned'], strict=True)]
        plot_tracking(tracks, record.segments, sc.joints, out / 'tracking.png')

    lines = [f'# Robot apprentice: {record.scenario.upper()} scenario', '',
             f'Run directory: `{out.name}`. Memory generation: `{record.memory_gen.name}`. '
             f'{figures["n_train"]} training and {figures["n_test"]} test examples from "the '
             f'human imitates the robot", taught with the {record.pose_plan} pose plan'
             + (f', {record.self_taught} of the training examples self-taught (the robot\'s own '
                'arm on its own cameras, before the watch)' if record.self_taught else '')
             + '.', '',
             '## Eye-arm models: errors per joint', '',
             'RMSE and maximum error on the training and the held-out test examples '
             '(degrees for shoulder and elbow, millimetres for z), and the RMSE of a k-fold '
             'cross-validation on the training examples ("CV"), by which the model to '
             'follow with is chosen (the test examples play no part in that choice).', '',
             '| model | epochs | train time (s) | ' + ' | '.join(
                 f'train RMSE {j} | CV RMSE {j} | test RMSE {j} | test max {j}'
                 for j in sc.joints) + ' |',
             '|---|---|---|' + '---|' * (4 * len(sc.joints))]
    for kind in kinds:
        m = figures['models'][kind]
        cells = []
        for c in range(len(sc.joints)):
            tr = m.get('train', {}).get('rmse', [math.nan] * 3)[c]
            te = m.get('test', {}).get('rmse', [math.nan] * 3)[c]
            mx = m.get('test', {}).get('max_error', [math.nan] * 3)[c]
            cv = m.get('cv', {}).get('rmse', [math.nan] * 3)[c]
            cells += [f'{tr:.2f}', f'{cv:.2f}' if math.isfinite(cv) else '-', f'{te:.2f}',
                      f'{mx:.2f}']
        epochs = m['epochs'] if m['epochs'] is not None else '-'
        secs = f'{m["train_seconds"]:.2f}' if m['train_seconds'] is not None else '-'
        lines.append(f'| {kind} | {epochs} | {secs} | ' + ' | '.join(cells) + ' |')
    lines += ['', '![outputs against targets](outputs.png)', '']
    lines += person_lines(figures['against_person'], sc.joints)
    lines += [
              '## Weights', '', 'Each weight modulates one cell of the '
              f'{brain.eye.rows} x {brain.eye.cols} eye (thesis Figs. 6.9, 6.11, 6.14, 6.22): '
              'fuzzy weights read as pictures of the arm\'s envelope ("rules in weights"); '
              'the classic weights (red positive, blue negative) do not. For the RBF network '
              '(beyond the thesis) the map is the mean gradient of each output over the '
              'training images.', '',
              '![weights](weights.png)', '']
    if curves:
        live = figures['live_learning']['models']
        lines += ['## Learning online, during the watch', '',
                  'The eye-arm neuron learned each training example as it arrived: the '
                  'one-pass fuzzy models at once, the classic and RBF models by refits in '
                  'the background. Each point is the '
                  f'{folds}-fold cross-validated RMSE of a model on the training examples it '
                  'had learned (degrees for shoulder and elbow, millimetres for z), as the '
                  'neuron published it; the table gives the last point of each model.', '',
                  '| model | examples | ' + ' | '.join(f'CV RMSE {j}' for j in sc.joints)
                  + ' |', '|---|---|' + '---|' * len(sc.joints)]
        for kind, curve in live.items():
            lines.append(f'| {kind} | {curve["n"][-1]} | ' + ' | '.join(
                f'{v:.2f}' for v in curve['cv_rmse'][-1]) + ' |')
        lines += ['', '![live learning curve](live_learning.png)', '']
    if has_history:
        lines += ['## Training', '', '![training curves](training.png)', '']
    if tracks:
        lines += ['## Following the master live, and repeating', '',
                  f'Model used to follow: **{record.follow_model}**'
                  f'{" (lowest CV RMSE)" if record.follow_by_cv else ""}; demonstration: '
                  f'**{record.demo}**. RMSE between the master\'s and the apprentice\'s '
                  'postures (thesis angles), raw and after removing the follow delay '
                  '(the lag that minimises the error). For the repeat, the reference is '
                  'the master\'s demonstration as it was followed, moved in time as the '
                  'replay moved the follow\'s commands (TINMAN first brings the arm to the '
                  'first command, then replays each at its time after the first). "still" '
                  'is the error an apprentice standing at the mean '
                  'posture would make: the size of the movement; a segment whose aligned '
                  'error is not below it is marked **not better than standing still**.', '',
                  '| segment | duration (s) | lag (s) | ' + ' | '.join(
                      f'RMSE {j} ({commands.joint_unit(j)}) | aligned {j} | still {j} | '
                      f'{j} better than still?' for j in sc.joints) + ' |',
                  '|---|---|---|' + '---|' * (4 * len(sc.joints))]
        for name, err in figures['tracking'].items():
            if 'rmse' not in err:
                lines.append(f'| {name} | - | - |' + ' - |' * (4 * len(sc.joints)))
                continue
            cells = [f'{err["rmse"][c]:.2f} | {err["rmse_aligned"][c]:.2f} | '
                     f'{err["rmse_still"][c]:.2f} | '
                     + ('yes' if err['better_than_still'][c]
                        else '**not better than standing still**')
                     for c in range(len(sc.joints))]
            lines.append(f'| {name} | {err["duration"]:.1f} | {err["lag"]:.2f} | '
                         + ' | '.join(cells) + ' |')
        lines.append('')
        lines += still_verdicts(figures['tracking'], sc.joints)
        repeat = figures['tracking'].get('repeat', {})
        if 'vs_follow' in repeat:
            lines += ['The repeat against the follow it replays: aligned RMSE minus the '
                      "follow's, " + ', '.join(
                          f'{j} {d:+.2f} {commands.joint_unit(j)}'
                          for j, d in zip(sc.joints, repeat['minus_follow'], strict=True))
                      + '; the apprentice\'s posture in the repeat against its posture in '
                      'the follow (same replayed time, aligned): ' + ', '.join(
                          f'{j} {v:.2f} {commands.joint_unit(j)}' for j, v in zip(
                              sc.joints, repeat['vs_follow']['rmse_aligned'], strict=True))
                      + '.', '']
        lines += ['![tracking](tracking.png)', '']
    if record.timings:
        lines += timings_table(record)
    lines += cpu_table(record)
    if record.cpu_seconds:
        figures['cpu_seconds'] = record.cpu_seconds
    lines += faults_section(record, figures['n_train'], figures['n_test'])
    if record.faults is not None:
        figures['faults'] = {'faults': record.faults, 'poses_asked': record.poses_asked}
    atomic_write_bytes(out / 'report.md', '\n'.join(lines).encode())
    atomic_write_json(out / 'figures.json', figures, sort_keys=False)
    return out / 'report.md', figures
