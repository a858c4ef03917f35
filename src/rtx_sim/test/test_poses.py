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
