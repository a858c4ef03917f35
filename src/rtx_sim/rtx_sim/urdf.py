"""A URDF of each arm, generated from the compiled MuJoCo scene (one source of dimensions).

:func:`describe_arm` reads one arm of a compiled scene (:func:`rtx_sim.scene.build_spec`
then ``MjSpec.compile``): the bodies whose names carry the arm's prefix (``apprentice/``,
``master/``, ``human/``), each body's position and orientation relative to its parent, its
one hinge or slide joint (axis in the body frame, range, damping, the force range of its
actuator, the velocity limit of :data:`rtx_sim.world.VELOCITY_LIMITS`), its mass and
inertia, and its geoms. :func:`arm_urdf` writes that description as URDF text:

* links ``<arm>_<body>`` (``apprentice_upper_arm``), the frames of the MuJoCo bodies;
* joints named as the ``sensor_msgs/JointState`` names (``apprentice_shoulder``): hinge ->
  ``revolute`` (``continuous`` when unlimited), slide -> ``prismatic``; a body without a joint
  hangs on a ``fixed`` joint ``<arm>_<body>_fixed``; the arm's root hangs on the link
  ``world`` by the fixed joint ``world_to_<arm>`` (where the scene's frame puts the arm);
* each rendered geom (geom groups 0 to 2, those MuJoCo draws by default) a ``<visual>`` with
  its colour, each colliding geom a ``<collision>``: box, cylinder and sphere as they are; a
  capsule, which URDF lacks, as a cylinder and two spheres (visuals ``<geom>``,
  ``<geom>_end_a``, ``<geom>_end_b``); an ellipsoid (only in sleeved appearances of the
  person's arm) as a sphere of its largest semi-axis, said in the visual's name suffix
  ``_as_sphere``.

The same description poses the arm (:meth:`ArmDescription.link_poses`,
:meth:`ArmDescription.shape_poses`) from joint positions, which is what a node needs to draw
the arm without TF. ROS-free: no rclpy here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from rtx_sim.scene import _JOINTS, _SCENE_ARMS, SCENES, SceneOptions, build_spec

__all__ = [
    'ArmDescription',
    'Joint',
    'Link',
    'Shape',
    'arm_urdf',
    'describe_arm',
    'matrix_to_quaternion',
    'matrix_to_rpy',
    'scene_arms',
    'to_urdf',
]

#: MuJoCo's default geom colour: a geom with a material and this rgba takes the material's.
_DEFAULT_RGBA = (0.5, 0.5, 0.5, 1.0)
#: Geom groups MuJoCo renders by default (mjvOption.geomgroup): these geoms become visuals.
_VISIBLE_GROUPS = (0, 1, 2)
_SCENE_ALIASES = {'2d': 'scene_2d', '3d': 'scene_3d'}


@dataclass(frozen=True)
class Shape:
    """A primitive of a link: one URDF visual or collision, one marker.

    Attributes
    ----------
    name : str
        The geom's name without the arm prefix, with a suffix for a capsule's end spheres
        (``_end_a``, ``_end_b``) or an ellipsoid drawn as a sphere (``_as_sphere``).
    geom : str
        The MuJoCo geom name (``apprentice/upper_arm_visual``).
    link : str
        The link that carries it.
    kind : {'box', 'cylinder', 'sphere'}
    size : tuple of float
        Box: full extents (x, y, z); cylinder: (radius, length) along its z axis; sphere:
        (radius,); metres.
    origin : numpy.ndarray, shape (4, 4)
        Its pose in the link frame.
    rgba : tuple of float
        Colour and opacity in [0, 1].
    material : str
        The name of its URDF material.
    """

    name: str
    geom: str
    link: str
    kind: str
    size: tuple[float, ...]
    origin: np.ndarray
    rgba: tuple[float, float, float, float]
    material: str


@dataclass(frozen=True)
class Link:
    """A link: a MuJoCo body of the arm (or ``world``), with its inertia if it has mass."""

    name: str
    body: str
    mass: float
    inertial_origin: np.ndarray | None
    inertia: tuple[float, float, float] | None   # principal moments (kg m^2)


@dataclass(frozen=True)
class Joint:
    """A URDF joint between two links.

    Attributes
    ----------
    name : str
        The JointState name for a moving joint (``apprentice_elbow``).
    type : {'fixed', 'revolute', 'continuous', 'prismatic'}
    parent, child : str
        Link names.
    origin : numpy.ndarray, shape (4, 4)
        The child's frame in the parent's at joint position 0.
    axis : numpy.ndarray, shape (3,)
        Unit axis in the child frame (zeros for a fixed joint).
    lower, upper : float
        Range (rad or m); infinite for continuous and fixed joints.
    effort, velocity, damping : float
        Force or torque limit (N, N m), velocity limit (rad/s, m/s), viscous damping.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float = -math.inf
    upper: float = math.inf
    effort: float = 0.0
    velocity: float = 0.0
    damping: float = 0.0


@dataclass(frozen=True)
class ArmDescription:
    """One arm as links, joints and shapes; poses them from joint positions.

    Attributes
    ----------
    name : str
        The arm (``apprentice``); the URDF robot name.
    scene : str
        The scene it was read from (``scene_2d``).
    links : tuple of Link
        ``world`` first, then the arm's bodies, parents before children.
    joints : tuple of Joint
        Parents before children; ``joints[0]`` is ``world_to_<arm>``.
    visuals, collisions : tuple of Shape
    joint_names : tuple of str
        The moving joints, in the order of :meth:`rtx_sim.world.World.joint_names`.
    """

    name: str
    scene: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    visuals: tuple[Shape, ...]
    collisions: tuple[Shape, ...]
    joint_names: tuple[str, ...]

    def link_poses(self, positions: Mapping[str, float]) -> dict[str, np.ndarray]:
        """Return every link's pose in ``world`` by forward kinematics.

        Parameters
        ----------
        positions : mapping of str to float
            A position (rad, m) for each of :attr:`joint_names`; other names are refused.

        Returns
        -------
        dict of str to numpy.ndarray, shape (4, 4)
            Homogeneous transform of each link, ``world`` included (the identity).

        Raises
        ------
        ValueError
            For a missing or unknown joint name, or a value that is not finite.
        """
        unknown = sorted(set(positions) - set(self.joint_names))
        missing = [n for n in self.joint_names if n not in positions]
        if unknown or missing:
            raise ValueError(f'positions must name exactly the joints {list(self.joint_names)};'
                             f' unknown {unknown}, missing {missing}')
        poses = {'world': np.eye(4)}
        for joint in self.joints:
            t = poses[joint.parent] @ joint.origin
            if joint.type != 'fixed':
                q = float(positions[joint.name])
                if not math.isfinite(q):
                    raise ValueError(f'{joint.name} position must be finite, got {q}')
                t = t @ joint_motion(joint.type, joint.axis, q)
            poses[joint.child] = t
        return poses

    def shape_poses(self, positions: Mapping[str, float],
                    shapes: tuple[Shape, ...] | None = None) -> list[np.ndarray]:
        """Return the pose in ``world`` of each visual (or of ``shapes``).

        Parameters
        ----------
        positions : mapping of str to float
            As for :meth:`link_poses`.
        shapes : tuple of Shape, optional
            Default :attr:`visuals`.

        Returns
        -------
        list of numpy.ndarray, shape (4, 4)
            One per shape, in order.
        """
        links = self.link_poses(positions)
        shapes = self.visuals if shapes is None else shapes
        return [links[s.link] @ s.origin for s in shapes]


def joint_motion(kind: str, axis: np.ndarray, q: float) -> np.ndarray:
    """Return the transform of a joint at position ``q`` about (or along) its axis."""
    t = np.eye(4)
    if kind == 'prismatic':
        t[:3, 3] = np.asarray(axis, dtype=float) * q
    else:
        t[:3, :3] = _axis_angle(np.asarray(axis, dtype=float), q)
    return t


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis / np.linalg.norm(axis)
    c, s = math.cos(angle), math.sin(angle)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def _transform(pos, quat) -> np.ndarray:
    t = np.eye(4)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    t[:3, :3] = mat.reshape(3, 3)
    t[:3, 3] = pos
    return t


def matrix_to_rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """Return URDF's roll, pitch, yaw of a rotation matrix: ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    Examples
    --------
    >>> import numpy as np
    >>> [round(v, 6) for v in matrix_to_rpy(np.array([[0., -1, 0], [1, 0, 0], [0, 0, 1]]))]
    [0.0, 0.0, 1.570796]
    """
    r = np.asarray(rot, dtype=float)
    cy = math.hypot(r[0, 0], r[1, 0])
    pitch = math.atan2(-r[2, 0], cy)
    if cy > 1e-12:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    else:   # gimbal lock: pitch +-90 deg, only roll - yaw (or roll + yaw) is defined
        roll = 0.0
        yaw = math.atan2(-r[0, 1], r[1, 1])
    return roll + 0.0, pitch + 0.0, yaw + 0.0   # + 0.0: no -0.0 in the text


def matrix_to_quaternion(rot: np.ndarray) -> tuple[float, float, float, float]:
    """Return the unit quaternion ``(x, y, z, w)`` of a rotation matrix (ROS order)."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(np.asarray(rot, dtype=float)).reshape(9))
    w, x, y, z = q
    return float(x), float(y), float(z), float(w)


def _scene_name(scene: str) -> str:
    name = _SCENE_ALIASES.get(scene, scene)
    if name not in SCENES:
        raise ValueError(f'scene must be one of {SCENES} (or 2d, 3d), got {scene!r}')
    return name


def scene_arms(scene: str) -> tuple[str, ...]:
    """Return the arms of a scene (``scene_2d`` or ``2d``: ``('apprentice', 'human')``)."""
    return tuple(name for name, _ in _SCENE_ARMS[_scene_name(scene)])


def describe_arm(scene: str, arm: str, options: SceneOptions | None = None,
                 model: mujoco.MjModel | None = None) -> ArmDescription:
    """Read one arm of a compiled scene as links, joints and shapes.

    Parameters
    ----------
    scene : str
        One of :data:`rtx_sim.scene.SCENES`, or ``'2d'`` / ``'3d'``.
    arm : str
        One of the scene's arms (:func:`scene_arms`).
    options : SceneOptions, optional
        The appearance of the person's arm matters (its colours, sleeves and, for ``arm2``,
        its lengths); the rest does not.
    model : mujoco.MjModel, optional
        An already compiled model of the scene (the default compiles it).

    Returns
    -------
    ArmDescription

    Raises
    ------
    ValueError
        For an unknown scene or arm, or a body the URDF cannot express (more than one joint,
        a ball or free joint, a hinge whose anchor is not the body origin).
    """
    from rtx_sim.world import VELOCITY_LIMITS  # the one table of velocity limits

    scene = _scene_name(scene)
    kinds = dict(_SCENE_ARMS[scene])
    if arm not in kinds:
        raise ValueError(f'arm must be one of {tuple(kinds)} in {scene}, got {arm!r}')
    if model is None:
        model = build_spec(scene, options or SceneOptions()).compile()
    prefix = f'{arm}/'
    bodies = [b for b in range(1, model.nbody) if model.body(b).name.startswith(prefix)]
    body_ids = set(bodies)

    def link_name(b: int) -> str:
        return f'{arm}_{model.body(b).name[len(prefix):]}'

    order = _JOINTS[kinds[arm]]
    vmax = dict(zip(order, VELOCITY_LIMITS[kinds[arm]], strict=True))
    links = [Link('world', 'world', 0.0, None, None)]
    joints: list[Joint] = []
    for b in bodies:   # MuJoCo numbers parents before children
        parent = int(model.body_parentid[b])
        origin = _transform(model.body_pos[b], model.body_quat[b])
        mass = float(model.body_mass[b])
        links.append(Link(
            link_name(b), model.body(b).name, mass,
            _transform(model.body_ipos[b], model.body_iquat[b]) if mass > 0 else None,
            tuple(float(v) for v in model.body_inertia[b]) if mass > 0 else None))
        parent_link = link_name(parent) if parent in body_ids else 'world'
        njnt = int(model.body_jntnum[b])
        if parent not in body_ids:
            if njnt:
                raise ValueError(f'the root body {model.body(b).name} of {arm} has a joint')
            joints.append(Joint(f'world_to_{arm}', 'fixed', 'world', link_name(b), origin,
                                np.zeros(3)))
            continue
        if njnt == 0:
            joints.append(Joint(f'{link_name(b)}_fixed', 'fixed', parent_link, link_name(b),
                                origin, np.zeros(3)))
            continue
        if njnt > 1:
            raise ValueError(f'body {model.body(b).name} has {njnt} joints; a URDF link has '
                             'one joint')
        j = int(model.body_jntadr[b])
        jtype = int(model.jnt_type[j])
        axis = np.array(model.jnt_axis[j], dtype=float)
        ref = float(model.qpos0[model.jnt_qposadr[j]])
        mj_name = model.joint(j).name[len(prefix):]
        if jtype == mujoco.mjtJoint.mjJNT_HINGE:
            if np.linalg.norm(model.jnt_pos[j]) > 1e-12:
                raise ValueError(f'hinge {model.joint(j).name} is not at its body origin; '
                                 'the URDF needs the anchor at the link frame')
            kind = 'revolute' if model.jnt_limited[j] else 'continuous'
        elif jtype == mujoco.mjtJoint.mjJNT_SLIDE:
            kind = 'prismatic'
        else:
            raise ValueError(f'joint {model.joint(j).name} is a ball or free joint; only hinge '
                             'and slide joints are accepted')
        if ref:   # MuJoCo measures the joint from its reference position
            origin = origin @ joint_motion(kind, axis, -ref)
        lower, upper = (float(v) for v in model.jnt_range[j])
        if kind == 'continuous':
            lower, upper = -math.inf, math.inf
        effort = 0.0
        for a in range(model.nu):
            if model.actuator_trnid[a, 0] == j and model.actuator_forcelimited[a]:
                effort = float(np.max(np.abs(model.actuator_forcerange[a])))
        joints.append(Joint(
            f'{arm}_{mj_name}', kind, parent_link, link_name(b), origin, axis, lower, upper,
            effort, float(vmax.get(mj_name, 0.0)), float(model.dof_damping[model.jnt_dofadr[j]])))

    visuals: list[Shape] = []
    collisions: list[Shape] = []
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if b not in body_ids:
            continue
        shapes = _geom_shapes(model, g, link_name(b), arm, prefix)
        if int(model.geom_group[g]) in _VISIBLE_GROUPS:
            visuals.extend(shapes)
        if model.geom_contype[g] or model.geom_conaffinity[g]:
            collisions.extend(shapes)
    names = tuple(f'{arm}_{j}' for j in order)
    moving = {j.name for j in joints if j.type != 'fixed'}
    if set(names) != moving:
        raise ValueError(f'{arm}: the model\'s joints {sorted(moving)} are not {names}')
    return ArmDescription(arm, scene, tuple(links), tuple(joints), tuple(visuals),
                          tuple(collisions), names)


def _geom_shapes(model: mujoco.MjModel, g: int, link: str, arm: str,
                 prefix: str) -> list[Shape]:
    gname = model.geom(g).name[len(prefix):] or f'geom{g}'
    origin = _transform(model.geom_pos[g], model.geom_quat[g])
    rgba = tuple(round(float(v), 6) for v in model.geom_rgba[g])   # float32 in the model
    matid = int(model.geom_matid[g])
    material = f'{arm}_rgba_' + '_'.join(f'{round(v * 1000):d}' for v in rgba)
    if matid >= 0 and np.allclose(rgba, _DEFAULT_RGBA):
        rgba = tuple(round(float(v), 6) for v in model.mat_rgba[matid])
        material = f'{arm}_{model.material(matid).name[len(prefix):]}'
    size = [float(v) for v in model.geom_size[g]]
    gtype = int(model.geom_type[g])
    full = model.geom(g).name

    def shape(name, kind, dims, pose):
        return Shape(name, full, link, kind, tuple(dims), pose, rgba, material)

    t = mujoco.mjtGeom
    if gtype == t.mjGEOM_BOX:
        return [shape(gname, 'box', [2 * s for s in size], origin)]
    if gtype == t.mjGEOM_SPHERE:
        return [shape(gname, 'sphere', [size[0]], origin)]
    if gtype == t.mjGEOM_CYLINDER:
        return [shape(gname, 'cylinder', [size[0], 2 * size[1]], origin)]
    if gtype == t.mjGEOM_CAPSULE:
        ends = []
        for suffix, sign in (('_end_a', -1.0), ('_end_b', 1.0)):
            offset = np.eye(4)
            offset[2, 3] = sign * size[1]
            ends.append(shape(gname + suffix, 'sphere', [size[0]], origin @ offset))
        return [shape(gname, 'cylinder', [size[0], 2 * size[1]], origin), *ends]
    if gtype == t.mjGEOM_ELLIPSOID:
        return [shape(gname + '_as_sphere', 'sphere', [max(size)], origin)]
    raise ValueError(f'geom {full} is of a type URDF cannot draw ({t(gtype).name}); '
                     'accepted: box, sphere, cylinder, capsule, ellipsoid')


def _num(values) -> str:
    return ' '.join(repr(float(v)) for v in values)


def _origin(parent: ET.Element, t: np.ndarray) -> None:
    ET.SubElement(parent, 'origin', xyz=_num(t[:3, 3]), rpy=_num(matrix_to_rpy(t[:3, :3])))


def _geometry(parent: ET.Element, s: Shape) -> None:
    geometry = ET.SubElement(parent, 'geometry')
    if s.kind == 'box':
        ET.SubElement(geometry, 'box', size=_num(s.size))
    elif s.kind == 'cylinder':
        ET.SubElement(geometry, 'cylinder', radius=repr(s.size[0]), length=repr(s.size[1]))
    else:
        ET.SubElement(geometry, 'sphere', radius=repr(s.size[0]))


def to_urdf(description: ArmDescription) -> str:
    """Write an arm description as URDF text (robot name = the arm).

    Parameters
    ----------
    description : ArmDescription

    Returns
    -------
    str
        The URDF document, with an XML declaration.
    """
    d = description
    robot = ET.Element('robot', name=d.name)
    robot.append(ET.Comment(
        f' Generated by rtx_sim.urdf from the compiled MuJoCo scene {d.scene} (the MJCF is '
        'the one source of the dimensions); do not edit. Capsules are a cylinder and two '
        'spheres. '))
    materials = {}
    for s in d.visuals:
        materials.setdefault(s.material, s.rgba)
    for name, rgba in materials.items():
        ET.SubElement(ET.SubElement(robot, 'material', name=name), 'color', rgba=_num(rgba))
    for link in d.links:
        element = ET.SubElement(robot, 'link', name=link.name)
        if link.mass > 0 and link.inertial_origin is not None and link.inertia is not None:
            inertial = ET.SubElement(element, 'inertial')
            _origin(inertial, link.inertial_origin)
            ET.SubElement(inertial, 'mass', value=repr(link.mass))
            ixx, iyy, izz = link.inertia
            ET.SubElement(inertial, 'inertia', ixx=repr(ixx), ixy='0.0', ixz='0.0',
                          iyy=repr(iyy), iyz='0.0', izz=repr(izz))
        for s in d.visuals:
            if s.link == link.name:
                visual = ET.SubElement(element, 'visual', name=s.name)
                _origin(visual, s.origin)
                _geometry(visual, s)
                ET.SubElement(visual, 'material', name=s.material)
        for s in d.collisions:
            if s.link == link.name:
                collision = ET.SubElement(element, 'collision', name=s.name)
                _origin(collision, s.origin)
                _geometry(collision, s)
    for joint in d.joints:
        element = ET.SubElement(robot, 'joint', name=joint.name, type=joint.type)
        _origin(element, joint.origin)
        ET.SubElement(element, 'parent', link=joint.parent)
        ET.SubElement(element, 'child', link=joint.child)
        if joint.type == 'fixed':
            continue
        ET.SubElement(element, 'axis', xyz=_num(joint.axis))
        limit = {'effort': repr(joint.effort), 'velocity': repr(joint.velocity)}
        if joint.type != 'continuous':
            limit.update(lower=repr(joint.lower), upper=repr(joint.upper))
        ET.SubElement(element, 'limit', limit)
        ET.SubElement(element, 'dynamics', damping=repr(joint.damping))
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding='unicode') + '\n'


def arm_urdf(scene: str, arm: str, options: SceneOptions | None = None) -> str:
    """Return the URDF of one arm of a scene, generated from its compiled MuJoCo model.

    Parameters
    ----------
    scene : str
        One of :data:`rtx_sim.scene.SCENES` (``scene_2d``, ``scene_3d``), or ``2d`` / ``3d``.
    arm : str
        One of the scene's arms: 2D ``apprentice``, ``human``; 3D ``apprentice``, ``master``.
    options : SceneOptions, optional
        The person's arm's appearance (default ``skin``).

    Returns
    -------
    str
        URDF text: robot ``arm``, links ``<arm>_<body>``, joints named as the JointState
        names, the arm on the link ``world`` by a fixed joint.

    Examples
    --------
    >>> text = arm_urdf('scene_2d', 'human')
    >>> '<joint name="human_elbow" type="revolute">' in text
    True
    """
    return to_urdf(describe_arm(scene, arm, options))
