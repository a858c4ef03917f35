"""Experiment 7: live follow of a demonstrated trajectory through the node graph.

Runs the main job (:mod:`eye_arm_nodes.job.apprentice_scenario`, every node its own process
over DDS) in a child process: the apprentice watches the person imitate it, trains, then follows a
demonstration live while the run is recorded to MCAP.  From the run's ``figures.json`` it
takes the follow RMSE per joint and the apprentice's response lag; from the recording it
measures the latency image -> command: the ``ArmCommand`` on ``/eye_arm/master_command``
carries the camera image's stamp, so the recorder's receive time minus that stamp is the
time from the image to the command (camera, eye, neuron and two DDS hops).
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess
import sys
import time

import numpy as np

from eye_arm_nodes.experiments import progress
from eye_arm_nodes.experiments.data import ExperimentConfig
from eye_arm_nodes.experiments.report import NO_FIGURE, Result
from eye_arm_nodes.experiments.scoring import fmt

NAME = 'live_follow'
#: Child process running the scenario's ``main``.
_LAUNCH = 'import sys; from eye_arm_nodes.job.apprentice_scenario import main; main(sys.argv[1:])'


def command_latencies(recording: Path, topic: str = '/eye_arm/master_command') -> np.ndarray:
    """Receive time minus header stamp of every recorded command (seconds).

    Parameters
    ----------
    recording : pathlib.Path
        MCAP file written by the ``recorder`` node.
    topic : str
        Topic of stamped commands.

    Returns
    -------
    numpy.ndarray, shape (k,)
        Latencies in seconds, in log-time order.
    """
    from eye_arm_nodes.recording.mcap_io import read_messages
    out = []
    for _, _, log_ns, msg in read_messages(recording, [topic]):
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        out.append((log_ns - stamp) * 1e-9)
    return np.asarray(out, dtype=float)


def last_line(path: Path, tail: int = 4096) -> str:
    """The last non-empty line of a text file that another process is writing.

    Parameters
    ----------
    path : pathlib.Path
        The file (missing or empty: ``''``).
    tail : int
        Bytes read from the end.

    Returns
    -------
    str
        The line, stripped (undecodable bytes replaced).

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / 'console.log'
    >>> _ = path.write_text(chr(10).join(['[scenario] watch', '[scenario] train 3/88', '']))
    >>> last_line(path)
    '[scenario] train 3/88'
    """
    try:
        with open(path, 'rb') as handle:
            handle.seek(0, os.SEEK_END)
            size = handle.tell()
            handle.seek(max(0, size - tail))
            text = handle.read().decode(errors='replace')
    except OSError:
        return ''
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return lines[-1] if lines else ''


def _run_child(argv: list[str], env: dict, log: Path, timeout: float) -> int:
    """Run the scenario, its console to ``log``; exit status, ``-1`` on timeout.

    While it runs, the last line of its console is the experiment's progress status.
    """
    t0 = time.monotonic()
    with open(log, 'wb') as handle:
        proc = subprocess.Popen(argv, env=env, stdout=handle, stderr=subprocess.STDOUT)
        try:
            while True:
                try:
                    return proc.wait(timeout=1.0)
                except subprocess.TimeoutExpired:
                    pass
                if time.monotonic() - t0 > timeout:
                    proc.kill()
                    proc.wait()
                    return -1
                line = last_line(log)
                progress.status('node graph: ' + line[:100] if line else 'node graph starting')
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()


def _scenario_args(cfg: ExperimentConfig, run_dir: Path) -> list[str]:
    if cfg.quick:
        return ['--poses', '16', '--test-poses', '3', '--models', 'maxmin_mbms',
                '--out', str(run_dir), '--quiet-nodes', '--demo', 'wave']
    return ['--poses', str(cfg.n_poses_2d), '--test-poses', str(cfg.n_test_2d),
            '--models', 'classic,maxmin_mbms,maxmin_alpha', '--epochs',
            str(min(cfg.classic_epochs, 3000)), '--out', str(run_dir), '--quiet-nodes',
            '--demo', 'wave']


def run(cfg: ExperimentConfig, out: Path, timeout: float = 1200.0) -> Result:
    """Run the node graph's follow and measure tracking errors and latency.

    Parameters
    ----------
    cfg : ExperimentConfig
        Sizes (quick: 16 poses, one fuzzy model).
    out : pathlib.Path
        Output folder; the run goes to ``out / 'live_follow_run'``.
    timeout : float
        Seconds allowed for the child process.

    Returns
    -------
    Result
        Claims, verdicts and numbers (a failed run is reported as such, not hidden).

    Notes
    -----
    Thesis sec. 6.4: "the postures looked very similar" (qualitative).  The child uses
    ``ROS_DOMAIN_ID`` from the environment, or ``20 + pid % 70`` when it is unset, so that
    it does not meet other graphs on the host.
    """
    t0 = time.monotonic()
    res = Result(NAME, '7. Live follow through the node graph (sec. 6.4)')
    run_dir = (out / 'live_follow_run').resolve()
    run_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env.setdefault('ROS_DOMAIN_ID', str(20 + os.getpid() % 70))
    args = _scenario_args(cfg, run_dir)
    fig = res.figures
    fig['scenario_args'] = args
    fig['ros_domain_id'] = int(env['ROS_DOMAIN_ID'])
    log = run_dir / 'scenario_console.log'
    status = _run_child([sys.executable, '-c', _LAUNCH, *args], env, log, timeout)
    fig['exit_status'] = status
    figures_path = run_dir / 'figures.json'
    if status != 0 or not figures_path.is_file():
        res.claim('The robot follows the master live through the node graph (sec. 6.4).',
                  f'the scenario failed (exit status {status}); see '
                  f'live_follow_run/scenario_console.log.', 'no',
                  'The node graph run did not complete, so nothing was measured.')
        res.seconds = round(time.monotonic() - t0, 2)
        return res
    run_fig = json.loads(figures_path.read_text())
    follow = run_fig.get('tracking', {}).get('follow', {})
    fig['follow_model'] = run_fig.get('follow_model')
    fig['models_test_rmse'] = {k: v.get('test', {}).get('rmse')
                               for k, v in run_fig.get('models', {}).items()}
    fig['follow'] = {k: follow.get(k) for k in ('n', 'duration', 'rmse', 'rmse_aligned', 'lag')}
    # the run's recording as run.json names it (a bag directory; older runs: follow.mcap)
    name = json.loads((run_dir / 'run.json').read_text()).get('recording', '') \
        if (run_dir / 'run.json').is_file() else ''
    recording = run_dir / name if name else None
    lat = command_latencies(recording) if recording is not None and recording.exists() \
        else np.zeros(0)
    if lat.size:
        fig['latency_ms'] = {'count': int(lat.size),
                             'median': round(float(np.median(lat)) * 1e3, 2),
                             'p95': round(float(np.percentile(lat, 95)) * 1e3, 2),
                             'max': round(float(lat.max()) * 1e3, 2)}
    res.images = []
    for name in ('tracking.png', 'outputs.png'):
        if (run_dir / name).is_file():
            res.images.append(f'live_follow_run/{name}')
    rmse = follow.get('rmse')
    if rmse:
        aligned = follow['rmse_aligned']
        tests = fig['models_test_rmse'].get(fig['follow_model']) or []
        res.claim('Following the master with the learned model, "the postures looked very '
                  'similar" (sec. 6.4; a qualitative statement: the thesis gives no figure '
                  'to compare the follow error with).',
                  f'follow of the "wave" demonstration with {fig["follow_model"]}: RMSE '
                  f'{fmt(rmse)}; after removing the response lag of {follow["lag"]:.2f} s: '
                  f'{fmt(aligned)}'
                  + (f'; the same model on the held-out poses: {fmt(tests)}.' if tests
                     else '.'),
                  NO_FIGURE,
                  'The thesis judged the follow by eye. Beside the follow error, the model\'s '
                  'held-out error (models_test_rmse) tells how much of it is the model\'s own '
                  'and how much the live loop adds.')
    else:
        res.claim('Following the master live (sec. 6.4).',
                  'no tracking errors in the run\'s figures.json.', 'no',
                  'The recording had too few samples in the follow segment.')
    if lat.size:
        la = fig['latency_ms']
        res.claim('Latency image -> command (the thesis gives no figure; issue 7 asks for '
                  'it).',
                  f'{la["count"]} commands: median {la["median"]:.1f} ms, 95th percentile '
                  f'{la["p95"]:.1f} ms, max {la["max"]:.1f} ms (recorder receive time minus '
                  f'the image stamp).', NO_FIGURE,
                  'The camera stamps each image with the time of the scene it shows (the '
                  'joint state of the watched arm it renders, camera.py), so the figure counts '
                  'the camera\'s wait for its next frame, the render, the eye, the inference '
                  'and the transport, and also the recorder\'s own delay in taking the message '
                  '(it writes the MCAP file meanwhile); bench/bench_graph.py measures the same '
                  'chain to the command\'s stamp, without the recorder. A node-graph run '
                  'depends on process timing, so these figures (and the follow RMSE above) '
                  'change from run to run, unlike experiments 1-6.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
