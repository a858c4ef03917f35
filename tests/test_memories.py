"""Memories survive kill -9 of TINMAN or the neuron during a save (issue 8, item 3).

The neuron and TINMAN run as real processes sharing a memory directory. Again and again the
test asks TINMAN to save (``/tinman/save_memory``: the neuron writes examples and models into
a staging directory, TINMAN adds its own files and commits the generation) and kills one of
the two with SIGKILL at a random moment of that save, then restarts it. After every kill:

* the memory on disk loads completely to the last committed generation (every file of it,
  and they agree), never older than before the kill and at most one newer;
* the restarted TINMAN wakes with that generation's age, and the restarted neuron with its
  examples.

Then a corrupt newest generation is refused with a clear message and the previous one loads.
Five kills run in the normal suite; ``--run-slow`` runs 100.
"""
from __future__ import annotations

from pathlib import Path
import time

import numpy as np
import pytest

from eye_arm_nodes.testing import graph_harness as harness

pytestmark = [pytest.mark.system, pytest.mark.long(rank=4)]


@pytest.fixture(scope='module')
def memgraph(tmp_path_factory):
    from apprentice_msgs.srv import AddExample, TrainModel

    from eye_arm_nodes.job.graph_client import GraphClient
    run_dir = tmp_path_factory.mktemp('memories')
    memory = run_dir / 'memory'
    with harness.ros_domain(2):
        overrides = {'tinman': {'phase_timeout': 3.0, 'wake_on_start': True},
                     'eye_arm_neuron': {'memory_dir': str(memory)}}
        graph = harness.start_graph(run_dir, ['eye_arm_neuron', 'tinman'], overrides,
                                    str(memory))
        client = GraphClient('memories_probe')
        try:
            for fqn in ('/eye_arm/eye_arm_neuron', '/tinman/tinman'):
                harness.wait_until(lambda f=fqn: harness.node_answers(client, f, 5.0),
                                   harness.STARTUP_TIMEOUT, f'{fqn} to answer', graph=graph)
            rng = np.random.default_rng(0)
            for i in range(30):   # something worth remembering: examples and a model
                request = harness.example_request(data=[float(v) for v in rng.random(192)],
                                          shoulder=0.1 + 0.02 * i, elbow=0.3 + 0.02 * i)
                assert client.call(AddExample, '/eye_arm/add_example', request).success
            trained = client.call(TrainModel, '/eye_arm/train',
                                  TrainModel.Request(model_kind='maxmin_alpha'), 60.0)
            assert trained.success, trained.message
            yield {'graph': graph, 'client': client, 'run_dir': run_dir, 'memory': memory}
        finally:
            client.close()
            graph.stop()


def disk_state(memory: Path) -> tuple[int, int]:
    """(age, training examples) of the committed generation, after loading all its files."""
    from eye_arm_nodes.cores.brain import EyeArmBrain
    from eye_arm_nodes.cores.memory import MemoryStore
    from eye_arm_nodes.cores.tinman import (
        REPEAT_FILE,
        TINMAN_FILE,
        RepeatBuffer,
        TinmanMemory,
    )

    current = MemoryStore(memory).current()
    if current is None:
        return 0, 0
    age = TinmanMemory.load(current / TINMAN_FILE).age
    RepeatBuffer.load(current / REPEAT_FILE)
    brain = EyeArmBrain(('shoulder', 'elbow'))
    brain.load(current)
    return age, brain.memory.count('train')


def save_once(env, timeout: float = 30.0) -> float:
    """Ask TINMAN to save and wait until it is asleep; return how long it took."""
    from apprentice_msgs.srv import SaveMemory

    c = env['client']
    before = disk_state(env['memory'])[0]
    for _attempt in range(3):
        # a neuron that has just restarted may miss TINMAN's first request: TINMAN then
        # gives the save up after phase_timeout (memories unchanged) and a user asks again
        t0 = time.monotonic()
        response = c.call(SaveMemory, '/tinman/save_memory', SaveMemory.Request(), timeout)
        assert response.success, response.message
        try:
            harness.wait_until(lambda: disk_state(env['memory'])[0] > before, 10.0,
                               'the save to commit', client=c, poll=0.02)
            return time.monotonic() - t0
        except AssertionError:
            harness.wait_until(lambda: c.state.behaviour == 'idle', 30.0, 'TINMAN to give up',
                               client=c)
    raise AssertionError(f'three saves did not commit; TINMAN says {c.state.status!r}')


def kill_during_saves(env, kills: int, seed: int) -> list[str]:
    from apprentice_msgs.srv import Evaluate, SaveMemory

    graph, c, memory = env['graph'], env['client'], env['memory']
    rng = np.random.default_rng(seed)
    duration = float(np.median([save_once(env) for _ in range(3)]))
    lines = []
    for k in range(kills):
        victim = str(rng.choice(['tinman', 'eye_arm_neuron']))
        age_before, _ = disk_state(memory)
        response = c.call(SaveMemory, '/tinman/save_memory', SaveMemory.Request(), 30.0)
        assert response.success, response.message
        time.sleep(float(rng.uniform(0.0, 1.5 * duration)))
        graph.restart(victim)
        age, n_train = disk_state(memory)   # loads every file, or raises
        assert age_before <= age <= age_before + 1, (k, victim, age_before, age)
        fqn = harness.FQN_2D[victim]
        harness.wait_until(lambda f=fqn: harness.node_answers(c, f, 5.0),
                           harness.STARTUP_TIMEOUT, f'{victim} to come back', graph=graph)
        if victim == 'tinman':
            harness.wait_until(lambda a=age: c.state is not None and c.state.age == a
                               and c.state.behaviour == 'idle', 60.0,
                               f'the restarted TINMAN to wake with age {age}', client=c,
                               logs=(env['run_dir'], ('tinman', 'eye_arm_neuron')))
        else:
            result = c.call(Evaluate, '/eye_arm/evaluate', Evaluate.Request(set='train'), 30.0)
            assert result.success and result.n_examples == n_train, result.message
            # TINMAN gives up a save whose neuron died (phase_timeout) and is ready again
            harness.wait_until(lambda: c.state is not None and c.state.behaviour in
                               ('idle', 'sleep'), 30.0, 'TINMAN to be ready', client=c)
        lines.append(f'kill {k + 1}: {victim} -> generation age {age} (before {age_before})')
    assert graph.dead() == []
    print(f'\n[memories] {kills} kills during saves of about {duration * 1000:.0f} ms: '
          f'memory always loaded to the last committed generation')
    return lines


def test_memories_survive_kills_during_saves(memgraph):
    lines = kill_during_saves(memgraph, 5, seed=1)
    assert len(lines) == 5


@pytest.mark.slow
def test_memories_survive_100_kills_during_saves(memgraph):
    lines = kill_during_saves(memgraph, 100, seed=2)
    assert len(lines) == 100


def test_a_corrupt_newest_generation_is_refused_and_the_previous_one_is_woken(memgraph):
    from eye_arm_nodes.cores.memory import MemoryStore

    graph, c, memory = memgraph['graph'], memgraph['client'], memgraph['memory']
    save_once(memgraph)
    save_once(memgraph)
    store = MemoryStore(memory)
    newest = store.current()
    previous_age = disk_state(memory)[0] - 1
    data = (newest / 'examples.npz').read_bytes()
    (newest / 'examples.npz').write_bytes(data[:len(data) // 2])    # truncated
    graph.restart('tinman')
    harness.wait_until(lambda: c.state is not None and c.state.age == previous_age and
                       c.state.behaviour == 'idle' and 'awake' in c.state.status, 60.0,
                       f'TINMAN to wake with the previous generation (age {previous_age})',
                       client=c, graph=graph)
    log = harness.log_text(memgraph['run_dir'], 'tinman')
    # the generation's manifest no longer matches: skipped before the neuron is asked
    assert f'generation {newest.name} skipped: ' in log
    assert 'examples.npz has' in log and '(truncated or extended after it was saved)' in log
    assert newest.is_dir() and store.current() == newest     # kept as it was
