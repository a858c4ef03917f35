"""Where a ``learn``/``watch`` session is, on disk, so that a killed TINMAN resumes it.

TINMAN keeps a session's place in memory: a TINMAN killed mid-watch and started again
would begin the plan anew. With a memory directory it also writes the place, atomically
(a temporary file renamed over ``teaching_progress.json``), whenever it changes: the plan's
key (behaviour, poses, held out, seed, plan), the next pose, the examples acknowledged, the
poses taught again at the end (skipped ones), and the poses whose example was sent but not
yet acknowledged (a new TINMAN has lost their eyes: they are taught again at the end of the
plan; a neuron that did store them answers the second one as already stored). A session
of the ``active`` plan is not written (its choices depend on the poses seen, kept in memory).
The file is removed when the session is done.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

#: The file in the memory directory.
PROGRESS_FILE = 'teaching_progress.json'


def save_progress(root: Path, key: tuple, i: int, added: int, appended: list,
                  unacknowledged: list) -> None:
    """Write a session's place (``appended``, ``unacknowledged``: lists of (pose, set)).

    Examples
    --------
    >>> import tempfile
    >>> root = Path(tempfile.mkdtemp())
    >>> save_progress(root, ('watch', 4, 1, 0, 'thesis'), 2, 1, [], [([0.5, 0.5], 'train')])
    >>> load_progress(root, ('watch', 4, 1, 0, 'thesis'))['i']
    2
    >>> load_progress(root, ('watch', 5, 1, 0, 'thesis')) is None
    True
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    entry = {'key': list(key), 'i': int(i), 'added': int(added),
             'appended': [[[float(v) for v in pose], which] for pose, which in appended],
             'unacknowledged': [[[float(v) for v in pose], which]
                                for pose, which in unacknowledged]}
    tmp = root / f'.{PROGRESS_FILE}.{os.getpid()}.tmp'
    tmp.write_text(json.dumps(entry))
    os.replace(tmp, root / PROGRESS_FILE)


def load_progress(root: Path, key: tuple) -> dict | None:
    """The saved place of the session of ``key``, or None (none, another plan, unreadable)."""
    path = Path(root) / PROGRESS_FILE
    try:
        entry = json.loads(path.read_text())
        if entry.get('key') != list(key):
            return None
        int(entry['i']), int(entry['added'])
        list(entry['appended']), list(entry['unacknowledged'])
        return entry
    except (OSError, ValueError, KeyError, TypeError):
        return None


def clear_progress(root: Path) -> None:
    """Remove the saved place (the session is done)."""
    try:
        (Path(root) / PROGRESS_FILE).unlink()
    except FileNotFoundError:
        pass
