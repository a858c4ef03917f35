import numpy as np
import pytest

from rtx_sim import commands, poses


@pytest.mark.parametrize('scenario, n', [('2d', 97), ('3d', 175)])
def test_teaching_poses_cover_the_range_uniformly(scenario, n):
    p = poses.teaching_poses(scenario)
    assert p.shape == (n, 2 if scenario == '2d' else 3)
    lim = commands.command_range(scenario)
    assert np.all(p >= lim[:, 0]) and np.all(p <= lim[:, 1])
    # covering radius (largest distance from a point of the range to its nearest pose) in
    # units of the ideal spacing h = (volume / n)^(1/d): ~0.7-0.9 for a grid, >= 1.33 for the
    # best of 20 uniform random samples of the same size
    d = p.shape[1]
    h = (np.prod(np.ptp(lim, axis=1)) / n) ** (1 / d)
    probe = np.random.default_rng(0).uniform(lim[:, 0], lim[:, 1], (3000, d))

    def covering(pts):
        return np.linalg.norm(probe[:, None] - pts[None], axis=-1).min(axis=1).max() / h

    assert covering(p) < 1.2
    random_pts = np.random.default_rng(1).uniform(lim[:, 0], lim[:, 1], (n, d))
    assert covering(random_pts) > 1.2  # the bound can fail
    # each half of each command holds about half of the poses
    for k in range(d):
        low = np.sum(p[:, k] < lim[k].mean())
        assert 0.4 * n <= low <= 0.6 * n
    # no two poses nearly equal
    d = np.linalg.norm(p[:, None] - p[None], axis=-1) + np.eye(n) * 9
    assert d.min() > 0.01


@pytest.mark.parametrize('scenario', ['2d', '3d'])
def test_consecutive_poses_change_little(scenario):
    p = poses.teaching_poses(scenario)
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    shuffled = np.random.default_rng(0).permutation(p)
    random_steps = np.linalg.norm(np.diff(shuffled, axis=0), axis=1)
    assert steps.mean() < 0.4 * random_steps.mean()
    # the largest change is a step to the next row or layer, never a jump across the range
    span = np.linalg.norm(np.ptp(commands.command_range(scenario), axis=1))
    assert steps.max() < 0.3 * span


def test_seeds():
    a = poses.teaching_poses('2d', seed=1)
    np.testing.assert_array_equal(a, poses.teaching_poses('2d', seed=1))
    assert not np.array_equal(a, poses.teaching_poses('2d', seed=2))
    assert poses.teaching_poses('2d', n=10).shape == (10, 2)
    with pytest.raises(ValueError, match='n must be >= 1, got 0'):
        poses.teaching_poses('2d', n=0)


@pytest.mark.parametrize('scenario', ['2d', '3d'])
@pytest.mark.parametrize('name', poses.DEMOS)
def test_demo_trajectories_are_smooth_and_in_range(name, scenario):
    rate = 30.0
    t, c = poses.demo_trajectory(name, scenario, duration=10.0, rate=rate)
    assert t.shape == (301,) and c.shape == (301, 2 if scenario == '2d' else 3)
    np.testing.assert_allclose(np.diff(t), 1 / rate)
    lim = commands.command_range(scenario)
    assert np.all(c >= lim[:, 0]) and np.all(c <= lim[:, 1])
    # joint speeds within the RTX velocity limits (shoulder 3.5, elbow 4 rad/s, zed 0.6 m/s)
    q = commands.to_joint('rtx', c)
    speed = np.abs(np.diff(q, axis=0)) * rate
    vmax = np.array([3.5, 4.0, 0.6])[: c.shape[1]]
    assert np.all(speed.max(axis=0) < vmax)
    # starts and ends at rest, and it moves
    assert np.all(speed[0] < 0.05) and np.all(speed[-1] < 0.05)
    assert np.ptp(c, axis=0).max() > 0.15


def test_demo_errors():
    with pytest.raises(ValueError, match=r"name must be one of \('wave', 'reach', 'circle'\), "
                                         r"got 'dance'"):
        poses.demo_trajectory('dance')
    with pytest.raises(ValueError, match='duration must be a finite number > 0 s, got 0.0'):
        poses.demo_trajectory('wave', duration=0.0)


# ---------------------------------------------------------------- the covering plan
def _probe_features(scenario, m=4000):
    lim = commands.command_range(scenario)
    probe = np.random.default_rng(99).uniform(lim[:, 0], lim[:, 1], (m, len(lim)))
    return poses.image_features(scenario, probe)


@pytest.mark.parametrize('n', [22, 44, 88])
@pytest.mark.parametrize('seed', [0, 1, 2])
def test_covering_plan_leaves_smaller_gaps_in_image_space_than_the_thesis_plan(n, seed):
    probe = _probe_features('2d')
    cover = poses.teaching_poses('2d', n, seed, plan='covering')
    thesis = poses.teaching_poses('2d', n, seed)
    gap_cover = poses.covering_radius(poses.image_features('2d', cover), probe)
    gap_thesis = poses.covering_radius(poses.image_features('2d', thesis), probe)
    assert gap_cover < gap_thesis
    # and near the ideal: a covering radius of a packing of n discs filling the image area
    # (the features are a 2D sheet): gap * sqrt(n) roughly constant, within a factor of 2
    # of the 88-pose value (independent of the candidates)
    ref = poses.covering_radius(
        poses.image_features('2d', poses.teaching_poses('2d', 88, seed, plan='covering')),
        probe) * np.sqrt(88)
    assert 0.5 * ref < gap_cover * np.sqrt(n) < 2.0 * ref


@pytest.mark.parametrize('scenario', ['2d', '3d'])
@pytest.mark.parametrize('n', [3, 22, 88])
def test_covering_plan_reaches_both_ends_of_each_command_and_respects_the_limits(scenario, n):
    lim = commands.command_range(scenario)
    p = poses.teaching_poses(scenario, n, 1, plan='covering')
    assert p.shape == (n, len(lim))
    assert np.all(p >= lim[:, 0]) and np.all(p <= lim[:, 1])
    if n >= 2 ** len(lim):
        np.testing.assert_array_equal(p.min(axis=0), lim[:, 0])
        np.testing.assert_array_equal(p.max(axis=0), lim[:, 1])
        # every corner of the range is a pose (the joint extremes together)
        for corner in np.array(np.meshgrid(*lim, indexing='ij')).reshape(len(lim), -1).T:
            assert np.any(np.all(p == corner, axis=1)), corner
    assert len(np.unique(p, axis=0)) == n          # no pose twice


def test_covering_plan_is_deterministic_per_seed_and_easy_to_follow():
    a = poses.teaching_poses('2d', 44, 3, plan='covering')
    np.testing.assert_array_equal(a, poses.teaching_poses('2d', 44, 3, plan='covering'))
    assert not np.array_equal(a, poses.teaching_poses('2d', 44, 4, plan='covering'))
    steps = np.linalg.norm(np.diff(a, axis=0), axis=1)
    shuffled = np.random.default_rng(0).permutation(a)
    assert steps.mean() < 0.5 * np.linalg.norm(np.diff(shuffled, axis=0), axis=1).mean()


def test_unknown_plan_is_refused():
    with pytest.raises(ValueError, match=r"plan must be one of \('thesis', 'covering'\), "
                                         r"got 'random'"):
        poses.teaching_poses('2d', 10, plan='random')
    assert np.array_equal(poses.teaching_poses('2d', 10), poses.teaching_poses(
        '2d', 10, plan='thesis'))                   # the default is the thesis plan


def test_image_features_hand_worked_and_errors():
    # arm to the front (c_s = 0), elbow at 90 deg (c_e = 0.5): the forearm points to -x
    np.testing.assert_allclose(poses.image_features('2d', [[0.0, 0.5]]),
                               [[0.0, 0.29, -0.25, 0.29]], atol=1e-12)
    # 3D: the RTX links (0.2535 m) and the column height over the stroke (0.6 m)
    np.testing.assert_allclose(poses.image_features('3d', [[0.5, 1.0, 0.5]]),
                               [[0.2535, 0.0, 0.3, 0.507, 0.0, 0.3]], atol=1e-12)
    with pytest.raises(ValueError, match=r"cmds must have shape \(p, 2\) for '2d', got \(1, 3\)"):
        poses.image_features('2d', [[0.1, 0.2, 0.3]])
    assert poses.covering_radius(np.array([[0.0, 0.0]]), np.array([[3.0, 4.0]])) == 5.0


def test_image_features_match_the_overhead_camera():
    """Feature distances are pixel distances of the elbow and wrist, up to one scale."""
    from rtx_sim import World
    cmds = np.array([[0.05, 0.25], [0.7, 1.0], [0.3, 0.6], [0.5, 0.9], [0.2, 0.4]])
    feats = poses.image_features('2d', cmds)
    pix = []
    with World('scene_2d') as world:
        names = world.joint_names('human')
        home = world.keyframe_positions('human')
        for q in commands.to_joint('human', cmds):
            full = home.copy()
            full[[names.index('human_shoulder'), names.index('human_elbow')]] = q[:2]
            full[names.index('human_wrist')] = 0.0
            world.set_joint_positions('human', full)
            wrist = world.data.xpos[world.model.body('human/hand').id]
            pix.append(np.concatenate([world.project('human_overhead',
                                                     world.elbow_position('human')),
                                       world.project('human_overhead', wrist)]))
    pix = np.array(pix)
    i, j = np.triu_indices(len(cmds), 1)
    d_feat = np.linalg.norm(feats[i] - feats[j], axis=1)
    d_pix = np.linalg.norm(pix[i] - pix[j], axis=1)
    ratio = d_pix / d_feat
    assert np.ptp(ratio) < 0.02 * ratio.mean()
