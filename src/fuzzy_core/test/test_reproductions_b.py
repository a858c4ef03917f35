"""Tests of the part-B reproduction modules: contract, outputs and the thesis claims."""

import json

import numpy as np
import pytest

from fuzzy_core.reproduce import (
    r_appendix_f_gd,
    r_hebbian,
    r_rules_in_weights,
    r_shared_weights,
    r_xor,
)

MODULES = [r_appendix_f_gd, r_rules_in_weights, r_shared_weights, r_xor, r_hebbian]
_CACHE = {}


def _run(module, tmp_path_factory):
    if module.__name__ not in _CACHE:
        out = tmp_path_factory.mktemp(module.__name__.rsplit('.', 1)[-1])
        _CACHE[module.__name__] = (module.run(out), out)
    return _CACHE[module.__name__]


@pytest.mark.parametrize('module', MODULES, ids=lambda m: m.__name__.rsplit('.', 1)[-1])
def test_contract(module, tmp_path_factory):
    assert module.__doc__ and 'claim' in module.__doc__.lower()
    result, out = _run(module, tmp_path_factory)
    assert set(result) == {'title', 'claim', 'figures', 'agrees', 'notes', 'images'}
    json.dumps(result)                                 # JSON-able
    assert isinstance(result['agrees'], bool) or result['agrees'] is None
    assert result['images']
    for name in result['images']:
        data = (out / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n'


def test_appendix_f_figures(tmp_path_factory):
    result, _ = _run(r_appendix_f_gd, tmp_path_factory)
    f = result['figures']
    for key in ('M', 'MM', 'SAE', 'SSE'):
        assert key in f['ex2_alpha']['indices']
        assert key in f['ex2_gd_s1e-6_200']['indices_maxmin']
    # the alpha solution of an unsolvable system never exceeds the targets (greatest
    # subsolution): recompute it independently
    X, Y = r_appendix_f_gd.X2, r_appendix_f_gd.Y2
    W = np.array(f['ex2_alpha']['W'])
    P = np.max(np.minimum(X[:, :, None], W[None]), axis=1)
    assert np.all(P <= Y + 1e-9)
    assert f['checks']['gd_beats_alpha_ex2']
    for rec in f['ex4_recovery'].values():
        assert 5.0 < rec['s'] < 20.0
        assert rec['max_abs_W_error'] < 0.05


def test_rules_in_weights_clusters(tmp_path_factory):
    result, _ = _run(r_rules_in_weights, tmp_path_factory)
    f = result['figures']
    assert np.array(f['W']).shape == (11, 11)
    assert f['cluster_of_each_input_set'] == {'VS': 'VS', 'S': 'S', 'M': 'M', 'L': 'L',
                                              'VL': 'VL'}
    assert result['agrees'] is True


def test_shared_weights_and_xor_agree(tmp_path_factory):
    shared, _ = _run(r_shared_weights, tmp_path_factory)
    assert shared['agrees'] is True
    xor, _ = _run(r_xor, tmp_path_factory)
    assert xor['figures']['outputs_00_01_10_11'] == pytest.approx([0, 1, 1, 0], abs=1e-6)
    assert xor['figures']['boolean_functions_exact_of_16'] == 16


def test_hebbian_figures(tmp_path_factory):
    result, _ = _run(r_hebbian, tmp_path_factory)
    f = result['figures']
    # a MAX-MIN Hebbian relation is X^T o Y: recompute one entry by hand
    X, Y = r_rules_in_weights.IN_E, r_rules_in_weights.OUT_E
    R = np.max(np.minimum(X[:, :, None], Y[:, None, :]), axis=0)
    assert np.all(R >= 0)
    assert f['sse_maxmin_hebbian'] == pytest.approx(
        float(np.sum((np.max(np.minimum(X[:, :, None], R[None]), axis=1) - Y) ** 2)),
        abs=1e-3)
