import numpy as np
import pytest

from rtx_sim import HumanImitator, commands


def test_without_error_the_person_takes_the_same_angles():
    person = HumanImitator(error_std_deg=0.0, wrist_std_deg=0.0)
    cmd = np.array([[0.2, 0.4], [0.5, 1.0], [0.65, 0.3]])
    q = person.imitate(cmd)
    np.testing.assert_allclose(q[:, :2], commands.to_joint('human', cmd), atol=1e-12)
    np.testing.assert_array_equal(q[:, 2], 0.0)


@pytest.mark.parametrize('std, bias', [(4.0, (0.0, 0.0)), (2.0, (3.0, -1.5))])
def test_error_has_the_configured_statistics(std, bias):
    n = 4000
    person = HumanImitator(error_std_deg=std, bias_deg=bias, seed=11)
    rng = np.random.default_rng(5)
    cmd = rng.uniform([0.2, 0.4], [0.5, 0.8], (n, 2))  # far from the person's limits
    q = person.imitate(cmd)
    err = commands.to_normalized('human', q[:, :2]) * 180.0 - cmd * 180.0
    tol_mean = 5.0 * std / np.sqrt(n)
    np.testing.assert_allclose(err.mean(axis=0), bias, atol=tol_mean)
    np.testing.assert_allclose(err.std(axis=0, ddof=1), [std, std], rtol=0.06)
    stats = person.statistics()
    assert stats['count'] == n
    np.testing.assert_allclose(stats['mean_deg'], err.mean(axis=0), atol=1e-9)
    np.testing.assert_allclose(stats['std_deg'], err.std(axis=0, ddof=1), atol=1e-9)
    # shoulder and elbow errors independent
    assert abs(np.corrcoef(err.T)[0, 1]) < 0.08


def test_within_the_persons_ranges_and_reproducible():
    a = HumanImitator(error_std_deg=30.0, seed=2).imitate(np.tile([0.0, 0.0], (200, 1)))
    from rtx_sim.imitation import HUMAN_LIMITS
    assert np.all(a >= HUMAN_LIMITS[:, 0]) and np.all(a <= HUMAN_LIMITS[:, 1])
    b = HumanImitator(error_std_deg=30.0, seed=2).imitate(np.tile([0.0, 0.0], (200, 1)))
    np.testing.assert_array_equal(a, b)


def test_bad_arguments():
    with pytest.raises(ValueError, match='error_std_deg must be a finite number >= 0, got -1.0'):
        HumanImitator(error_std_deg=-1.0)
    with pytest.raises(ValueError, match='bias_deg must be two finite numbers'):
        HumanImitator(bias_deg=(1.0,))
    person = HumanImitator()
    with pytest.raises(ValueError, match=r'robot_cmd must have shape \(2,\) or \(n, 2\)'):
        person.imitate([0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match=r'robot_cmd values must be finite and in \[0, 1\]'):
        person.imitate([0.5, 1.5])


def test_a_held_error_is_the_same_misjudgement_at_every_posture():
    # hand-worked: thesis angles (90, 90) + (3, -2) deg -> human joints (-3, 92) deg
    person = HumanImitator(error_std_deg=4.0, seed=1)
    held = np.array([3.0, -2.0, 0.1])
    q = person.imitate([0.5, 0.5], error=held, record=False)
    np.testing.assert_allclose(q, [np.deg2rad(-3.0), np.deg2rad(92.0), 0.1], atol=1e-12)
    assert person.statistics()['count'] == 0  # tracking is not counted
    cmds = np.array([[0.3, 0.4], [0.45, 0.6]])
    q = person.imitate(cmds, error=held)
    err = commands.to_normalized('human', q[:, :2]) * 180.0 - cmds * 180.0
    np.testing.assert_allclose(err, [[3.0, -2.0]] * 2, atol=1e-9)
    np.testing.assert_allclose(person.errors_deg, err, atol=1e-12)


def test_drawn_errors_have_the_configured_statistics():
    person = HumanImitator(error_std_deg=4.0, bias_deg=(1.0, -1.0), wrist_std_deg=3.0, seed=4)
    e = np.array([person.draw_error() for _ in range(4000)])
    np.testing.assert_allclose(e[:, :2].mean(axis=0), [1.0, -1.0], atol=5 * 4.0 / np.sqrt(4000))
    np.testing.assert_allclose(e[:, :2].std(axis=0, ddof=1), [4.0, 4.0], rtol=0.06)
    np.testing.assert_allclose(e[:, 2].std(ddof=1), np.deg2rad(3.0), rtol=0.06)
    with pytest.raises(ValueError, match=r'error must be finite with shape \(3,\)'):
        person.imitate([0.5, 0.5], error=[1.0, np.nan, 0.0])
    with pytest.raises(ValueError, match=r'error must be finite with shape \(3,\)'):
        person.imitate([0.5, 0.5], error=[1.0, 2.0])
