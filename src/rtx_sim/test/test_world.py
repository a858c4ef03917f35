import math

import mujoco
import numpy as np
import pytest

from rtx_sim import SCENES, SceneOptions, World, commands
from rtx_sim.imitation import HUMAN_LIMITS
from rtx_sim.world import MODELS_DIR

DEG = math.pi / 180.0


@pytest.fixture(scope='module')
def world2d():
    w = World('scene_2d')
    yield w
    w.close()


def test_arms_and_names():
    w2 = World('scene_2d')
    assert w2.arms == ('apprentice', 'human')
    assert w2.arm_kind('apprentice') == 'rtx' and w2.arm_kind('human') == 'human'
    assert w2.joint_names('apprentice') == (
        'apprentice_zed', 'apprentice_shoulder', 'apprentice_elbow', 'apprentice_yaw',
        'apprentice_gripper')
    assert w2.joint_names('human') == ('human_shoulder', 'human_elbow', 'human_wrist')
    assert set(w2.camera_names) == {'apprentice_overhead', 'human_overhead'}
    w3 = World('scene_3d')
    assert w3.arms == ('apprentice', 'master')
    assert w3.joint_names('master')[0] == 'master_zed'
    assert set(w3.camera_names) == {'master_oblique', 'apprentice_oblique', 'master_side',
                                    'apprentice_side'}
    w2.close()
    w3.close()


def test_rtx_limits_are_the_design_facts(world2d):
    # DESIGN.md facts table: zed 0..925 mm, shoulder +-90, elbow -180..+151, yaw +-110 deg,
    # gripper 0..90 mm
    expected = np.array([[0.0, 0.925], [-90 * DEG, 90 * DEG], [-180 * DEG, 151 * DEG],
                         [-110 * DEG, 110 * DEG], [0.0, 0.09]])
    np.testing.assert_allclose(world2d.joint_limits('apprentice'), expected, atol=1e-7)
    assert world2d.joint_limits('human').shape == (3, 2)
    np.testing.assert_allclose(world2d.joint_limits('human'), HUMAN_LIMITS, atol=1e-7)
    v = world2d.velocity_limits('apprentice')
    assert v.shape == (5,) and np.all(v > 0)


def test_park_keyframe_is_the_design_park():
    w = World('scene_3d')
    w.reset('park')
    # DESIGN.md: park pose zed 800 mm, shoulder -90 deg, elbow 0
    np.testing.assert_allclose(w.joint_positions('master')[:3], [0.8, -90 * DEG, 0.0],
                               atol=1e-7)
    np.testing.assert_allclose(w.keyframe_positions('apprentice', 'park')[:3],
                               [0.8, -90 * DEG, 0.0], atol=1e-7)
    np.testing.assert_allclose(w.targets('master'), w.joint_positions('master'))
    # home: thesis shoulder 90 deg (to the side), elbow 135 deg
    home = w.keyframe_positions('master', 'home')
    np.testing.assert_allclose(home[1:3], commands.to_joint('rtx', [0.5, 0.75]), atol=1e-7)
    with pytest.raises(ValueError, match=r"keyframe must be one of \('home', 'park'\), "
                                         r"got 'rest'"):
        w.keyframe_positions('master', 'rest')
    w.close()


def test_bad_arguments():
    with pytest.raises(ValueError, match=r"scene must be one of \('scene_2d', 'scene_3d'\), "
                                         r"got 'scene_4d'"):
        World('scene_4d')
    with pytest.raises(ValueError, match=r"appearance must be one of \('skin', 'grey', "
                                         r"'black', 'arm2'\), got 'purple'"):
        SceneOptions(appearance='purple')
    with pytest.raises(ValueError, match=r"distractors must be one of"):
        SceneOptions(distractors='many')
    with pytest.raises(ValueError, match=r"lighting must be one of"):
        SceneOptions(lighting='dark')
    with pytest.raises(TypeError, match='options must be a SceneOptions, got dict'):
        World('scene_2d', options={'appearance': 'skin'})
    for period in (0.003, float('nan'), 0.0):
        with pytest.raises(ValueError, match='control_period must be a positive multiple of '
                                             'the physics time step 0.002 s'):
            World('scene_2d', control_period=period)


def test_bad_targets(world2d):
    w = world2d
    with pytest.raises(ValueError, match=r"arm must be one of \('apprentice', 'human'\), "
                                         r"got 'master'"):
        w.set_targets('master', [0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r'apprentice_elbow target 3 rad is outside its range '
                                         r'\[-3.14159, 2.63545\] rad'):
        w.set_targets('apprentice', [0.5, 0.0, 3.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r'apprentice_zed target 1 m is outside its range '
                                         r'\[0, 0.925\] m'):
        w.set_targets('apprentice', [1.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match='human_wrist target must be finite, got nan'):
        w.set_targets('human', [0.0, 0.5, float('nan')])
    with pytest.raises(ValueError, match=r"target for arm 'human' must have shape \(3,\)"):
        w.set_targets('human', [0.0, 0.5])
    # elbow command 0.1 = 18 deg between the links: beyond the RTX's 151 deg bend
    with pytest.raises(ValueError, match=r'apprentice_elbow target 2.82743 rad is outside'):
        w.set_command('apprentice', [0.5, 0.1])
    with pytest.raises(ValueError, match=r'cmd values must lie in \[0, 1\]'):
        w.set_command('human', [0.5, -0.2])
    with pytest.raises(ValueError, match=r'duration must be a finite number >= 0 s, got -1.0'):
        w.step(-1.0)
    # nothing above changed the targets
    np.testing.assert_allclose(w.targets('apprentice'), w.joint_positions('apprentice'),
                               atol=1e-6)


@pytest.mark.parametrize('scene', SCENES)
def test_scene_steps_under_random_commands_without_warnings(scene):
    opts = SceneOptions(distractors='inside', appearance='arm2')
    w = World(scene, opts)
    rng = np.random.default_rng(7)
    for _ in range(8):
        for arm in w.arms:
            lim = w.joint_limits(arm)
            w.set_targets(arm, rng.uniform(lim[:, 0], lim[:, 1]))
        w.step(0.25)
    assert w.time == pytest.approx(2.0, abs=1e-9)
    assert w.warnings() == {}
    for i in range(int(mujoco.mjtWarning.mjNWARNING)):
        assert w.data.warning[i].number == 0
    assert np.all(np.isfinite(w.data.qpos)) and np.all(np.isfinite(w.data.qvel))
    w.close()


@pytest.mark.parametrize('scene, arm, start, end', [
    ('scene_2d', 'apprentice', (0.05, 0.25), (0.70, 1.0)),
    ('scene_2d', 'human', (0.70, 1.0), (0.05, 0.25)),
    ('scene_3d', 'master', (0.05, 0.25, 0.0), (0.95, 1.0, 1.0)),
])
def test_move_across_workspace_settles_in_about_a_second(scene, arm, start, end):
    w = World(scene)
    w.set_command(arm, start)
    w.step(3.0)
    assert w.at_target(arm)
    t0 = w.time
    w.set_command(arm, end)
    assert not w.at_target(arm)
    vmax = w.velocity_limits(arm)
    peak = np.zeros_like(vmax)
    while not w.at_target(arm, tol=0.01) and w.time - t0 < 5.0:
        w.step()
        peak = np.maximum(peak, np.abs(w.joint_velocities(arm)))
    settle = w.time - t0
    assert 0.3 < settle < 2.0  # simulated seconds: physics, not wall time
    assert np.all(peak <= 1.25 * vmax)
    q = w.joint_positions(arm)
    names = [n.split('_', 1)[1] for n in w.joint_names(arm)]
    reached = [q[names.index('shoulder')], q[names.index('elbow')]]
    if len(end) == 3:
        reached.append(q[names.index('zed')])
    np.testing.assert_allclose(commands.to_normalized(w.arm_kind(arm), reached), end,
                               atol=0.01)
    w.close()


def test_step_and_time(world2d):
    t0 = world2d.time
    assert world2d.step() == pytest.approx(t0 + 0.01)
    assert world2d.step(0.5) == pytest.approx(t0 + 0.51)
    assert world2d.time == pytest.approx(t0 + 0.51)


def test_teleport_and_forward_kinematics(world2d):
    # hand site from the RTX dimensions: links 0.2535 m, upper arm 0.33 m + zed above the
    # floor, forearm 0.08 m lower, hand body 0.03 m below it, site 0.055 m above the hand
    w = world2d
    q = np.array([0.4, 0.3, 1.1, -0.2, 0.05])
    got = w.set_joint_positions('apprentice', q)
    np.testing.assert_array_equal(got, q)
    np.testing.assert_allclose(w.joint_positions('apprentice'), q)
    np.testing.assert_array_equal(w.joint_velocities('apprentice'), 0.0)
    a, b, L = q[1], q[1] + q[2], 0.2535
    hand = [L * math.cos(a) + L * math.cos(b), L * math.sin(a) + L * math.sin(b),
            0.33 + q[0] - 0.08 - 0.03 + 0.055]
    np.testing.assert_allclose(w.hand_position('apprentice'), hand, atol=1e-9)
    np.testing.assert_allclose(w.elbow_position('apprentice'),
                               [L * math.cos(a), L * math.sin(a), 0.33 + q[0] + 0.03], atol=1e-9)
    assert w.at_target('apprentice')
    # clipped, and says so by returning what was set
    got = w.set_joint_positions('apprentice', [0.5, 0.0, 0.0, 0.0, 0.0905])
    assert got[4] == pytest.approx(0.09)
    # human: upper arm 0.29 m, forearm 0.25 m, hand site 0.05 m into the palm
    qh = np.array([0.3, 0.9, 0.1])
    w.set_joint_positions('human', qh)
    c = np.cumsum(qh)
    base = np.array([0.0, 2.0, 0.85])
    expect = base + [0.29 * math.cos(c[0]) + 0.25 * math.cos(c[1]) + 0.05 * math.cos(c[2]),
                     0.29 * math.sin(c[0]) + 0.25 * math.sin(c[1]) + 0.05 * math.sin(c[2]),
                     0.02]
    np.testing.assert_allclose(w.hand_position('human'), expect, atol=1e-9)


def test_models_load_alone_with_keyframes():
    for path in ('umi_rtx/umi_rtx.xml', 'human_arm/human_arm.xml'):
        m = mujoco.MjModel.from_xml_path(str(MODELS_DIR / path))
        names = {m.key(i).name for i in range(m.nkey)}
        assert names == {'home', 'park'}
        d = mujoco.MjData(m)
        for i in range(m.nkey):
            mujoco.mj_resetDataKeyframe(m, d, i)
            mujoco.mj_step(m, d, nstep=200)
            assert all(d.warning[k].number == 0 for k in range(int(mujoco.mjtWarning.mjNWARNING)))


def test_backproject_inverts_project_on_the_distractor_surfaces():
    # law: a pixel's ray meets the plane z at the point that projects back onto the pixel
    from rtx_sim import render
    from rtx_sim.scene import _SURFACE_Z
    for scene in SCENES:
        with World(scene, SceneOptions(width=160, height=120)) as w:
            for cam in w.camera_names:
                if cam not in _SURFACE_Z:
                    continue
                cid = w.model.camera(cam).id
                for u, v in ((10.0, 15.0), (80.0, 60.0), (150.5, 110.25)):
                    p = render.backproject(w.model, w.data, cid, 160, 120, u, v,
                                           _SURFACE_Z[cam])
                    assert p[2] == pytest.approx(_SURFACE_Z[cam], abs=1e-12)
                    np.testing.assert_allclose(w.project(cam, p), (u, v), atol=1e-9)


def test_the_appearance_table_is_shared_and_is_what_scene_options_accept():
    # rtx_sim.world re-exports scene's table (one object): a look added to it for a while
    # (as experiments.appearance does) is a valid appearance, and invalid once removed
    from rtx_sim import scene, world
    assert world._APPEARANCE is scene._APPEARANCE
    assert world.APPEARANCES == scene.APPEARANCES == ('skin', 'grey', 'black', 'arm2')
    world._APPEARANCE['test_look'] = dict(world._APPEARANCE['skin'])
    try:
        assert SceneOptions(appearance='test_look').appearance == 'test_look'
    finally:
        world._APPEARANCE.pop('test_look')
    with pytest.raises(ValueError, match="appearance must be one of .*got 'test_look'"):
        SceneOptions(appearance='test_look')


#: Postures at the corners and the middle of the 3D teaching range (shoulder, elbow, z).
_CORNERS_3D = ([0.1, 0.3, 0.05], [0.9, 0.95, 0.95], [0.5, 0.5, 0.5], [0.1, 0.95, 0.95],
               [0.9, 0.3, 0.05])


def test_no_3d_camera_sees_the_other_robot():
    """Each camera of one RTX renders the same image whatever the other RTX does."""
    w = World('scene_3d')
    try:
        for cams, other in ((('master_oblique', 'master_side'), 'apprentice'),
                            (('apprentice_oblique', 'apprentice_side'), 'master')):
            images = {cam: [] for cam in cams}
            for cmd in _CORNERS_3D:
                w.set_command(other, cmd)
                w.set_joint_positions(other, w.targets(other))
                for cam in cams:
                    images[cam].append(w.render(cam))
            for cam in cams:
                for image in images[cam][1:]:
                    np.testing.assert_array_equal(image, images[cam][0], err_msg=cam)
    finally:
        w.close()


def test_the_apprentice_s_3d_cameras_see_it_as_the_master_s_see_the_master():
    """Same posture, same view: the apprentice's images are the master's (one model reads
    both); a different posture gives a different image (the check can fail)."""
    w = World('scene_3d')
    try:
        for cmd in _CORNERS_3D[:3]:
            for arm in ('master', 'apprentice'):
                w.set_command(arm, cmd)
                w.set_joint_positions(arm, w.targets(arm))
            for own, master in (('apprentice_oblique', 'master_oblique'),
                                ('apprentice_side', 'master_side')):
                diff = np.abs(w.render(own).astype(float) - w.render(master).astype(float))
                assert diff.mean() < 0.1, (own, cmd, diff.mean())
        w.set_command('apprentice', [0.5, 0.9, 0.2])
        w.set_joint_positions('apprentice', w.targets('apprentice'))
        for own, master in (('apprentice_oblique', 'master_oblique'),
                            ('apprentice_side', 'master_side')):
            diff = np.abs(w.render(own).astype(float) - w.render(master).astype(float))
            assert diff.mean() > 1.0, own
    finally:
        w.close()
