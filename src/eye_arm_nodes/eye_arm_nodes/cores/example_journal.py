"""A journal of the examples a neuron stores, so that a killed neuron loses none of them.

The eye-arm neuron keeps its examples in memory until a ``save``; a neuron killed (SIGKILL)
in between would lose every example stored since. With a journal the neuron appends each
example it stores as one JSON line (the set, the command, the eye, the source) before it
answers ``add_example``, and each ``clear_examples`` as a line too; a (re)started neuron
replays the journal before it serves. Each line is written with a single ``write`` on a file
opened with ``O_APPEND``, so a kill leaves at most a torn last line, which the replay skips
(and says so).

A journal also makes storing an example idempotent: an example whose set and command are
those of a stored one is not stored twice (the teaching poses of a session are distinct,
so an identical command is the same example sent again, e.g. by TINMAN after its first
request went unanswered when the neuron was killed).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np


def example_key(which: str, command) -> tuple:
    """The identity of an example in a journal: its set and its command's values."""
    return (which, tuple(float(v) for v in np.asarray(command, dtype=np.float64).ravel()))


class ExampleJournal:
    """An append-only journal of added and cleared examples (JSON lines).

    Parameters
    ----------
    path : str or pathlib.Path
        The journal file; its directory is created if missing.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / 'examples.jsonl'
    >>> journal = ExampleJournal(path)
    >>> journal.add('train', np.zeros((2, 2)), [0.5, 0.25], 'master/cam')
    >>> journal.add('test', np.ones((2, 2)), [0.1, 0.2])
    >>> journal.clear('test')
    >>> [(w, c) for w, _e, c, _s in ExampleJournal(path).replay()[0]]
    [('train', [0.5, 0.25])]
    """

    def __init__(self, path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._end_line()

    def _end_line(self) -> None:
        """End a line torn by a kill, so that the next entry starts a line of its own."""
        try:
            with self.path.open('rb') as f:
                f.seek(-1, os.SEEK_END)
                torn = f.read(1) != b'\n'
        except OSError:     # missing or empty
            return
        if torn:
            with self.path.open('ab') as f:
                f.write(b'\n')

    def _append(self, entry: dict) -> None:
        line = (json.dumps(entry, separators=(',', ':')) + '\n').encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, line)     # one write: a kill leaves the line whole or torn
        finally:
            os.close(fd)

    def add(self, which: str, eye: np.ndarray, command, source: str = '') -> None:
        """Append a stored example."""
        eye = np.asarray(eye, dtype=np.float64)
        self._append({'add': which, 'shape': list(eye.shape), 'eye': eye.ravel().tolist(),
                      'command': [float(v) for v in np.asarray(command).ravel()],
                      'source': source})

    def clear(self, which: str) -> None:
        """Append a ``clear_examples`` of ``which`` (``train``, ``test`` or ``all``)."""
        self._append({'clear': which})

    def replay(self) -> tuple[list[tuple[str, np.ndarray, list[float], str]], list[str]]:
        """The examples the journal holds now, in order, and the problems met.

        Returns
        -------
        examples : list of (set, eye, command, source)
            The examples added and not cleared since, each (set, command) once.
        problems : list of str
            Lines skipped (torn by a kill, or not a journal entry), each with its number.
        """
        if not self.path.is_file():
            return [], []
        examples: list[tuple[str, np.ndarray, list[float], str]] = []
        problems: list[str] = []
        with self.path.open('rb') as f:
            for n, raw in enumerate(f, 1):
                try:
                    entry = json.loads(raw)
                    if 'clear' in entry:
                        which = entry['clear']
                        examples = [e for e in examples if which not in ('all', e[0])]
                        continue
                    eye = np.asarray(entry['eye'], dtype=np.float64).reshape(entry['shape'])
                    item = (str(entry['add']), eye, [float(v) for v in entry['command']],
                            str(entry.get('source', '')))
                except (ValueError, KeyError, TypeError) as exc:
                    problems.append(f'{self.path.name} line {n} skipped: {exc}')
                    continue
                key = example_key(item[0], item[2])
                if all(example_key(e[0], e[2]) != key for e in examples):
                    examples.append(item)
        return examples, problems
