"""Saving and loading eye-arm models as versioned npz files (no pickle).

A model file is an npz archive holding only numeric and string arrays: ``format_version``
(int), ``kind`` (str), ``metadata`` (a JSON object as str) and the model's own arrays
under the prefix ``model/``.  Files are written atomically (temporary file in the same
folder, fsync, ``os.replace``), so a crash never leaves a half-written model behind, and
they are read with ``allow_pickle=False``.
"""

from __future__ import annotations

import io
import json
import logging
import math
import os
from pathlib import Path
import struct
from typing import Any, NamedTuple
import warnings
import zipfile
import zlib

import numpy as np

from fuzzy_core.atomic import atomic_write
from fuzzy_core.eye_arm import MODEL_KINDS, EyeArmModel

__all__ = ['FORMAT_VERSION', 'MAX_NPZ_BYTES', 'LoadedModel', 'MissingModelFile', 'load_model',
           'check_zip_layout', 'read_npz', 'save_model']

_LOG = logging.getLogger(__name__)

#: Version of the file layout written by :func:`save_model`.
FORMAT_VERSION = 1
_PREFIX = 'model/'
#: Largest total of uncompressed array data :func:`read_npz` accepts (bytes).
MAX_NPZ_BYTES = 2 ** 30
#: Array dtype kinds :func:`read_npz` accepts: bool, integers, floats, complex, strings.
_KINDS = 'biufcUS'
#: What a damaged zip archive may raise while it is read (all become ``ValueError``).
_ZIP_ERRORS = (zipfile.BadZipFile, zlib.error, OSError, EOFError, ValueError, KeyError,
               IndexError, TypeError, struct.error, NotImplementedError, RuntimeError,
               OverflowError, UnicodeDecodeError, SyntaxError)


class MissingModelFile(FileNotFoundError, ValueError):
    """No model file at the path: a ``FileNotFoundError`` that is also a ``ValueError``."""


def read_npz(path: str | os.PathLike[str],
             max_bytes: int = MAX_NPZ_BYTES) -> dict[str, np.ndarray]:
    """Read every array of an npz archive strictly, without pickles.

    Unlike :func:`numpy.load`, each member's ``.npy`` header is checked against the size
    of the member before any array is allocated, so a damaged header that claims a huge
    shape is refused instead of exhausting memory, and whatever a damaged archive raises
    (``zipfile.BadZipFile``, ``zlib.error``, ``EOFError``, ``struct.error``, ...) becomes
    a ``ValueError``.

    Parameters
    ----------
    path : str or os.PathLike
        The npz file.
    max_bytes : int, optional
        Largest total of uncompressed member data accepted (default :data:`MAX_NPZ_BYTES`).

    Returns
    -------
    dict of str to numpy.ndarray
        The arrays by name (the member name without ``.npy``).

    Raises
    ------
    ValueError
        Saying what is wrong (without the path: callers name the file), for a file that
        is not a zip archive, a member that is not a ``.npy`` array of a plain dtype
        (bool, integer, float, complex or string), a member whose header does not match
        its size, a duplicate member, a bad CRC, more than ``max_bytes`` of data, or an
        archive not laid out as :func:`numpy.savez` writes one (:func:`check_zip_layout`).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / 'a.npz'
    >>> np.savez(path, x=np.arange(3))
    >>> read_npz(path)['x'].tolist()
    [0, 1, 2]
    """
    try:
        raw = Path(path).read_bytes()
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            infos = archive.infolist()
            names = [info.filename for info in infos]
            if len(set(names)) != len(names):
                raise ValueError(f'it has duplicate members {sorted(names)}')
            check_zip_layout(raw)
            total = sum(info.file_size for info in infos)
            if total > max_bytes:
                raise ValueError(f'its members hold {total} bytes, more than the {max_bytes} '
                                 'accepted')
            return {info.filename[:-4]: _read_member(archive, info) for info in infos}
    except _ZIP_ERRORS as exc:
        if isinstance(exc, ValueError) and str(exc).startswith(('it ', 'member ')):
            raise ValueError(str(exc)) from None
        raise ValueError(f'{type(exc).__name__}: {exc}') from None


_LOCAL = struct.Struct('<4s5H3I2H')     # local file header, 30 bytes
_CENTRAL = struct.Struct('<4s6H3I5H2I')  # central directory entry, 46 bytes
_END = struct.Struct('<4s4H2IH')         # end of central directory record, 22 bytes
_ZIP64_EXTRA = 0x0001
#: ``external_attr`` as :meth:`zipfile.ZipFile.open` writes it (mode 0600), or none.
_EXTERNAL_ATTRS = (0o600 << 16, 0)


def _zip64_sizes(extra: bytes) -> tuple[int, ...] | None:
    """The 8-byte sizes of an extra field that is exactly one zip64 block, else None."""
    if len(extra) < 4:
        return None
    tag, size = struct.unpack_from('<2H', extra)
    if tag != _ZIP64_EXTRA or size != len(extra) - 4 or size % 8:
        return None
    return struct.unpack_from(f'<{size // 8}Q', extra, 4)


def check_zip_layout(raw: bytes) -> None:
    """Check that ``raw`` is a zip archive laid out as :func:`numpy.savez` writes one.

    The zip format keeps several fields twice (in each member's local header and in the
    central directory) and some that no reader needs (timestamps, attributes); a damaged
    copy there leaves every array readable, so :mod:`zipfile` alone loads the archive as
    if nothing had happened. Here the members must follow each other from byte 0 without
    gaps, the central directory must follow them and the end record close the file (no
    comment, no trailing bytes, one disk), each local header must repeat its central
    entry (version, flags, method, time, date, CRC, sizes, name), the sizes of a zip64
    extra must be those of the member, and the fields a writer sets alone must hold what
    :mod:`zipfile` writes (made by MS-DOS or Unix with the version needed, no data
    descriptor, stored or deflated, no comments, attributes 0 or mode 0600). The CRC of
    each member's data is checked by the reader (:func:`read_npz`).

    Parameters
    ----------
    raw : bytes
        The whole file.

    Raises
    ------
    ValueError
        Naming the first field that differs (without the path: callers name the file).

    Examples
    --------
    >>> buffer = io.BytesIO()
    >>> np.savez(buffer, x=np.arange(3))
    >>> check_zip_layout(buffer.getvalue())
    >>> damaged = bytearray(buffer.getvalue())
    >>> damaged[10] ^= 1                       # the time of the first local header
    >>> check_zip_layout(bytes(damaged))
    Traceback (most recent call last):
    ...
    ValueError: its member 'x.npy' has a local header that differs from its central \
directory entry (time); the archive is not laid out as numpy.savez writes one
    """
    def bad(what: str) -> ValueError:
        return ValueError(f'{what}; the archive is not laid out as numpy.savez writes one')

    if len(raw) < _END.size:
        raise bad(f'it has {len(raw)} bytes, fewer than a zip end record')
    (sig, disk, disk_cd, n_disk, n_total, cd_size, cd_offset,
     comment_len) = _END.unpack_from(raw, len(raw) - _END.size)
    if sig != b'PK\x05\x06' or comment_len:
        raise bad('its last 22 bytes are not a zip end record without a comment')
    if disk or disk_cd or n_disk != n_total:
        raise bad(f'its end record names disks {disk} and {disk_cd} and {n_disk} of '
                  f'{n_total} entries')
    if cd_offset + cd_size != len(raw) - _END.size:
        raise bad(f'its central directory ({cd_size} bytes at {cd_offset}) does not end '
                  'where the end record starts')
    at, expected_offset = cd_offset, 0
    for _ in range(n_total):
        if at + _CENTRAL.size > len(raw) - _END.size:
            raise bad('its central directory is shorter than its entries')
        (sig, made_by, needed, flags, method, time_, date, crc, csize, usize, nlen, elen,
         clen, disk, iattr, eattr, offset) = _CENTRAL.unpack_from(raw, at)
        name = raw[at + _CENTRAL.size:at + _CENTRAL.size + nlen]
        extra = raw[at + _CENTRAL.size + nlen:at + _CENTRAL.size + nlen + elen]
        label = repr(name.decode('utf-8', 'replace'))
        at += _CENTRAL.size + nlen + elen + clen
        if sig != b'PK\x01\x02':
            raise bad(f'its central directory entry of member {label} has no signature')
        if made_by >> 8 not in (0, 3) or made_by & 0xFF != needed or needed not in (20, 45):
            raise bad(f'its member {label} was made by {made_by:#06x} needing version '
                      f'{needed}')
        if flags & ~0x800 or method not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
            raise bad(f'its member {label} has flags {flags:#06x} and method {method}')
        if clen or disk or iattr or eattr not in _EXTERNAL_ATTRS:
            raise bad(f'its member {label} has a comment of {clen} bytes, disk {disk}, '
                      f'attributes {iattr:#x} and {eattr:#x}')
        big = _zip64_sizes(extra)
        if extra and big is None:
            raise bad(f'its member {label} has a central extra field that is not zip64')
        if big is not None:    # the 32-bit fields marked 0xFFFFFFFF come from zip64
            values = list(big)
            if usize == 0xFFFFFFFF:
                usize = values.pop(0)
            if csize == 0xFFFFFFFF:
                csize = values.pop(0)
            if offset == 0xFFFFFFFF:
                offset = values.pop(0)
        if offset != expected_offset:
            raise bad(f'its member {label} starts at {offset}, the previous one ended at '
                      f'{expected_offset}')
        if offset + _LOCAL.size > cd_offset:
            raise bad(f'its member {label} starts inside the central directory')
        (lsig, lneeded, lflags, lmethod, ltime, ldate, lcrc, lcsize, lusize, lnlen,
         lelen) = _LOCAL.unpack_from(raw, offset)
        lname = raw[offset + _LOCAL.size:offset + _LOCAL.size + lnlen]
        lextra = raw[offset + _LOCAL.size + lnlen:offset + _LOCAL.size + lnlen + lelen]
        if lsig != b'PK\x03\x04':
            raise bad(f'its member {label} has no local header signature')
        if (lusize, lcsize) == (0xFFFFFFFF, 0xFFFFFFFF):
            lbig = _zip64_sizes(lextra)
            if lbig is None or len(lbig) != 2:
                raise bad(f'its member {label} has a local zip64 extra field of '
                          f'{len(lextra)} bytes')
            lusize, lcsize = lbig
        elif lextra:
            raise bad(f'its member {label} has a local extra field that is not zip64')
        for field, here, there in (('version', lneeded, needed), ('flags', lflags, flags),
                                   ('method', lmethod, method), ('time', ltime, time_),
                                   ('date', ldate, date), ('CRC', lcrc, crc),
                                   ('compressed size', lcsize, csize),
                                   ('size', lusize, usize), ('name', lname, name)):
            if here != there:
                raise bad(f'its member {label} has a local header that differs from its '
                          f'central directory entry ({field})')
        expected_offset = offset + _LOCAL.size + lnlen + lelen + csize
    if at != cd_offset + cd_size:
        raise bad(f'its central directory holds {at - cd_offset} bytes of entries, its end '
                  f'record says {cd_size}')
    if expected_offset != cd_offset:
        raise bad(f'its last member ends at {expected_offset}, its central directory starts '
                  f'at {cd_offset}')


def _read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """One ``.npy`` member, its header checked against its size before reading the data."""
    name = info.filename
    if not name.endswith('.npy') or len(name) == 4:
        raise ValueError(f'member {name!r} is not a .npy array; accepted: only name.npy '
                         'members')
    with archive.open(info) as handle:
        version = np.lib.format.read_magic(handle)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle)
        else:
            raise ValueError(f'member {name!r} has .npy format version {version}; accepted: '
                             '(1, 0) or (2, 0)')
        if dtype.hasobject or dtype.fields is not None or dtype.kind not in _KINDS:
            raise ValueError(f'member {name!r} has dtype {dtype}; accepted: bool, integer, '
                             'float, complex or string arrays (no objects, no records)')
        count = math.prod(shape)
        data_bytes = info.file_size - handle.tell()
        if count * dtype.itemsize != data_bytes:
            raise ValueError(f'member {name!r} claims shape {shape} of {dtype} '
                             f'({count * dtype.itemsize} bytes) but holds {data_bytes} bytes '
                             'of data')
        data = handle.read(data_bytes)
        if len(data) != data_bytes or handle.read(1):
            raise ValueError(f'member {name!r} is shorter or longer than its header says')
    return np.ndarray(shape, dtype=dtype, buffer=data, order='F' if fortran else 'C').copy()


class LoadedModel(NamedTuple):
    """Result of :func:`load_model`: unpack as ``model, metadata = load_model(path)``."""

    model: EyeArmModel
    metadata: dict[str, Any]


def save_model(path: str | os.PathLike[str], model: EyeArmModel,
               metadata: dict[str, Any] | None = None) -> Path:
    """Write a model and its metadata to an npz file, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        Destination file (its folder must exist).  Written exactly as given; use an
        ``.npz`` suffix by convention.
    model : EyeArmModel
        The model to save (fitted or not).
    metadata : dict, optional
        JSON-serialisable information stored with the model (age, epochs, ...).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    TypeError
        If ``model`` is not an :class:`~fuzzy_core.eye_arm.EyeArmModel` or ``metadata``
        is not a dict.
    ValueError
        If ``metadata`` is not JSON-serialisable or the folder does not exist.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from fuzzy_core.eye_arm import make_model
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = save_model(folder / 'm.npz', make_model('mbms'), {'age': 1})
    >>> load_model(folder / 'm.npz').metadata
    {'age': 1}
    """
    if not isinstance(model, EyeArmModel):
        raise TypeError(f'model must be an EyeArmModel, got {type(model).__name__}')
    metadata = {} if metadata is None else metadata
    if not isinstance(metadata, dict):
        raise TypeError(f'metadata must be a dict, got {type(metadata).__name__}')
    try:
        meta_json = json.dumps(metadata, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'metadata must be JSON-serialisable: {exc}') from exc
    path = Path(path)
    folder = path.parent if str(path.parent) else Path('.')
    if not folder.is_dir():
        raise ValueError(f'folder {folder} does not exist')
    arrays: dict[str, np.ndarray] = {
        'format_version': np.array(FORMAT_VERSION, dtype=np.int64),
        'kind': np.array(model.kind),
        'metadata': np.array(meta_json),
    }
    for key, value in model.to_arrays().items():
        arr = np.asarray(value)
        if arr.dtype == object:
            raise TypeError(f'model array {key!r} has dtype object, which cannot be saved '
                            f'without pickle')
        arrays[_PREFIX + key] = arr
    atomic_write(path, lambda fh: np.savez_compressed(fh, **arrays))
    _LOG.info('saved %s model to %s', model.kind, path)
    return path


def load_model(path: str | os.PathLike[str]) -> LoadedModel:
    """Read a model written by :func:`save_model`.

    Parameters
    ----------
    path : str or os.PathLike
        The npz file.

    Returns
    -------
    LoadedModel
        ``(model, metadata)``.

    Raises
    ------
    FileNotFoundError
        If the file does not exist (a :class:`MissingModelFile`, also a ``ValueError``).
    ValueError
        If the file is corrupt or truncated (:func:`read_npz`), lacks the format version,
        has another version, names an unknown kind, holds non-finite numbers or an
        inconsistent model, or arrays that the model does not give back exactly (another
        dtype or shape, values changed on the way in, arrays it does not have).
    """
    path = Path(path)
    if not path.is_file():
        raise MissingModelFile(f'no model file at {path}')
    try:
        arrays = read_npz(path)
    except ValueError as exc:
        raise ValueError(f'{path} is not a readable model file (corrupt or truncated npz): '
                         f'{exc}') from None
    if 'format_version' not in arrays:
        raise ValueError(f'{path} is not a model file: it has no format_version')
    unknown = sorted(k for k in arrays if k not in ('format_version', 'kind', 'metadata') and
                     not k.startswith(_PREFIX))
    if unknown:
        raise ValueError(f'{path} holds arrays {unknown} that a model file has not; accepted: '
                         f'format_version, kind, metadata and {_PREFIX}*')
    stored = arrays['format_version']
    if stored.shape != () or stored.dtype != np.int64:
        raise ValueError(f'{path} has a malformed format_version {stored.tolist()!r} of '
                         f'dtype {stored.dtype}; accepted: one integer (int64, as saved)')
    version = int(stored)
    if version != FORMAT_VERSION:
        raise ValueError(f'{path} has model format version {version}; this library reads '
                         f'version {FORMAT_VERSION}')
    for key in ('kind', 'metadata'):
        if key not in arrays:
            raise ValueError(f'{path} is not a model file: it has no {key}')
    for key in ('kind', 'metadata'):
        if arrays[key].shape != () or arrays[key].dtype.kind != 'U':
            raise ValueError(f'{path}: {key} must be one string, got dtype '
                             f'{arrays[key].dtype} and shape {arrays[key].shape}')
    kind = str(arrays['kind'])
    if kind not in MODEL_KINDS:
        raise ValueError(f'{path} holds unknown model kind {kind!r}; known kinds: '
                         f'{list(MODEL_KINDS)}')
    try:
        metadata = json.loads(str(arrays['metadata']))
    except json.JSONDecodeError as exc:
        raise ValueError(f'{path} has metadata that is not valid JSON: {exc}') from exc
    if not isinstance(metadata, dict):
        raise ValueError(f'{path} has metadata that is not a JSON object')
    model_arrays = {key[len(_PREFIX):]: value for key, value in arrays.items()
                    if key.startswith(_PREFIX)}
    stored_kind = str(model_arrays.get('kind', kind))
    if stored_kind != kind:
        raise ValueError(f'{path} is inconsistent: kind {kind!r} but model arrays of kind '
                         f'{stored_kind!r}')
    for key, value in model_arrays.items():
        if value.dtype.kind in 'fc' and not np.all(np.isfinite(value)):
            raise ValueError(f'{path}: {_PREFIX}{key} holds NaN or infinite values; accepted: '
                             'finite numbers')
    try:
        with warnings.catch_warnings():   # a lossy cast of a stored array is a refusal
            warnings.simplefilter('error', np.exceptions.ComplexWarning)
            model = EyeArmModel.from_arrays(model_arrays)
            back = model.to_arrays()
    except (TypeError, ValueError, KeyError, IndexError, OverflowError,
            np.exceptions.ComplexWarning) as exc:
        raise ValueError(f'{path} holds an invalid {kind} model: {exc}') from exc
    _check_round_trip(path, kind, model_arrays, back)
    return LoadedModel(model, metadata)


def _check_round_trip(path: Path, kind: str, stored: dict[str, np.ndarray],
                      back: dict[str, np.ndarray]) -> None:
    """Refuse a model whose arrays do not come back exactly from the model they built.

    A model rebuilt from its file gives the arrays of the file again (same dtypes, or
    string kinds, shapes and values; a file of an older version may lack arrays the model
    now has); any difference is an array the model does not use, converted or recomputed:
    a wrong dtype (floats stored as integers or strings), a shape it reshaped, a state it
    could not keep.
    """
    unexpected = sorted(set(stored) - set(back))
    if unexpected:
        raise ValueError(f'{path} holds an invalid {kind} model: arrays {unexpected} are not '
                         f'the model\'s; accepted: {sorted(back)}')
    for key, value in stored.items():
        other = np.asarray(back[key])
        same_dtype = value.dtype.kind == other.dtype.kind if value.dtype.kind in 'US' \
            else value.dtype == other.dtype
        if not same_dtype or value.shape != other.shape:
            raise ValueError(f'{path}: {_PREFIX}{key} has dtype {value.dtype} and shape '
                             f'{value.shape}; a {kind} model keeps dtype {other.dtype} and '
                             f'shape {other.shape} there')
        if key != 'options' and not np.array_equal(value, other):
            raise ValueError(f'{path}: {_PREFIX}{key} holds values the {kind} model does not '
                             'give back (inconsistent with its other arrays)')
