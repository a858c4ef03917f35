"""Tests of eye_arm_nodes.supervision.fastdds_shm on look-alike segments and lock files."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from eye_arm_nodes.supervision.fastdds_shm import remove_stale_segments, stale_segments

OLD = 60.0   # seconds: older than any min_age used here


def _segment(folder, name: str, size: int = 1000, age: float = OLD):
    segment, lock = folder / name, folder / f'{name}_el'
    segment.write_bytes(b'\0' * size)
    lock.write_bytes(b'')
    then = os.path.getmtime(lock) - age
    os.utime(lock, (then, then))
    return segment, lock


def test_only_unowned_old_data_segments_are_removed(tmp_path):
    dead, _ = _segment(tmp_path, 'fastrtps_00c0cf46e93e02c3', size=4096)
    dead3, _ = _segment(tmp_path, 'fastdds_0123456789abcdef', size=100)
    live, live_lock = _segment(tmp_path, 'fastrtps_4cb0740e81caee0e')
    young, _ = _segment(tmp_path, 'fastrtps_aaaaaaaaaaaaaaaa', age=0.0)
    port, _ = _segment(tmp_path, 'fastrtps_port7411')          # Fast DDS checks these
    other, _ = _segment(tmp_path, 'fastrtps_xyz')               # not a data segment name
    orphan_lock = tmp_path / 'fastrtps_bbbbbbbbbbbbbbbb_el'      # lock file, no segment
    orphan_lock.write_bytes(b'')
    os.utime(orphan_lock, (0, 0))
    # the owner of `live` holds its lock, as a running participant does
    owner = subprocess.Popen(
        [sys.executable, '-c', 'import fcntl, sys; f = open(sys.argv[1]); '
         'fcntl.flock(f, fcntl.LOCK_EX); print("locked", flush=True); sys.stdin.read()',
         str(live_lock)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert owner.stdout.readline() == 'locked\n'
        expected = sorted([dead, dead3, tmp_path / 'fastrtps_bbbbbbbbbbbbbbbb'])
        assert stale_segments(tmp_path, min_age=5.0) == expected
        assert dead.exists()                       # listing removes nothing
        assert remove_stale_segments(tmp_path, min_age=5.0) == (3, 4096 + 100)
        left = sorted(p.name for p in tmp_path.iterdir())
        assert left == sorted(['fastrtps_4cb0740e81caee0e', 'fastrtps_4cb0740e81caee0e_el',
                               'fastrtps_aaaaaaaaaaaaaaaa', 'fastrtps_aaaaaaaaaaaaaaaa_el',
                               'fastrtps_port7411', 'fastrtps_port7411_el',
                               'fastrtps_xyz', 'fastrtps_xyz_el'])
        assert young.exists() and port.exists() and other.exists()
    finally:
        owner.stdin.close()
        owner.wait(timeout=10)
    # its owner gone, the live one's segment is stale too; the young one once old enough
    assert remove_stale_segments(tmp_path, min_age=5.0) == (1, 1000)
    assert not live.exists() and not live_lock.exists()
    assert stale_segments(tmp_path, min_age=0.0) == [young]


def test_a_missing_folder_and_bad_age():
    assert stale_segments('/nonexistent/shm') == []
    assert remove_stale_segments('/nonexistent/shm') == (0, 0)
    with pytest.raises(ValueError, match='min_age must be >= 0'):
        stale_segments(min_age=-1)
