"""Seeded random corruptions of a saved memory generation, and what loading then does (no ROS).

:func:`build_store` saves real generations (an :class:`~eye_arm_nodes.cores.brain.EyeArmBrain`
with random examples and two small trained models, TINMAN's memory file and repeat buffer)
in a :class:`~eye_arm_nodes.cores.memory.MemoryStore`. :func:`run` then damages one file of
the newest generation at a time with a seeded random fault of :data:`FAULTS`, loads the
store as a waking graph does (:meth:`MemoryStore.load_newest` with :func:`load_all`: TINMAN's
files, then the neuron's), classifies what happened (:class:`Outcome`) and puts the file
back before the next one.

With ``verified=True`` the generations keep their manifests (what this program writes);
with ``verified=False`` the manifests are removed first, as in a store written before
manifests existed, so that only the loaders' own checks stand between a fault and the
graph. The JSON memory files carry the SHA-256 of their own values
(:data:`~eye_arm_nodes.cores.memory.CHECKSUM_FIELD`); in a file written before they did, a
bit flip in a digit that leaves valid JSON of the same form (:func:`same_json_form`) is
what nothing but a manifest can tell from the original: such a load is marked
:attr:`Outcome.undetectable`.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
import hashlib
import io
import json
from pathlib import Path
import zipfile

import numpy as np

from eye_arm_nodes.cores.brain import BRAIN_FILE, EyeArmBrain
from eye_arm_nodes.cores.memory import (
    EXAMPLES_FILE,
    FORMAT_VERSION,
    MANIFEST_FILE,
    MemoryStore,
    parse_json,
)
from eye_arm_nodes.cores.tinman import REPEAT_FILE, TINMAN_FILE, RepeatBuffer, TinmanMemory
from fuzzy_core.persistence import read_npz

JOINTS = ('shoulder', 'elbow')
#: The models trained in every generation (small and fast to fit and to load).
MODEL_KINDS = ('maxmin_alpha', 'classic')
MODEL_OPTIONS = {'classic': {'epochs': 30}}
NPZ_FAULTS = ('bit_flip', 'truncate', 'wrong_dtype', 'absurd_shape', 'non_finite',
              'newer_version', 'missing', 'member_renamed')
#: A model file's faults: those of every npz, and a NaN in one of its weight arrays.
MODEL_FAULTS = NPZ_FAULTS + ('nan_weight',)
JSON_FAULTS = ('bit_flip', 'truncate', 'json_invalid', 'json_wrong_type', 'newer_version',
               'missing')
FAULTS = tuple(dict.fromkeys(MODEL_FAULTS + JSON_FAULTS))
#: Verdicts of :class:`Outcome`.
VERDICTS = ('refused', 'identical', 'changed', 'escaped')
#: With a manifest, the words a refusal of each file must hold (one of them): the fault.
MANIFEST_PHRASES = ('(its content changed after it was saved)',
                    '(truncated or extended after it was saved)',
                    f'{MANIFEST_FILE} lists it')
MANIFEST_FILE_PHRASES = ('is not valid JSON', 'is not in the canonical form',
                         'is malformed', 'must hold a JSON object', 'format version',
                         'files must be an object', f'{MANIFEST_FILE} is missing',
                         f', {MANIFEST_FILE} records ', f'{MANIFEST_FILE} lists it')


def faults_for(name: str) -> tuple[str, ...]:
    """The faults that apply to a file of a generation, by its name."""
    if name.endswith('.npz'):
        return MODEL_FAULTS if name.startswith('model_') else NPZ_FAULTS
    return JSON_FAULTS


def build_store(root: Path, generations: int = 3, seed: int = 0) -> MemoryStore:
    """Commit ``generations`` real generations into a new store at ``root``.

    Each holds random training and test examples, the models of :data:`MODEL_KINDS`
    trained on them, a repeat buffer of a few commands and TINMAN's memory (age = the
    generation's number), as a sleep writes them.
    """
    rng = np.random.default_rng(seed)
    store = MemoryStore(root, keep=generations)
    for age in range(1, generations + 1):
        brain = EyeArmBrain(JOINTS)
        for i in range(12 + age):
            brain.add_example('train' if i % 4 else 'test', rng.random((12, 16)),
                              rng.random(2), f'pose {i}')
        for kind in MODEL_KINDS:
            brain.train(kind, MODEL_OPTIONS.get(kind))
        stage = store.begin()
        brain.save(stage)
        repeat = RepeatBuffer()
        for i in range(3 + age):
            repeat.append(0.1 * i, rng.random(2))
        repeat.save(stage / REPEAT_FILE)
        TinmanMemory(age=age, epoch=brain.epochs_total, model_kind=brain.active).save(
            stage / TINMAN_FILE)
        store.commit(stage)
    return store


def load_all(gen: Path) -> str:
    """Load every file of a generation as a waking graph does; a digest of what loaded.

    TINMAN reads its two files, then the neuron's brain loads examples and models
    (:meth:`EyeArmBrain.load`). The digest covers every value loaded, so that two loads
    agree exactly when it is the same.
    """
    memory = TinmanMemory.load(gen / TINMAN_FILE)
    repeat = RepeatBuffer.load(gen / REPEAT_FILE)
    brain = EyeArmBrain(JOINTS)
    brain.load(gen)
    digest = hashlib.sha256(repr(sorted(memory.__dict__.items())).encode())
    for array in (*repeat.arrays(), *brain.memory.arrays('train'),
                  *brain.memory.arrays('test')):
        digest.update(repr((array.dtype.str, array.shape)).encode() + array.tobytes())
    digest.update(repr((brain.memory.sources, brain.active, brain.epochs_total,
                        brain.histories, sorted(brain.models))).encode())
    for kind in sorted(brain.models):
        for key, value in sorted(brain.models[kind].to_arrays().items()):
            value = np.asarray(value)
            digest.update(key.encode() + value.dtype.str.encode() + value.tobytes())
    return digest.hexdigest()


# ------------------------------------------------------------------------ the faults
def _write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    np.savez(path, **arrays)


def _pick(rng: np.random.Generator, items):
    items = list(items)
    return items[int(rng.integers(len(items)))]


def _bit_flip(raw: bytes, rng: np.random.Generator) -> tuple[bytes, str]:
    data = bytearray(raw)
    k = int(rng.integers(1, 9))
    bits = rng.choice(len(data) * 8, size=min(k, len(data) * 8), replace=False)
    for bit in bits:
        data[bit // 8] ^= 1 << (bit % 8)
    return bytes(data), f'{len(bits)} bits flipped at bytes {sorted(int(b) // 8 for b in bits)}'


def _wrong_dtype(arrays: dict, rng: np.random.Generator) -> str:
    key = _pick(rng, arrays)
    value = arrays[key]
    if value.dtype.kind in 'US':
        choices = ('int64', 'float64', 'bytes')
    elif value.dtype.kind == 'f':
        choices = ('int64', 'str', 'complex128', 'bool', 'float32')
    else:
        choices = ('float64', 'str', 'complex128', 'bool', 'uint8')
    target = _pick(rng, choices)
    if target == 'str':
        arrays[key] = value.astype('U32')
    elif target == 'bytes':
        arrays[key] = np.char.encode(value, 'utf-8') if value.dtype.kind == 'U' else value
    elif value.dtype.kind in 'US':
        arrays[key] = np.full(value.shape, 7, dtype=target)
    else:
        arrays[key] = value.astype(target)
    return f'{key} rewritten from {value.dtype} as {arrays[key].dtype}'


def _huge_member(value: np.ndarray, shape: tuple[int, ...]) -> bytes:
    """A .npy member whose header claims ``shape`` but that holds the data of ``value``."""
    buffer = io.BytesIO()
    header = {'descr': np.lib.format.dtype_to_descr(value.dtype), 'fortran_order': False,
              'shape': shape}
    np.lib.format.write_array_header_1_0(buffer, header)
    return buffer.getvalue() + np.ascontiguousarray(value).tobytes()


def _absurd_shape(path: Path, arrays: dict, rng: np.random.Generator) -> str:
    key = _pick(rng, arrays)
    value = arrays[key]
    how = _pick(rng, ('extra axis', 'flattened', 'zero rows', 'huge', 'mismatched rows'))
    if how == 'huge':
        shape = _pick(rng, ((2 ** 40,), (10 ** 6, 10 ** 6), (2 ** 62 // 8,),
                            (max(value.size, 1) * 10 ** 9,) + value.shape[1:]))
        buffer = io.BytesIO()
        np.savez(buffer, **{k: v for k, v in arrays.items() if k != key})
        with zipfile.ZipFile(buffer, 'a') as archive:
            archive.writestr(key + '.npy', _huge_member(value, shape))
        path.write_bytes(buffer.getvalue())
        return f'{key} of shape {value.shape} given a header claiming shape {shape}'
    if how == 'flattened' and value.ndim != 1:
        arrays[key] = value.reshape(-1)
    elif how == 'zero rows' and value.ndim >= 1 and len(value):
        arrays[key] = value[:0]
    elif how == 'mismatched rows' and value.ndim >= 1 and len(value) > 1:
        arrays[key] = value[:-1] if rng.random() < 0.5 else np.concatenate([value,
                                                                              value[:1]])
    else:
        how = 'extra axis'
        arrays[key] = value[None] if value.ndim else np.stack([value, value])
    _write_npz(path, arrays)
    return f'{key} of shape {value.shape} rewritten ({how}) as shape {arrays[key].shape}'


def _non_finite(arrays: dict, rng: np.random.Generator) -> str:
    floats = [k for k, v in arrays.items() if v.dtype.kind == 'f' and v.size]
    key = _pick(rng, floats)
    value = arrays[key].copy()
    bad = _pick(rng, (np.nan, np.inf, -np.inf))
    index = int(rng.integers(value.size))
    value.reshape(-1)[index] = bad
    arrays[key] = value
    return f'{key}[{index}] (flat) set to {bad}'


def _nan_weight(arrays: dict, rng: np.random.Generator) -> str:
    """NaN into one element of a model's weight array (``model/*weight*`` or ``*_W*``)."""
    floats = [k for k, v in arrays.items() if k.startswith('model/') and
              v.dtype.kind == 'f' and v.size]
    weights = [k for k in floats if 'weight' in k or '_W' in k] or floats
    key = _pick(rng, weights)
    value = arrays[key].copy()
    index = int(rng.integers(value.size))
    value.reshape(-1)[index] = np.nan
    arrays[key] = value
    return f'{key}[{index}] (flat) set to nan'


def _member_renamed(path: Path, raw: bytes, rng: np.random.Generator) -> str:
    with zipfile.ZipFile(io.BytesIO(raw)) as archive:
        members = {info.filename: archive.read(info) for info in archive.infolist()}
    old = _pick(rng, members)
    how = _pick(rng, ('letter', 'suffix', 'no .npy', 'another member'))
    stem = old[:-4]
    if how == 'letter':
        i = int(rng.integers(len(stem)))
        new = stem[:i] + ('x' if stem[i] != 'x' else 'y') + stem[i + 1:] + '.npy'
    elif how == 'suffix':
        new = stem + '_old.npy'
    elif how == 'no .npy':
        new = stem + '.bin'
    else:
        others = [m for m in members if m != old]
        new = _pick(rng, others)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, 'w') as archive:
        for name, data in members.items():
            if name == new and how == 'another member':
                continue
            archive.writestr(new if name == old else name, data)
    path.write_bytes(buffer.getvalue())
    return f'member {old} renamed {new} ({how})'


def _json_paths(obj, prefix=()):
    """Every (path of keys and indices) inside a JSON value, the value's own first."""
    yield prefix
    if isinstance(obj, dict):
        for key, value in obj.items():
            yield from _json_paths(value, prefix + (key,))
    elif isinstance(obj, list):
        for i, value in enumerate(obj):
            yield from _json_paths(value, prefix + (i,))


def _json_wrong_type(obj, rng: np.random.Generator) -> tuple[object, str]:
    paths = [p for p in _json_paths(obj) if p]
    path = _pick(rng, paths)
    parent = obj
    for step in path[:-1]:
        parent = parent[step]
    old = parent[path[-1]]
    choices = [None, True, -1, 1.5, 'x', [], {}, [1, 'a'], {'a': None}, 2 ** 70, '12']
    new = _pick(rng, [c for c in choices if type(c) is not type(old)])
    parent[path[-1]] = new
    return obj, f'{"/".join(map(str, path))} changed from {old!r} to {new!r}'


def _json_invalid(raw: bytes, rng: np.random.Generator) -> tuple[bytes, str]:
    text = raw.decode()
    how = _pick(rng, ('cut', 'NaN', 'bad utf-8', 'trailing', 'single quote', 'empty'))
    if how == 'cut':
        end = text.rstrip().rfind('}')
        n = int(rng.integers(0, max(end, 1)))
        return text[:n].encode(), f'cut to {n} of {len(raw)} bytes, before its last brace'
    if how == 'NaN':
        digits = [i for i, c in enumerate(text) if c.isdigit() and text[i - 1] in ' :,[']
        if digits:
            i = _pick(rng, digits)
            j = i
            while j < len(text) and (text[j].isdigit() or text[j] in '.eE+-'):
                j += 1
            token = _pick(rng, ('NaN', 'Infinity', '-Infinity'))
            return (text[:i] + token + text[j:]).encode(), f'number at {i} replaced by {token}'
        how = 'trailing'
    if how == 'bad utf-8':
        i = int(rng.integers(len(raw) + 1))
        return raw[:i] + b'\xff' + raw[i:], f'byte 0xff inserted at {i}'
    if how == 'single quote':
        quotes = [i for i, c in enumerate(text) if c == '"']
        i = _pick(rng, quotes)
        return (text[:i] + "'" + text[i + 1:]).encode(), f'quote at {i} made single'
    if how == 'empty':
        return b'', 'emptied'
    return raw + b'}garbage', 'garbage appended'


def corrupt_file(path: Path, fault: str, rng: np.random.Generator) -> str:
    """Damage ``path`` in place with ``fault`` (one of :data:`FAULTS`); what was done."""
    path = Path(path)
    raw = path.read_bytes()
    if fault not in faults_for(path.name):
        raise ValueError(f'fault {fault!r} does not apply to {path.name}; accepted: '
                         f'{", ".join(faults_for(path.name))}')
    if fault == 'bit_flip':
        data, what = _bit_flip(raw, rng)
        path.write_bytes(data)
        return what
    if fault == 'truncate':
        n = int(rng.integers(0, len(raw)))
        path.write_bytes(raw[:n])
        return f'truncated to {n} of {len(raw)} bytes'
    if fault == 'missing':
        path.unlink()
        return 'deleted'
    if fault == 'member_renamed':
        return _member_renamed(path, raw, rng)
    if path.name.endswith('.npz'):
        arrays = read_npz(path)
        if fault == 'absurd_shape':
            return _absurd_shape(path, arrays, rng)
        if fault == 'wrong_dtype':
            what = _wrong_dtype(arrays, rng)
        elif fault == 'non_finite':
            what = _non_finite(arrays, rng)
        elif fault == 'nan_weight':
            what = _nan_weight(arrays, rng)
        else:
            version = FORMAT_VERSION + int(rng.integers(1, 100))
            arrays['format_version'] = np.array(version)
            what = f'format_version set to {version}'
        _write_npz(path, arrays)
        return what
    if fault == 'json_invalid':
        data, what = _json_invalid(raw, rng)
        path.write_bytes(data)
        return what
    obj = json.loads(raw)
    if fault == 'newer_version':
        version = FORMAT_VERSION + int(rng.integers(1, 100))
        obj['format_version'] = version
        what = f'format_version set to {version}'
    else:
        obj, what = _json_wrong_type(obj, rng)
    canonical = path.name == MANIFEST_FILE
    text = json.dumps(obj, sort_keys=True, separators=(',', ':')) if canonical else \
        json.dumps(obj, indent=2, sort_keys=True)
    path.write_text(text + '\n')
    return what


# ------------------------------------------------------------------------ the runs
def _same_form(a: object, b: object) -> bool:
    """Same JSON structure: keys, lengths, types and strings; numbers may differ."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same_form(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(map(_same_form, a, b))
    if isinstance(a, (int, float)) and not isinstance(a, bool):
        return True
    return a == b


def same_json_form(original: bytes, damaged: bytes) -> bool:
    """Whether a damaged JSON file is still valid JSON of the same form as the original.

    Same keys, list lengths, types and strings, only numbers (may) differ: a bit flip in
    a digit (``0.2551`` to ``0.2571``, an age 3 to 2) gives such a file, whose values are
    as plausible as those saved. Nothing in the file alone tells it from the original;
    only its manifest can (:func:`~eye_arm_nodes.cores.memory.verify_generation`).

    Examples
    --------
    >>> same_json_form(b'{"age": 3, "kind": "rbf"}', b'{"age": 2, "kind": "rbf"}')
    True
    >>> same_json_form(b'{"age": 3, "kind": "rbf"}', b'{"age": 3, "kind": "rbg"}')
    False
    """
    try:
        parsed = [parse_json(Path('file'), raw) for raw in (original, damaged)]
    except ValueError:
        return False
    return _same_form(*parsed)


@dataclass
class Outcome:
    """What loading the store gave after one corruption.

    Attributes
    ----------
    file, fault, what : str
        The damaged file's name, the fault and what exactly was done.
    verdict : str
        ``refused`` (the damaged generation skipped, the previous one loaded),
        ``identical`` (it loaded, every value as saved: the damage touched nothing read),
        ``changed`` (it loaded with other values: a silent load of bad values) or
        ``escaped`` (an exception other than ``ValueError``/``OSError`` left the loaders).
    message : str
        The refusal (or the escaped exception); '' otherwise.
    previous_loaded : bool
        Whether the generation loaded was the previous one, exactly as saved.
    undetectable : bool
        Loaded (not refused) after a bit flip that left valid JSON of the same form as
        saved, only numbers changed (:func:`same_json_form`): no check of the file alone
        can tell it from the original, its manifest can.
    """

    file: str
    fault: str
    what: str
    verdict: str
    message: str
    previous_loaded: bool
    undetectable: bool = False

    def names_file_and_fault(self, verified: bool) -> bool:
        """Whether the refusal names the file (path within the generation) and the fault."""
        if self.verdict != 'refused':
            return False
        if verified:
            phrases = MANIFEST_FILE_PHRASES if self.file == MANIFEST_FILE else \
                MANIFEST_PHRASES
        else:
            phrases = ('is not a readable', 'does not exist', 'holds', 'no model file',
                       'must', 'has ', 'lacks', 'not valid JSON', 'is inconsistent',
                       'missing', 'invalid', 'accepted', 'is not one of', 'do not match')
        return self.file in self.message and any(p in self.message for p in phrases)


class MemoLoader:
    """:func:`load_all`, remembered by the SHA-256 of every file of the generation.

    The loaders are functions of the files' bytes alone, so a generation whose bytes are
    those of one loaded before loads to the same values: the previous, untouched
    generation is loaded for real once and then recognised by its bytes (read and hashed
    every time), which makes a run several times faster. What a load raised is
    remembered too.
    """

    def __init__(self) -> None:
        self.seen: dict[str, tuple[bool, object]] = {}
        self.real_loads = 0

    def __call__(self, gen: Path) -> str:
        """The digest of :func:`load_all` of ``gen`` (raising what it raised)."""
        digest = hashlib.sha256()
        for item in sorted(Path(gen).iterdir()):
            if item.is_file():
                digest.update(item.name.encode() + b'\0' + item.read_bytes() + b'\0')
        key = digest.hexdigest()
        if key not in self.seen:
            self.real_loads += 1
            try:
                self.seen[key] = (True, load_all(gen))
            except Exception as exc:  # noqa: BLE001 - raised again, as it was
                self.seen[key] = (False, exc)
        ok, value = self.seen[key]
        if not ok:
            raise value
        return value


def run(root: Path, n_per_file: int, seed: int = 0, verified: bool = True,
        files: tuple[str, ...] | None = None, memo: bool = False) -> list[Outcome]:
    """Corrupt each file of the newest generation ``n_per_file`` times and load the store.

    Parameters
    ----------
    root : pathlib.Path
        A new directory for the store (:func:`build_store`).
    n_per_file : int
        Corruptions of each file, the faults that apply to it taken in turn.
    seed : int
        Seed of the store's contents and of the corruptions.
    verified : bool
        Keep the manifests (True) or remove them from every generation first (False:
        the loaders' own checks alone).
    files : tuple of str, optional
        Names of the files to corrupt (default every file of the generation).
    memo : bool
        Load through a :class:`MemoLoader` (same outcomes, faster) instead of loading
        every generation tried for real.

    Returns
    -------
    list of Outcome
    """
    store = build_store(Path(root), seed=seed)
    gens = store.generations()
    newest, previous = gens[-1], gens[-2]
    if not verified:
        for gen in gens:
            (gen / MANIFEST_FILE).unlink()
    expected_previous = load_all(previous)
    expected_newest = load_all(newest)
    names = files or tuple(sorted(p.name for p in newest.iterdir()))
    load = MemoLoader() if memo else load_all
    rng = np.random.default_rng(seed + 1)
    outcomes = []
    for name in names:
        path = newest / name
        original = path.read_bytes()
        faults = faults_for(name)
        for i in range(n_per_file):
            fault = faults[i % len(faults)]
            what = corrupt_file(path, fault, rng)
            same_form = fault == 'bit_flip' and name.endswith('.json') and \
                same_json_form(original, path.read_bytes())
            try:
                loaded, digest, messages = store.load_newest(load)
            except Exception as exc:  # noqa: BLE001 - the harness records what escapes
                outcomes.append(Outcome(name, fault, what, 'escaped',
                                        f'{type(exc).__name__}: {exc}', False))
            else:
                mine = [m for m in messages if m.startswith(f'generation {newest.name} ')]
                if loaded == newest:
                    verdict = 'identical' if digest == expected_newest else 'changed'
                else:
                    verdict = 'refused' if mine else 'changed'
                outcomes.append(Outcome(
                    name, fault, what, verdict, ' | '.join(mine),
                    loaded == previous and digest == expected_previous,
                    same_form and verdict != 'refused'))
            path.write_bytes(original)
    return outcomes


def summary(outcomes: list[Outcome], verified: bool = True) -> dict[tuple[str, str], Counter]:
    """Counts per (file, fault): the verdicts, and ``named`` / ``previous`` for refusals.

    ``named``: refusals whose message names the file and the fault; ``previous``: loads
    that fell back to the previous generation, exactly as saved; ``undetectable``:
    damaged files of the same form as saved (:attr:`Outcome.undetectable`).
    """
    table: dict[tuple[str, str], Counter] = {}
    for outcome in outcomes:
        counts = table.setdefault((outcome.file, outcome.fault), Counter())
        counts['total'] += 1
        counts[outcome.verdict] += 1
        counts['named'] += outcome.names_file_and_fault(verified)
        counts['previous'] += outcome.previous_loaded
        counts['undetectable'] += outcome.undetectable
    return table


#: The counts :func:`format_summary` prints after the total.
COLUMNS = (*VERDICTS, 'named', 'previous', 'undetectable')


def format_summary(table: dict[tuple[str, str], Counter]) -> str:
    """The counts of :func:`summary` as a text table, one line per (file, fault)."""
    lines = [f'{"file":24} {"fault":16} {"total":>6} ' +
             ' '.join(f'{v:>12}' for v in COLUMNS)]
    for (name, fault), counts in sorted(table.items()):
        lines.append(f'{name:24} {fault:16} {counts["total"]:6d} ' +
                     ' '.join(f'{counts[v]:12d}' for v in COLUMNS))
    return '\n'.join(lines)


__all__ = ['BRAIN_FILE', 'EXAMPLES_FILE', 'FAULTS', 'MemoLoader', 'Outcome', 'build_store',
           'corrupt_file', 'faults_for', 'format_summary', 'load_all', 'run',
           'same_json_form', 'summary']
