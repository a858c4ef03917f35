"""The apprentice's memories on disk: atomic files and generations that never half-exist.

A memory is a directory of open-format files (npz with ``allow_pickle=False``, JSON) written
by several nodes. :class:`MemoryStore` keeps generations ``gen-000001``, ``gen-000002``, ...
under a root; a new generation is written into a staging directory, every file and the
directory are fsynced, the staging directory is renamed to its generation name, and only then
the ``CURRENT`` pointer is replaced atomically. A process killed at any moment leaves either
the previous generation or the new one as ``CURRENT``, never a mixture; a generation that
fails to load is refused with a clear message and the previous one is kept.

Every generation committed holds a manifest, :data:`MANIFEST_FILE`: the size and SHA-256 of
each of its files, written at commit time. :meth:`MemoryStore.candidates` verifies it before
offering a generation, so a bit flip anywhere in any file (even inside a float that still
parses, or a digit of a JSON file) is refused with a message naming the file, and the
previous generation is offered instead. The loaders' own checks (npz structure, dtype,
shape, finite values, versions, JSON types) run as well, manifest or not.

Generations written before manifests existed stay loadable: a generation without a manifest
is offered (checked by the loaders alone) unless an older generation of the store has one,
since then this code wrote it and its manifest was lost.
"""
from __future__ import annotations

from collections.abc import Callable
import hashlib
import json
import os
from pathlib import Path
import secrets
import shutil
from typing import Any

import numpy as np

from fuzzy_core.atomic import atomic_write, atomic_write_bytes, fsync_dir
from fuzzy_core.persistence import read_npz

FORMAT_VERSION = 1
EXAMPLES_FILE = 'examples.npz'
#: Size and SHA-256 of every file of a generation, written by :meth:`MemoryStore.commit`.
MANIFEST_FILE = 'MANIFEST.json'


#: The field of a JSON memory file that holds the SHA-256 of its other fields.
CHECKSUM_FIELD = 'sha256'


def atomic_write_json(path: Path, obj: Any, sort_keys: bool = True,
                      checksum: bool = False) -> None:
    """Write ``obj`` as JSON atomically.

    Parameters
    ----------
    path : pathlib.Path
    obj : object
        Anything :func:`json.dumps` takes.
    sort_keys : bool, optional
        Sort the keys of every object (True, the default for the memory files), or keep
        the order the dicts were filled in (a report's table order).
    checksum : bool, optional
        Add :data:`CHECKSUM_FIELD` to the object ``obj`` (:func:`json_checksum`), which
        :func:`verify_json_checksum` checks when the file is read, so that a changed
        digit is refused even without the generation's manifest.
    """
    if checksum:
        obj = {**obj, CHECKSUM_FIELD: json_checksum(obj)}
    atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=sort_keys) + '\n').encode())


def json_checksum(obj: dict) -> str:
    """SHA-256 of the canonical JSON text of ``obj`` without :data:`CHECKSUM_FIELD`.

    The text is compact with sorted keys (floats as their shortest repr), so the object
    parsed back from the file gives the same text and the same digest.

    Examples
    --------
    >>> json_checksum({'age': 3}) == json_checksum({'age': 3, CHECKSUM_FIELD: 'x'})
    True
    >>> json_checksum({'age': 3}) == json_checksum({'age': 2})
    False
    """
    rest = {k: v for k, v in obj.items() if k != CHECKSUM_FIELD}
    text = json.dumps(rest, sort_keys=True, separators=(',', ':'))
    return hashlib.sha256(text.encode()).hexdigest()


def verify_json_checksum(path: Path, data: dict) -> None:
    """Refuse a JSON memory whose values do not give back its :data:`CHECKSUM_FIELD`.

    A file written before checksums (no such field) passes: its loader's own checks are
    all there is for it. Loaders call this last, after their checks of versions and
    types, so that those faults are named as such.

    Raises
    ------
    ValueError
        Naming the file and the fault (a malformed checksum, or values changed).
    """
    if CHECKSUM_FIELD not in data:
        return
    stored = data[CHECKSUM_FIELD]
    if not _is_sha256(stored):
        raise ValueError(f'{path}: {CHECKSUM_FIELD} must be 64 lowercase hex digits, got '
                         f'{stored!r}; it is refused')
    if stored != json_checksum(data):
        raise ValueError(f'{path}: its values and its {CHECKSUM_FIELD} do not match (a value '
                         'changed after it was saved); it is refused')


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
        arrays = read_npz(path)
    except ValueError as exc:
        raise ValueError(f'{path} is not a readable npz file ({exc}); it is refused') from None
    missing = [name for name in required if name not in arrays]
    if missing:
        raise ValueError(f'{path} lacks {missing}; it is refused')
    return arrays


def check_npz_int(path: Path, name: str, value: np.ndarray) -> None:
    """Refuse an npz scalar that is not one int64, the dtype :func:`atomic_write_npz` saves.

    A version or a count stored as another dtype (uint8, float64, bool) may still hold the
    right number, but the file is not one this program wrote.

    Examples
    --------
    >>> check_npz_int(Path('m.npz'), 'format_version', np.array(1, dtype=np.uint8))
    Traceback (most recent call last):
    ...
    ValueError: m.npz has a malformed format version 1 of dtype uint8 and shape (); \
accepted: one int64 (as saved); it is refused
    """
    if value.shape != () or value.dtype != np.int64:
        what = f'{path} has a malformed format version' if name == 'format_version' else \
            f'{path}: {name} must be one integer, got'
        raise ValueError(f'{what} {value.tolist()!r} of dtype {value.dtype} and shape '
                         f'{value.shape}; accepted: one int64 (as saved); it is refused')


def load_json_object(path: Path) -> dict:
    """Load a JSON object (the versioned memory files); ``ValueError`` for a refused file.

    The file must exist, be valid JSON and hold an object; its ``format_version`` is
    checked by :func:`read_version`.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f'{path} does not exist')
    data = parse_json(path, path.read_bytes())
    if not isinstance(data, dict):
        raise ValueError(f'{path} must hold a JSON object; it is refused')
    read_version(path, data.get('format_version', 0))
    return data


def _no_constant(name: str) -> None:
    raise ValueError(f'{name} is not a JSON number (RFC 8259)')


def parse_json(path: Path, raw: bytes) -> Any:
    """Parse strict JSON (UTF-8, no NaN or Infinity); ``ValueError`` naming ``path``.

    Examples
    --------
    >>> parse_json(Path('m.json'), b'{"a": [1, 2.5]}')
    {'a': [1, 2.5]}
    >>> parse_json(Path('m.json'), b'[NaN]')
    Traceback (most recent call last):
    ...
    ValueError: m.json is not valid JSON (NaN is not a JSON number (RFC 8259)); it is refused
    """
    try:
        return json.loads(raw.decode('utf-8'), parse_constant=_no_constant)
    except (ValueError, UnicodeDecodeError, RecursionError) as exc:
        raise ValueError(f'{path} is not valid JSON ({exc}); it is refused') from None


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
        check_npz_int(path, 'format_version', data['format_version'])
        read_version(Path(path), data['format_version'])
        n_commands = data['n_commands']
        check_npz_int(path, 'n_commands', n_commands)
        if not 1 <= int(n_commands) <= 16:
            raise ValueError(f'{path}: n_commands must be one integer in 1..16, got '
                             f'{n_commands.tolist()!r}; it is refused')
        memory = cls(int(n_commands))
        for s in cls.SETS:
            eyes, cmds, srcs = (data[f'{s}_eyes'], data[f'{s}_commands'],
                                data[f'{s}_sources'])
            if eyes.ndim != 3 or cmds.ndim != 2 or srcs.ndim != 1 or \
                    eyes.dtype != np.float64 or cmds.dtype != np.float64 or \
                    srcs.dtype.kind != 'U':
                raise ValueError(f'{path}: {s} set must hold float64 eyes (p, rows, cols), '
                                 f'float64 commands (p, n) and string sources (p,), got '
                                 f'{eyes.dtype} {eyes.shape}, {cmds.dtype} {cmds.shape} and '
                                 f'{srcs.dtype} {srcs.shape}; it is refused')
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


def _file_digest(path: Path) -> tuple[int, str]:
    """(size in bytes, SHA-256 hex) of a file."""
    digest = hashlib.sha256()
    size = 0
    with open(path, 'rb') as handle:
        for block in iter(lambda: handle.read(1 << 20), b''):
            digest.update(block)
            size += len(block)
    return size, digest.hexdigest()


def _manifest_bytes(manifest: dict) -> bytes:
    """The one canonical text of a manifest: compact, sorted keys, ASCII, a newline."""
    return (json.dumps(manifest, sort_keys=True, separators=(',', ':')) + '\n').encode()


def files_signature(directory: str) -> tuple:
    """Name, size and modification time of each file in ``directory`` (empty if none).

    Two equal signatures mean the directory's files were not rewritten in between.
    """
    try:
        entries = sorted(os.scandir(directory), key=lambda e: e.name)
        return tuple((e.name, e.stat().st_size, e.stat().st_mtime_ns) for e in entries
                     if e.is_file())
    except OSError:
        return ()


def write_manifest(directory: Path) -> dict:
    """Write :data:`MANIFEST_FILE` of a (staging) generation: size and SHA-256 of its files.

    Parameters
    ----------
    directory : pathlib.Path
        The generation; every regular file in it but the manifest is listed.

    Returns
    -------
    dict
        The manifest written: ``{"format_version": 1, "files": {name: {"bytes": int,
        "sha256": str}}}``.
    """
    directory = Path(directory)
    files = {}
    for item in sorted(directory.iterdir()):
        if item.is_file() and item.name != MANIFEST_FILE:
            size, sha = _file_digest(item)
            files[item.name] = {'bytes': size, 'sha256': sha}
    manifest = {'format_version': FORMAT_VERSION, 'files': files}
    atomic_write_bytes(directory / MANIFEST_FILE, _manifest_bytes(manifest))
    return manifest


def _is_sha256(value: Any) -> bool:
    return isinstance(value, str) and len(value) == 64 and \
        all(c in '0123456789abcdef' for c in value)


def read_manifest(directory: Path) -> dict:
    """Read and check a generation's manifest; ``ValueError`` naming it and the fault.

    The manifest must be the canonical text :func:`write_manifest` writes (so that any
    changed byte is refused, even one that leaves the same JSON), of a format version this
    program reads, listing each file with an int size >= 0 and a lowercase hex SHA-256.
    """
    path = Path(directory) / MANIFEST_FILE
    if not path.is_file():
        raise ValueError(f'{path} is missing; it is refused')
    raw = path.read_bytes()
    data = parse_json(path, raw)
    if not isinstance(data, dict) or set(data) != {'format_version', 'files'}:
        raise ValueError(f'{path} must hold a JSON object of format_version and files, got '
                         f'{sorted(data) if isinstance(data, dict) else type(data).__name__}; '
                         'it is refused')
    read_version(path, data['format_version'])
    files = data['files']
    if not isinstance(files, dict):
        raise ValueError(f'{path}: files must be an object of file names, got '
                         f'{type(files).__name__}; it is refused')
    for name, entry in files.items():
        size = entry.get('bytes') if isinstance(entry, dict) else None
        if not isinstance(entry, dict) or set(entry) != {'bytes', 'sha256'} or \
                isinstance(size, bool) or not isinstance(size, int) or size < 0 or \
                not _is_sha256(entry['sha256']) or not name or '/' in name or \
                name.startswith('.') or name == MANIFEST_FILE:
            raise ValueError(f'{path}: the entry of {name!r} is malformed ({entry!r}); '
                             'accepted: a file name and {"bytes": int >= 0, "sha256": 64 '
                             'lowercase hex digits}; it is refused')
    if raw != _manifest_bytes(data):
        raise ValueError(f'{path} is not in the canonical form this program writes (a byte '
                         'changed after it was saved); it is refused')
    return data


def verify_generation(directory: Path) -> None:
    """Check every file of a generation against its manifest; ``ValueError`` for a fault.

    The message names the file (its path) and the fault: the manifest missing or
    malformed, a listed file missing, of another size (truncated or extended) or of
    another SHA-256 (its content changed after it was saved), followed for the last two
    by what reading the file alone finds (:func:`diagnose_file`: unreadable and why, a
    malformed or newer format version, non-finite values and where, or values changed).
    """
    directory = Path(directory)
    manifest = read_manifest(directory)
    for name, entry in sorted(manifest['files'].items()):
        path = directory / name
        if not path.is_file():
            raise ValueError(f'{path} is missing; {MANIFEST_FILE} lists it '
                             f'({entry["bytes"]} bytes); it is refused')
        size, sha = _file_digest(path)
        if size != entry['bytes']:
            raise ValueError(f'{path} has {size} bytes, {MANIFEST_FILE} records '
                             f'{entry["bytes"]} (truncated or extended after it was saved): '
                             f'{diagnose_file(path)}; it is refused')
        if sha != entry['sha256']:
            raise ValueError(f'{path} has SHA-256 {sha[:16]}..., {MANIFEST_FILE} records '
                             f'{entry["sha256"][:16]}... (its content changed after it was '
                             f'saved): {diagnose_file(path)}; it is refused')


def diagnose_file(path: Path) -> str:
    """What reading a damaged memory file alone finds in it, for a refusal's message.

    Only the checks every npz or JSON memory file shares (no loader, nothing kept): the
    file unreadable, its format version malformed or newer, non-finite numbers in its
    arrays; else that it reads as a file of its kind whose values changed.

    Parameters
    ----------
    path : pathlib.Path
        An ``.npz`` or ``.json`` file.

    Returns
    -------
    str
        Beginning with ``read alone, it``.
    """
    path = Path(path)
    try:
        if path.suffix == '.npz':
            try:
                arrays = read_npz(path)
            except ValueError as exc:
                return f'read alone, it is not a readable npz file ({exc})'
            if 'format_version' in arrays:
                check_npz_int(path.name, 'format_version', arrays['format_version'])
                read_version(Path(path.name), arrays['format_version'])
            bad = sorted(k for k, v in arrays.items()
                         if v.dtype.kind in 'fc' and not np.all(np.isfinite(v)))
            if bad:
                return f'read alone, it holds non-finite values in {", ".join(bad)}'
            return 'read alone, it is a readable npz file whose values changed'
        data = parse_json(Path(path.name), path.read_bytes())
        if isinstance(data, dict) and 'format_version' in data:
            read_version(Path(path.name), data['format_version'])
        return 'read alone, it is valid JSON whose values changed'
    except ValueError as exc:
        found = str(exc).removeprefix(path.name).strip(': ').split('; it is refused')[0]
        return f'read alone, it {found}'
    except OSError as exc:
        return f'read alone, it cannot be read ({exc})'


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
            newest first (a generation is complete once renamed from staging). A generation
            whose files do not match its manifest (:func:`verify_generation`), or that has
            no manifest although an older generation has one, is left out.
        list of str
            Messages about a broken ``CURRENT`` pointer and about each generation left out
            (which, and why); empty when all is sound.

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
            ordered = gens[::-1]
        else:
            ordered = [current] + [g for g in gens if g.name < current.name][::-1]
        manifested = [g.name for g in gens if (g / MANIFEST_FILE).exists()]
        sound = []
        for gen in ordered:
            problem = self._verify(gen, manifested)
            if problem:
                problems.append(f'generation {gen.name} skipped: {problem}')
            else:
                sound.append(gen)
        return sound, problems

    @staticmethod
    def _verify(gen: Path, manifested: list[str]) -> str:
        """Why a generation cannot be offered ('' when it can)."""
        if not (gen / MANIFEST_FILE).exists():
            older = [name for name in manifested if name < gen.name]
            if older:
                return (f'{gen / MANIFEST_FILE} is missing, but the older {older[0]} has one '
                        '(this program writes one in every generation); it is refused')
            return ''   # written before manifests: the loaders' checks alone
        try:
            verify_generation(gen)
        except (ValueError, OSError) as exc:
            return str(exc)
        return ''

    def load_newest(self, load: Callable[[Path], Any]) -> tuple[Path | None, Any, list[str]]:
        """Load the newest generation that loads completely.

        Parameters
        ----------
        load : callable
            ``load(path)`` reads every file of a generation, raising ``ValueError`` (or
            ``OSError``) for one it refuses.

        Returns
        -------
        (pathlib.Path or None, object, list of str)
            The generation loaded (None when none loads), what ``load`` returned, and the
            messages: a broken pointer, and each generation skipped with why.

        Examples
        --------
        >>> import tempfile
        >>> MemoryStore(tempfile.mkdtemp()).load_newest(print)
        (None, None, [])
        """
        candidates, messages = self.candidates()
        for gen in candidates:
            try:
                return gen, load(gen), messages
            except (ValueError, OSError) as exc:
                messages.append(f'generation {gen.name} skipped: {exc}')
        return None, None, messages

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
        """Make a staged generation the current one; return its directory.

        Its manifest (:func:`write_manifest`) is written first, then every file and the
        directory are fsynced, the directory renamed and ``CURRENT`` replaced.
        """
        staging = Path(staging)
        write_manifest(staging)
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
        """Remove the generations beyond ``keep``, each renamed away first.

        A generation is renamed out of the ``gen-*`` names (atomic) before it is deleted,
        so that a process killed while deleting leaves no half-deleted generation to be
        offered, only a ``.trash-*`` directory that the next prune removes.
        """
        gens = self.generations()
        for old in gens[:-self.keep]:
            if old != current:
                trash = self.root / f'.trash-{old.name}-{secrets.token_hex(4)}'
                try:
                    os.rename(old, trash)
                except OSError:
                    continue
                shutil.rmtree(trash, ignore_errors=True)
        for stale in (*self.root.glob('.staging-*'), *self.root.glob('.trash-*')):
            shutil.rmtree(stale, ignore_errors=True)
