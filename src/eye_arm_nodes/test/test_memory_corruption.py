"""Corrupt memories are refused, naming the file and the fault, and the previous generation loads.

Issue 22, item 7. A store of three real generations (examples, two trained models, the
brain's state, TINMAN's memory and repeat buffer, and the manifest) is built by
:mod:`eye_arm_nodes.testing.corrupt`; every file of the newest generation is damaged again
and again with seeded random faults (bit flips, truncation, wrong dtype, absurd shapes,
NaN and infinite values, NaN weights in the models, a newer format version, a missing
file, invalid JSON, JSON of the wrong types, a renamed zip member), and the store is
loaded as a waking graph does.

* With the manifests (what this program writes), every corruption is refused with a
  message naming the file and the fault, and the previous generation loads, exactly as
  saved.
* Without manifests (a store whose manifests were all lost), the loaders' own checks
  refuse every one as well, naming the file and the fault, and the previous generation
  loads. In the npz files the zip layout is checked field by field (each local header
  against its central entry, no gaps, the fields a writer sets alone as :mod:`zipfile`
  writes them), so a flipped timestamp or size copy is refused; the JSON files carry the
  SHA-256 of their values, so a flipped digit that leaves valid JSON (an age 3 read as 2)
  is refused too. Files written before that field have only their loaders' checks: the
  ``undetectable`` column counts such digit flips that loaded (none here).

The fast default corrupts each file 60 times, with manifests and without; the full
1000 per file runs with ``APPRENTICE_RUN_SLOW=1`` (or ``--run-slow`` where the workspace's
tests/conftest.py defines it) and prints the counts per file and fault (``-s``).
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

from eye_arm_nodes.cores.memory import MANIFEST_FILE, MemoryStore, verify_generation
from eye_arm_nodes.testing import corrupt
from fuzzy_core.persistence import read_npz

FAST_VERIFIED = 60
FAST_UNVERIFIED = 60
FULL = 1000

def run_slow(request) -> bool:
    return os.environ.get('APPRENTICE_RUN_SLOW') == '1' or \
        bool(request.config.getoption('--run-slow', default=False))


def check_verified(outcomes: list[corrupt.Outcome], n: int) -> None:
    table = corrupt.summary(outcomes, verified=True)
    print('\n[corrupt memories, with manifests]\n' + corrupt.format_summary(table))
    files = {o.file for o in outcomes}
    assert files == {'MANIFEST.json', 'brain.json', 'examples.npz', 'model_classic.npz',
                     'model_maxmin_alpha.npz', 'repeat.npz', 'tinman.json'}
    assert len(outcomes) == n * len(files)
    bad = [o for o in outcomes if not (o.verdict == 'refused' and o.previous_loaded and
                                       o.names_file_and_fault(True))]
    # a file of another size or content: what reading it alone finds follows
    bad += [o for o in outcomes if o.file != MANIFEST_FILE and o.fault != 'missing' and
            ': read alone, it ' not in o.message]
    assert not bad, bad[:5]
    for (name, fault), counts in table.items():
        assert counts['refused'] == counts['named'] == counts['previous'] == \
            counts['total'], (name, fault, counts)
    faults = {fault for _, fault in table}
    assert faults == set(corrupt.FAULTS)
    print(f'{len(outcomes)} of {len(outcomes)} refused naming the file and the fault with '
          'the previous generation loaded')


def check_unverified(outcomes: list[corrupt.Outcome]) -> None:
    table = corrupt.summary(outcomes, verified=False)
    print('\n[corrupt memories, without manifests: the loaders alone]\n' +
          corrupt.format_summary(table))
    assert {o.file for o in outcomes} == {'brain.json', 'examples.npz', 'model_classic.npz',
                                          'model_maxmin_alpha.npz', 'repeat.npz',
                                          'tinman.json'}
    bad = [o for o in outcomes if not (o.verdict == 'refused' and o.previous_loaded and
                                       o.names_file_and_fault(False))]
    assert not bad, (len(bad), bad[:5])
    assert {fault for _, fault in table} == set(corrupt.FAULTS)
    print(f'{len(outcomes)} of {len(outcomes)} refused naming the file and the fault with '
          'the previous generation loaded')


def test_every_corruption_is_refused_naming_file_and_fault_and_the_previous_loads(tmp_path):
    outcomes = corrupt.run(tmp_path / 'memory', FAST_VERIFIED, seed=1, memo=True)
    check_verified(outcomes, FAST_VERIFIED)


def test_without_manifests_the_loaders_refuse_the_faults_they_check(tmp_path):
    outcomes = corrupt.run(tmp_path / 'memory', FAST_UNVERIFIED, seed=2, verified=False,
                           memo=True)
    check_unverified(outcomes)


@pytest.mark.slow
def test_1000_corruptions_of_each_file(tmp_path, request):
    if not run_slow(request):
        pytest.skip('long test: run with APPRENTICE_RUN_SLOW=1 (or --run-slow)')
    check_verified(corrupt.run(tmp_path / 'verified', FULL, seed=3), FULL)
    check_unverified(corrupt.run(tmp_path / 'unverified', FULL, seed=4, verified=False,
                                 memo=True))


# ------------------------------------------------------------------ the manifest itself
def test_the_manifest_lists_the_size_and_sha256_of_every_file(tmp_path):
    store = corrupt.build_store(tmp_path / 'memory', generations=2)
    gen = store.current()
    manifest = json.loads((gen / MANIFEST_FILE).read_text())
    names = sorted(p.name for p in gen.iterdir() if p.name != MANIFEST_FILE)
    assert sorted(manifest['files']) == names
    for name in names:
        raw = (gen / name).read_bytes()
        assert manifest['files'][name] == {'bytes': len(raw),
                                           'sha256': hashlib.sha256(raw).hexdigest()}
    verify_generation(gen)


def test_a_flip_inside_a_float_that_still_parses_is_caught_by_the_manifest(tmp_path):
    """The lowest mantissa bit of one eye value: a valid npz, a valid value, refused."""
    store = corrupt.build_store(tmp_path / 'memory', generations=2)
    gen = store.current()
    arrays = read_npz(gen / 'examples.npz')
    eyes = arrays['train_eyes'].copy()
    eyes.reshape(-1)[5] = np.nextafter(eyes.reshape(-1)[5], 2.0)
    arrays['train_eyes'] = eyes
    np.savez(gen / 'examples.npz', **arrays)
    corrupt.load_all(gen)     # the loaders alone accept it: a plausible value
    candidates, problems = store.candidates()
    assert [p.name for p in candidates] == ['gen-000001']
    assert len(problems) == 1 and problems[0].startswith('generation gen-000002 skipped: ')
    assert 'examples.npz has SHA-256' in problems[0]
    assert '(its content changed after it was saved): read alone, it is a readable npz file ' \
        'whose values changed; it is refused' in problems[0]


def test_generations_without_manifests_stay_loadable_unless_an_older_one_has_one(tmp_path):
    store = corrupt.build_store(tmp_path / 'memory', generations=3)
    gens = store.generations()
    for gen in gens:                         # a store written before manifests
        (gen / MANIFEST_FILE).unlink()
    assert store.candidates() == (gens[::-1], [])
    store2 = corrupt.build_store(tmp_path / 'memory2', generations=3)
    gens2 = store2.generations()
    (gens2[2] / MANIFEST_FILE).unlink()      # the newest lost its manifest
    candidates, problems = store2.candidates()
    assert candidates == [gens2[1], gens2[0]]
    assert problems == [f'generation gen-000003 skipped: {gens2[2] / MANIFEST_FILE} is '
                        'missing, but the older gen-000001 has one (this program writes one '
                        'in every generation); it is refused']


def test_load_newest_says_which_generation_it_skipped_and_why(tmp_path):
    store = corrupt.build_store(tmp_path / 'memory', generations=3)
    gens = store.generations()
    size = (gens[2] / 'repeat.npz').stat().st_size
    (gens[2] / 'repeat.npz').write_bytes(b'')
    path, digest, messages = store.load_newest(corrupt.load_all)
    assert path == gens[1] and digest == corrupt.load_all(gens[1])
    assert messages == [f'generation gen-000003 skipped: {gens[2] / "repeat.npz"} has 0 '
                        f'bytes, MANIFEST.json records {size} (truncated or extended after it '
                        'was saved): read alone, it is not a readable npz file (BadZipFile: '
                        'File is not a zip file); it is refused']

    def refuse_all(gen: Path):
        raise ValueError(f'{gen.name} refused by the loader')

    path, result, messages = store.load_newest(refuse_all)
    assert path is None and result is None
    assert messages[1:] == ['generation gen-000002 skipped: gen-000002 refused by the loader',
                            'generation gen-000001 skipped: gen-000001 refused by the loader']
    assert MemoryStore(tmp_path / 'none').load_newest(refuse_all) == (None, None, [])


def test_json_memories_carry_their_checksum_and_older_files_still_load(tmp_path):
    """A changed digit is refused without a manifest; a file without the field loads."""
    from eye_arm_nodes.cores.memory import CHECKSUM_FIELD, atomic_write_json
    from eye_arm_nodes.cores.tinman import TinmanMemory

    path = tmp_path / 'tinman.json'
    TinmanMemory(age=3, epoch=7, model_kind='classic').save(path)
    data = json.loads(path.read_text())
    assert len(data[CHECKSUM_FIELD]) == 64
    assert TinmanMemory.load(path) == TinmanMemory(age=3, epoch=7, model_kind='classic')
    path.write_text(path.read_text().replace('"age": 3', '"age": 2'))
    with pytest.raises(ValueError, match=f'{path}: its values and its {CHECKSUM_FIELD} do '
                                         'not match'):
        TinmanMemory.load(path)
    del data[CHECKSUM_FIELD]                 # written before the field: its checks alone
    atomic_write_json(path, {**data, 'age': 2})
    assert TinmanMemory.load(path).age == 2
    assert corrupt.same_json_form(b'{"age": 3}', b'{"age": 2}')
