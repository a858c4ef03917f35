"""The scenario's report: weight maps, outputs against targets, tracking plots, error tables.

Everything is computed from open files the run left behind: the memory generation (examples
and models, npz and JSON) and the MCAP recording of the follow and the repeat. Figures are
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
from eye_arm_nodes.report import plots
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
        'learning': record.learning}, sort_keys=False)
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
        list(data.get('learning', [])))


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
            'rmse_aligned': aligned.tolist(), 'lag': best, 'rmse_still': still.tolist()}


def _to_units(values: np.ndarray, joints) -> list[float]:
    """Normalised errors -> degrees for shoulder/elbow, millimetres for z."""
    return [float(v) * commands.joint_span(j) for v, j in zip(values, joints, strict=True)]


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
                     'n_train': brain.memory.count('train'),
                     'n_test': brain.memory.count('test'), 'models': {},
                     'follow_model': record.follow_model, 'demo': record.demo}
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
    if record.recording is not None and Path(record.recording).is_file():
        tracks = joint_tracks(record.recording, record.scenario)
        figures['tracking'] = {}
        follow = next((seg for seg in record.segments if seg.name == 'follow'), None)
        for seg in record.segments:
            reference = tracks['master']
            if seg.name == 'repeat' and follow is not None:
                # a repeat reproduces the demonstration: compare with the master as it moved
                # during the follow, shifted to the repeat's start
                shift = seg.start - follow.start
                reference = Track(reference.t + shift, reference.cmd)
                tracks['master (demonstration, replayed)'] = reference
            err = tracking_errors(reference, tracks['apprentice'], seg)
            if 'rmse' in err:
                err['rmse'] = _to_units(np.array(err['rmse']), sc.joints)
                err['rmse_aligned'] = _to_units(np.array(err['rmse_aligned']), sc.joints)
                err['rmse_still'] = _to_units(np.array(err['rmse_still']), sc.joints)
            figures['tracking'][seg.name] = err
        plot_tracking(tracks, record.segments, sc.joints, out / 'tracking.png')

    lines = [f'# Robot apprentice: {record.scenario.upper()} scenario', '',
             f'Run directory: `{out.name}`. Memory generation: `{record.memory_gen.name}`. '
             f'{figures["n_train"]} training and {figures["n_test"]} test examples from "the '
             'human imitates the robot".', '',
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
    lines += ['', '![outputs against targets](outputs.png)', '',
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
                  'the master\'s demonstration as it was followed, shifted to the start of '
                  'the repeat. "still" is the error an apprentice standing at the mean '
                  'posture would make: the size of the movement.', '',
                  '| segment | duration (s) | lag (s) | ' + ' | '.join(
                      f'RMSE {j} ({commands.joint_unit(j)}) | aligned {j} | still {j}'
                      for j in sc.joints) + ' |', '|---|---|---|' + '---|' * (3 * len(sc.joints))]
        for name, err in figures['tracking'].items():
            if 'rmse' not in err:
                lines.append(f'| {name} | - | - |' + ' - |' * (3 * len(sc.joints)))
                continue
            cells = [f'{err["rmse"][c]:.2f} | {err["rmse_aligned"][c]:.2f} | '
                     f'{err["rmse_still"][c]:.2f}' for c in range(len(sc.joints))]
            lines.append(f'| {name} | {err["duration"]:.1f} | {err["lag"]:.2f} | '
                         + ' | '.join(cells) + ' |')
        lines += ['', '![tracking](tracking.png)', '']
    if record.timings:
        lines += ['## Timings', '', '| step | wall time (s) |', '|---|---|']
        lines += [f'| {k} | {v:.1f} |' for k, v in record.timings.items()]
        lines.append('')
    atomic_write_bytes(out / 'report.md', '\n'.join(lines).encode())
    atomic_write_json(out / 'figures.json', figures, sort_keys=False)
    return out / 'report.md', figures
