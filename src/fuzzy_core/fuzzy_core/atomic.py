"""Atomic file writes: a temporary file in the same folder, fsync, ``os.replace``.

A process killed at any moment leaves either the old file or the new one, never a half-written
one. The file gets the mode a plain ``open`` gives a new file (0666 less the umask, 0644 under
the usual umask 022), not the owner-only 0600 of :func:`tempfile.mkstemp`.
"""
from __future__ import annotations

from collections.abc import Callable
import errno
import os
from pathlib import Path
import secrets
from typing import BinaryIO

__all__ = ['atomic_write', 'atomic_write_bytes', 'atomic_write_text', 'create_temporary',
           'fsync_dir']


def fsync_dir(path: str | os.PathLike[str]) -> None:
    """Fsync a directory so that renames inside it are durable.

    Where the platform cannot open or fsync a directory (Windows; some file systems answer
    EINVAL), this returns quietly; any other error is raised.
    """
    try:
        fd = os.open(path, os.O_RDONLY)
    except (PermissionError, IsADirectoryError):
        return
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP):
            raise
    finally:
        os.close(fd)


def create_temporary(directory: str | os.PathLike[str], name: str,
                     suffix: str = '.tmp') -> tuple[int, Path]:
    """Create a new hidden file ``.<name>.<random><suffix>`` in ``directory`` for writing.

    Parameters
    ----------
    directory : str or os.PathLike
        Where the file goes: the folder of the file it will replace.
    name : str
        The name of that file.
    suffix : str, optional
        Ending of the temporary's name.

    Returns
    -------
    (int, pathlib.Path)
        An open, write-only file descriptor and the temporary's path. The file is created
        with mode 0666 less the umask, as ``open(path, 'w')`` would create it.

    Raises
    ------
    FileExistsError
        When no free name was found in 100 tries.
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, 'O_CLOEXEC', 0)
    for _ in range(100):
        tmp = Path(directory) / f'.{name}.{secrets.token_hex(6)}{suffix}'
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f'no free temporary name for {name} in {directory}')


def atomic_write(path: str | os.PathLike[str], write: Callable[[BinaryIO], object]) -> Path:
    """Write a file atomically through ``write(handle)`` on a binary handle.

    Parameters
    ----------
    path : str or os.PathLike
        Destination; its folder must exist.
    write : callable
        Called once with the open binary file; it writes the content.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    FileNotFoundError
        When the folder of ``path`` does not exist.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> atomic_write(folder / 'a.bin', lambda fh: fh.write(b'abc')).read_bytes()
    b'abc'
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path('.')
    if not folder.is_dir():
        raise FileNotFoundError(f'folder {folder} does not exist (writing {path.name})')
    fd, tmp = create_temporary(folder, path.name)
    try:
        with os.fdopen(fd, 'wb') as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    fsync_dir(folder)
    return path


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; see :func:`atomic_write`."""
    return atomic_write(path, lambda handle: handle.write(data))


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`atomic_write`."""
    return atomic_write_bytes(path, text.encode('utf-8'))
