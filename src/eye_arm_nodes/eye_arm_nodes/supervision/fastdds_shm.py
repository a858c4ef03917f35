"""Find and remove the shared-memory segments that killed Fast DDS processes leave behind.

Each Fast DDS participant with the shared-memory transport creates a data segment in
``/dev/shm`` (``fastrtps_<16 hex digits>``, about 0.5 MiB with the default transport, and
``fastdds_`` in Fast DDS 3) and a lock file beside it (the same name with ``_el``) on which it
holds an exclusive ``flock`` for its whole life. A process that exits cleanly removes both; one
killed with SIGKILL cannot, and the segment stays in memory (tmpfs) until the machine
reboots. A graph that respawns a crashing node would leak half a megabyte per crash.

A segment whose lock file can be locked has no owner any more: :func:`remove_stale_segments`
removes it, holding the lock meanwhile so that no new owner can take it. Segments younger than
``min_age`` are left alone (a participant creates the lock file a moment before it locks
it), and so are the per-port segments (``fastrtps_port<N>``), which Fast DDS reopens by name
and checks itself. This is what ``fastdds shm clean`` does for the data segments, run by the
graph supervisor where that tool is not installed (PyPI).
"""
from __future__ import annotations

import fcntl
import logging
import os
from pathlib import Path
import re
import time

_LOG = logging.getLogger(__name__)

#: Where POSIX shared memory lives on Linux.
SHM_DIR = Path('/dev/shm')
#: Data segments of Fast DDS 2 (``fastrtps_``) and 3 (``fastdds_``); not the port segments.
_SEGMENT_RE = re.compile(r'^fast(?:rtps|dds)_[0-9a-f]{16}$')
_LOCK_SUFFIX = '_el'
#: Seconds a lock file must have existed before its segment may be judged stale.
MIN_AGE = 5.0


def stale_segments(directory: Path = SHM_DIR, min_age: float = MIN_AGE) -> list[Path]:
    """Return the data segments in ``directory`` whose owner is gone (sorted).

    Parameters
    ----------
    directory : pathlib.Path
        The shared-memory folder.
    min_age : float
        Seconds since the lock file's last change before it is considered, >= 0.

    Returns
    -------
    list[pathlib.Path]
        Paths of the segments (without ``_el``); empty if the folder cannot be read.
    """
    return [segment for segment, _ in _scan(Path(directory), min_age, remove=False)]


def remove_stale_segments(directory: Path = SHM_DIR, min_age: float = MIN_AGE
                          ) -> tuple[int, int]:
    """Remove the data segments whose owner is gone, with their lock files.

    Parameters
    ----------
    directory : pathlib.Path
        The shared-memory folder.
    min_age : float
        As in :func:`stale_segments`.

    Returns
    -------
    tuple[int, int]
        How many segments were removed and how many bytes they held.
    """
    removed = _scan(Path(directory), min_age, remove=True)
    return len(removed), sum(size for _, size in removed)


def _scan(directory: Path, min_age: float, remove: bool) -> list[tuple[Path, int]]:
    if not (isinstance(min_age, (int, float)) and min_age >= 0):
        raise ValueError(f'min_age must be >= 0, got {min_age!r}')
    try:
        names = os.listdir(directory)
    except OSError:
        return []
    now = time.time()
    found = []
    for name in sorted(names):
        if not name.endswith(_LOCK_SUFFIX) or not _SEGMENT_RE.match(name[:-len(_LOCK_SUFFIX)]):
            continue
        lock_path = directory / name
        segment = directory / name[:-len(_LOCK_SUFFIX)]
        try:
            if now - lock_path.stat().st_mtime < min_age:
                continue
            fd = os.open(lock_path, os.O_RDONLY | os.O_CLOEXEC)
        except OSError:
            continue
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue   # its owner lives
            try:
                size = segment.stat().st_size
            except OSError:
                size = 0
            if remove:
                try:
                    segment.unlink(missing_ok=True)
                    lock_path.unlink()
                except OSError as exc:   # not ours to remove (another user's)
                    _LOG.debug('cannot remove %s: %s', segment, exc)
                    continue
            found.append((segment, size))
        finally:
            os.close(fd)
    return found
