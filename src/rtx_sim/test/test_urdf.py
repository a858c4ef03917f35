"""The arms' URDF: parsed on its own and checked against World and MuJoCo's kinematics.

The forward kinematics here reads only the URDF text (xml.etree, its own rpy and axis-angle
matrices), so it checks the generated file, not rtx_sim.urdf's own pose functions.
"""
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from rtx_sim import SceneOptions, World
from rtx_sim.scene import build_spec
from rtx_sim.urdf import arm_urdf, describe_arm, matrix_to_quaternion, scene_arms

CASES = [('scene_2d', 'apprentice'), ('scene_2d', 'human'), ('scene_3d', 'apprentice'),
         ('scene_3d', 'master')]


def _floats(text):
    return np.array([float(v) for v in text.split()])


def _rpy(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _origin(element):
    t = np.eye(4)
    o = element.find('origin')
    if o is not None:
        t[:3, :3] = _rpy(*_floats(o.get('rpy', '0 0 0')))
        t[:3, 3] = _floats(o.get('xyz', '0 0 0'))
    return t


def _rotation(axis, angle):
    # Rodrigues, written out element by element
    x, y, z = axis / np.linalg.norm(axis)
    c, s, v = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array([[c + x * x * v, x * y * v - z * s, x * z * v + y * s],
                     [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
                     [z * x * v - y * s, z * y * v + x * s, c + z * z * v]])


def _urdf_fk(root, q):
    """Link poses in the frame of the link 'world' from the URDF's joints alone."""
    joints = {j.find('child').get('link'): j for j in root.findall('joint')}
    poses = {'world': np.eye(4)}

    def pose(link):
        if link not in poses:
            j = joints[link]
            t = pose(j.find('parent').get('link')) @ _origin(j)
            if j.get('type') != 'fixed':
                axis = _floats(j.find('axis').get('xyz'))
                motion = np.eye(4)
                if j.get('type') == 'prismatic':
                    motion[:3, 3] = axis * q[j.get('name')]
                else:
                    motion[:3, :3] = _rotation(axis, q[j.get('name')])
                t = t @ motion
            poses[link] = t
        return poses[link]

    for link in root.findall('link'):
        pose(link.get('name'))
    return poses


@pytest.fixture(scope='module')
def worlds():
    made = {scene: World(scene) for scene in ('scene_2d', 'scene_3d')}
    yield made
    for w in made.values():
        w.close()


@pytest.mark.parametrize(('scene', 'arm'), CASES)
def test_joints_equal_the_worlds(worlds, scene, arm):
    world = worlds[scene]
    root = ET.fromstring(arm_urdf(scene, arm))
    assert root.tag == 'robot' and root.get('name') == arm
    moving = [j for j in root.findall('joint') if j.get('type') != 'fixed']
    assert [j.get('name') for j in moving] == list(world.joint_names(arm))
    m = world.model
    for j, (lo, hi) in zip(moving, world.joint_limits(arm), strict=True):
        mj = m.joint(f'{arm}/' + j.get('name')[len(arm) + 1:])
        expected = 'prismatic' if mj.type[0] == mujoco.mjtJoint.mjJNT_SLIDE else 'revolute'
        assert j.get('type') == expected
        assert np.array_equal(_floats(j.find('axis').get('xyz')), mj.axis)
        limit = j.find('limit')
        assert float(limit.get('lower')) == lo and float(limit.get('upper')) == hi
        assert float(limit.get('velocity')) > 0 and float(limit.get('effort')) > 0
    # hand-checked values from the MJCF: the RTX zed is a slide of 0..0.925 m along z
    if arm != 'human':
        zed = moving[0]
        assert (zed.get('type'), zed.find('limit').get('upper')) == ('prismatic', '0.925')
        assert _floats(zed.find('axis').get('xyz')).tolist() == [0.0, 0.0, 1.0]
    # every link is a MuJoCo body of the arm, named <arm>_<body>; world hangs the root
    bodies = {m.body(b).name for b in range(m.nbody) if m.body(b).name.startswith(arm + '/')}
    links = {link.get('name') for link in root.findall('link')}
    assert links == {'world'} | {f'{arm}_' + b.split('/', 1)[1] for b in bodies}
    fixed = [j for j in root.findall('joint') if j.get('type') == 'fixed']
    assert [j.find('parent').get('link') for j in fixed] == ['world']


@pytest.mark.parametrize(('scene', 'arm'), CASES)
def test_urdf_kinematics_equal_mujocos(scene, arm):
    root = ET.fromstring(arm_urdf(scene, arm))
    model = build_spec(scene, SceneOptions()).compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    moving = [j for j in root.findall('joint') if j.get('type') != 'fixed']
    for _ in range(20):
        q = {}
        for j in moving:
            lo, hi = float(j.find('limit').get('lower')), float(j.find('limit').get('upper'))
            q[j.get('name')] = rng.uniform(lo, hi)
            mj = model.joint(f'{arm}/' + j.get('name')[len(arm) + 1:])
            data.qpos[mj.qposadr[0]] = q[j.get('name')]
        mujoco.mj_kinematics(model, data)
        poses = _urdf_fk(root, q)
        for b in range(1, model.nbody):
            name = model.body(b).name
            if not name.startswith(arm + '/'):
                continue
            t = poses[f'{arm}_' + name.split('/', 1)[1]]
            np.testing.assert_allclose(t[:3, 3], data.xpos[b], rtol=0, atol=1e-9)
            np.testing.assert_allclose(t[:3, :3], data.xmat[b].reshape(3, 3), rtol=0,
                                       atol=1e-9)
        # the visuals: a box, cylinder or sphere where MuJoCo puts the geom of that name
        for link in root.findall('link'):
            for visual in link.findall('visual'):
                name = visual.get('name')
                if name.endswith(('_end_a', '_end_b')):
                    continue
                g = model.geom(f'{arm}/{name}').id
                t = poses[link.get('name')] @ _origin(visual)
                np.testing.assert_allclose(t[:3, 3], data.geom_xpos[g], atol=1e-9, rtol=0)
                np.testing.assert_allclose(t[:3, :3], data.geom_xmat[g].reshape(3, 3),
                                           atol=1e-9, rtol=0)


@pytest.mark.parametrize(('scene', 'arm'), CASES)
def test_every_geom_has_a_visual_of_its_size_and_colour(scene, arm):
    root = ET.fromstring(arm_urdf(scene, arm))
    model = build_spec(scene, SceneOptions()).compile()
    visuals = {v.get('name'): v for link in root.findall('link')
               for v in link.findall('visual')}
    colours = {m.get('name'): _floats(m.find('color').get('rgba'))
               for m in root.findall('material')}
    rendered = [g for g in range(model.ngeom)
                if model.geom(g).name.startswith(arm + '/') and model.geom_group[g] <= 2]
    assert rendered
    for g in rendered:
        name = model.geom(g).name.split('/', 1)[1]
        geometry = visuals[name].find('geometry')[0]
        size = model.geom_size[g]
        kind = model.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            assert geometry.tag == 'box'
            np.testing.assert_allclose(_floats(geometry.get('size')), 2 * size)
        elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            assert geometry.tag == 'sphere' and float(geometry.get('radius')) == size[0]
        else:   # cylinder, or a capsule's cylinder with a sphere at each end
            assert geometry.tag == 'cylinder'
            assert float(geometry.get('radius')) == size[0]
            assert float(geometry.get('length')) == 2 * size[1]
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                for end in ('_end_a', '_end_b'):
                    assert visuals[name + end].find('geometry')[0].tag == 'sphere'
        matid = model.geom_matid[g]
        rgba = model.mat_rgba[matid] if matid >= 0 else model.geom_rgba[g]
        colour = colours[visuals[name].find('material').get('name')]
        np.testing.assert_allclose(colour, rgba, atol=1e-6)
    # the RTX's collision boxes are collisions, not visuals
    collisions = [c.get('name') for link in root.findall('link')
                  for c in link.findall('collision')]
    if arm != 'human':
        assert 'column_collision' in collisions and 'column_collision' not in visuals
        assert 'column_visual' in visuals and 'column_visual' not in collisions
    else:
        assert collisions == []


def test_hand_worked_positions():
    # the 3D master at home-like joint positions, worked out from the MJCF by hand:
    # zed 0.5 m: carriage at 0.33 + 0.5 m; shoulder 90 deg: the forearm's origin is 0.2535 m
    # along +y, 0.08 m lower; elbow 0: the hand 0.2535 m further, 0.03 m lower
    d = describe_arm('3d', 'master')
    poses = d.link_poses({'master_zed': 0.5, 'master_shoulder': math.pi / 2,
                          'master_elbow': 0.0, 'master_yaw': 0.0, 'master_gripper': 0.02})
    np.testing.assert_allclose(poses['master_carriage'][:3, 3], [0, 0, 0.83], atol=1e-12)
    np.testing.assert_allclose(poses['master_forearm'][:3, 3], [0, 0.2535, 0.75], atol=1e-12)
    np.testing.assert_allclose(poses['master_hand'][:3, 3], [0, 0.507, 0.72], atol=1e-12)
    # the moving jaw: 0.034 m towards -y of the hand, 0.155 m lower, +0.02 m along the slide
    # (+y of the hand, which the shoulder turned to -x)
    np.testing.assert_allclose(poses['master_moving_jaw'][:3, 3],
                               [0.034 - 0.02, 0.507, 0.72 - 0.155], atol=1e-12)
    # the 3D apprentice stands 4 m along x
    a = describe_arm('scene_3d', 'apprentice')
    assert a.joints[0].name == 'world_to_apprentice'
    np.testing.assert_allclose(a.joints[0].origin[:3, 3], [4, 0, 0])
    assert scene_arms('2d') == ('apprentice', 'human')


def test_bad_input_is_refused_with_the_accepted_values():
    with pytest.raises(ValueError, match=r"arm must be one of \('apprentice', 'human'\)"):
        arm_urdf('scene_2d', 'master')
    with pytest.raises(ValueError, match='scene must be one of'):
        arm_urdf('scene_4d', 'apprentice')
    d = describe_arm('2d', 'human')
    with pytest.raises(ValueError, match=r"unknown \['human_knee'\]"):
        d.link_poses({'human_shoulder': 0, 'human_elbow': 0, 'human_wrist': 0,
                      'human_knee': 0})
    with pytest.raises(ValueError, match='human_elbow position must be finite'):
        d.link_poses({'human_shoulder': 0, 'human_elbow': math.nan, 'human_wrist': 0})


def test_matrix_to_quaternion_is_ros_order():
    x, y, z, w = matrix_to_quaternion(np.array([[0., -1, 0], [1, 0, 0], [0, 0, 1]]))
    np.testing.assert_allclose([x, y, z, w], [0, 0, math.sqrt(0.5), math.sqrt(0.5)])


def test_docstring_examples_run():
    import doctest

    import rtx_sim.urdf
    assert doctest.testmod(rtx_sim.urdf).failed == 0
