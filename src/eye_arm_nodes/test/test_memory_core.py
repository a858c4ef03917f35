"""Tests of the memories on disk (eye_arm_nodes.cores.memory and the files TINMAN writes), no ROS.

* A child process commits generations (examples, models' brain file, TINMAN's memory, the
  repeat buffer) as fast as it can and is killed with SIGKILL at random moments, many times:
  the memory always loads to the last committed generation, complete, never a mixture.
* Corrupt, truncated and newer-version files are refused with a message that says what is
  wrong, and the loader falls back to the previous generation, which is kept.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from eye_arm_nodes.cores.brain import EyeArmBrain
from eye_arm_nodes.cores.memory import (
    MANIFEST_FILE,
    ExampleMemory,
    MemoryStore,
    atomic_write_json,
    atomic_write_npz,
    read_version,
)
from eye_arm_nodes.cores.tinman import REPEAT_FILE, TINMAN_FILE, RepeatBuffer, TinmanMemory

KILLS = int(os.environ.get('APPRENTICE_MEMORY_KILLS', '25'))

WRITER = textwrap.dedent('''
    import sys, numpy as np
    from eye_arm_nodes.cores.brain import EyeArmBrain
    from eye_arm_nodes.cores.memory import MemoryStore
    from eye_arm_nodes.cores.tinman import RepeatBuffer, TinmanMemory
    store = MemoryStore(sys.argv[1])
    cur = store.current()
    age = TinmanMemory.load(cur / 'tinman.json').age if cur else 0
    brain = EyeArmBrain(('shoulder', 'elbow'))
    while True:
        age += 1
        stage = store.begin()
        brain.memory.clear('all')
        for i in range(age % 7 + 1):     # the generation's number is in every file
            brain.add_example('train', np.full((12, 16), (age % 100) / 100.0),
                              [(age % 1000) / 1000.0, 0.5])
        brain.epochs_total = age
        brain.save(stage)
        repeat = RepeatBuffer()
        for i in range(age % 5):
            repeat.append(float(i), np.array([(age % 1000) / 1000.0, 0.5]))
        repeat.save(stage / 'repeat.npz')
        TinmanMemory(age=age).save(stage / 'tinman.json')
        store.commit(stage)
        print(age, flush=True)
''')


def load_generation(path: Path) -> int:
    """Load every file of a generation; return its number after checking they agree."""
    age = TinmanMemory.load(path / TINMAN_FILE).age
    brain = EyeArmBrain(('shoulder', 'elbow'))
    brain.load(path)
    repeat = RepeatBuffer.load(path / REPEAT_FILE)
    X, Y = brain.memory.arrays('train')
    assert brain.epochs_total == age
    assert len(X) == age % 7 + 1
    assert np.allclose(X, (age % 100) / 100.0) and np.allclose(Y[:, 0], (age % 1000) / 1000)
    assert len(repeat) == age % 5
    return age


def test_sigkill_at_random_moments_always_leaves_the_last_committed_generation(tmp_path):
    rng = np.random.default_rng(5)
    root = tmp_path / 'memory'
    store = MemoryStore(root)
    last_seen = 0
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    for kill in range(KILLS):
        proc = subprocess.Popen([sys.executable, '-c', WRITER, str(root)],
                                stdout=subprocess.PIPE, text=True, env=env)
        committed = []
        first = proc.stdout.readline()     # wait until it has committed once
        assert first.strip().isdigit(), first
        committed.append(int(first))
        time.sleep(float(rng.uniform(0.0, 0.05)))
        proc.send_signal(signal.SIGKILL)
        out, _ = proc.communicate(timeout=30)
        committed += [int(x) for x in out.split()]
        assert proc.returncode == -signal.SIGKILL
        current = store.current()
        assert current is not None
        age = load_generation(current)
        # the last generation the writer reported committed, or the one after it if the kill
        # came between the pointer's replacement and the report
        assert committed[-1] <= age <= committed[-1] + 1, (kill, committed[-3:], age)
        assert age > last_seen
        last_seen = age
        candidates, problems = store.candidates()
        assert candidates[0] == current and problems == []
        assert len(store.generations()) <= store.keep + 1
    assert last_seen >= KILLS


def make_generations(root: Path, n: int) -> MemoryStore:
    store = MemoryStore(root)
    brain = EyeArmBrain(('shoulder', 'elbow'))
    for age in range(1, n + 1):
        stage = store.begin()
        brain.add_example('train', np.full((12, 16), age / 10), [age / 10, 0.5])
        brain.epochs_total = age
        brain.save(stage)
        RepeatBuffer().save(stage / REPEAT_FILE)
        TinmanMemory(age=age).save(stage / TINMAN_FILE)
        store.commit(stage)
    return store


def newest_loadable(store: MemoryStore) -> tuple[int | None, list[str]]:
    """What a waking TINMAN does: the first candidate that loads completely."""
    candidates, messages = store.candidates()
    for path in candidates:
        try:
            age = TinmanMemory.load(path / TINMAN_FILE).age
            RepeatBuffer.load(path / REPEAT_FILE)
            EyeArmBrain(('shoulder', 'elbow')).load(path)
            return age, messages
        except (ValueError, OSError) as exc:
            messages.append(str(exc))
    return None, messages


@pytest.mark.parametrize('damage, message', [
    (lambda g: (g / 'examples.npz').write_bytes((g / 'examples.npz').read_bytes()[:100]),
     'examples.npz is not a readable npz file'),
    (lambda g: (g / 'examples.npz').write_bytes(b''), 'examples.npz is not a readable npz'),
    (lambda g: (g / TINMAN_FILE).write_text('{"age": 3, '), 'tinman.json is not valid JSON'),
    (lambda g: (g / TINMAN_FILE).write_bytes(b'\xff\xfe\x00'), 'tinman.json is not valid JSON'),
    (lambda g: atomic_write_json(g / TINMAN_FILE, {'age': 3, 'format_version': 2}),
     "tinman.json has format version 2, newer than this program's 1"),
    (lambda g: atomic_write_json(g / 'brain.json', {'format_version': 9}),
     "brain.json has format version 9, newer than this program's 1"),
    (lambda g: atomic_write_json(g / TINMAN_FILE, {'age': -1, 'format_version': 1}),
     'age must be an int in [0, 2**32), got -1'),
    (lambda g: atomic_write_json(g / TINMAN_FILE, {'age': 1, 'model_kind': [1],
                                                   'format_version': 1}),
     'model_kind must be a string'),
    (lambda g: (g / REPEAT_FILE).unlink(), 'repeat.npz does not exist'),
    (lambda g: np.savez(g / REPEAT_FILE, format_version=np.array(1), times=np.zeros(2),
                        commands=np.zeros(2)), 'times must have shape (p,) and commands'),
    (lambda g: np.savez(g / 'examples.npz', format_version=np.array(1)),
     'examples.npz lacks'),
])
@pytest.mark.parametrize('manifests', [True, False])
def test_a_damaged_newest_generation_is_refused_and_the_previous_one_loads(tmp_path, damage,
                                                                           message,
                                                                           manifests):
    """With manifests the damage is found by its checksum, without by the loaders."""
    store = make_generations(tmp_path / 'memory', 3)
    newest = store.current()
    if not manifests:                 # a store written before manifests existed
        for gen in store.generations():
            (gen / MANIFEST_FILE).unlink()
    damage(newest)
    age, messages = newest_loadable(store)
    assert age == 2
    if manifests:
        first = message.split()[0]
        damaged = first if first.endswith(('.npz', '.json')) else \
            REPEAT_FILE if first == 'times' else TINMAN_FILE
        assert messages[0].startswith(f'generation {newest.name} skipped: {newest / damaged} '), \
            messages
        assert any(fault in messages[0] for fault in (
            '(its content changed after it was saved)', 'MANIFEST.json lists it',
            '(truncated or extended after it was saved)')), messages
    else:
        assert any(message in m for m in messages), messages
    assert newest.is_dir() and store.current() == newest   # nothing deleted or moved


def test_broken_pointers_fall_back_to_the_newest_generation(tmp_path):
    store = make_generations(tmp_path / 'memory', 2)
    (store.root / 'CURRENT').write_text('gen-000099\n')
    candidates, problems = store.candidates()
    assert [p.name for p in candidates] == ['gen-000002', 'gen-000001']
    assert problems == [f'{store.root / "CURRENT"} names gen-000099, which does not exist; '
                        'it is refused']
    (store.root / 'CURRENT').write_text('../../etc\n')
    assert 'not a generation' in store.candidates()[1][0]
    (store.root / 'CURRENT').write_bytes(b'\xff\xfe')
    assert store.candidates()[1] == [f'{store.root / "CURRENT"} is not text; it is refused']


def test_a_renamed_but_uncommitted_generation_is_not_offered(tmp_path):
    """A kill between the rename and the pointer's replacement: the old one stays current."""
    store = make_generations(tmp_path / 'memory', 2)
    stage = store.begin()
    (stage / 'partial').write_text('x')
    os.rename(stage, store.root / 'gen-000003')
    assert [p.name for p in store.candidates()[0]] == ['gen-000002', 'gen-000001']
    assert MemoryStore(tmp_path / 'empty').candidates() == ([], [])


def test_example_memory_refuses_inconsistent_files(tmp_path):
    path = tmp_path / 'examples.npz'
    memory = ExampleMemory(2)
    memory.add('train', np.zeros((2, 2)), [0.1, 0.2], 'a')
    memory.save(path)
    assert ExampleMemory.load(path).count('train') == 1
    data = dict(np.load(path))
    for key, value, text in (('train_eyes', np.full((1, 2, 2), 7.0), 'finite in [0, 1]'),
                             ('n_commands', np.array([2, 3]), 'n_commands must be one'),
                             ('train_commands', np.zeros(2), 'must hold float64 eyes'),
                             ('train_eyes', np.zeros((1, 2, 2), np.float32),
                              'float64 eyes (p, rows, cols)'),
                             ('train_sources', np.array([3]), 'string sources'),
                             ('format_version', np.array('1'), 'malformed format version')):
        np.savez(path, **{**data, key: value})
        with pytest.raises(ValueError, match='it is refused') as info:
            ExampleMemory.load(path)
        assert text in str(info.value)


@pytest.mark.parametrize('value, accepted', [(1, True), (np.array(1), True), (1.0, True),
                                             (None, False), ('1', False), (True, False),
                                             (1.5, False), (float('nan'), False),
                                             ([1], False), (0, False), (2, False)])
def test_read_version(value, accepted):
    if accepted:
        assert read_version(Path('m.json'), value) == 1
    else:
        with pytest.raises(ValueError, match='m.json has'):
            read_version(Path('m.json'), value)


def test_brain_refuses_a_memory_of_other_joints_and_keeps_its_own(tmp_path):
    brain3 = EyeArmBrain(('shoulder', 'elbow', 'z'))
    brain3.add_example('train', np.zeros((12, 16)), [0.1, 0.2, 0.3])
    brain3.save(tmp_path / 'three')
    brain = EyeArmBrain(('shoulder', 'elbow'))
    brain.add_example('train', np.ones((12, 16)), [0.4, 0.5])
    with pytest.raises(ValueError, match=r"holds joints \['shoulder', 'elbow', 'z'\]"):
        brain.load(tmp_path / 'three')
    state = json.loads((tmp_path / 'three' / 'brain.json').read_text())
    atomic_write_json(tmp_path / 'three' / 'brain.json', {**state, 'joints': ['shoulder',
                                                                              'elbow']})
    with pytest.raises(ValueError, match='holds 3-value commands, this neuron learns 2'):
        brain.load(tmp_path / 'three')
    assert brain.memory.count('train') == 1
    assert brain.memory.arrays('train')[1].tolist() == [[0.4, 0.5]]


@pytest.mark.parametrize(('edit', 'words'), [
    ({'active': ['rbf']}, "active must be a model kind (a string), got ['rbf']"),
    ({'histories': {'rbf': [True]}}, 'histories must map model kinds to lists of finite'),
    ({'histories': {'rbf': ['12']}}, 'histories must map model kinds to lists of finite'),
    ({'histories': {'rbf': [2 ** 1100]}}, 'histories must map model kinds to lists of finite'),
    ({'histories': [0.1]}, 'histories must map model kinds to lists of finite'),
    ({'eye': [24, 32]}, 'eye must be [12, 16] (the rows and columns of the eye this neuron '
                        'sees), got [24, 32]'),
])
def test_brain_refuses_a_state_of_wrong_types_and_keeps_its_own(tmp_path, edit, words):
    saved = EyeArmBrain(('shoulder', 'elbow'))
    saved.add_example('train', np.zeros((12, 16)), [0.1, 0.2])
    saved.save(tmp_path / 'g')
    state = json.loads((tmp_path / 'g' / 'brain.json').read_text())
    atomic_write_json(tmp_path / 'g' / 'brain.json', {**state, **edit})
    brain = EyeArmBrain(('shoulder', 'elbow'))
    brain.add_example('train', np.ones((12, 16)), [0.4, 0.5])
    with pytest.raises(ValueError, match=re.escape(words)):
        brain.load(tmp_path / 'g')
    assert brain.memory.arrays('train')[1].tolist() == [[0.4, 0.5]]
    atomic_write_json(tmp_path / 'g' / 'brain.json', state)     # the saved state loads
    brain.load(tmp_path / 'g')
    assert brain.memory.arrays('train')[1].tolist() == [[0.1, 0.2]]


def test_repeat_buffer_trim_keeps_the_newest_commands(tmp_path):
    buffer = RepeatBuffer()
    for i in range(10):
        buffer.append(float(i), np.array([i / 10, 0.5]))
    buffer.trim(4)
    t, c = buffer.arrays()
    assert t.tolist() == [0.0, 1.0, 2.0, 3.0]           # times from the new start
    assert c[:, 0].tolist() == [0.6, 0.7, 0.8, 0.9]
    buffer.trim(100)
    assert len(buffer) == 4
    with pytest.raises(ValueError, match='max_len must be >= 1, got 0'):
        buffer.trim(0)
    buffer.save(tmp_path / 'r.npz')
    assert RepeatBuffer.load(tmp_path / 'r.npz').arrays()[1].tolist() == c.tolist()


@pytest.mark.parametrize(('times', 'commands', 'words'), [
    (np.arange(3, dtype=np.float32), np.full((3, 2), 0.5), 'must be float64 (as saved), got '
     'float32 and float64'),
    (np.arange(3.0), np.full((3, 2), 1, dtype=np.int64), 'got float64 and int64'),
    (np.arange(3.0), np.full((3, 2), 1.5), 'commands must hold 2 or 3 normalised values in '
     '[0, 1] each, got shape (3, 2), range [1.5, 1.5]'),
    (np.arange(3.0), np.full((3, 4), 0.5), 'got shape (3, 4)'),
])
def test_repeat_buffer_refuses_other_dtypes_and_commands_out_of_range(tmp_path, times,
                                                                      commands, words):
    atomic_write_npz(tmp_path / 'r.npz', format_version=np.array(1), times=times,
                     commands=commands)
    with pytest.raises(ValueError, match=re.escape(words)):
        RepeatBuffer.load(tmp_path / 'r.npz')


@pytest.mark.parametrize('umask', [0o022, 0o027])
def test_atomic_files_and_generations_get_the_mode_of_any_new_file(tmp_path, umask):
    """The atomic writers honour the umask as ``open``/``mkdir`` do (not mkstemp's 0600)."""
    from eye_arm_nodes.cores.memory import atomic_write_bytes, atomic_write_npz
    old = os.umask(umask)
    try:
        (tmp_path / 'plain.txt').write_text('x')          # the reference: a plain open()
        (tmp_path / 'plain_dir').mkdir()
        atomic_write_bytes(tmp_path / 'report.md', b'# report\n')
        atomic_write_json(tmp_path / 'figures.json', {'b': 1, 'a': 2})
        atomic_write_npz(tmp_path / 'a.npz', x=np.arange(3))
        store = MemoryStore(tmp_path / 'memory')
        stage = store.begin()
        TinmanMemory(age=1).save(stage / TINMAN_FILE)
        RepeatBuffer().save(stage / REPEAT_FILE)
        generation = store.commit(stage)
    finally:
        os.umask(old)

    def mode(path):
        return path.stat().st_mode & 0o777

    assert mode(tmp_path / 'plain.txt') == 0o666 & ~umask
    assert mode(tmp_path / 'plain_dir') == 0o777 & ~umask
    for path in (tmp_path / 'report.md', tmp_path / 'figures.json', tmp_path / 'a.npz',
                 generation / TINMAN_FILE, generation / REPEAT_FILE,
                 tmp_path / 'memory' / MemoryStore.POINTER):
        assert mode(path) == mode(tmp_path / 'plain.txt'), path.name
    assert mode(generation) == mode(tmp_path / 'plain_dir')
    assert np.load(tmp_path / 'a.npz')['x'].tolist() == [0, 1, 2]
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        'a.npz', 'figures.json', 'memory', 'plain.txt', 'plain_dir', 'report.md']  # no temps


def test_atomic_json_keeps_the_order_it_is_given_when_asked(tmp_path):
    atomic_write_json(tmp_path / 'sorted.json', {'watch': 1, 'start-up': 2})
    atomic_write_json(tmp_path / 'kept.json', {'watch': 1, 'start-up': 2}, sort_keys=False)
    assert list(json.loads((tmp_path / 'sorted.json').read_text())) == ['start-up', 'watch']
    assert list(json.loads((tmp_path / 'kept.json').read_text())) == ['watch', 'start-up']
