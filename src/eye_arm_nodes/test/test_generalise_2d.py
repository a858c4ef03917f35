"""Tests of experiment 11, models that generalise from few examples (quick run: verdicts not
meaningful)."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest

from eye_arm_nodes.experiments import cli
from eye_arm_nodes.experiments import generalise_2d as g
from eye_arm_nodes.experiments.report import VERDICTS
from fuzzy_core.eye_arm import cross_validate, make_model

try:
    from rtx_sim import World
    World('scene_2d').render('human_overhead')
    HAVE_GL = True
except Exception:  # noqa: BLE001 - any GL failure means: skip rendering tests
    HAVE_GL = False


def test_folds_and_selection_are_those_of_the_library():
    rng = np.random.default_rng(0)
    X, Y = rng.uniform(0, 1, (23, 6)), rng.uniform(0.2, 0.8, (23, 2))
    configs = {w: g._fixed_rbf({'width': w}) for w in (0.5, 2.0)}
    choice, cv, oof = g._select(configs, X, Y)
    lib = {w: cross_validate('rbf', X, Y, k=5, width=w) * 180 for w in (0.5, 2.0)}
    for j in range(2):
        best = min(lib, key=lambda w, j=j: lib[w][j])
        assert choice[j] == best
        assert cv[j] == pytest.approx(lib[best][j], abs=1e-3)
    np.testing.assert_allclose(g._rmse_deg(oof, Y), cv, atol=1e-3)


def test_gauss_kernel_ridge_is_the_library_rbf():
    rng = np.random.default_rng(1)
    X, Y, Xq = rng.uniform(0, 1, (15, 8)), rng.uniform(0.2, 0.8, (15, 2)), rng.uniform(0, 1,
                                                                                          (4, 8))
    model = make_model('rbf', width=1.5, ridge=1e-2)
    model.fit(X, Y)
    np.testing.assert_allclose(np.clip(g.kernel_ridge('gauss', X, Y, Xq, 1.5, 1e-2), 0, 1),
                               model.predict(Xq), atol=1e-10)


def test_forward_inverse_reads_back_a_smooth_map():
    rng = np.random.default_rng(2)
    Y = rng.uniform(0.1, 0.9, (80, 2))
    X = 0.5 + 0.25 * np.hstack([np.sin(3 * Y), np.cos(2 * Y), np.sin(Y[:, :1] + Y[:, 1:])])
    Yq = rng.uniform(0.15, 0.85, (10, 2))
    Xq = 0.5 + 0.25 * np.hstack([np.sin(3 * Yq), np.cos(2 * Yq),
                                 np.sin(Yq[:, :1] + Yq[:, 1:])])
    model = g.ForwardInverse(0.15, 1e-8).fit(X, Y)
    assert np.abs(model.predict(Xq) - Yq).max() < 0.01


def test_hidden_net_fits_xor_and_decay_shrinks_it():
    X = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    Y = np.array([[1.0], [1.0], [0.0], [0.0]])
    assert np.abs(g.hidden_net(X, Y, X, 0.0, 0, 500) - Y).max() < 0.1
    flat = g.hidden_net(X, Y, X, 10.0, 0, 500)      # strong decay: about the mean
    assert np.abs(flat - 0.5).max() < 0.05


def test_blend_weights_and_ensemble_choice():
    w = g.blend_weights(0.25, 3)
    assert len(w) == 15 and all(abs(sum(c) - 1) < 1e-12 for c in w)
    Y = np.linspace(0.1, 0.9, 10)[:, None] * np.ones((1, 2))
    good = {'oof': Y.copy(), 'pred': np.full((3, 2), 0.3)}
    bad = {'oof': np.clip(Y + 0.2, 0, 1), 'pred': np.full((3, 2), 0.9)}
    out = g.ensemble_cv({'good': good, 'bad': bad}, Y)
    assert out['choice'] == [{'good': 1.0, 'bad': 0.0}] * 2
    np.testing.assert_allclose(out['pred'], 0.3)
    assert out['cv'] == [0.0, 0.0]


def test_edge_features_are_in_the_unit_range():
    rng = np.random.default_rng(3)
    F = g.edge_features(rng.uniform(0, 1, (3, 192)), 1.0)
    assert F.shape == (3, 5 * 192) and F.min() >= 0 and F.max() <= 1


def _numbers(obj, out):
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.extend(float(x) for x in re.findall(r'\d+(?:\.\d+)?', str(k)))
            _numbers(v, out)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _numbers(v, out)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.append(float(obj))


@pytest.mark.skipif(not HAVE_GL, reason='no offscreen OpenGL (set MUJOCO_GL=egl)')
def test_quick_run_report_and_json(tmp_path):
    assert 'generalise_2d' in cli.EXPERIMENTS
    assert cli.main(['--quick', '--only', 'generalise_2d', '--out', str(tmp_path)]) == 0
    data = json.loads((tmp_path / 'figures.json').read_text())
    exp = data['experiments']['generalise_2d']
    fig = exp['figures']
    assert fig['budgets'] == list(g.QUICK_BUDGETS)
    for plan in g.PLANS:
        for model in g.MODELS + g.DIAGNOSTICS:
            curve = fig['curves'][plan][model]
            per = np.array(curve['rmse_per_seed'], dtype=float)      # budget, seed, joint
            np.testing.assert_allclose(per.mean(axis=1), curve['rmse_mean'], atol=1e-4)
            worst = np.array(curve['max_per_seed'], dtype=float).max(axis=1)
            np.testing.assert_allclose(worst, curve['max_all'], atol=1e-3)
            assert np.all(worst + 1e-6 >= per.max(axis=1))          # max >= RMSE
        follow = fig['curves'][plan]['follow_cv']
        for k, picks in enumerate(follow['choices']):
            assert all(p in g.LIBRARY_RBF for p in picks)
            for s, p in enumerate(picks):         # the pick's own figures, unchanged
                assert follow['rmse_per_seed'][k][s] == fig['curves'][plan][p][
                    'rmse_per_seed'][k][s]
    leaves: list[float] = []
    _numbers(fig, leaves)
    assert exp['claims'] and all(c['agree'] in VERDICTS for c in exp['claims'])
    for c in exp['claims']:
        for part in ('measured', 'why'):
            for token in re.findall(r'\d+(?:\.\d+)?', c[part]):
                tol = 0.5 * 10 ** -(len(token.split('.')[1]) if '.' in token else 0) + 1e-9
                assert any(abs(abs(v) - float(token)) <= tol for v in leaves), (token, c[part])
