"""Self-taught examples: the robot poses its own arm and learns from its own cameras (``learn``).

A person's time is what teaching costs; the robot's own arm is free and its labels are exact
(the command it gave). In 3D the apprentice's cameras see it as the master's see the master
(the same placements relative to each robot, rtx_sim ``scene_3d``), so an example of its own
arm is an example for the master's images. The main job's ``--self-taught N`` runs this
before the person's watch; the examples join the training set.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import time

#: Offset of the self-taught poses' seed from the watch's: other jitter, other poses.
SEED_OFFSET = 1000
TINMAN = '/tinman/tinman'


@dataclass(frozen=True)
class SelfTaught:
    """What a self-taught session stored."""

    n_poses: int          # poses asked for
    n_examples: int       # training examples stored (all of the own arm)
    seconds: float        # wall time of the session


def learn_own_arm(client, n_poses: int, seed: int, restore: dict, say: Callable[[str], None],
                  on_tick: Callable[[], None] | None = None) -> SelfTaught:
    """Run TINMAN's ``learn`` over ``n_poses`` poses of the robot's own arm, all for training.

    Parameters
    ----------
    client : eye_arm_nodes.job.graph_client.GraphClient
        A client of the running graph.
    n_poses : int
        Poses to learn from, >= 2.
    seed : int
        The watch's pose seed; the self-taught poses use ``seed + SEED_OFFSET``.
    restore : dict
        TINMAN's teaching parameters to set again afterwards (``n_poses``, ``n_test``,
        ``pose_seed``, ``pose_plan`` of the watch that follows).
    say : callable
        Prints a progress line.
    on_tick : callable, optional
        Called while waiting (e.g. to check the graph is alive).

    Raises
    ------
    RuntimeError
        When TINMAN refuses the parameters or the behaviour, or ``n_poses`` < 2.
    """
    if n_poses < 2:
        raise RuntimeError(f'--self-taught needs at least 2 poses, got {n_poses}')
    start = time.monotonic()
    before = client.state.n_train if client.state is not None else 0
    ok, why = client.set_parameters(TINMAN, {'n_poses': int(n_poses), 'n_test': 0,
                                             'pose_seed': int(seed) + SEED_OFFSET,
                                             'pose_plan': 'thesis'})
    if not ok:
        raise RuntimeError(f'TINMAN refused the self-taught session: {why}')
    client.set_master_mode('hold')       # nobody imitates the robot while it teaches itself
    response = client.set_behaviour('learn')
    if not response.success:
        raise RuntimeError(f'learn refused: {response.message}')
    say(f'learn: {n_poses} poses of its own arm on its own cameras (exact labels, no person)')
    last = [-1.0]

    def tick():
        if on_tick is not None:
            on_tick()
        p = client.state.progress if client.state else 0.0
        if p - last[0] >= 0.25 or (p >= 1.0 and last[0] < 1.0):
            say(f'learn {100 * p:3.0f}%  {client.state.status}')
            last[0] = p

    client.wait_for(lambda: client.state.behaviour == 'learn', 30.0, 'learn to start', tick)
    state = client.wait_behaviour('idle', timeout=30.0 * n_poses, on_tick=tick)
    ok, why = client.set_parameters(TINMAN, restore)
    if not ok:
        raise RuntimeError(f'TINMAN refused the watch\'s teaching parameters again: {why}')
    master = client.set_master_mode('imitate')
    if not master.success:
        raise RuntimeError(f'the master refused to imitate again: {master.message}')
    stored = int(state.n_train) - int(before)
    result = SelfTaught(int(n_poses), stored, time.monotonic() - start)
    say(f'learn done: {stored} self-taught examples in {result.seconds:.0f} s')
    return result
