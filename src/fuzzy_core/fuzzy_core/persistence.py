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
import os
from pathlib import Path
from typing import Any, NamedTuple
import zipfile

import numpy as np

from fuzzy_core.atomic import atomic_write
from fuzzy_core.eye_arm import MODEL_KINDS, EyeArmModel

__all__ = ['FORMAT_VERSION', 'LoadedModel', 'load_model', 'save_model']

_LOG = logging.getLogger(__name__)

#: Version of the file layout written by :func:`save_model`.
FORMAT_VERSION = 1
_PREFIX = 'model/'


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
        If the file does not exist.
    ValueError
        If the file is corrupt or truncated, lacks the format version, has another
        version, names an unknown kind or holds an inconsistent model.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f'no model file at {path}')
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {key: npz[key] for key in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise ValueError(f'{path} is not a readable model file (corrupt or truncated npz): '
                         f'{exc}') from exc
    if 'format_version' not in arrays:
        raise ValueError(f'{path} is not a model file: it has no format_version')
    try:
        version = int(arrays['format_version'])
    except (TypeError, ValueError) as exc:
        raise ValueError(f'{path} has a malformed format_version') from exc
    if version != FORMAT_VERSION:
        raise ValueError(f'{path} has model format version {version}; this library reads '
                         f'version {FORMAT_VERSION}')
    for key in ('kind', 'metadata'):
        if key not in arrays:
            raise ValueError(f'{path} is not a model file: it has no {key}')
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
    try:
        model = EyeArmModel.from_arrays(model_arrays)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'{path} holds an invalid {kind} model: {exc}') from exc
    return LoadedModel(model, metadata)
