"""Atomic writes: all or nothing, and the mode of an ordinary new file."""
from __future__ import annotations

import os
import stat

import pytest

from fuzzy_core.atomic import atomic_write, atomic_write_bytes, atomic_write_text


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    try:
        yield
    finally:
        os.umask(old)


def test_written_file_has_the_mode_of_open_under_the_umask(tmp_path, umask_022):
    plain = tmp_path / 'plain.txt'
    with open(plain, 'w') as handle:
        handle.write('x')
    atomic = atomic_write_text(tmp_path / 'atomic.txt', 'x')
    assert stat.S_IMODE(atomic.stat().st_mode) == stat.S_IMODE(plain.stat().st_mode) == 0o644


def test_replaces_the_old_content_and_leaves_no_temporary(tmp_path):
    target = tmp_path / 'f.bin'
    atomic_write_bytes(target, b'old')
    atomic_write_bytes(target, b'new content')
    assert target.read_bytes() == b'new content'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['f.bin']


def test_a_failing_writer_keeps_the_old_file_and_removes_its_temporary(tmp_path):
    target = tmp_path / 'f.bin'
    atomic_write_bytes(target, b'old')

    def half_then_fail(handle):
        handle.write(b'half')
        raise RuntimeError('disk on fire')

    with pytest.raises(RuntimeError, match='disk on fire'):
        atomic_write(target, half_then_fail)
    assert target.read_bytes() == b'old'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['f.bin']


def test_missing_folder_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match='does not exist'):
        atomic_write_text(tmp_path / 'nowhere' / 'f.txt', 'x')
