"""Tests of the chapter-6 experiments: machinery, report/JSON shape and robust claims.

The experiments run in quick mode (few poses and epochs): their verdicts are not the
thesis' but the machinery, the report and the laws below must hold at any size.
"""
from __future__ import annotations

import io
import json
from pathlib import Path
import re

import numpy as np
import pytest

from eye_arm_nodes.cores.tinman import split_poses
from eye_arm_nodes.experiments import cli
from eye_arm_nodes.experiments.data import (
    DataSet,
    ExperimentConfig,
    collect_2d,
    collect_3d,
    length_normalised,
    split_mask,
    two_views,
)
from eye_arm_nodes.experiments.geometry import (
    EARLIER_MASTER_VIEW,
    CameraView,
    arm_reach,
    scale_about,
    shoulder_pixel_2d,
)
from eye_arm_nodes.experiments.progress import Heartbeat, status
from eye_arm_nodes.experiments.report import NO_FIGURE, VERDICTS, Result
from eye_arm_nodes.experiments.scoring import cross_validate, errors_si, learning_curve
from eye_arm_nodes.experiments.three_d import SIDE, eye_sensitivity

try:
    from rtx_sim import World
    World('scene_2d').render('human_overhead')
    HAVE_GL = True
except Exception:  # noqa: BLE001 - any GL failure means: skip rendering tests
    HAVE_GL = False

needs_gl = pytest.mark.skipif(not HAVE_GL, reason='no offscreen OpenGL (set MUJOCO_GL=egl)')
OFFLINE = ['classic_vs_fuzzy', 'coat', 'resolution', 'appearance', 'structured_noise',
           'three_d']


# ---------------------------------------------------------------- small pieces
@pytest.mark.parametrize('p, t', [(97, 9), (10, 2), (24, 4), (5, 1), (7, 0)])
def test_split_mask_matches_tinman_split(p, t):
    poses = np.zeros((p, 2))
    expected = np.array([s == 'train' for _, s in split_poses(poses, t)])
    np.testing.assert_array_equal(split_mask(p, t), expected)
    assert (~split_mask(p, t)).sum() == t


def test_split_mask_rejects_bad_sizes():
    with pytest.raises(ValueError, match=r'n_test must be in \[0, 3\] for 4 poses, got 4'):
        split_mask(4, 4)


def test_errors_si_hand_worked():
    pred = np.array([[0.5, 0.5, 0.0], [0.5, 0.7, 0.1]])
    target = np.array([[0.5, 0.6, 0.0], [0.5, 0.6, 0.0]])
    # elbow: both 0.1 off -> 18 deg; z: errors 0, 0.1 -> sqrt(0.005) * 600 mm
    got = errors_si(pred, target, ('shoulder', 'elbow', 'z'))
    assert got[0] == 0.0
    assert got[1] == pytest.approx(18.0)
    assert got[2] == pytest.approx(np.sqrt(0.005) * 600.0, abs=1e-3)


def test_errors_si_rejects_shape_mismatch():
    with pytest.raises(ValueError, match=r'pred and target must both have shape \(p, 2\)'):
        errors_si(np.zeros((3, 2)), np.zeros((3, 3)), ('shoulder', 'elbow'))


def test_config_quick_and_validation():
    cfg = ExperimentConfig(quick=True)
    assert cfg.n_poses_2d < 97 and cfg.classic_epochs <= 300
    with pytest.raises(ValueError, match='error_std_deg must be a finite number >= 0, got -1'):
        ExperimentConfig(error_std_deg=-1)
    with pytest.raises(ValueError, match='copy_error_std_deg must be a finite number >= 0, '
                                         'got -0.5'):
        ExperimentConfig(copy_error_std_deg=-0.5)
    assert ExperimentConfig().copy_error_std_deg == 0.0   # the thesis' "copy" program
    with pytest.raises(ValueError, match=r'n_test_2d must be in \[1, 8\], got 9'):
        ExperimentConfig(n_poses_2d=10, n_test_2d=9)


def _toy_data(train: np.ndarray) -> DataSet:
    """Eight 3-pixel images whose darkest pixel encodes a 1-output target."""
    X = np.array([[0.9, 0.1, 0.1], [0.1, 0.9, 0.1], [0.1, 0.1, 0.9], [0.8, 0.2, 0.1],
                  [0.2, 0.8, 0.1], [0.1, 0.2, 0.8], [0.9, 0.2, 0.2], [0.2, 0.2, 0.9]])
    Y = np.array([[0.1], [0.5], [0.9], [0.2], [0.6], [0.8], [0.1], [0.9]])
    return DataSet(X, Y, Y, train, (1, 3), np.zeros((8, 1, 3), np.uint8), ('shoulder',))


def test_cross_validate_matches_folds_fitted_by_hand():
    from fuzzy_core.eye_arm import make_model
    data = _toy_data(np.ones(8, dtype=bool))
    pred = np.zeros_like(data.Y)
    for f in range(2):                       # fold f holds pairs f, f + 2, f + 4, ...
        held = np.arange(8) % 2 == f
        model = make_model('maxmin_alpha')
        model.fit(data.X[~held], data.Y[~held])
        pred[held] = model.predict(data.X[held])
    expected = 180.0 * np.sqrt(np.mean((pred - data.Y) ** 2))
    got = cross_validate('maxmin_alpha', data, ExperimentConfig(), k=2)
    assert got == [pytest.approx(expected, abs=1e-3)]


def test_cross_validate_never_uses_held_out_pairs():
    train = np.array([True, True, True, True, True, True, False, False])
    a = _toy_data(train)
    b = _toy_data(train)
    b.X[~train] = 1.0 - b.X[~train]          # change only the held-out pairs
    b.Y[~train] = 0.5
    cfg = ExperimentConfig()
    assert cross_validate('maxt_frank', a, cfg, k=3) == cross_validate('maxt_frank', b, cfg,
                                                                       k=3)
    with pytest.raises(ValueError, match=r'k must be in \[2, 6\] for 6 training pairs, got 7'):
        cross_validate('maxmin_alpha', a, cfg, k=7)


def _blob_data(p: int, n_test: int, seed: int) -> DataSet:
    """A dark blob moving along 12 pixels; the joints are its place and its square."""
    rng = np.random.default_rng(seed)
    t = rng.uniform(0.0, 1.0, p)
    X = np.exp(-((np.arange(12)[None, :] / 11.0 - t[:, None]) / 0.15) ** 2)
    Y = np.column_stack([t, t ** 2]) * 0.8 + 0.1
    H = np.clip(Y + rng.normal(0.0, 0.01, Y.shape), 0.0, 1.0)
    return DataSet(X, Y, H, split_mask(p, n_test), (1, 12), np.zeros((p, 1, 12), np.uint8))


def _naive_rbf_test_rmse(data: DataSet, width: float, ridge: float = 1e-3) -> np.ndarray:
    """Held-out RMSE (deg) of a Gaussian RBF network written out here."""
    A, Y = data.X[data.train], data.Y[data.train]
    D = np.sqrt(((A[:, None, :] - A[None, :, :]) ** 2).sum(-1))
    sigma = width * np.median(D[np.triu_indices(len(A), 1)])
    coef = np.linalg.solve(np.exp(-D ** 2 / (2 * sigma ** 2)) + ridge * np.eye(len(A)),
                           Y - Y.mean(0))
    B = data.X[~data.train]
    Kb = np.exp(-((B[:, None, :] - A[None, :, :]) ** 2).sum(-1) / (2 * sigma ** 2))
    pred = Kb @ coef + Y.mean(0)
    return 180.0 * np.sqrt(np.mean((pred - data.Y[~data.train]) ** 2, axis=0))


def test_learning_curve_chooses_each_joints_width_by_cv_and_scores_the_held_out_poses():
    cfg = ExperimentConfig()
    widths = (0.3, 1.0, 3.0)
    sets = [_blob_data(20, 4, 1), _blob_data(60, 8, 2)]
    rows = learning_curve(sets, cfg, widths)
    assert [(r['train_pairs'], r['test_pairs']) for r in rows] == [(16, 4), (52, 8)]
    for row, data in zip(rows, sets, strict=True):
        cv = {w: cross_validate('rbf', data, cfg, width=w) for w in widths}
        for j in range(2):
            best = min(widths, key=lambda w, j=j: cv[w][j])
            assert row['width'][j] == best
            assert row['cv5'][j] == cv[best][j]
            assert row['test'][j] == pytest.approx(_naive_rbf_test_rmse(data, best)[j],
                                                   abs=1e-3)
        te = ~data.train
        assert row['floor'] == errors_si(data.H[te], data.Y[te], data.joints)
    # the held-out pairs never enter a choice
    other = _blob_data(60, 8, 2)
    other.X[~other.train] = 1.0 - other.X[~other.train]
    again = learning_curve([other], cfg, widths)[0]
    assert (again['width'], again['cv5']) == (rows[1]['width'], rows[1]['cv5'])


@needs_gl
def test_3d_master_copies_exactly_unless_told_otherwise():
    exact = collect_3d(ExperimentConfig(quick=True))
    np.testing.assert_array_equal(exact.H, exact.Y)
    noisy = collect_3d(ExperimentConfig(quick=True, copy_error_std_deg=4.0))
    np.testing.assert_array_equal(noisy.Y, exact.Y)        # same teaching poses
    rmse = np.sqrt(np.mean((noisy.H - noisy.Y) ** 2)) * 180.0
    assert 2.5 < rmse < 5.5                                 # 90 draws of N(0, 4 deg)
    assert not np.array_equal(noisy.X, exact.X)             # the image shows the master


@needs_gl
def test_camera_view_moves_the_master_camera():
    cfg = ExperimentConfig(quick=True, n_poses_3d=6, n_test_3d=1)
    default = collect_3d(cfg)
    with World('scene_3d') as world:
        cid = world.model.camera('master_oblique').id
        body = int(world.model.cam_targetbodyid[cid])
        own = CameraView(tuple(world.model.cam_pos[cid]), tuple(world.model.body_pos[body]),
                         float(world.model.cam_fovy[cid]))
    np.testing.assert_array_equal(collect_3d(cfg, view=own).images, default.images)
    earlier = collect_3d(cfg, view=EARLIER_MASTER_VIEW)
    assert np.mean(earlier.images != default.images) > 0.2
    with World('scene_3d') as world:
        with pytest.raises(ValueError, match=r'fovy must be in \[1, 180\) deg, got 0.5'):
            CameraView((1.0, 1.0, 1.0), (0.0, 0.0, 0.0), 0.5).apply(world, 'master_oblique')


def test_two_views_stacks_the_eyes_and_needs_the_same_poses():
    Y = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])
    train = np.array([True, False])
    a = DataSet(np.array([[0.1, 0.2], [0.3, 0.4]]), Y, Y, train, (1, 2),
                np.zeros((2, 3, 4), np.uint8), ('shoulder', 'elbow', 'z'))
    b = DataSet(np.array([[0.5, 0.6], [0.7, 0.8]]), Y, Y, train, (1, 2),
                np.full((2, 3, 4), 9, np.uint8), ('shoulder', 'elbow', 'z'))
    both = two_views(a, b)
    np.testing.assert_array_equal(both.X, [[0.1, 0.2, 0.5, 0.6], [0.3, 0.4, 0.7, 0.8]])
    assert both.shape == (2, 2)                    # the two 1 x 2 eyes, one above the other
    np.testing.assert_array_equal(both.X[0].reshape(both.shape), [[0.1, 0.2], [0.5, 0.6]])
    assert both.images.shape == (2, 6, 4) and both.images[0, 3:].min() == 9
    np.testing.assert_array_equal(both.train, train)
    other = DataSet(b.X, Y[::-1], Y[::-1], train, (1, 2), b.images, b.joints)
    with pytest.raises(ValueError, match='both views must hold the same poses'):
        two_views(a, other)
    with pytest.raises(ValueError, match=r'both views need the same eye, got \(1, 2\)'):
        two_views(a, DataSet(np.zeros((2, 4)), Y, Y, train, (2, 2), b.images, b.joints))


def test_eye_sensitivity_of_a_linear_eye_hand_worked():
    # eye = commands @ A: shoulder moves pixel 0, elbow pixel 1, z all three pixels
    A = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [1.0, 1.0, 1.0]])
    H = np.array([[0.5, 0.5, 0.5], [0.2, 0.99, 0.995]])   # the second steps elbow, z down
    out = eye_sensitivity(lambda h: h @ A, H, (0.1, 0.1, 0.1))
    assert out['per_step'] == pytest.approx([0.1, 0.2, 0.1 * np.sqrt(3.0)], abs=1e-4)
    # the z change (1, 1, 1) minus its projection on (1, 0, 0), (0, 1, 0) leaves (0, 0, 1)
    assert out['z_unexplained'] == pytest.approx(1.0 / np.sqrt(3.0), abs=1e-3)
    assert out['z_over_shoulder'] == pytest.approx(np.sqrt(3.0), abs=0.01)
    # z that looks exactly like a shoulder change is not its own
    same = eye_sensitivity(lambda h: h @ np.array([[1.0, 0.0], [0.0, 1.0], [2.0, 0.0]]), H)
    assert same['z_unexplained'] == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match=r'H must have shape \(p, 3\) with p >= 1'):
        eye_sensitivity(lambda h: h, np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r'steps must be 3 numbers in \(0, 0.5\)'):
        eye_sensitivity(lambda h: h, H, (0.1, 0.0, 0.1))


@needs_gl
def test_side_camera_sees_z_as_height_and_not_the_apprentice():
    from rtx_sim import commands
    with World('scene_3d') as world:
        cid = world.model.camera(SIDE).id
        f = 0.5 * 192 / np.tan(np.radians(world.model.cam_fovy[cid]) / 2)
        # looks along +y at the column; the silhouette's top is the near face of the upper
        # arm (a box 0.05 m either side of its axis, which lies along +x at y = 0)
        depth = 0.0 - world.data.cam_xpos[cid][1] - 0.05
        names = world.joint_names('master')
        idx = [names.index(f'master_{j}') for j in ('shoulder', 'elbow', 'zed')]
        u_col = world.project(SIDE, np.zeros(3))[0]        # image column of the master's axis
        tops = []
        for c_z in (0.3, 0.6):
            q = world.keyframe_positions('master')
            q[idx] = commands.to_joint('rtx', [0.5, 1.0, c_z])   # arm along +x, stretched
            world.set_joint_positions('master', q)
            img = world.render(SIDE)
            beside = img[:, int(u_col) + 20:int(u_col) + 60] < 60   # the upper arm, dark
            tops.append(np.flatnonzero(beside.any(axis=1))[0])
        # pinhole: 0.18 m of column travel at depth 1.95 m moves the arm up f * 0.18 / 1.95 px
        dz = 0.3 * (commands.ZED_STROKE_3D[1] - commands.ZED_STROKE_3D[0])
        assert tops[0] - tops[1] == pytest.approx(f * dz / depth, abs=1.0)
        before = world.render(SIDE)
        seen = world.render('apprentice_oblique')
        q = world.keyframe_positions('apprentice')
        q[:3] = [0.9, 0.8, -1.2]                           # the apprentice moves a lot
        world.set_joint_positions('apprentice', q)
        assert not np.array_equal(world.render('apprentice_oblique'), seen)   # it moved
        np.testing.assert_array_equal(world.render(SIDE), before)   # unseen by master_side


@needs_gl
def test_collect_3d_side_camera_and_pose_count():
    cfg = ExperimentConfig(quick=True, n_poses_3d=6, n_test_3d=1)
    oblique = collect_3d(cfg)
    side = collect_3d(cfg, camera=SIDE)
    np.testing.assert_array_equal(side.Y, oblique.Y)
    assert side.X.shape == oblique.X.shape == (6, 192)
    assert np.mean(side.images != oblique.images) > 0.2
    assert collect_3d(cfg, n_poses=8).X.shape == (8, 192)
    with pytest.raises(ValueError, match='n_poses must be >= n_test_3d \\+ 2 = 3, got 2'):
        collect_3d(cfg, n_poses=2)


def _bar(length: int, size: int = 64) -> np.ndarray:
    """A dark horizontal bar from the centre pixel to the right, on a grey table."""
    img = np.full((1, size, size), 200, np.uint8)
    img[0, size // 2 - 1:size // 2 + 1, size // 2:size // 2 + length] = 20
    return img


def test_arm_reach_hand_worked_and_percentile():
    origin = np.array([32.0, 32.0])
    # farthest dark pixel centre of a bar of 20: (32 + 19.5, 31.5 or 32.5) -> hypot(19.5, 0.5)
    assert arm_reach(_bar(20), origin) == pytest.approx(np.hypot(19.5, 0.5))
    two = np.concatenate([_bar(20), _bar(10)])
    assert arm_reach(two, origin, percentile=100) == pytest.approx(np.hypot(19.5, 0.5))
    assert arm_reach(two, origin, percentile=50) == pytest.approx(
        0.5 * (np.hypot(19.5, 0.5) + np.hypot(9.5, 0.5)))
    with pytest.raises(ValueError, match=r'percentile must be in \(0, 100\], got 0'):
        arm_reach(two, origin, percentile=0)
    with pytest.raises(ValueError, match=r'images must have shape \(p, H, W\)'):
        arm_reach(np.zeros((8, 8)), origin)


def test_scale_about_divides_lengths_and_keeps_the_origin():
    origin = np.array([32.0, 32.0])
    img = _bar(24)
    np.testing.assert_array_equal(scale_about(img, origin, 1.0), img)   # identity
    for factor in (1.2, 1.5, 0.8):
        out = scale_about(img, origin, factor)
        assert arm_reach(out, origin) == pytest.approx(arm_reach(img, origin) / factor,
                                                       abs=1.0)
        assert out[0, 32, 32] < 100                     # the shoulder end stays dark
    with pytest.raises(ValueError, match='factor must be a finite number > 0, got 0.0'):
        scale_about(img, origin, 0.0)


@needs_gl
def test_length_normalisation_measures_the_second_arm_from_its_images():
    from rtx_sim import SceneOptions
    cfg = ExperimentConfig(quick=True)
    skin = collect_2d(cfg, options=SceneOptions(appearance='skin'))
    arm2 = collect_2d(cfg, options=SceneOptions(appearance='arm2'))
    origin = shoulder_pixel_2d()
    ref = arm_reach(skin.images[skin.train], origin)
    _, k_skin = length_normalised(skin, ref, origin)
    scaled, k2 = length_normalised(arm2, ref, origin)
    assert k_skin == pytest.approx(1.0, abs=0.03)
    assert 1.04 < k2 < 1.16                  # rtx_sim's arm2 is 10 % longer
    assert arm_reach(scaled.images, origin) == pytest.approx(ref, rel=0.03)
    np.testing.assert_array_equal(scaled.Y, arm2.Y)


def test_result_rejects_unknown_verdict():
    with pytest.raises(ValueError, match="agree must be one of .*'no figure to compare'.*, "
                                         "got 'maybe'"):
        Result('x', 'X').claim('c', 'm', 'maybe')
    res = Result('x', 'X')
    res.claim('c', 'm', NO_FIGURE)
    assert res.claims[0]['agree'] == 'no figure to compare'


# ---------------------------------------------------------------- progress
class _Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_heartbeat_writes_a_line_per_interval_to_a_log():
    out, clock = io.StringIO(), _Clock()
    beat = Heartbeat(out, interval=10.0, clock=clock, tty=False)
    beat.begin('2/7 coat')
    status('fitting classic on 88 pairs')
    clock.t += 9.9
    assert not beat.tick() and out.getvalue() == ''
    clock.t += 0.2
    assert beat.tick()
    assert out.getvalue() == '[experiments] 2/7 coat, 10 s: fitting classic on 88 pairs\n'
    clock.t += 5.0
    assert not beat.tick()                     # the next line comes 10 s after the last
    status('5-fold CV of classic on 88 pairs')
    clock.t += 5.0
    assert beat.tick()
    assert out.getvalue().splitlines()[-1] == ('[experiments] 2/7 coat, 20 s: 5-fold CV of '
                                               'classic on 88 pairs')
    beat.say('[experiments] coat done')
    clock.t += 9.0
    assert not beat.tick()                     # a permanent line also counts as life
    assert len(out.getvalue().splitlines()) == 3


def test_heartbeat_rewrites_one_line_on_a_terminal():
    out, clock = io.StringIO(), _Clock()
    beat = Heartbeat(out, clock=clock, tty=True)
    assert beat.interval == 1.0
    beat.begin('1/1 three_d')
    status('rendering 190 3D poses')
    clock.t += 1.0
    beat.tick()
    clock.t += 1.0
    beat.tick()
    assert out.getvalue().count('\n') == 0 and out.getvalue().count('\r') == 2
    beat.say('done')
    assert out.getvalue().endswith('\r\x1b[Kdone\n')     # status line cleared first
    with pytest.raises(ValueError, match='interval must be > 0 s, got 0.0'):
        Heartbeat(out, interval=0.0)


# ---------------------------------------------------------------- verdicts
def test_footnote_4_is_judged_against_the_thesis_figures():
    from eye_arm_nodes.experiments.classic_vs_fuzzy import THESIS_GAIN, gain_verdict
    assert THESIS_GAIN == {'train': 6.0, 'test': 3.5}
    assert gain_verdict({'train': 6.0, 'test': 3.5}) == ('yes', ['train', 'test'])
    # the gains the old rule accepted ("yes" at 3x and 2x) are far from 6 and 3.5
    assert gain_verdict({'train': 3.0, 'test': 2.0}) == ('no', [])
    assert gain_verdict({'train': 6.5, 'test': 2.0}) == ('partly', ['train'])
    # the 25 % band: 4.5 ... 7.5 and 2.625 ... 4.375
    assert gain_verdict({'train': 4.49, 'test': 4.38})[0] == 'no'
    assert gain_verdict({'train': 7.5, 'test': 2.625})[0] == 'yes'
    with pytest.raises(ValueError, match="gains must have the keys"):
        gain_verdict({'train': 6.0})


def test_satisfactory_is_a_fraction_of_the_constant_model():
    from eye_arm_nodes.experiments.classic_vs_fuzzy import fraction_of_constant
    assert fraction_of_constant([3.0, 12.0], [12.0, 16.0]) == [0.25, 0.75]
    assert fraction_of_constant([1.0], [0.0]) == [float('inf')]
    with pytest.raises(ValueError, match='the same length, got 2 and 1'):
        fraction_of_constant([1.0, 2.0], [1.0])


# ---------------------------------------------------------------- arm2, factor by factor
@needs_gl
def test_arm2_decomposition_renders_between_skin_and_arm2():
    from eye_arm_nodes.experiments.appearance import decomposition_looks, extra_appearances
    from rtx_sim import SceneOptions
    from rtx_sim import world as rtx_world
    cfg = ExperimentConfig(quick=True, n_poses_2d=8, n_test_2d=2)
    looks = decomposition_looks()
    before = (rtx_world.APPEARANCES, dict(rtx_world._APPEARANCE))
    with extra_appearances(looks) as names:
        parts = {p: collect_2d(cfg, options=SceneOptions(appearance=n))
                 for p, n in zip(looks, names, strict=True)}
    assert (rtx_world.APPEARANCES, rtx_world._APPEARANCE) == before   # restored
    with pytest.raises(ValueError, match='appearance must be one of'):
        SceneOptions(appearance=names[0])
    skin = collect_2d(cfg, options=SceneOptions(appearance='skin'))
    arm2 = collect_2d(cfg, options=SceneOptions(appearance='arm2'))
    np.testing.assert_array_equal(parts['all'].images, arm2.images)
    origin = shoulder_pixel_2d()
    ref = arm_reach(skin.images, origin)
    # the length alone makes the arm reach as far as arm2; the girth and colour alone do not
    assert arm_reach(parts['length'].images, origin) / ref == pytest.approx(
        looks['length']['length'], abs=0.04)
    assert arm_reach(parts['girth'].images, origin) == pytest.approx(ref, rel=0.03)
    assert arm_reach(parts['colour'].images, origin) == pytest.approx(ref, rel=0.03)
    # the colour alone changes the pixels of the arm, not where it is
    moved = np.abs(parts['colour'].images.astype(int) - skin.images) > 30
    assert moved.any() and not np.array_equal(parts['colour'].images, arm2.images)
    with pytest.raises(ValueError, match="lack 'girth'"):
        with extra_appearances({'bad': {'skin': (1, 1, 1), 'sleeve': None,
                                        'sleeve_geoms': (), 'length': 1.0}}):
            pass


# ---------------------------------------------------------------- camera search
def test_look_at_and_framing_hand_worked():
    from eye_arm_nodes.experiments.camera_search import cv_score, frame
    from eye_arm_nodes.experiments.geometry import look_at_matrix
    R = look_at_matrix(np.array([2.0, 0.0, 0.0]), np.zeros(3))   # looking along -x
    np.testing.assert_allclose(R, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-12)
    # a 2 m wide, 1 m tall box 4 m away: the width decides, with aspect 2
    pts = np.array([[0.0, y, z] for y in (-1.0, 1.0) for z in (-0.5, 0.5)])
    view = frame(np.array([4.0, 0.0, 0.0]), pts, margin=0.0, aspect=2.0)
    assert view.fovy == pytest.approx(2 * np.degrees(np.arctan(0.125)), abs=0.01)
    assert frame(np.array([4.0, 0.0, 0.0]), pts, margin=0.0, aspect=1.0).fovy == \
        pytest.approx(2 * np.degrees(np.arctan(0.25)), abs=0.01)
    assert cv_score([9.0, 18.0, 30.0]) == pytest.approx(0.05 + 0.1 + 0.05)
    with pytest.raises(ValueError, match='straight up or down'):
        look_at_matrix(np.array([0.0, 0.0, 2.0]), np.zeros(3))
    with pytest.raises(ValueError, match='behind the camera'):
        frame(np.array([4.0, 0.0, 0.0]), pts, target=np.array([8.0, 0.0, 0.0]))


@needs_gl
def test_framed_placements_keep_the_sweep_in_the_image():
    from eye_arm_nodes.experiments.camera_search import (
        oblique_candidates,
        side_candidates,
        swept_points,
    )
    from rtx_sim import poses
    pts = swept_points(poses.teaching_poses('3d', 12, seed=0))
    cands = oblique_candidates(pts, azimuths=(30.0,), distances=(1.2,)) + side_candidates(pts)
    for cand, camera in zip(cands, ('master_oblique', SIDE, SIDE, SIDE), strict=True):
        with World('scene_3d') as world:
            cand.view.apply(world, camera)
            world.set_joint_positions('master', world.keyframe_positions('master'))
            uv = np.array([world.project(camera, p) for p in pts[::7]])
        # every corner inside the 256 x 192 image, and the margin leaves a border
        assert uv[:, 0].min() > 0 and uv[:, 0].max() < 256, cand.name
        assert uv[:, 1].min() > 0 and uv[:, 1].max() < 192, cand.name
        assert min(uv[:, 1].min(), 192 - uv[:, 1].max(), uv[:, 0].min() * 0.75,
                   (256 - uv[:, 0].max()) * 0.75) < 20, cand.name   # tight in one direction
    # placing the fixed side camera where the scene has it changes nothing
    from eye_arm_nodes.experiments.geometry import CameraView
    with World('scene_3d') as world:
        cid = world.model.camera(SIDE).id
        before = world.render(SIDE)
        pos = world.data.cam_xpos[cid].copy()
        ahead = pos - world.data.cam_xmat[cid].reshape(3, 3)[:, 2]
        CameraView(tuple(pos), tuple(ahead), float(world.model.cam_fovy[cid])).apply(world, SIDE)
        world.set_joint_positions('master', world.keyframe_positions('master'))
        np.testing.assert_array_equal(world.render(SIDE), before)


# ---------------------------------------------------------------- low to high resolution
def test_upsampled_weights_give_the_coarse_output_at_the_fine_eye():
    from eye_arm_nodes.experiments.resolution import upsample_weights
    from rtx_sim import Eye
    rng = np.random.default_rng(3)
    images = rng.integers(0, 256, (5, 192, 256)).astype(np.uint8)
    lo = np.stack([Eye(rows=12, cols=16)(img).ravel() for img in images])
    hi = np.stack([Eye(rows=24, cols=32)(img).ravel() for img in images])
    W = rng.normal(size=(192, 2))
    Wh = upsample_weights(W, (12, 16), (24, 32))
    assert Wh.shape == (768, 2)
    np.testing.assert_allclose(hi @ Wh, lo @ W, atol=1e-9)
    # fine pixel (r, c) carries a quarter of coarse pixel (r // 2, c // 2)
    assert Wh[5 * 32 + 7, 1] == pytest.approx(W[2 * 16 + 3, 1] / 4)
    with pytest.raises(ValueError, match=r'W must have shape \(192, n\)'):
        upsample_weights(np.zeros((10, 2)), (12, 16), (24, 32))
    with pytest.raises(ValueError, match='must be a multiple of'):
        upsample_weights(W, (12, 16), (20, 32))


def test_refinement_starts_from_the_coarse_solution():
    from eye_arm_nodes.experiments.resolution import refine_from_low
    from fuzzy_core.eye_arm import make_model
    from rtx_sim import Eye
    rng = np.random.default_rng(4)
    images = np.full((30, 192, 256), 200, np.uint8)
    Y = rng.uniform(0.1, 0.9, (30, 2))
    for img, (a, b) in zip(images, Y, strict=True):        # a dark bar whose place is Y
        img[int(150 * a):int(150 * a) + 30, int(200 * b):int(200 * b) + 40] = 30
    train = split_mask(30, 5)

    def data(shape):
        X = np.stack([Eye(rows=shape[0], cols=shape[1])(img).ravel() for img in images])
        return DataSet(X, Y, Y, train, shape, images)

    lo, hi = data((12, 16)), data((24, 32))
    cfg = ExperimentConfig(classic_epochs=50)
    coarse = make_model('classic', epochs=50, seed=0)
    coarse.fit(lo.X[train], lo.Y[train])
    scores, history = refine_from_low(coarse, hi, cfg)
    assert scores['start_train'] == errors_si(coarse.predict(lo.X[train]), Y[train],
                                              lo.joints)
    assert scores['start_test'] == errors_si(coarse.predict(lo.X[~train]), Y[~train],
                                             lo.joints)
    assert history[0] == pytest.approx(np.sqrt(np.mean((coarse.predict(lo.X[train])
                                                        - Y[train]) ** 2)), rel=1e-9)
    assert scores['epochs'] == 50 and len(history) == 51
    assert history[-1] <= history[0]           # the rule only accepts non-increasing steps
    with pytest.raises(ValueError, match='the coarse model is not fitted'):
        refine_from_low(make_model('classic'), hi, cfg)


def test_cli_rejects_unknown_experiment(capsys):
    with pytest.raises(SystemExit):
        cli.parse_args(['--only', 'nonsense'])
    assert 'unknown experiment' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.parse_args(['--bogus'])
    assert 'unrecognized arguments: --bogus' in capsys.readouterr().err
    assert cli.parse_args(['--seed', '3', '--ros-args', '-r', '__node:=x']).seed == 3


def test_cli_runs_the_long_sweeps_only_when_named():
    default = cli.parse_args([]).only
    assert 'generalise_2d' not in default and 'classic_vs_fuzzy' in default
    assert default == [n for n in cli.EXPERIMENTS if n not in cli.LONG_EXPERIMENTS]
    assert cli.parse_args(['--only', 'generalise_2d']).only == ['generalise_2d']


# ---------------------------------------------------------------- the report
def _numbers(obj, out):
    """Every numeric leaf and every number written in a key, recursively."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.extend(float(x) for x in re.findall(r'\d+(?:\.\d+)?', str(k)))
            _numbers(v, out)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _numbers(v, out)
    elif isinstance(obj, bool):
        return
    elif isinstance(obj, (int, float)):
        out.append(float(obj))


_REFS = re.compile(r'(?:Figs?\.|eqs?\.|secs?\.)\s*\d+(?:\.\d+)*(?:[-,]\s*\d+(?:\.\d+)*)*')


def _shown_in(token: str, leaves: list[float]) -> bool:
    decimals = len(token.split('.')[1]) if '.' in token else 0
    value = float(token)
    tol = 0.5 * 10 ** -decimals + 1e-9
    # the text's sign is not part of the token: compare magnitudes
    return any(abs(abs(v) - value) <= tol or abs(100 * abs(v) - value) <= tol for v in leaves)


@pytest.fixture(scope='module')
def quick_report(tmp_path_factory):
    if not HAVE_GL:
        pytest.skip('no offscreen OpenGL')
    out = tmp_path_factory.mktemp('experiments')
    status = cli.main(['--quick', '--only', ','.join(OFFLINE), '--out', str(out)])
    assert status == 0
    return out, json.loads((out / 'figures.json').read_text())


@needs_gl
def test_report_and_json_shape(quick_report):
    out, data = quick_report
    assert sorted(data['experiments']) == sorted(OFFLINE)  # JSON keys are sorted
    assert data['config']['quick'] is True
    assert data['total_seconds'] > 0
    text = (out / 'report.md').read_text()
    assert 'Total wall time' in text
    for name, exp in data['experiments'].items():
        assert exp['claims'], name
        for c in exp['claims']:
            assert set(c) == {'claim', 'measured', 'agree', 'why'}
            assert c['agree'] in VERDICTS
            assert c['measured'] in text
        for img in exp['images']:
            assert (out / img).is_file() and (out / img).stat().st_size > 1000, img
            assert f']({img})' in text


@needs_gl
def test_every_number_of_the_measured_and_why_texts_is_in_the_json(quick_report):
    _, data = quick_report
    for name, exp in data['experiments'].items():
        leaves: list[float] = []
        _numbers(exp['figures'], leaves)
        _numbers(data['config'], leaves)
        for c in exp['claims']:
            for part in ('measured', 'why'):
                text = _REFS.sub('', c[part])
                for token in re.findall(r'\d+(?:\.\d+)?', text):
                    assert _shown_in(token, leaves), f'{name} {part}: {token} of {c[part]!r}'


@needs_gl
def test_summary_has_one_row_per_claim_with_its_verdict(quick_report, tmp_path, capsys):
    from eye_arm_nodes.experiments import summary
    out, data = quick_report
    text = summary.render(data)
    rows = [ln for ln in text.splitlines() if ln.startswith('| ') and ln != '| experiment | '
            'thesis | verdict |']
    in_order = sorted(data['experiments'].values(), key=lambda e: int(e['title'].split('.')[0]))
    assert [e['title'][:2] for e in in_order] == ['1.', '2.', '3.', '4.', '5.', '6.']
    claims = [(e['title'], c) for e in in_order for c in e['claims']]
    assert len(rows) == len(claims)
    for row, (title, c) in zip(rows, claims, strict=True):
        assert row.startswith(f'| {title} | ') and row.endswith(f' | {c["agree"]} |')
    assert summary.main([str(out / 'figures.json')]) == 0
    assert capsys.readouterr().out == text + '\n'
    bad = tmp_path / 'other.json'
    bad.write_text('{"x": 1}')
    assert summary.main([str(bad)]) == 2
    assert "no 'command'" in capsys.readouterr().err


@needs_gl
def test_only_runs_the_named_experiment(tmp_path):
    assert cli.main(['--quick', '--only', 'coat', '--out', str(tmp_path)]) == 0
    data = json.loads((tmp_path / 'figures.json').read_text())
    assert list(data['experiments']) == ['coat']


@needs_gl
def test_runs_are_reproducible(tmp_path):
    for d in ('a', 'b'):
        assert cli.main(['--quick', '--only', 'coat,three_d', '--out', str(tmp_path / d)]) == 0
    a, b = (json.loads((tmp_path / d / 'figures.json').read_text())['experiments']
            for d in ('a', 'b'))

    def strip_times(obj):
        if isinstance(obj, dict):
            return {k: strip_times(v) for k, v in obj.items()
                    if k not in ('seconds', 'fit_seconds')}
        if isinstance(obj, list):
            return [strip_times(v) for v in obj]
        return obj

    assert strip_times(a) == strip_times(b)
    assert a['three_d']['figures']['scores']['classic']['test']


# ---------------------------------------------------------------- robust claims
@needs_gl
def test_raw_targets_unsolvable_and_coat_meets_more_equations(quick_report):
    _, data = quick_report
    f = data['experiments']['coat']['figures']
    assert f['raw']['solvable'] is False
    assert f['compressed_margin_0.05']['equations_met'] > f['raw']['equations_met']
    assert sum(f['compressed_margin_0.05']['columns_failing_6_3'].values()) == 0
    lo, hi = f['target_band']
    assert f['band'][0] < lo < hi < f['band'][1]


@needs_gl
def test_alpha_m_gives_the_alpha_output_on_training_images():
    # sec. 6.3.2: replacing the 1's by MAX_k Y cannot change min(x, w) for training images,
    # since a 1 sits only where every training x is <= its target <= MAX_k Y.
    from fuzzy_core.eye_arm import make_model
    cfg = ExperimentConfig(quick=True)
    data = collect_2d(cfg)
    X, Y = data.X[data.train], data.Y[data.train]
    a = make_model('maxmin_alpha')
    am = make_model('maxmin_alpha_m')
    a.fit(X, Y)
    am.fit(X, Y)
    np.testing.assert_allclose(am.predict(X), a.predict(X), atol=1e-12)
    assert np.all(am.weights <= a.weights)


@needs_gl
def test_mbms_filter_ignores_objects_outside_the_envelope(quick_report):
    _, data = quick_report
    f = data['experiments']['structured_noise']['figures']
    assert f['pixels_changed']['outside']['pixels_changed'] > 0
    assert f['pixels_changed']['outside']['changed_inside_filter'] == 0
    assert max(f['output_shift_rmse_deg']['maxmin_mbms']['outside']) == 0.0


@needs_gl
def test_maxmin_output_capped_by_darkest_pixel():
    # a MAX-MIN output can never exceed the darkest pixel of its image (in the compressed
    # scale): the law behind the appearance findings.
    from fuzzy_core.eye_arm import make_model
    data = collect_2d(ExperimentConfig(quick=True))
    model = make_model('maxmin_alpha')
    model.fit(data.X[data.train], data.Y[data.train])
    lo, hi = model.band
    comp = lo + (hi - lo) * model.predict(data.X)
    assert np.all(comp <= data.X.max(axis=1)[:, None] + 1e-12)


def test_command_latencies_from_a_recording(tmp_path: Path):
    from apprentice_msgs.msg import ArmCommand
    from rclpy.serialization import serialize_message

    from eye_arm_nodes.experiments.live_follow import command_latencies
    from eye_arm_nodes.recording.mcap_io import McapRecorderWriter
    path = tmp_path / 'r.mcap'
    writer = McapRecorderWriter()
    writer.open(path)
    writer.add_topic('/eye_arm/master_command', 'apprentice_msgs/msg/ArmCommand')
    stamps = [(5, 0), (5, 500_000_000), (6, 0)]
    delays_ns = [30_000_000, 45_000_000, 12_000_000]
    for (sec, nsec), d in zip(stamps, delays_ns, strict=True):
        msg = ArmCommand()
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
        writer.write('/eye_arm/master_command', serialize_message(msg),
                     sec * 1_000_000_000 + nsec + d)
    writer.close()
    np.testing.assert_allclose(command_latencies(path), [0.030, 0.045, 0.012], atol=1e-9)


# ---------------------------------------------------------------- the eye's automatic gain
def test_eye_auto_gain_undoes_a_uniform_dimming():
    from rtx_sim import Eye
    rng = np.random.default_rng(0)
    img = np.full((192, 256), 220.0)
    img[40:120, 60:140] = rng.uniform(40, 120, (80, 80))   # a dark "arm" on a light floor
    bright = img.astype(np.uint8)
    dim = np.round(img * 0.55).astype(np.uint8)             # every grey level x 0.55
    agc = Eye(background_level=1.0 - 220.0 / 255.0)
    np.testing.assert_allclose(agc(dim), agc(bright), atol=2.5 / 255.0)
    # without the gain the floor reads 1 - 121/255 instead of 1 - 220/255
    assert Eye()(dim)[0, 0] == pytest.approx(1.0 - 121.0 / 255.0)
    assert agc(bright)[0, 0] == pytest.approx(1.0 - 220.0 / 255.0)


def test_eye_default_is_unchanged_and_gain_validated():
    from rtx_sim import Eye
    from rtx_sim.eye import eye
    img = np.arange(192 * 256, dtype=np.int64).reshape(192, 256) % 256
    img = img.astype(np.uint8)
    blocks = img.reshape(12, 16, 16, 16).astype(float).mean(axis=(1, 3))
    np.testing.assert_allclose(Eye()(img), 1.0 - blocks / 255.0)
    np.testing.assert_array_equal(eye(img, background_level=None), Eye()(img))
    with pytest.raises(ValueError, match=r'background_level must be None or in \[0, 1\), '
                                         r'got 1.5'):
        Eye(background_level=1.5)


@pytest.mark.parametrize('name', ['progress', 'summary', 'camera_search', 'resolution',
                                  'classic_vs_fuzzy', 'appearance', 'live_follow', 'data',
                                  'geometry', 'scoring'])
def test_docstring_examples_run(name):
    import doctest
    import importlib
    module = importlib.import_module(f'eye_arm_nodes.experiments.{name}')
    result = doctest.testmod(module)
    assert result.failed == 0 and result.attempted > 0


@needs_gl
def test_self_taught_experiment_judges_each_goal_by_its_own_figure(tmp_path):
    """Experiment 9 (quick): both curves for every seed; each verdict follows from the numbers
    in the JSON (a goal missed gives 'no' or 'partly')."""
    from eye_arm_nodes.experiments import self_taught
    assert cli.main(['--quick', '--only', 'self_taught', '--out', str(tmp_path)]) == 0
    exp = json.loads((tmp_path / 'figures.json').read_text())['experiments']['self_taught']
    fig = exp['figures']
    assert (tmp_path / 'self_taught_3d.png').stat().st_size > 1000
    assert fig['budgets'][0] == 0 and len(fig['seeds']) == 3
    for b in fig['budgets']:
        cell = fig['curves']['with_self'][str(b)]
        assert len(cell['per_seed']) == 3 and len(cell['mean']) == 3
        np.testing.assert_allclose(cell['mean'], np.mean(cell['per_seed'], axis=0), atol=1e-3)
    assert '0' not in fig['curves']['master_only']       # no model from no example
    goals = self_taught.GOALS
    verdicts = [c['agree'] for c in exp['claims']]

    def expected(values, limits):
        hits = sum(v <= g for v, g in zip(values, limits, strict=True))
        return 'yes' if hits == len(limits) else ('partly' if hits else 'no')
    assert verdicts[0] == expected(fig['curves']['with_self']['0']['mean'][:2],
                                   goals['self_only_deg'])
    full = str(fig['budgets'][-1])
    assert verdicts[-1] == ('yes' if fig['curves']['with_self'][full]['mean'][2]
                            <= goals['z_175_mm'] else 'no')
