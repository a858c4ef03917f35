"""The simulated world: physics of a compiled scene and its named queries.

:class:`World` loads one of the scenes of :mod:`rtx_sim.scene` (``scene_2d``: apprentice RTX
and a person's arm, one ceiling camera over each; ``scene_3d``: master and apprentice RTX,
one oblique camera at a person's eye position over each) with its :class:`SceneOptions`,
compiles it, and owns the physics: the arm table (joint, actuator and site ids), position
targets with velocity limits (:data:`VELOCITY_LIMITS`, one :data:`CONTROL_PERIOD` per
step), kinematic teleports, and named queries (joint positions and velocities, hand and
elbow points, at-target, keyframes, warnings). Its cameras (``project``, ``render``) are
thin wrappers of :mod:`rtx_sim.render`; it places the distractor objects from its own
queries and recompiles.

The names of :mod:`rtx_sim.scene` that callers have always taken from here
(:data:`SCENES`, :data:`APPEARANCES`, :class:`SceneOptions`, :func:`scene_path`, ...) are
exported from this module too.
"""

from __future__ import annotations

from dataclasses import dataclass
import logging
import math
import types
from typing import Any

import mujoco
import numpy as np

from rtx_sim import commands
from rtx_sim import render as _render
from rtx_sim.scene import (  # noqa: F401 - private tables: callers read them from here
    _APPEARANCE,
    _INSIDE_CMDS,
    _JOINTS,
    _OUTSIDE_UV,
    _SCENE_ARMS,
    _SURFACE_Z,
    APPEARANCES,
    DISTRACTORS,
    LIGHTINGS,
    MODELS_DIR,
    SCENES,
    SceneOptions,
    add_distractors,
    build_spec,
    scene_path,
)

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

#: Control period (s): one call of ``World.step()`` without argument.
CONTROL_PERIOD = 0.01

_UNITS = {'zed': 'm', 'gripper': 'm'}
#: Velocity limit (SI per second) of every joint: the setpoint of each position actuator moves
#: towards its target at most this fast, so a move across the workspace takes about 1 s.
VELOCITY_LIMITS: dict[str, tuple[float, ...]] = {
    'rtx': (0.6, 3.5, 4.0, 4.0, 0.15),
    'human': (3.0, 4.0, 4.0),
}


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
        if options is None:
            options = SceneOptions()
        spec = build_spec(scene, options)   # checks the scene, then the options' type
        self.scene = scene
        self.options = options
        self._closed = False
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
        self._build_arms(_SCENE_ARMS[scene])
        self.reset()
        if options.distractors != 'none':
            self._add_distractors(options.distractors, options.seed)
        # made after the distractors' recompile: it renders the final model
        self._renderer = _render.GreyRenderer(self.model, options.width, options.height)

    # ------------------------------------------------------------------ construction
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
        spec = self._spec
        add_distractors(spec, self._distractor_points(where), seed)
        qpos, qvel = self.data.qpos.copy(), self.data.qvel.copy()
        ctrl = self.data.ctrl.copy()
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:], self.data.qvel[:], self.data.ctrl[:] = qpos, qvel, ctrl
        mujoco.mj_forward(self.model, self.data)

    def _distractor_points(self, where: str) -> list[np.ndarray]:
        """Points on the surface under each camera where the distractors stand."""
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
        return points

    def _backproject(self, camera: str, u: float, v: float, z: float) -> np.ndarray:
        return _render.backproject(self.model, self.data, self._camera_id(camera),
                                   self.options.width, self.options.height, u, v, z)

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

    def command(self, arm: str, k: int) -> np.ndarray:
        """Return the normalised thesis command of an arm's present posture.

        The inverse of :meth:`set_command` for the arm's positions (not its targets), clipped
        to [0, 1].

        Parameters
        ----------
        arm : str
            One of :attr:`arms`.
        k : {2, 3}
            (shoulder, elbow), or (shoulder, elbow, z) for an RTX.

        Returns
        -------
        numpy.ndarray, shape (k,)

        Examples
        --------
        >>> world = World('scene_2d')
        >>> world.set_command('human', [0.3, 0.6])
        >>> _ = world.set_joint_positions('human', world.targets('human'))
        >>> world.command('human', 2).round(6).tolist()
        [0.3, 0.6]
        """
        kind = self._arm(arm).kind
        if k not in (2, 3) or (k == 3 and kind != 'rtx'):
            raise ValueError(f'k must be 2, or 3 for an RTX arm; got {k} for a {kind} arm')
        q = self.joint_positions(arm)[self._command_indices(arm, k)]
        return np.clip(commands.to_normalized(kind, q), 0.0, 1.0)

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
        return _render.camera_names(self.model)

    def _camera_id(self, camera: str) -> int:
        return _render.camera_id(self.model, camera)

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
        uv = _render.project(self.model, self.data, cid, self.options.width,
                             self.options.height, np.atleast_2d(p))
        if p.ndim == 1:
            return float(uv[0, 0]), float(uv[0, 1])
        return uv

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
        if self._closed:
            raise RuntimeError('this World is closed')
        return self._renderer.render(self.data, cid)

    def close(self) -> None:
        """Release the renderer (its GL context). The World cannot render afterwards."""
        self._renderer.close()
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
