"""Tests of experiment 10: 2D transfer of self-taught examples to the person's arm.

The appearance normalisation (silhouette, fixed parts, length scale, thinning and
fixed-width redraw), the weighted RBF network, the choice by CV on the person's training
examples only, and the experiment's JSON and verdicts (quick mode).
"""
from __future__ import annotations

import doctest
import json

import numpy as np
import pytest

from eye_arm_nodes.experiments import cli
from eye_arm_nodes.experiments import self_taught_2d as st
from eye_arm_nodes.experiments.data import ExperimentConfig, render_2d
from eye_arm_nodes.experiments.geometry import scale_about
from fuzzy_core.eye_arm import make_model

try:
    from rtx_sim import World
    World('scene_2d').render('human_overhead')
    HAVE_GL = True
except Exception:  # noqa: BLE001 - any GL failure means: skip rendering tests
    HAVE_GL = False

needs_gl = pytest.mark.skipif(not HAVE_GL, reason='no offscreen OpenGL (set MUJOCO_GL=egl)')


def _bar_session(lengths, width: int, origin=(128.0, 150.0), angles=None) -> np.ndarray:
    """Images of dark bars from ``origin``, one per angle, on a light table."""
    import cv2

    angles = np.linspace(-150, -30, 9) if angles is None else angles
    out = []
    for i, a in enumerate(angles):
        img = np.full((192, 256), 220, np.uint8)
        L = lengths[i % len(lengths)]
        end = (origin[0] + L * np.cos(np.radians(a)), origin[1] + L * np.sin(np.radians(a)))
        cv2.line(img, (int(round(origin[0])), int(round(origin[1]))),
                 (int(round(end[0])), int(round(end[1]))), 40, width)
        out.append(img)
    return np.stack(out)


def test_doctests():
    result = doctest.testmod(st)
    assert result.failed == 0 and result.attempted > 0


def test_thinning_leaves_a_one_pixel_line_as_long_as_the_bar():
    bar = np.zeros((20, 40), bool)
    bar[6:13, 5:35] = True                       # 7 rows thick, 30 columns long
    skeleton = st.thin(bar)
    assert skeleton.sum(axis=0).max() == 1       # one pixel across the bar
    cols = np.flatnonzero(skeleton.any(axis=0))
    assert cols.min() <= 9 and cols.max() >= 30  # thinning shortens a bar by about its half-width
    assert not (skeleton & ~bar).any()
    # a stack is thinned image by image
    other = np.zeros_like(bar)
    other[2:18, 20:26] = True
    stack = st.thin(np.stack([bar, other]))
    np.testing.assert_array_equal(stack[0], skeleton)
    np.testing.assert_array_equal(stack[1], st.thin(other))


def test_thick_and_thin_bars_normalise_to_nearly_the_same_eye():
    thin_bars = _bar_session([100], 6)
    thick_bars = _bar_session([100], 18)
    origin = np.array([128.0, 150.0])
    raw = [np.stack([(1 - im.reshape(12, 16, 16, 16).mean(axis=(1, 3)) / 255).ravel()
                     for im in s]) for s in (thin_bars, thick_bars)]
    norm = [st.normalised_eyes(s, origin, (0.0, st.session_scale(s, origin))) for s in
            (thin_bars, thick_bars)]
    before = np.abs(raw[0] - raw[1]).sum(axis=1).mean()
    after = np.abs(norm[0] - norm[1]).sum(axis=1).mean()
    assert after < 0.5 * before


def test_length_scale_of_a_longer_arm_is_in_the_ratio_of_the_lengths():
    origin = np.array([128.0, 150.0])
    short = _bar_session([70, 90, 100], 10, origin=tuple(origin))
    long_ = _bar_session([84, 108, 120], 10, origin=tuple(origin))     # 1.2 times longer
    k = st.session_scale(long_, origin) / st.session_scale(short, origin)
    assert k == pytest.approx(1.2, rel=0.04)
    # the normalised eyes of the two sessions agree better than their raw silhouettes
    e_short = st.normalised_eyes(short, origin, (0.0, st.session_scale(short, origin)))
    e_long = st.normalised_eyes(long_, origin, (0.0, st.session_scale(long_, origin)))
    e_long_unscaled = st.normalised_eyes(long_, origin, (0.0, st.session_scale(short, origin)))
    assert np.abs(e_short - e_long).sum() < np.abs(e_short - e_long_unscaled).sum()


def test_radial_map_with_one_constant_is_a_scaling_and_with_two_is_piecewise():
    r = np.array([0.0, 30.0, 60.0])
    np.testing.assert_allclose(st.radial_map(r, (0.0, 60.0)), r * st.REACH_PX / 60.0)
    two = st.radial_map(np.array([0.0, 40.0, 80.0]), (40.0, 80.0))
    np.testing.assert_allclose(two, [0.0, st.INNER_PX, st.REACH_PX])
    rn = np.linspace(0, 150, 31)
    np.testing.assert_allclose(st.radial_map(st._inverse_radial(rn, (40.0, 80.0)),
                                             (40.0, 80.0)), rn)


def test_fixed_parts_are_those_present_in_almost_every_image():
    sil = np.zeros((10, 4, 4), bool)
    sil[:, 0, 0] = True                          # always
    sil[:8, 1, 1] = True                         # 8 of 10
    fixed = st.fixed_parts(sil, 0.9)
    assert fixed[0, 0] and not fixed[1, 1] and fixed.sum() == 1


@needs_gl
def test_a_thick_dark_arm_and_a_thin_light_one_normalise_closer_than_their_eyes():
    """The same postures on two arms of rtx_sim's appearance table that differ in girth and
    colour: after the normalisation their eyes are nearer than before."""
    from eye_arm_nodes.experiments.appearance import extra_appearances
    from rtx_sim import SceneOptions
    from rtx_sim import world as rtx_world

    skin = dict(rtx_world._APPEARANCE['skin'])
    looks = {'thick_dark': {**skin, 'girth': 1.5, 'skin': (0.25, 0.2, 0.18)},
             'thin_light': {**skin, 'girth': 0.7}}
    Q = np.array([[0.3, 1.2, 0.0], [0.8, 0.6, 0.0], [1.2, 1.5, 0.0], [0.5, 0.3, 0.0],
                  [1.0, 1.0, 0.0], [1.4, 0.5, 0.0]])
    origin = st._shoulder_pixel('human')
    with extra_appearances(looks) as names:
        sessions = [render_2d(Q, 'human', SceneOptions(appearance=n)) for n in names]
    before = np.abs(sessions[0][1] - sessions[1][1]).sum(axis=1).mean()
    norm = [st.Normaliser(images, origin)(images) for images, _ in sessions]
    after = np.abs(norm[0] - norm[1]).sum(axis=1).mean()
    assert after < 0.6 * before


@needs_gl
def test_an_enlarged_session_has_its_length_scale_enlarged():
    from rtx_sim import commands, poses
    P = poses.teaching_poses('2d', 24, seed=7)
    images, _ = render_2d(commands.to_joint('rtx', P), 'apprentice')
    origin = st._shoulder_pixel('apprentice')
    bigger = scale_about(images, origin, 1 / 1.15)          # content 1.15 times larger
    k = st.session_scale(bigger, origin) / st.session_scale(images, origin)
    assert k == pytest.approx(1.15, rel=0.03)


def test_weighted_rbf_with_unit_weights_is_the_rbf_model_and_weights_pull():
    rng = np.random.default_rng(0)
    X, Y = rng.random((30, 5)), rng.random((30, 2))
    Xt = rng.random((7, 5))
    ref = make_model('rbf', width=1.0, ridge=st.RIDGE)
    ref.fit(X, Y)
    ours = st.WeightedRBF(1.0).fit(X, Y)
    np.testing.assert_allclose(np.clip(ours.predict(Xt), 0, 1), ref.predict(Xt), atol=1e-9)
    # a heavier example is fitted more closely (ridge large enough to leave residuals)
    w = np.ones(30)
    errs = []
    for weight in (1.0, 100.0):
        w[0] = weight
        model = st.WeightedRBF(1.0, ridge=1.0).fit(X, Y, w)
        errs.append(np.abs(model.predict(X[:1]) - Y[:1]).sum())
    assert errs[1] < errs[0]


def _toy_sources(seed: int = 0):
    """Two sources of one linear map of 6 inputs, the second shifted (another 'arm')."""
    rng = np.random.default_rng(seed)
    A = rng.random((6, 2))
    Xs = rng.random((60, 6))
    Ys = np.clip(Xs @ A / 3, 0, 1)
    Xp = rng.random((12, 6))
    Yp = np.clip(Xp @ A / 3 + 0.05, 0, 1)
    return Xs, Ys, Xp, Yp


def test_cv_choice_equals_folds_scored_by_hand_on_the_person_examples_only():
    Xs, Ys, Xp, Yp = _toy_sources()
    choice = st.choose_by_cv(Xs, Ys, Xp, Yp, methods=('mixed_4',), self_width=[1.0, 1.0])
    k = min(st.CV_FOLDS, len(Xp))
    assert choice['folds'] == k
    err = np.zeros_like(Yp)
    for f in range(k):
        te = np.arange(f, len(Xp), k)
        tr = np.setdiff1d(np.arange(len(Xp)), te)
        w = np.r_[np.ones(len(Xs)), np.full(len(tr), 4.0)]
        model = st.WeightedRBF(2.0).fit(np.vstack([Xs, Xp[tr]]), np.vstack([Ys, Yp[tr]]), w)
        err[te] = model.predict(Xp[te]) - Yp[te]
    by_hand = np.sqrt(np.mean(err ** 2, axis=0)) * 180.0
    np.testing.assert_allclose(choice['cv_deg']['mixed_4@2'], by_hand, atol=1e-3)


def test_cv_choice_is_a_function_of_the_training_examples_it_is_given():
    """The same training examples give the same choice; one person's training label changed
    changes its CV table (the person's examples are what it scores)."""
    Xs, Ys, Xp, Yp = _toy_sources()
    a = st.choose_by_cv(Xs, Ys, Xp, Yp, self_width=[1.0, 1.0])
    b = st.choose_by_cv(Xs, Ys, Xp, Yp, self_width=[1.0, 1.0])
    assert a == b
    Yp2 = Yp.copy()
    Yp2[0] += 0.3
    c = st.choose_by_cv(Xs, Ys, Xp, Yp2, self_width=[1.0, 1.0])
    assert c['cv_deg'] != a['cv_deg']


@needs_gl
def test_experiment_choices_are_blind_to_the_held_out_poses(tmp_path, monkeypatch):
    """Two quick runs that differ only in the held-out poses: every CV choice is the same,
    the held-out errors are not."""
    from eye_arm_nodes.experiments import pose_plans

    cfg = ExperimentConfig(quick=True)
    first = st.run(cfg, tmp_path)
    monkeypatch.setattr(st, 'held_out_poses',
                        lambda n, seed: pose_plans.held_out_poses(n, seed + 77))
    second = st.run(cfg, tmp_path)
    for b, rows in first.figures['choices'].items():
        for r1, r2 in zip(rows, second.figures['choices'][b], strict=True):
            assert r1 == r2
    assert first.figures['curves']['with_self']['0']['per_seed'] != \
        second.figures['curves']['with_self']['0']['per_seed']


@needs_gl
def test_experiment_json_has_the_curve_and_each_verdict_follows_its_figure(tmp_path):
    assert cli.main(['--quick', '--only', 'self_taught_2d', '--out', str(tmp_path)]) == 0
    exp = json.loads((tmp_path / 'figures.json').read_text())['experiments']['self_taught_2d']
    fig = exp['figures']
    assert (tmp_path / 'self_taught_2d.png').stat().st_size > 1000
    assert fig['budgets'][0] == 0 and len(fig['seeds']) == 3
    for b in fig['budgets']:
        cell = fig['curves']['with_self'][str(b)]
        assert len(cell['per_seed']) == 3 and len(cell['mean']) == 2
        np.testing.assert_allclose(cell['mean'], np.mean(cell['per_seed'], axis=0), atol=1e-3)
        if b >= 10:
            assert len(fig['curves']['person_only'][str(b)]['per_seed']) == 3
    assert '0' not in fig['curves']['person_only']
    assert all(m == ['self', 'self'] for m in fig['curves']['with_self']['0']['method'])
    for b in fig['budgets'][1:]:
        for m in fig['curves']['with_self'][str(b)]['method']:
            assert set(m) <= set(st.METHODS)

    def expected(values, limits):
        hits = sum(v <= g for v, g in zip(values, limits, strict=True))
        return 'yes' if hits == len(limits) else ('partly' if hits else 'no')
    verdicts = [c['agree'] for c in exp['claims']]
    assert verdicts[0] == expected(fig['curves']['with_self']['0']['mean'],
                                   st.GOALS['self_only_deg'])
    assert fig['goal_met']['self_only'] == (verdicts[0] == 'yes')
    met = 'goal met' if fig['goal_met']['self_only'] else 'goal not met'
    assert met in exp['claims'][0]['measured']
