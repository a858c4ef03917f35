"""Benchmark of the running apprentice graph: latency, follow rate, learning time.

Run (in the workspace environment, ``. scripts/env.sh``)::

    python bench/bench_graph.py [--poses 97] [--follow-seconds 20] [--sim-time] [--json out.json]

The whole 2D graph runs as separate processes over DDS, as ``bringup`` starts it. The bench

1. measures, in this process, the floor of one camera-to-command step: rendering a
   256 x 192 frame of the scene, the eye (16 x 16 block means) and the trained model's
   inference (the three things a frame needs, without any middleware);
2. lets TINMAN learn by watching (the human imitates the robot) over ``--poses`` teaching
   poses and trains the fuzzy model: the wall time, and where it goes per pose (the robot's
   move and settling, the person's imitation, the look);
3. follows the master's ``wave`` demonstration with both cameras rendering: the loop rate
   (apprentice commands per second) and the latency from a camera image (its stamp, taken
   when the frame is published) to the apprentice command made from it (its stamp).

Each figure is printed with its ratio to the thesis (one sample per finished move, about
one a second; learning from 97 poses in under five minutes) and to the floor measured in the
same run, and against the goals of issue 8 (follow >= 15 Hz, p95 latency <= 50 ms, learning
from 97 poses <= 60 s). Nothing is compared with a constant of this machine.
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import statistics
import sys
import tempfile
import time

os.environ.setdefault('MUJOCO_GL', 'egl')
ROOT = Path(__file__).resolve().parents[1]

import numpy as np  # noqa: E402

THESIS_SAMPLE_RATE = 1.0      # Hz: one image-command sample per finished move
THESIS_LEARNING = 300.0       # s: "under five minutes" for the 97 poses
GOAL_RATE, GOAL_P95, GOAL_LEARNING = 15.0, 0.050, 60.0
#: Issue 22: the watch of 97 poses in at most this many wall seconds on the simulated clock.
GOAL_SIM_WATCH = 15.0
#: Looser settle detection (``--tuned``): rest is judged at 0.05 rad/s for 50 ms (as the
#: scenario files do) and a pose is reached within 0.02 rad (1.1 degrees, a quarter of the
#: person's imitation error) instead of 0.01 rad.
TUNED = ['master_arm.settle_speed=0.05', 'master_arm.settle_time=0.05',
         'master_arm.reaction_time=0.05', 'tinman.settle_time=0.05',
         'tinman.settle_speed=0.05', 'tinman.settle_tolerance=0.02']


def floor_step(repeats: int = 40) -> dict:
    """Median render, eye and inference times of one frame, in this process (s)."""
    from fuzzy_core.eye_arm import make_model
    from rtx_sim import Eye, World, commands, poses

    eye = Eye(12, 16)
    cmds = poses.teaching_poses('2d', n=repeats)
    renders, eyes, X = [], [], []
    with World('scene_2d') as world:
        world.render('human_overhead')   # GL context and first upload outside the timing
        for cmd in cmds:
            q = world.joint_positions('apprentice')
            q[[1, 2]] = commands.to_joint('rtx', cmd)
            world.set_joint_positions('apprentice', q)
            t0 = time.perf_counter()
            frame = world.render('human_overhead')
            t1 = time.perf_counter()
            grey = frame if frame.ndim == 2 else frame.mean(axis=2).astype(np.uint8)
            e = eye(grey)
            t2 = time.perf_counter()
            renders.append(t1 - t0)
            eyes.append(t2 - t1)
            X.append(e.ravel())
    X = np.array(X)
    model = make_model('maxmin_mbms')
    model.fit(X, np.asarray(cmds))
    infer = []
    for x in X:
        t0 = time.perf_counter()
        model.predict(x)
        infer.append(time.perf_counter() - t0)
    out = {'render': statistics.median(renders), 'eye': statistics.median(eyes),
           'inference': statistics.median(infer)}
    out['step'] = out['render'] + out['eye'] + out['inference']
    return out


def breakdown(sent, done, joints, pos_tol: float = 0.01, vel_tol: float = 0.03) -> dict:
    """Mean seconds per pose of: the robot's move until at rest at the pose; the person's
    imitation until "ready" (imitation_done); the look and store until the next pose.

    From the probe's arrival times of the apprentice commands (a new value = a new pose),
    the apprentice's joint states (at rest: within ``pos_tol`` of the pose, slower than
    ``vel_tol``, TINMAN's default settle test) and the master's ``imitation_done``.
    """
    from rtx_sim import commands

    changes, last = [], None
    for msg, t in zip(sent.messages, sent.times, strict=True):
        value = (msg.shoulder, msg.elbow)
        if value != last:
            changes.append((t, value))
            last = value
    js = [(t, np.array(m.position), np.array(m.velocity), list(m.name))
          for m, t in zip(joints.messages, joints.times, strict=True)]
    move, imitate, look = [], [], []
    start = 0
    for i, (t, value) in enumerate(changes[:-1]):
        target = commands.to_joint('rtx', np.array(value))
        settled = None
        while start < len(js) and js[start][0] < t:
            start += 1
        for tj, q, qd, names in js[start:]:
            idx = [names.index('apprentice_shoulder'), names.index('apprentice_elbow')]
            if np.abs(q[idx] - target).max() <= pos_tol and np.abs(qd[idx]).max() <= vel_tol:
                settled = tj
                break
        ready = [x for x in done.times if x > t]
        if settled is not None and ready and ready[0] < changes[i + 1][0]:
            move.append(settled - t)
            imitate.append(ready[0] - settled)
            look.append(changes[i + 1][0] - ready[0])
    def mean(values):
        return float(np.mean(values)) if values else float('nan')
    return {'move': mean(move), 'imitate': mean(imitate), 'look': mean(look)}


def run_graph(n_poses: int, follow_seconds: float, echo: bool,
              extra: dict | None = None, sim_time: bool = False) -> dict:
    from apprentice_msgs.msg import ArmCommand, ImitationDone
    from sensor_msgs.msg import JointState

    from eye_arm_nodes.job.graph_client import GraphClient
    from eye_arm_nodes.nodes.conversions import stamp_to_seconds
    from eye_arm_nodes.testing import graph_harness as harness

    run_dir = Path(tempfile.mkdtemp(prefix='bench_graph-'))
    memory = run_dir / 'memory'
    overrides = {'tinman': {'n_poses': n_poses, 'n_test': min(9, max(n_poses // 10, 1)),
                            'model_kind': 'maxmin_mbms', 'auto_train': True,
                            'wake_on_start': False}}
    for node, params in (extra or {}).items():
        overrides[node] = {**overrides.get(node, {}), **params}
    out: dict = {'run_dir': str(run_dir), 'overrides': overrides}
    with harness.ros_domain(8):
        graph = harness.start_graph(run_dir, harness.NODES_2D, overrides, str(memory),
                                    echo=echo, use_sim_time=sim_time)
        client = GraphClient('bench_graph', use_sim_time=sim_time)
        try:
            for key, fqn in harness.FQN_2D.items():
                harness.wait_until(lambda f=fqn: harness.node_answers(client, f, 5.0),
                                   harness.STARTUP_TIMEOUT, f'{key} to answer', graph=graph)
            sent = harness.TopicLog(client, ArmCommand, '/apprentice/command')
            done = harness.TopicLog(client, ImitationDone, '/master/imitation_done')
            joints = harness.TopicLog(client, JointState, '/apprentice/joint_states')
            if sim_time:
                harness.wait_until(lambda: client.now() > 0.0, 30.0, 'the simulated clock',
                                   client=client, graph=graph)
            t0, sim0 = time.monotonic(), client.now()
            assert client.set_behaviour('watch').success
            harness.wait_until(lambda: client.state is not None and
                               client.state.behaviour == 'idle' and
                               client.state.model_kind != '', 60.0 * n_poses,
                               'TINMAN to watch and train', client=client, graph=graph,
                               poll=0.1)
            out['learning'] = time.monotonic() - t0
            out['learning_simulated'] = client.now() - sim0
            out['examples'] = client.state.n_train + client.state.n_test
            out['status'] = client.state.status
            out['per_pose'] = out['learning'] / max(out['examples'], 1)
            out.update(breakdown(sent, done, joints))
            for log in (sent, done, joints):
                client.node.destroy_subscription(log.sub)
            # follow with both cameras rendering (on the simulated clock, in real time, as
            # the main job does: the loop's latency is then what it is in real time)
            if sim_time:
                ok, reason = client.set_parameters('/sim_clock', {'real_time_factor': 1.0})
                assert ok, reason
            image_stamps: list[float] = []
            client.node.create_subscription(
                ArmCommand, '/eye_arm/master_command',
                lambda m: image_stamps.append(stamp_to_seconds(m.header.stamp)), 100)
            cmds = harness.TopicLog(client, ArmCommand, '/apprentice/command', qos=100)
            harness.start_following(client, graph)
            client.spin_for(2.0)   # the loop settles
            t_start = time.monotonic()
            n0 = len(cmds.messages)
            client.spin_for(follow_seconds)
            span = time.monotonic() - t_start
            msgs = cmds.messages[n0:]
            out['follow_rate'] = len(msgs) / span
            images = np.array(sorted(image_stamps))
            latencies = []
            for m in msgs:
                t_cmd = stamp_to_seconds(m.header.stamp)
                k = int(np.searchsorted(images, t_cmd, side='right')) - 1
                if k >= 0:
                    latencies.append(t_cmd - images[k])
            out['latency_p50'] = float(np.percentile(latencies, 50))
            out['latency_p95'] = float(np.percentile(latencies, 95))
            out['latency_n'] = len(latencies)
            out['dead'] = graph.dead()
        finally:
            client.close()
            graph.stop()
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--poses', type=int, default=97)
    parser.add_argument('--follow-seconds', type=float, default=20.0)
    parser.add_argument('--json', default='', help='also write the figures to this file')
    parser.add_argument('--echo', action='store_true', help='show the nodes\' output')
    parser.add_argument('--set', action='append', default=[], metavar='NODE.PARAM=VALUE',
                        help='override a node parameter, e.g. master_arm.settle_time=0.05')
    parser.add_argument('--sim-time', action='store_true',
                        help='run the graph on the simulated clock (sim_clock): the watch as '
                        'fast as the graph keeps up, the follow in real time')
    parser.add_argument('--tuned', action='store_true',
                        help='use the faster settle detection and person (see OPERATIONS.md)')
    args = parser.parse_args(argv)
    from eye_arm_nodes.supervision.bringup import parse_overrides
    extra = parse_overrides((TUNED if args.tuned else []) + args.set)

    floor = floor_step()
    print(f'[bench] floor of one frame (this process): render {floor["render"] * 1e3:.1f} ms '
          f'+ eye {floor["eye"] * 1e3:.2f} ms + inference {floor["inference"] * 1e3:.2f} ms '
          f'= {floor["step"] * 1e3:.1f} ms ({1 / floor["step"]:.0f} Hz)', flush=True)
    graph = run_graph(args.poses, args.follow_seconds, args.echo, extra, args.sim_time)
    if extra:
        print(f'[bench] parameters changed: {extra}')
    rate, p50, p95 = graph['follow_rate'], graph['latency_p50'], graph['latency_p95']
    learning = graph['learning']
    print(f'[bench] latency image -> apprentice command: p50 {p50 * 1e3:.1f} ms, p95 '
          f'{p95 * 1e3:.1f} ms over {graph["latency_n"]} commands; p95 / floor '
          f'{p95 / floor["step"]:.2f}; thesis (one sample per move, ~1 s) / p95 '
          f'{1 / THESIS_SAMPLE_RATE / p95:.0f}; goal <= {GOAL_P95 * 1e3:.0f} ms: '
          f'{"met" if p95 <= GOAL_P95 else "NOT met"}')
    print(f'[bench] follow loop rate with both cameras rendering: {rate:.1f} Hz; / thesis '
          f'{rate / THESIS_SAMPLE_RATE:.1f}; / floor {rate * floor["step"]:.2f}; goal >= '
          f'{GOAL_RATE:.0f} Hz: {"met" if rate >= GOAL_RATE else "NOT met"}')
    floor_learning = graph['examples'] * floor['step']
    print(f'[bench] learning from {args.poses} poses ({graph["examples"]} examples stored, '
          f'then trained): {learning:.1f} s, {graph["per_pose"]:.2f} s a pose; / thesis '
          f'({THESIS_LEARNING:.0f} s) {learning / THESIS_LEARNING:.2f}; / floor (one frame a '
          f'pose) {learning / floor_learning:.0f}; goal <= {GOAL_LEARNING:.0f} s: '
          f'{"met" if learning <= GOAL_LEARNING else "NOT met"}')
    if args.sim_time:
        sim = graph['learning_simulated']
        print(f'[bench] on the simulated clock: the watch took {sim:.1f} s of simulated time '
              f'in {learning:.1f} s of wall time (real-time factor {sim / learning:.2f}); goal '
              f'<= {GOAL_SIM_WATCH:.0f} s wall: '
              f'{"met" if learning <= GOAL_SIM_WATCH else "NOT met"}')
    # the probe times the messages as they arrive: wall seconds, on either clock
    print('[bench] where a pose\'s time goes (wall s' + (', on the simulated clock)'
                                                       if args.sim_time else ')')
          + ': robot moves and comes to rest '
          f'{graph["move"]:.2f} s, the person imitates until ready {graph["imitate"]:.2f} s, '
          f'look and store {graph["look"]:.2f} s')
    print(f'[bench] {graph["status"]}; nodes dead: {graph["dead"] or "none"}; logs in '
          f'{graph["run_dir"]}')
    if args.json:
        Path(args.json).write_text(json.dumps({'floor': floor, **graph}, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
