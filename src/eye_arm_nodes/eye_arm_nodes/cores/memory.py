"""The apprentice's memories on disk: atomic files and generations that never half-exist.

A memory is a directory of open-format files (npz with ``allow_pickle=False``, JSON) written
by several nodes. :class:`MemoryStore` keeps generations ``gen-000001``, ``gen-000002``, ...
under a root; a new generation is written into a staging directory, every file and the
directory are fsynced, the staging directory is renamed to its generation name, and only then
the ``CURRENT`` pointer is replaced atomically. A process killed at any moment leaves either
the previous generation or the new one as ``CURRENT``, never a mixture; a generation that
fails to load is refused with a clear message and the previous one is kept.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import secrets
import shutil
from typing import Any
import zipfile

import numpy as np

from fuzzy_core.atomic import atomic_write, atomic_write_bytes, fsync_dir

FORMAT_VERSION = 1
EXAMPLES_FILE = 'examples.npz'


def atomic_write_json(path: Path, obj: Any, sort_keys: bool = True) -> None:
    """Write ``obj`` as JSON atomically.

    Parameters
    ----------
    path : pathlib.Path
    obj : object
        Anything :func:`json.dumps` takes.
    sort_keys : bool, optional
        Sort the keys of every object (True, the default for the memory files), or keep
        the order the dicts were filled in (a report's table order).
    """
    atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=sort_keys) + '\n').encode())


def atomic_write_npz(path: Path, **arrays: np.ndarray) -> None:
    """Write arrays as an uncompressed npz atomically (no object arrays allowed)."""
    path = Path(path)
    for name, value in arrays.items():
        if np.asarray(value).dtype == object:
            raise ValueError(f'array {name!r} has dtype object; only plain arrays are saved')
    atomic_write(path, lambda handle: np.savez(handle, **arrays))


def load_npz(path: Path, required: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Load an npz without pickles; ``ValueError`` for a missing, corrupt or short file."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f'{path} does not exist')
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        raise ValueError(f'{path} is not a readable npz file ({exc}); it is refused') from None
    missing = [name for name in required if name not in arrays]
    if missing:
        raise ValueError(f'{path} lacks {missing}; it is refused')
    return arrays


def load_json_object(path: Path) -> dict:
    """Load a JSON object (the versioned memory files); ``ValueError`` for a refused file.

    The file must exist, be valid JSON and hold an object; its ``format_version`` is
    checked by :func:`read_version`.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f'{path} does not exist')
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f'{path} is not valid JSON ({exc}); it is refused') from None
    if not isinstance(data, dict):
        raise ValueError(f'{path} must hold a JSON object; it is refused')
    read_version(path, data.get('format_version', 0))
    return data


def read_version(path: Path, value: Any) -> int:
    """Return a file's format version, checked; ``ValueError`` for a refused one.

    Parameters
    ----------
    path : pathlib.Path
        The file (named in the messages).
    value : object
        The stored version: an int, or a 0-d integral array or float.

    Returns
    -------
    int
        The version, 1 <= version <= :data:`FORMAT_VERSION`.

    Examples
    --------
    >>> read_version(Path('m.json'), 1)
    1
    """
    array = np.asarray(value) if isinstance(value, (int, float, np.ndarray, np.generic)) \
        else None
    if array is None or isinstance(value, bool) or array.ndim != 0 or \
            array.dtype.kind not in 'iuf' or not np.isfinite(array) or \
            not float(array).is_integer():
        raise ValueError(f'{path} has a malformed format version {value!r}; it is refused')
    number = float(array)
    version = int(number)
    check_version(path, version)
    return version


def check_version(path: Path, version: int) -> None:
    """Refuse files written by a newer format."""
    if version > FORMAT_VERSION:
        raise ValueError(f'{path} has format version {version}, newer than this program\'s '
                         f'{FORMAT_VERSION}; it is refused (update the workspace to load it)')
    if version < 1:
        raise ValueError(f'{path} has an invalid format version {version}; it is refused')


class ExampleMemory:
    """Image-command pairs held by the eye-arm neuron, in a train and a test set.

    Parameters
    ----------
    n_commands : int
        2 (shoulder, elbow) or 3 (with z).
    """

    SETS = ('train', 'test')

    def __init__(self, n_commands: int) -> None:
        self.n_commands = n_commands
        self.eyes: dict[str, list[np.ndarray]] = {s: [] for s in self.SETS}
        self.commands: dict[str, list[np.ndarray]] = {s: [] for s in self.SETS}
        self.sources: dict[str, list[str]] = {s: [] for s in self.SETS}

    def count(self, which: str) -> int:
        """Number of examples in a set."""
        return len(self.eyes[which])

    def add(self, which: str, eye: np.ndarray, command: np.ndarray, source: str = '') -> None:
        """Add an example; ``ValueError`` for an unknown set, a size change or bad values."""
        if which not in self.SETS:
            raise ValueError(f'unknown example set {which!r}; accepted: train, test')
        eye = np.asarray(eye, dtype=np.float64)
        command = np.asarray(command, dtype=np.float64).ravel()
        if command.size != self.n_commands:
            raise ValueError(f'command has {command.size} values; this neuron learns '
                             f'{self.n_commands}')
        if not np.all(np.isfinite(command)) or command.min() < 0 or command.max() > 1:
            raise ValueError(f'command values must be finite in [0, 1], got {command.tolist()}')
        shapes = {e.shape for s in self.SETS for e in self.eyes[s]}
        if shapes and eye.shape not in shapes:
            raise ValueError(f'eye of shape {eye.shape} does not match the stored examples '
                             f'{shapes.pop()}; clear the examples to change resolution')
        self.eyes[which].append(eye)
        self.commands[which].append(command)
        self.sources[which].append(source)

    def clear(self, which: str) -> None:
        """Forget a set, or ``all``."""
        if which not in (*self.SETS, 'all'):
            raise ValueError(f'unknown example set {which!r}; accepted: train, test, all')
        for s in self.SETS if which == 'all' else (which,):
            self.eyes[s], self.commands[s], self.sources[s] = [], [], []

    def arrays(self, which: str) -> tuple[np.ndarray, np.ndarray]:
        """(X, Y): eyes flattened ``(p, rows*cols)`` and commands ``(p, n)``; ``all`` joins."""
        sets = self.SETS if which == 'all' else (which,)
        if which not in (*self.SETS, 'all'):
            raise ValueError(f'unknown example set {which!r}; accepted: train, test, all')
        eyes = [e.ravel() for s in sets for e in self.eyes[s]]
        cmds = [c for s in sets for c in self.commands[s]]
        if not eyes:
            return np.zeros((0, 0)), np.zeros((0, self.n_commands))
        return np.stack(eyes), np.stack(cmds)

    def eye_shape(self) -> tuple[int, int] | None:
        """Shape of the stored eyes, or None when empty."""
        for s in self.SETS:
            if self.eyes[s]:
                return self.eyes[s][0].shape
        return None

    def save(self, path: Path) -> None:
        """Write the examples to ``path`` (npz) atomically."""
        arrays: dict[str, np.ndarray] = {
            'format_version': np.array(FORMAT_VERSION),
            'n_commands': np.array(self.n_commands)}
        for s in self.SETS:
            shape = self.eye_shape() or (0, 0)
            arrays[f'{s}_eyes'] = (np.stack(self.eyes[s]) if self.eyes[s]
                                   else np.zeros((0, *shape)))
            arrays[f'{s}_commands'] = (np.stack(self.commands[s]) if self.commands[s]
                                       else np.zeros((0, self.n_commands)))
            arrays[f'{s}_sources'] = np.array(self.sources[s], dtype=np.str_)
        atomic_write_npz(path, **arrays)

    @classmethod
    def load(cls, path: Path) -> ExampleMemory:
        """Read examples saved by :meth:`save`; ``ValueError`` for a refused file."""
        required = ('format_version', 'n_commands') + tuple(
            f'{s}_{k}' for s in cls.SETS for k in ('eyes', 'commands', 'sources'))
        data = load_npz(path, required)
        read_version(Path(path), data['format_version'])
        n_commands = data['n_commands']
        if n_commands.shape != () or n_commands.dtype.kind not in 'iu' or \
                not 1 <= int(n_commands) <= 16:
            raise ValueError(f'{path}: n_commands must be one integer in 1..16, got '
                             f'{n_commands.tolist()!r}; it is refused')
        memory = cls(int(n_commands))
        for s in cls.SETS:
            eyes, cmds, srcs = (data[f'{s}_eyes'], data[f'{s}_commands'],
                                data[f'{s}_sources'])
            if eyes.ndim != 3 or cmds.ndim != 2 or srcs.ndim != 1 or \
                    eyes.dtype.kind not in 'fiu' or cmds.dtype.kind not in 'fiu':
                raise ValueError(f'{path}: {s} set must hold numeric eyes (p, rows, cols), '
                                 f'commands (p, n) and sources (p,), got shapes {eyes.shape}, '
                                 f'{cmds.shape}, {srcs.shape}; it is refused')
            if not (len(eyes) == len(cmds) == len(srcs)):
                raise ValueError(f'{path}: {s} set has {len(eyes)} eyes, {len(cmds)} commands '
                                 f'and {len(srcs)} sources; it is refused')
            if eyes.size and (not np.all(np.isfinite(eyes)) or eyes.min() < 0 or
                              eyes.max() > 1):
                raise ValueError(f'{path}: {s} eyes must be finite in [0, 1]; it is refused')
            for eye, cmd, src in zip(eyes, cmds, srcs, strict=True):
                try:
                    memory.add(s, eye, cmd, str(src))
                except ValueError as exc:
                    raise ValueError(f'{path}: {exc}; it is refused') from None
        return memory


class MemoryStore:
    """Generations of a memory directory with an atomic ``CURRENT`` pointer.

    Parameters
    ----------
    root : path
        Directory holding ``CURRENT`` and ``gen-*`` directories (created if missing).
    keep : int
        Generations kept (the newest ones); older ones are removed after a commit.
    """

    POINTER = 'CURRENT'

    def __init__(self, root, keep: int = 3) -> None:
        self.root = Path(root)
        self.keep = max(2, int(keep))

    def current(self) -> Path | None:
        """The committed generation directory, or None when nothing was ever saved."""
        pointer = self.root / self.POINTER
        if not pointer.is_file():
            return None
        try:
            name = pointer.read_text().strip()
        except UnicodeDecodeError:
            raise ValueError(f'{pointer} is not text; it is refused') from None
        if not name.startswith('gen-') or '/' in name:
            raise ValueError(f'{pointer} names {name!r}, not a generation; it is refused')
        path = self.root / name
        if not path.is_dir():
            raise ValueError(f'{pointer} names {name}, which does not exist; it is refused')
        return path

    def candidates(self) -> tuple[list[Path], list[str]]:
        """Generations to load, best first, and the problems met finding them.

        Returns
        -------
        list of pathlib.Path
            The ``CURRENT`` generation, then the older committed ones, newest first. When
            ``CURRENT`` is missing or broken while generations exist, every generation,
            newest first (a generation is complete once renamed from staging).
        list of str
            Messages about a broken ``CURRENT`` pointer (empty when it is sound).

        Notes
        -----
        A generation newer than ``CURRENT`` was renamed but its commit (the pointer write)
        never happened: it is not offered, so that memory loads to the last committed state.
        A loader tries the candidates in order and keeps the first that loads completely,
        so a corrupt newest generation falls back to the previous one.

        Examples
        --------
        >>> import tempfile
        >>> MemoryStore(tempfile.mkdtemp()).candidates()
        ([], [])
        """
        problems: list[str] = []
        try:
            current = self.current()
        except (ValueError, OSError) as exc:
            problems.append(str(exc))
            current = None
        gens = self.generations()
        if current is None:
            if not problems and not (self.root / self.POINTER).exists():
                return [], problems
            return gens[::-1], problems
        older = [g for g in gens if g.name < current.name]
        return [current] + older[::-1], problems

    def generations(self) -> list[Path]:
        """Committed generation directories, oldest first."""
        if not self.root.is_dir():
            return []
        return sorted(p for p in self.root.glob('gen-*') if p.is_dir())

    def begin(self) -> Path:
        """Make and return a fresh staging directory for the next generation."""
        self.root.mkdir(parents=True, exist_ok=True)
        for _ in range(100):   # not mkdtemp: its 0700 would become the generation's mode
            staging = self.root / f'.staging-{secrets.token_hex(6)}'
            try:
                staging.mkdir(mode=0o777)   # less the umask, like any directory
            except FileExistsError:
                continue
            return staging
        raise FileExistsError(f'no free staging name in {self.root}')

    def commit(self, staging: Path) -> Path:
        """Make a staged generation the current one; return its directory."""
        staging = Path(staging)
        for item in staging.iterdir():
            if item.is_file():
                with open(item, 'rb') as handle:
                    os.fsync(handle.fileno())
        fsync_dir(staging)
        numbers = [int(p.name[4:]) for p in self.generations() if p.name[4:].isdigit()]
        target = self.root / f'gen-{(max(numbers) if numbers else 0) + 1:06d}'
        os.rename(staging, target)
        fsync_dir(self.root)
        atomic_write_bytes(self.root / self.POINTER, (target.name + '\n').encode())
        self._prune(target)
        return target

    def abort(self, staging: Path) -> None:
        """Throw a staging directory away."""
        shutil.rmtree(staging, ignore_errors=True)

    def _prune(self, current: Path) -> None:
        gens = self.generations()
        for old in gens[:-self.keep]:
            if old != current:
                shutil.rmtree(old, ignore_errors=True)
        for stale in self.root.glob('.staging-*'):
            shutil.rmtree(stale, ignore_errors=True)
