"""The simulated world: MuJoCo scenes with the RTX apprentice, a master and cameras.

:class:`World` loads one of the scene files in ``models/`` (``scene_2d``: apprentice RTX and a
person's arm, one ceiling camera over each; ``scene_3d``: master and apprentice RTX, one
oblique camera at a person's eye position over each), applies the :class:`SceneOptions`
(arm appearance of thesis Fig. 6.29, distractor objects, lighting, a noisy background,
image size) through MuJoCo's ``MjSpec`` editing, and offers named physics queries
(positions, velocities, hand and elbow points), position targets with velocity limits,
kinematic teleports and grey offscreen rendering.
"""

from __future__ import annotations

from dataclasses import dataclass
import logging
import math
from pathlib import Path
import types
from typing import Any

import cv2
import mujoco
import numpy as np

from rtx_sim import commands

__all__ = [
    'APPEARANCES',
    'CONTROL_PERIOD',
    'DISTRACTORS',
    'LIGHTINGS',
    'MODELS_DIR',
    'SCENES',
    'SceneOptions',
    'VELOCITY_LIMITS',
    'World',
    'scene_path',
]

_LOG = logging.getLogger(__name__)

MODELS_DIR = Path(__file__).resolve().parent / 'models'
SCENES = ('scene_2d', 'scene_3d')
APPEARANCES = ('skin', 'grey', 'black', 'arm2')
DISTRACTORS = ('none', 'outside', 'inside')
LIGHTINGS = ('normal', 'dim', 'bright')
#: Control period (s): one call of ``World.step()`` without argument.
CONTROL_PERIOD = 0.01

_SCENE_ARMS: dict[str, tuple[tuple[str, str], ...]] = {
    'scene_2d': (('apprentice', 'rtx'), ('human', 'human')),
    'scene_3d': (('apprentice', 'rtx'), ('master', 'rtx')),
}
_JOINTS = {
    'rtx': ('zed', 'shoulder', 'elbow', 'yaw', 'gripper'),
    'human': ('shoulder', 'elbow', 'wrist'),
}
_UNITS = {'zed': 'm', 'gripper': 'm'}
#: Velocity limit (SI per second) of every joint: the setpoint of each position actuator moves
#: towards its target at most this fast, so a move across the workspace takes about 1 s.
VELOCITY_LIMITS: dict[str, tuple[float, ...]] = {
    'rtx': (0.6, 3.5, 4.0, 4.0, 0.15),
    'human': (3.0, 4.0, 4.0),
}
#: Surface (z, m) on which distractors stand, per camera that looks down at one; the others
#: (master_side, horizontal) get none.
_SURFACE_Z = {
    'apprentice_overhead': 0.0,
    'human_overhead': 0.75,
    'master_oblique': 0.0,
    'apprentice_oblique': 0.0,
}

# Appearance of the person's arm (thesis Fig. 6.29). Colours are linear RGB in [0, 1].
_SKIN = (0.70, 0.52, 0.42)
_APPEARANCE: dict[str, dict[str, Any]] = {
    'skin': {'skin': _SKIN, 'sleeve': None, 'sleeve_geoms': (), 'length': 1.0, 'girth': 1.0},
    'grey': {
        'skin': _SKIN, 'sleeve': (0.38, 0.38, 0.39), 'length': 1.0, 'girth': 1.0,
        'sleeve_geoms': ('upper_sleeve', 'upper_fold_1', 'upper_fold_2', 'upper_fold_3',
                         'lower_sleeve', 'lower_fold_1', 'lower_fold_2', 'cuff'),
    },
    'black': {
        'skin': _SKIN, 'sleeve': (0.07, 0.07, 0.08), 'length': 1.0, 'girth': 1.0,
        'sleeve_geoms': ('upper_sleeve', 'upper_fold_1', 'upper_fold_2', 'upper_fold_3',
                         'lower_sleeve', 'lower_fold_1', 'lower_fold_2', 'cuff'),
    },
    # a second person: 10 % longer and 12 % thinner, darker skin, a short navy sleeve
    'arm2': {
        'skin': (0.55, 0.40, 0.32), 'sleeve': (0.16, 0.19, 0.32), 'length': 1.10,
        'girth': 0.88, 'sleeve_geoms': ('upper_sleeve', 'upper_fold_1', 'upper_fold_2'),
    },
}
_ALL_SLEEVE_GEOMS = _APPEARANCE['grey']['sleeve_geoms']
_LIGHT_SCALE = {'normal': 1.0, 'dim': 0.55, 'bright': 1.45}
# Normalised image positions (u / width, v / height) of distractors outside the arms'
# envelope (image corners), the same for every camera.
_OUTSIDE_UV = ((0.07, 0.10), (0.93, 0.10), (0.95, 0.93))
# Postures (normalised commands) whose hand positions place distractors inside the envelope.
_INSIDE_CMDS = ((0.25, 0.85), (0.55, 0.55), (0.40, 1.0))


def scene_path(scene: str) -> Path:
    """Return the MJCF file of a scene.

    Parameters
    ----------
    scene : str
        One of :data:`SCENES`.

    Returns
    -------
    pathlib.Path
        The scene file inside the installed package.

    Examples
    --------
    >>> scene_path('scene_2d').name
    'scene_2d.xml'
    """
    if scene not in SCENES:
        raise ValueError(f'scene must be one of {SCENES}, got {scene!r}')
    return MODELS_DIR / f'{scene}.xml'


@dataclass(frozen=True)
class SceneOptions:
    """Options of a scene.

    Parameters
    ----------
    appearance : {'skin', 'grey', 'black', 'arm2'}
        The person's arm (thesis Fig. 6.29): bare skin, a grey sleeve, a black sleeve, or a
        second person with other proportions (10 % longer, 12 % thinner, short sleeve). Used
        by scenes with a human arm, validated always.
    distractors : {'none', 'outside', 'inside'}
        Extra objects on the surface under the arm: none, in the image corners outside the
        arm's envelope, or under the arm inside its envelope (sec. 6.6, robustness to
        structured noise).
    lighting : {'normal', 'dim', 'bright'}
        Scale of all lights: 1.0, 0.55 or 1.45.
    noisy_background : bool
        Give the floor and table a blotchy random texture (seeded by ``seed``).
    width, height : int
        Camera image size in pixels (256 x 192 gives the 12 x 16 eye with 16 x 16 blocks).
    seed : int
        Seed of the random parts of the scene (distractor shades, background texture).
    antialias : bool
        Render with 4-sample multisample antialiasing. Off by default: on a CPU renderer it
        costs more than half of a frame's render time, and the eye, which averages blocks
        of pixels, hardly sees it (over the 97 teaching images of the 2D scene its 12 x 16
        values change by 0.0003 on average and 0.035 at most).
    """

    appearance: str = 'skin'
    distractors: str = 'none'
    lighting: str = 'normal'
    noisy_background: bool = False
    width: int = 256
    height: int = 192
    seed: int = 0
    antialias: bool = False

    def __post_init__(self) -> None:
        if self.appearance not in APPEARANCES:
            raise ValueError(
                f'appearance must be one of {APPEARANCES}, got {self.appearance!r}')
        if self.distractors not in DISTRACTORS:
            raise ValueError(
                f'distractors must be one of {DISTRACTORS}, got {self.distractors!r}')
        if self.lighting not in LIGHTINGS:
            raise ValueError(f'lighting must be one of {LIGHTINGS}, got {self.lighting!r}')
        for name in ('noisy_background', 'antialias'):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(
                    f'{name} must be a bool, got {type(getattr(self, name)).__name__}')
        for name in ('width', 'height', 'seed'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f'{name} must be an int, got {type(value).__name__}')
        for name in ('width', 'height'):
            value = getattr(self, name)
            if not 8 <= value <= 4096:
                raise ValueError(f'{name} must be in [8, 4096] pixels, got {value}')
        if self.seed < 0:
            raise ValueError(f'seed must be >= 0, got {self.seed}')


@dataclass(frozen=True)
class _Arm:
    name: str
    kind: str
    ros_names: tuple[str, ...]
    qadr: np.ndarray
    dadr: np.ndarray
    act: np.ndarray
    limits: np.ndarray
    vmax: np.ndarray
    slots: slice
    hand_site: int
    elbow_site: int


class World:
    """A MuJoCo scene with arms, position targets and offscreen cameras.

    Parameters
    ----------
    scene : {'scene_2d', 'scene_3d'}
        The scene: 2D (apprentice RTX and a person's arm, cameras ``apprentice_overhead`` and
        ``human_overhead``) or 3D (master and apprentice RTX, cameras ``master_oblique`` and
        ``apprentice_oblique``).
    options : SceneOptions, optional
        Appearance, distractors, lighting, background, image size, seed.
    control_period : float, optional
        Duration (s) of one control period, the default step; a multiple of the 2 ms physics
        time step.

    Notes
    -----
    Each joint is driven by a MuJoCo position actuator (stiffness and damping in the model
    file, force limits). Its setpoint moves towards the target at most at the joint's velocity
    limit (:data:`VELOCITY_LIMITS`), updated once per control period: the rate limiter of the
    drives. Joint names follow ROS ``JointState`` names: ``<arm>_<joint>`` (e.g.
    ``apprentice_elbow``); MuJoCo names are ``<arm>/<joint>``.

    Examples
    --------
    >>> world = World('scene_2d')
    >>> world.arms
    ('apprentice', 'human')
    >>> world.set_command('apprentice', [0.5, 1.0])
    >>> t = world.step(1.5)
    >>> world.at_target('apprentice')
    True
    >>> world.close()
    """

    def __init__(
        self,
        scene: str = 'scene_2d',
        options: SceneOptions | None = None,
        control_period: float = CONTROL_PERIOD,
    ) -> None:
        path = scene_path(scene)
        if options is None:
            options = SceneOptions()
        if not isinstance(options, SceneOptions):
            raise TypeError(f'options must be a SceneOptions, got {type(options).__name__}')
        self.scene = scene
        self.options = options
        self._renderer: mujoco.Renderer | None = None
        self._closed = False

        spec = mujoco.MjSpec.from_file(str(path))
        arm_table = _SCENE_ARMS[scene]
        if any(kind == 'human' for _, kind in arm_table):
            self._apply_appearance(spec, options.appearance)
        self._apply_lighting(spec, options.lighting)
        if options.noisy_background:
            self._apply_background(spec, options.seed)
        # the offscreen buffer only ever holds this World's camera images: one of exactly
        # their size renders the same pixels as the scene's larger default buffer for about
        # 30 % less CPU (every frame clears and multisamples the whole buffer)
        spec.visual.global_.offwidth = options.width
        spec.visual.global_.offheight = options.height
        spec.visual.quality.offsamples = 4 if options.antialias else 0
        model = spec.compile()
        timestep = model.opt.timestep
        control_period = float(control_period)
        substeps = round(control_period / timestep) if math.isfinite(control_period) else 0
        if substeps < 1 or abs(substeps * timestep - control_period) > 1e-9:
            raise ValueError(
                f'control_period must be a positive multiple of the physics time step '
                f'{timestep} s, got {control_period}')
        self.control_period = float(control_period)
        self._substeps = substeps
        self._spec = spec
        self.model = model
        self.data = mujoco.MjData(model)
        self._build_arms(arm_table)
        self.reset()
        if options.distractors != 'none':
            self._add_distractors(options.distractors, options.seed)

    # ------------------------------------------------------------------ construction
    @staticmethod
    def _apply_appearance(spec: mujoco.MjSpec, appearance: str) -> None:
        look = _APPEARANCE[appearance]
        spec.material('human/skin').rgba = [*look['skin'], 1.0]
        if look['sleeve'] is not None:
            spec.material('human/sleeve').rgba = [*look['sleeve'], 1.0]
        for name in _ALL_SLEEVE_GEOMS:
            geom = spec.geom(f'human/{name}')
            if name in look['sleeve_geoms']:
                geom.group = 2
            else:
                spec.delete(geom)
        length, girth = look['length'], look['girth']
        if length == 1.0 and girth == 1.0:
            return
        for body_name in ('forearm', 'hand'):
            body = spec.body(f'human/{body_name}')
            body.pos = [body.pos[0] * length, body.pos[1], body.pos[2]]
        for site_name in ('elbow', 'hand'):
            site = spec.site(f'human/{site_name}')
            site.pos = [site.pos[0] * length, site.pos[1], site.pos[2]]
        human = spec.body('human/shoulder')
        for geom in human.find_all(mujoco.mjtObj.mjOBJ_GEOM):
            if not np.isnan(geom.fromto[0]):
                ft = np.array(geom.fromto, dtype=float)
                ft[[0, 3]] *= length
                geom.fromto = ft
                geom.size = [geom.size[0] * girth, geom.size[1], geom.size[2]]
            elif geom.type == mujoco.mjtGeom.mjGEOM_SPHERE:
                geom.size = [geom.size[0] * girth, 0.0, 0.0]
                geom.pos = [geom.pos[0] * length, geom.pos[1], geom.pos[2]]
            else:
                geom.size = [geom.size[0] * length, geom.size[1] * girth,
                             geom.size[2] * girth]
                geom.pos = [geom.pos[0] * length, geom.pos[1] * girth, geom.pos[2]]

    @staticmethod
    def _apply_lighting(spec: mujoco.MjSpec, lighting: str) -> None:
        scale = _LIGHT_SCALE[lighting]
        if scale == 1.0:
            return
        head = spec.visual.headlight
        head.ambient = np.asarray(head.ambient) * scale
        head.diffuse = np.asarray(head.diffuse) * scale
        for light in spec.lights:
            light.diffuse = np.asarray(light.diffuse) * scale

    @staticmethod
    def _apply_background(spec: mujoco.MjSpec, seed: int) -> None:
        rng = np.random.default_rng(seed)
        size = 256
        # periodic blotches (low-pass filtered white noise, so tiles join without seams) plus
        # a fine grain
        white = np.fft.fft2(rng.standard_normal((size, size)))
        freq = np.fft.fftfreq(size)
        lowpass = np.exp(-(freq[:, None] ** 2 + freq[None, :] ** 2) / (2.0 * (5.0 / size) ** 2))
        blotch = np.real(np.fft.ifft2(white * lowpass))
        blotch = (blotch - blotch.min()) / (np.ptp(blotch) + 1e-12)
        grain = rng.random((size, size))
        field = 0.70 + 0.24 * blotch + 0.06 * grain
        rgb = np.repeat(np.clip(field * 255.0, 0, 255).astype(np.uint8)[:, :, None], 3, axis=2)
        tex = spec.add_texture(name='noisy_background', type=mujoco.mjtTexture.mjTEXTURE_2D,
                               width=size, height=size, nchannel=3)
        tex.data = rgb.tobytes()
        for mat in spec.materials:
            if mat.name in ('floor', 'table'):
                mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = 'noisy_background'
                mat.texrepeat = [0.7, 0.7]
                mat.texuniform = True
                mat.rgba = [1.0, 1.0, 1.0, 1.0]

    def _build_arms(self, table: tuple[tuple[str, str], ...]) -> None:
        m = self.model
        arms: dict[str, _Arm] = {}
        start = 0
        for name, kind in table:
            joints = _JOINTS[kind]
            jids = [m.joint(f'{name}/{j}').id for j in joints]
            acts = [m.actuator(f'{name}/{j}').id for j in joints]
            n = len(joints)
            arms[name] = _Arm(
                name=name,
                kind=kind,
                ros_names=tuple(f'{name}_{j}' for j in joints),
                qadr=np.array([m.jnt_qposadr[j] for j in jids]),
                dadr=np.array([m.jnt_dofadr[j] for j in jids]),
                act=np.array(acts),
                limits=np.array([m.jnt_range[j] for j in jids], dtype=float),
                vmax=np.array(VELOCITY_LIMITS[kind], dtype=float),
                slots=slice(start, start + n),
                hand_site=m.site(f'{name}/hand').id,
                elbow_site=m.site(f'{name}/elbow').id,
            )
            start += n
        self._arms = arms
        self._act_all = np.concatenate([a.act for a in arms.values()])
        self._vmax_all = np.concatenate([a.vmax for a in arms.values()])
        self._targets = np.zeros(start)
        self._setpoints = np.zeros(start)

    def _add_distractors(self, where: str, seed: int) -> None:
        rng = np.random.default_rng(seed)
        spec = self._spec
        w, h = self.options.width, self.options.height
        points: list[np.ndarray] = []
        for cam in self.camera_names:
            if cam not in _SURFACE_Z:
                continue   # a camera that does not look down at a surface (master_side)
            z = _SURFACE_Z[cam]
            if where == 'outside':
                uvs = [(u * w, v * h) for u, v in _OUTSIDE_UV]
            else:
                arm = cam.split('_')[0]
                kind = self._arms[arm].kind
                saved = self.joint_positions(arm)
                uvs = []
                for cmd in _INSIDE_CMDS:
                    q = saved.copy()
                    idx = self._command_indices(arm, 2)
                    q[idx] = commands.to_joint(kind, cmd)
                    self.set_joint_positions(arm, q)
                    uvs.append(self.project(cam, self.hand_position(arm)))
                self.set_joint_positions(arm, saved)
            for u, v in uvs:
                points.append(self._backproject(cam, u, v, z))
        shapes = ('cup', 'book', 'ball')
        for i, p in enumerate(points):
            shape = shapes[i % len(shapes)]
            grey = float(rng.uniform(0.35, 0.6))
            yaw = float(rng.uniform(0.0, np.pi))
            body = spec.worldbody.add_body(name=f'distractor_{i}',
                                           quat=[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
            common = {'contype': 0, 'conaffinity': 0, 'rgba': [grey, grey, grey * 0.95, 1.0]}
            if shape == 'cup':
                body.pos = [p[0], p[1], p[2] + 0.045]
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.04, 0.045, 0.0],
                              **common)
            elif shape == 'book':
                body.pos = [p[0], p[1], p[2] + 0.015]
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.07, 0.015],
                              **common)
            else:
                body.pos = [p[0], p[1], p[2] + 0.04]
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.04, 0.0, 0.0],
                              **common)
        qpos, qvel = self.data.qpos.copy(), self.data.qvel.copy()
        ctrl = self.data.ctrl.copy()
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:], self.data.qvel[:], self.data.ctrl[:] = qpos, qvel, ctrl
        mujoco.mj_forward(self.model, self.data)

    def _backproject(self, camera: str, u: float, v: float, z: float) -> np.ndarray:
        cid = self._camera_id(camera)
        pos = self.data.cam_xpos[cid]
        rot = self.data.cam_xmat[cid].reshape(3, 3)
        f = self._focal(cid)
        w, h = self.options.width, self.options.height
        ray_cam = np.array([(u - 0.5 * w) / f, -(v - 0.5 * h) / f, -1.0])
        ray = rot @ ray_cam
        s = (z - pos[2]) / ray[2]
        return pos + s * ray

    # ------------------------------------------------------------------ arms
    @property
    def arms(self) -> tuple[str, ...]:
        """Names of the arms in the scene, e.g. ``('apprentice', 'human')``."""
        return tuple(self._arms)

    def _arm(self, arm: str) -> _Arm:
        try:
            return self._arms[arm]
        except (KeyError, TypeError):
            raise ValueError(f'arm must be one of {self.arms}, got {arm!r}') from None

    def arm_kind(self, arm: str) -> str:
        """Return ``'rtx'`` or ``'human'`` for an arm.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        str
            The kind of the arm.
        """
        return self._arm(arm).kind

    def joint_names(self, arm: str) -> tuple[str, ...]:
        """Return the ROS ``JointState`` names of an arm's joints, e.g. ``apprentice_zed``.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        tuple of str
            RTX: ``<arm>_zed, _shoulder, _elbow, _yaw, _gripper``; human:
            ``human_shoulder, human_elbow, human_wrist``.
        """
        return self._arm(arm).ros_names

    def joint_limits(self, arm: str) -> np.ndarray:
        """Return the joint ranges (rad or m).

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        numpy.ndarray, shape (n, 2)
            Lower and upper limit of each joint.
        """
        return self._arm(arm).limits.copy()

    def velocity_limits(self, arm: str) -> np.ndarray:
        """Return the joint velocity limits (rad/s or m/s).

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Maximum setpoint speed of each joint.
        """
        return self._arm(arm).vmax.copy()

    def _check_q(self, a: _Arm, q: object, what: str) -> np.ndarray:
        arr = np.asarray(q, dtype=float)
        n = len(a.ros_names)
        if arr.shape != (n,):
            raise ValueError(
                f'{what} for arm {a.name!r} must have shape ({n},) for joints {a.ros_names}, '
                f'got shape {arr.shape}')
        for name, value in zip(a.ros_names, arr, strict=True):
            if not math.isfinite(value):
                raise ValueError(f'{name} {what} must be finite, got {value}')
        return arr

    def set_targets(self, arm: str, q: object) -> None:
        """Set the position targets of an arm's joints.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.
        q : array_like, shape (n,)
            Targets in SI units (rad, m), in the order of :meth:`joint_names`.

        Raises
        ------
        ValueError
            For a wrong shape, a NaN or infinite value, or a target outside its joint's
            range; the message names the joint, the value and the range.
        """
        a = self._arm(arm)
        arr = self._check_q(a, q, 'target')
        for name, value, (lo, hi) in zip(a.ros_names, arr, a.limits, strict=True):
            if not lo - 1e-9 <= value <= hi + 1e-9:
                unit = _UNITS.get(name.rsplit('_', 1)[1], 'rad')
                raise ValueError(
                    f'{name} target {value:.6g} {unit} is outside its range '
                    f'[{lo:.6g}, {hi:.6g}] {unit}')
        self._targets[a.slots] = np.clip(arr, a.limits[:, 0], a.limits[:, 1])

    def targets(self, arm: str) -> np.ndarray:
        """Return the current position targets of an arm.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Targets (SI) in the order of :meth:`joint_names`.
        """
        return self._targets[self._arm(arm).slots].copy()

    def _command_indices(self, arm: str, k: int) -> list[int]:
        names = _JOINTS[self._arm(arm).kind]
        idx = [names.index('shoulder'), names.index('elbow')]
        if k == 3:
            idx.append(names.index('zed'))
        return idx

    def set_command(self, arm: str, cmd: object) -> None:
        """Set targets from a normalised thesis command.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.
        cmd : array_like, shape (2,) or (3,)
            (shoulder, elbow) or, for an RTX, (shoulder, elbow, z) in [0, 1]
            (:func:`rtx_sim.commands.to_joint`). Other joints keep their targets.

        Raises
        ------
        ValueError
            For a wrong shape, a value outside [0, 1], or a posture outside the joint ranges.
        """
        a = self._arm(arm)
        c = np.asarray(cmd, dtype=float)
        if c.ndim != 1:
            raise ValueError(f'cmd must be one command of shape (2,) or (3,), got {c.shape}')
        q_part = commands.to_joint(a.kind, c)
        q = self._targets[a.slots].copy()
        q[self._command_indices(arm, c.shape[0])] = q_part
        self.set_targets(arm, q)

    # ------------------------------------------------------------------ time
    def reset(self, keyframe: str = 'home') -> None:
        """Put every arm in a keyframe of its model (``'home'`` or ``'park'``), at rest.

        Parameters
        ----------
        keyframe : {'home', 'park'}
            The keyframe of each robot model.
        """
        m, d = self.model, self.data
        positions = {name: self.keyframe_positions(name, keyframe) for name in self._arms}
        mujoco.mj_resetData(m, d)
        for a in self._arms.values():
            d.qpos[a.qadr] = positions[a.name]
            self._targets[a.slots] = positions[a.name]
        self._setpoints[:] = self._targets
        d.ctrl[self._act_all] = self._setpoints
        mujoco.mj_forward(m, d)

    def keyframe_positions(self, arm: str, keyframe: str = 'home') -> np.ndarray:
        """Return an arm's joint positions in a keyframe of its model.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.
        keyframe : {'home', 'park'}
            RTX home: zed 0.85 m, arm to the side, elbow bent 45 deg; RTX park: zed 0.8 m,
            shoulder -90 deg, elbow 0. Person: home arm to the side, elbow bent 45 deg; park
            forearm across the front.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Joint positions (SI) in the order of :meth:`joint_names`.
        """
        a = self._arm(arm)
        if keyframe not in ('home', 'park'):
            raise ValueError(f"keyframe must be one of ('home', 'park'), got {keyframe!r}")
        key = self.model.key(f'{a.name}/{keyframe}').id
        return self.model.key_qpos[key][a.qadr].copy()

    def step(self, duration: float | None = None) -> float:
        """Advance the physics.

        Parameters
        ----------
        duration : float, optional
            Simulated time (s) to advance, rounded to whole control periods; default one
            control period.

        Returns
        -------
        float
            The simulated time after the step.
        """
        if duration is None:
            n = 1
        else:
            duration = float(duration)
            if not math.isfinite(duration) or duration < 0.0:
                raise ValueError(f'duration must be a finite number >= 0 s, got {duration}')
            n = round(duration / self.control_period)
        m, d = self.model, self.data
        max_delta = self._vmax_all * self.control_period
        for _ in range(n):
            delta = np.clip(self._targets - self._setpoints, -max_delta, max_delta)
            self._setpoints += delta
            d.ctrl[self._act_all] = self._setpoints
            mujoco.mj_step(m, d, nstep=self._substeps)
        if n:
            mujoco.mj_forward(m, d)
        return float(d.time)

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return float(self.data.time)

    def warnings(self) -> dict[str, int]:
        """Return MuJoCo's warning counters that are not zero.

        Returns
        -------
        dict of str to int
            E.g. ``{'mjWARN_BADQACC': 1}``; empty when the simulation has been clean.
        """
        out = {}
        for name, value in mujoco.mjtWarning.__members__.items():
            if name == 'mjNWARNING':
                continue
            count = int(self.data.warning[int(value)].number)
            if count:
                out[name] = count
        return out

    # ------------------------------------------------------------------ state
    def joint_positions(self, arm: str) -> np.ndarray:
        """Return an arm's joint positions.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Positions (rad, m) in the order of :meth:`joint_names`.

        Examples
        --------
        >>> world = World('scene_2d')
        >>> world.joint_positions('human').round(4).tolist()  # the home keyframe
        [0.0, 0.7854, 0.0]
        >>> world.close()
        """
        return self.data.qpos[self._arm(arm).qadr].copy()

    def joint_velocities(self, arm: str) -> np.ndarray:
        """Return an arm's joint velocities.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Velocities (rad/s, m/s) in the order of :meth:`joint_names`.
        """
        return self.data.qvel[self._arm(arm).dadr].copy()

    def set_joint_positions(self, arm: str, q: object) -> np.ndarray:
        """Teleport an arm kinematically (velocities zero) and update the kinematics.

        Used by processes that only show an arm whose dynamics run elsewhere (a camera that
        follows ``joint_states``). Targets and setpoints follow the new positions.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.
        q : array_like, shape (n,)
            Joint positions (SI); values just outside the ranges (as measured positions can
            be) are clipped.

        Returns
        -------
        numpy.ndarray, shape (n,)
            The positions actually set, after clipping.
        """
        a = self._arm(arm)
        arr = np.clip(self._check_q(a, q, 'position'), a.limits[:, 0], a.limits[:, 1])
        d = self.data
        d.qpos[a.qadr] = arr
        d.qvel[a.dadr] = 0.0
        self._targets[a.slots] = arr
        self._setpoints[a.slots] = arr
        d.ctrl[a.act] = arr
        mujoco.mj_forward(self.model, d)
        return arr

    def at_target(self, arm: str, tol: float = 0.01, vel_tol: float = 0.05) -> bool:
        """Tell whether an arm has settled at its targets.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.
        tol : float, optional
            Largest position error of every joint (rad or m).
        vel_tol : float, optional
            Largest speed of every joint (rad/s or m/s).

        Returns
        -------
        bool
            True when every joint is within ``tol`` of its target and slower than ``vel_tol``.
        """
        a = self._arm(arm)
        err = np.abs(self.data.qpos[a.qadr] - self._targets[a.slots])
        vel = np.abs(self.data.qvel[a.dadr])
        return bool(np.all(err <= tol) and np.all(vel <= vel_tol))

    def hand_position(self, arm: str) -> np.ndarray:
        """Return the hand point of an arm in the world frame.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        numpy.ndarray, shape (3,)
            Position (m). RTX: the top of the wrist on the yaw axis (site ``hand``); person:
            the back of the palm.

        Examples
        --------
        >>> world = World('scene_3d')
        >>> world.hand_position('master').round(3).tolist()  # home: (L + L cos 45, L sin 45)
        [0.433, 0.179, 1.125]
        >>> world.close()
        """
        return self.data.site_xpos[self._arm(arm).hand_site].copy()

    def elbow_position(self, arm: str) -> np.ndarray:
        """Return the elbow point of an arm in the world frame.

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.

        Returns
        -------
        numpy.ndarray, shape (3,)
            Position (m) on top of the elbow axis (site ``elbow``).
        """
        return self.data.site_xpos[self._arm(arm).elbow_site].copy()

    # ------------------------------------------------------------------ cameras
    @property
    def camera_names(self) -> tuple[str, ...]:
        """Names of the scene's cameras."""
        return tuple(self.model.camera(i).name for i in range(self.model.ncam))

    def _camera_id(self, camera: str) -> int:
        if camera not in self.camera_names:
            raise ValueError(f'camera must be one of {self.camera_names}, got {camera!r}')
        return self.model.camera(camera).id

    def _focal(self, cid: int) -> float:
        fovy = math.radians(float(self.model.cam_fovy[cid]))
        return 0.5 * self.options.height / math.tan(0.5 * fovy)

    def project(self, camera: str, point3: object) -> Any:
        """Project world points into a camera's image.

        Parameters
        ----------
        camera : str
            One of :attr:`camera_names`.
        point3 : array_like, shape (3,) or (n, 3)
            Points in the world frame (m).

        Returns
        -------
        tuple of float or numpy.ndarray, shape (n, 2)
            Pixel coordinates ``(u, v)``: u to the right, v down, (0, 0) at the top-left
            corner of the top-left pixel (pixel centres at half-integers).

        Notes
        -----
        Pinhole model of MuJoCo's camera: ``f = (H / 2) / tan(fovy / 2)``,
        ``u = W / 2 + f x_c / (-z_c)``, ``v = H / 2 - f y_c / (-z_c)`` with ``(x_c, y_c, z_c)``
        the point in the camera frame (the camera looks along its -z axis).

        Examples
        --------
        >>> world = World('scene_2d')
        >>> u, v = world.project('apprentice_overhead', world.hand_position('apprentice'))
        >>> 0 < u < 256 and 0 < v < 192
        True
        >>> world.close()
        """
        cid = self._camera_id(camera)
        p = np.asarray(point3, dtype=float)
        if p.shape[-1:] != (3,) or p.ndim not in (1, 2):
            raise ValueError(f'point3 must have shape (3,) or (n, 3), got shape {p.shape}')
        pos = self.data.cam_xpos[cid]
        rot = self.data.cam_xmat[cid].reshape(3, 3)
        pc = (np.atleast_2d(p) - pos) @ rot
        if np.any(pc[:, 2] >= 0.0):
            raise ValueError(f'point3 must lie in front of camera {camera!r}')
        f = self._focal(cid)
        u = 0.5 * self.options.width + f * pc[:, 0] / -pc[:, 2]
        v = 0.5 * self.options.height - f * pc[:, 1] / -pc[:, 2]
        uv = np.stack([u, v], axis=1)
        if p.ndim == 1:
            return float(uv[0, 0]), float(uv[0, 1])
        return uv

    def _get_renderer(self) -> mujoco.Renderer:
        if self._closed:
            raise RuntimeError('this World is closed')
        if self._renderer is None:
            try:
                self._renderer = mujoco.Renderer(
                    self.model, height=self.options.height, width=self.options.width)
            except Exception as exc:  # noqa: BLE001 - any GL failure means the same thing
                raise RuntimeError(
                    'could not create an offscreen OpenGL context for rendering '
                    f'({type(exc).__name__}: {exc}); set MUJOCO_GL=egl (GPU or Mesa EGL) or '
                    'MUJOCO_GL=osmesa (software) in the environment before mujoco is '
                    'imported') from exc
        return self._renderer

    def render(self, camera: str) -> np.ndarray:
        """Render a camera's grey image offscreen.

        Parameters
        ----------
        camera : str
            One of :attr:`camera_names`.

        Returns
        -------
        numpy.ndarray, shape (height, width), dtype uint8
            Luma (ITU-R BT.601) of the rendered colour image: dark arm, light background.

        Raises
        ------
        ValueError
            For an unknown camera.
        RuntimeError
            Where no OpenGL context can be made (the message says to set ``MUJOCO_GL``).

        Examples
        --------
        >>> world = World('scene_2d')
        >>> img = world.render('apprentice_overhead')
        >>> img.shape, img.dtype.name
        ((192, 256), 'uint8')
        >>> world.close()
        """
        cid = self._camera_id(camera)
        renderer = self._get_renderer()
        renderer.update_scene(self.data, camera=cid)
        rgb = renderer.render()
        return cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)

    def close(self) -> None:
        """Release the renderer (its GL context). The World cannot render afterwards."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self._closed = True

    def __enter__(self) -> World:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: types.TracebackType | None) -> None:
        self.close()

    def __del__(self) -> None:  # best effort: free the GL context
        try:
            renderer = getattr(self, '_renderer', None)
            if renderer is not None:
                renderer.close()
        except Exception:  # noqa: BLE001
            _LOG.debug('renderer close failed at garbage collection', exc_info=True)
