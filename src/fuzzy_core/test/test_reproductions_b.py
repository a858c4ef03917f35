"""Tests of the part-B reproduction modules: contract, outputs and the thesis claims."""

import json

import numpy as np
import pytest

from fuzzy_core.compositions import maxmin, st
from fuzzy_core.reproduce import (
    VERDICTS,
    agreement,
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
    assert set(result) == {'title', 'claim', 'figures', 'agrees', 'verdicts', 'notes',
                           'images'}
    json.dumps(result)                                 # JSON-able
    assert isinstance(result['agrees'], bool) or result['agrees'] is None
    assert result['agrees'] is agreement(result['verdicts'])
    for row in result['verdicts']:
        assert row['verdict'] in VERDICTS
    assert result['images']
    for name in result['images']:
        data = (out / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n'


def test_appendix_f_figures(tmp_path_factory):
    result, _ = _run(r_appendix_f_gd, tmp_path_factory)
    f = result['figures']
    # example 1: one step from every start is within the thesis' 1e-4
    assert max(f['example_1']['max_abs_error_after_one_step'].values()) < 1e-4
    # with lr = 1 on the full SSE (X = I: dSSE/dw = 2 (w - y)) one step lands on 2Y - W0,
    # clipped to [0, 1]
    Y1 = r_appendix_f_gd.Y1
    over = np.abs(np.clip(2 * Y1 - 0.5, 0, 1) - Y1).max()
    assert f['example_1']['same_with_rho_1_on_the_full_SSE']['W0=0.5'] == pytest.approx(over,
                                                                                     abs=1e-4)
    ex2 = f['example_2']
    for key in ('M', 'MM', 'SAE', 'SSE'):
        assert key in ex2['alpha']['indices']
        assert key in ex2['gd_s1e-06_200']['indices_maxmin']
    # the alpha solution of an unsolvable system never exceeds the targets (greatest
    # subsolution): recompute it independently
    X, Y = r_appendix_f_gd.X2, r_appendix_f_gd.Y2
    W = np.array(ex2['alpha']['W'])
    P = np.max(np.minimum(X[:, :, None], W[None]), axis=1)
    assert np.all(P <= Y + 1e-9)
    # example 3: every reported SSE is recomputed from the reported W and s
    ex3 = f['example_3']
    for label in ('select_non_corresponding', 'select_corresponding',
                  'gradient_non_corresponding'):
        rec = ex3[label]
        s_T, s_S = np.exp(rec['ln_s_T']), np.exp(rec['ln_s_S'])
        W = np.array(rec['W'])
        assert np.sum((st(X, W, s_T, s_S) - Y) ** 2) == pytest.approx(rec['SSE'], abs=2e-3)
        assert rec['stopped'] in ('converged', 'epochs', 'stalled', 'tol')
    maxmin_sse = np.sum((maxmin(X, np.array(ex2['gd_s1e-06_200']['W'])) - Y) ** 2)
    best = min(ex3[k]['SSE'] for k in ('select_non_corresponding', 'select_corresponding',
                                       'gradient_non_corresponding'))
    assert best < maxmin_sse - 0.1
    better = [r for r in result['verdicts'] if 'better approximation' in r['claim']]
    assert [r['verdict'] for r in better] == ['yes']
    # example 4: the printed Y is the truncated S-T output (independent truncation)
    P4 = st(r_appendix_f_gd.X4, r_appendix_f_gd.W4, 10.0, 10.0)
    assert np.array_equal(np.floor(P4 * 100 + 1e-9) / 100 == r_appendix_f_gd.Y4,
                          np.ones_like(P4, dtype=bool))
    assert f['example_4']['printed_Y_vs_st_s10']['equal_after_truncation'] == 30
    for s0 in ('0.5', '1000'):
        rec = f['example_4']['select_runs'][f'generated_s10_from_s={s0}']
        assert rec['s'] == pytest.approx(10.0, rel=0.01)
        assert rec['max_abs_W_error'] <= 0.01
        assert rec['stopped'] == 'converged'
    fixed = f['example_4']['fixed_s_final_sse_300_steps']
    assert min(fixed, key=fixed.get) == '10'
    assert result['agrees'] is True


def test_truncate():
    assert r_appendix_f_gd.truncate(np.array([0.5809, 0.599, 0.58, 0.0])).tolist() == \
        [0.58, 0.59, 0.58, 0.0]


def test_rules_in_weights_clusters(tmp_path_factory):
    result, _ = _run(r_rules_in_weights, tmp_path_factory)
    f = result['figures']
    assert np.array(f['W']).shape == (11, 11)
    assert f['cluster_of_each_input_set'] == {'VS': 'VS', 'S': 'S', 'M': 'M', 'L': 'L',
                                              'VL': 'VL'}
    # the clusters follow the Appendix E data, so Table 3.2 as printed (S->VS, VS->S) is
    # not met for its rules 1-2, and the reproduction says so
    assert [r['verdict'] for r in result['verdicts']] == ['yes', 'yes', 'no']
    assert result['agrees'] is False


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
