"""Tests of model persistence: round trips and every refused file."""

import json
import zipfile

import numpy as np
import pytest

from fuzzy_core.eye_arm import MODEL_KINDS, make_model
from fuzzy_core.persistence import FORMAT_VERSION, load_model, save_model


def _data(p=10, m=12, n=2, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 0.03, size=(p, m))
    for k in range(p):
        X[k, rng.choice(m, size=3, replace=False)] = rng.uniform(0.6, 1.0, size=3)
    Y = rng.uniform(size=(p, n))
    return X, Y


@pytest.mark.parametrize('kind', MODEL_KINDS)
def test_round_trip(tmp_path, kind):
    X, Y = _data()
    model = make_model(kind, epochs=25) if kind == 'classic' else make_model(kind)
    model.fit(X, Y)
    meta = {'age': 3, 'epochs': [1, 2], 'name': 'shoulder-elbow'}
    path = save_model(tmp_path / 'model.npz', model, meta)
    loaded, metadata = load_model(path)
    assert metadata == meta
    assert loaded.kind == kind
    np.testing.assert_allclose(loaded.predict(X), model.predict(X))
    np.testing.assert_allclose(loaded.weights, model.weights)
    # no temporary file is left behind
    assert [q.name for q in tmp_path.iterdir()] == ['model.npz']


def test_overwrite_and_unfitted(tmp_path):
    path = tmp_path / 'm.npz'
    save_model(path, make_model('mbms'), {'v': 1})
    X, Y = _data()
    model = make_model('maxmin_alpha')
    model.fit(X, Y)
    save_model(path, model, {'v': 2})
    loaded = load_model(path)
    assert loaded.metadata == {'v': 2}
    assert loaded.model.kind == 'maxmin_alpha'
    empty = load_model(save_model(tmp_path / 'e.npz', make_model('classic'))).model
    assert empty.n_inputs is None


def test_file_holds_no_pickled_objects(tmp_path):
    X, Y = _data()
    model = make_model('maxmin_mbms')
    model.fit(X, Y)
    path = save_model(tmp_path / 'm.npz', model, {})
    with np.load(path, allow_pickle=False) as npz:
        assert int(npz['format_version']) == FORMAT_VERSION
        assert str(npz['kind']) == 'maxmin_mbms'
        for key in npz.files:
            assert npz[key].dtype != object


def _rewrite(path, **changes):
    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    with open(path, 'wb') as fh:
        np.savez(fh, **arrays)


@pytest.fixture
def saved(tmp_path):
    X, Y = _data()
    model = make_model('maxmin_alpha')
    model.fit(X, Y)
    return save_model(tmp_path / 'm.npz', model, {'a': 1})


def test_refuses_corrupt_file(tmp_path):
    path = tmp_path / 'junk.npz'
    path.write_bytes(b'this is not a zip archive at all' * 10)
    with pytest.raises(ValueError, match='is not a readable model file'):
        load_model(path)


def test_refuses_truncated_file(saved):
    data = saved.read_bytes()
    saved.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match='is not a readable model file'):
        load_model(saved)


def test_refuses_wrong_version(saved):
    _rewrite(saved, format_version=np.array(FORMAT_VERSION + 1))
    with pytest.raises(ValueError, match=f'has model format version {FORMAT_VERSION + 1}; '
                                         f'this library reads version {FORMAT_VERSION}'):
        load_model(saved)


def test_refuses_missing_version(saved):
    _rewrite(saved, format_version=None)
    with pytest.raises(ValueError, match='is not a model file: it has no format_version'):
        load_model(saved)


def test_refuses_unknown_kind(saved):
    _rewrite(saved, kind=np.array('quantum'))
    with pytest.raises(ValueError, match=r"holds unknown model kind 'quantum'; known kinds: "
                                         r"\['classic'"):
        load_model(saved)


def test_refuses_inconsistent_state(saved):
    _rewrite(saved, **{'model/state_W_great': np.zeros((3, 3))})
    with pytest.raises(ValueError, match='holds an invalid maxmin_alpha model'):
        load_model(saved)


def test_refuses_bad_metadata_json(saved):
    _rewrite(saved, metadata=np.array('{not json'))
    with pytest.raises(ValueError, match='has metadata that is not valid JSON'):
        load_model(saved)


def test_refuses_object_arrays_in_file(saved):
    with np.load(saved, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays['evil'] = np.array([{'a': 1}], dtype=object)
    with open(saved, 'wb') as fh:
        np.savez(fh, **arrays)
    with pytest.raises(ValueError, match='is not a readable model file'):
        load_model(saved)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match='no model file at'):
        load_model(tmp_path / 'nope.npz')


def test_save_argument_errors(tmp_path):
    model = make_model('mbms')
    with pytest.raises(ValueError, match='metadata must be JSON-serialisable'):
        save_model(tmp_path / 'm.npz', model, {'x': object()})
    with pytest.raises(TypeError, match='metadata must be a dict, got list'):
        save_model(tmp_path / 'm.npz', model, [1])
    with pytest.raises(TypeError, match='model must be an EyeArmModel, got str'):
        save_model(tmp_path / 'm.npz', 'model', {})
    with pytest.raises(ValueError, match='does not exist'):
        save_model(tmp_path / 'missing' / 'm.npz', model, {})
    assert not any(tmp_path.iterdir())


def test_archive_members_are_plain_npy(saved):
    with zipfile.ZipFile(saved) as zf:
        names = zf.namelist()
    assert 'format_version.npy' in names and 'metadata.npy' in names
    with np.load(saved, allow_pickle=False) as npz:
        assert json.loads(str(npz['metadata'])) == {'a': 1}
