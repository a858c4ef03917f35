import math

from hypothesis import given, settings
import hypothesis.strategies as st
import numpy as np
import pytest

from rtx_sim import World, commands

unit = st.floats(0.0, 1.0, allow_nan=False)


def test_hand_worked_values():
    # thesis sec. 6.1.3: shoulder 0 = front, 90 = side, 180 = back; elbow 180 = extended
    np.testing.assert_allclose(commands.to_joint('rtx', [0.0, 0.0]), [math.pi / 2, math.pi])
    np.testing.assert_allclose(commands.to_joint('rtx', [0.5, 1.0]), [0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(commands.to_joint('rtx', [1.0, 0.5]), [-math.pi / 2, math.pi / 2])
    np.testing.assert_allclose(commands.to_joint('rtx', [0.5, 1.0, 0.0]), [0.0, 0.0, 0.25],
                               atol=1e-15)
    np.testing.assert_allclose(commands.to_joint('rtx', [0.5, 1.0, 1.0])[2], 0.85)
    np.testing.assert_allclose(commands.to_joint('human', [0.25, 0.75]),
                               [math.pi / 4, math.pi / 4])


@settings(max_examples=60, deadline=None)
@given(st.lists(unit, min_size=3, max_size=3))
def test_round_trip(c):
    for kind, k in (('rtx', 3), ('rtx', 2), ('human', 2)):
        back = commands.to_normalized(kind, commands.to_joint(kind, c[:k]))
        np.testing.assert_allclose(back, c[:k], atol=1e-12)


def test_batch_equals_rows():
    rng = np.random.default_rng(1)
    c = rng.random((20, 3))
    batch = commands.to_joint('rtx', c)
    rows = np.array([commands.to_joint('rtx', row) for row in c])
    np.testing.assert_array_equal(batch, rows)
    np.testing.assert_array_equal(commands.to_normalized('rtx', batch),
                                  np.array([commands.to_normalized('rtx', r) for r in batch]))


def test_errors():
    with pytest.raises(ValueError, match=r"kind must be one of \('rtx', 'human'\), got 'robot'"):
        commands.to_joint('robot', [0.5, 0.5])
    with pytest.raises(ValueError, match=r'cmd values must lie in \[0, 1\], got \[1.5, 0.5\]'):
        commands.to_joint('rtx', [1.5, 0.5])
    with pytest.raises(ValueError, match=r'cmd must be finite'):
        commands.to_joint('rtx', [float('nan'), 0.5])
    with pytest.raises(ValueError, match=r"cmd for kind 'human' must have shape \(k,\) or "
                                         r'\(n, k\) with k in \(2,\), got shape \(3,\)'):
        commands.to_joint('human', [0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match="scenario must be one of '2d', '3d', got '4d'"):
        commands.command_range('4d')


def test_ranges_are_reachable_by_both_arms():
    world = World('scene_2d')
    lo, hi = np.array(commands.COMMAND_RANGE_2D).T
    corners = np.array(np.meshgrid([lo[0], hi[0]], [lo[1], hi[1]])).reshape(2, -1).T
    for arm in world.arms:
        kind = world.arm_kind(arm)
        limits = world.joint_limits(arm)
        q = commands.to_joint(kind, corners)
        names = [n.split('_', 1)[1] for n in world.joint_names(arm)]
        for col, joint in enumerate(('shoulder', 'elbow')):
            j = names.index(joint)
            assert np.all(q[:, col] >= limits[j, 0]) and np.all(q[:, col] <= limits[j, 1])
    world.close()


def _inner_angle(a, b, c):
    """Angle at b of the triangle a-b-c, degrees (seen from above: x, y only)."""
    u, v = a[:2] - b[:2], c[:2] - b[:2]
    return math.degrees(math.acos(np.dot(u, v) / np.linalg.norm(u) / np.linalg.norm(v)))


@pytest.mark.parametrize('cmd', [(0.2, 0.4), (0.5, 0.9), (0.65, 0.3), (0.1, 0.95)])
def test_equal_commands_give_equal_angles_from_above(cmd):
    # independent check through the models' forward kinematics: the angle between the front
    # (+y of the arm base) and the upper arm is theta_s, the angle at the elbow is theta_e
    world = World('scene_2d')
    theta_s, theta_e = 180.0 * cmd[0], 180.0 * cmd[1]
    for arm in world.arms:
        q = world.joint_positions(arm)
        names = [n.split('_', 1)[1] for n in world.joint_names(arm)]
        part = commands.to_joint(world.arm_kind(arm), cmd)
        q[names.index('shoulder')] = part[0]
        q[names.index('elbow')] = part[1]
        world.set_joint_positions(arm, q)
        m, d = world.model, world.data
        shoulder = d.xpos[m.body(f'{arm}/upper_arm').id]
        elbow = d.xpos[m.body(f'{arm}/forearm').id]
        wrist = d.xpos[m.body(f'{arm}/hand').id]
        upper = elbow[:2] - shoulder[:2]
        front = np.array([0.0, 1.0])
        got_s = math.degrees(math.acos(np.dot(upper, front) / np.linalg.norm(upper)))
        assert got_s == pytest.approx(theta_s, abs=1e-6)
        assert _inner_angle(shoulder, elbow, wrist) == pytest.approx(theta_e, abs=1e-6)
        # the forearm turns towards the front when the elbow bends (right arm)
        fore = wrist[:2] - elbow[:2]
        assert upper[0] * fore[1] - upper[1] * fore[0] >= -1e-9
    world.close()
