"""Saving and loading eye-arm models as versioned npz files (no pickle).

A model file is an npz archive holding only numeric and string arrays: ``format_version``
(int), ``kind`` (str), ``metadata`` (a JSON object as str) and the model's own arrays
under the prefix ``model/``.  Files are written atomically (temporary file in the same
folder, fsync, ``os.replace``), so a crash never leaves a half-written model behind, and
they are read with ``allow_pickle=False``.
"""

from __future__ import annotations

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
           'read_npz', 'save_model']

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
        its size, a duplicate member, a bad CRC or more than ``max_bytes`` of data.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / 'a.npz'
    >>> np.savez(path, x=np.arange(3))
    >>> read_npz(path)['x'].tolist()
    [0, 1, 2]
    """
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            names = [info.filename for info in infos]
            if len(set(names)) != len(names):
                raise ValueError(f'it has duplicate members {sorted(names)}')
            total = sum(info.file_size for info in infos)
            if total > max_bytes:
                raise ValueError(f'its members hold {total} bytes, more than the {max_bytes} '
                                 'accepted')
            return {info.filename[:-4]: _read_member(archive, info) for info in infos}
    except _ZIP_ERRORS as exc:
        if isinstance(exc, ValueError) and str(exc).startswith(('it ', 'member ')):
            raise ValueError(str(exc)) from None
        raise ValueError(f'{type(exc).__name__}: {exc}') from None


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
    if stored.shape != () or stored.dtype.kind not in 'iu':
        raise ValueError(f'{path} has a malformed format_version {stored.tolist()!r} of '
                         f'dtype {stored.dtype}; accepted: one integer')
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
