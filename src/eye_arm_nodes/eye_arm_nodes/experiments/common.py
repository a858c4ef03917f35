"""Shared machinery of the chapter-6 experiments: data sets, fits, errors, figures.

The 2D and 3D image-command pairs are made as the node graph makes them, but without
processes: the robot takes each teaching pose (:func:`rtx_sim.poses.teaching_poses`), the
master copies it (a person with :class:`rtx_sim.HumanImitator` in 2D; in 3D a second RTX
running the same command list, exactly by default, as the thesis' "copy" program does), the
master camera renders and the eye (:class:`rtx_sim.Eye`) reduces the image.  The only difference
from the graph is that the master is placed kinematically at its imitated posture instead of
being driven there by its actuators (the graph waits until it is still, so the posture is
the same within the settle tolerance).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import logging
import time
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from eye_arm_nodes.experiments.progress import status  # noqa: E402
from fuzzy_core.eye_arm import EyeArmModel, make_model  # noqa: E402
from fuzzy_core.eye_arm import cross_validate as fuzzy_cross_validate  # noqa: E402
from rtx_sim import Eye, HumanImitator, SceneOptions, World, commands, poses  # noqa: E402

__all__ = [
    'EARLIER_MASTER_VIEW',
    'NO_FIGURE',
    'VERDICTS',
    'CameraView',
    'DataSet',
    'ExperimentConfig',
    'Result',
    'collect_2d',
    'collect_3d',
    'cross_validate',
    'arm_reach',
    'errors_si',
    'fit_and_score',
    'learning_curve',
    'length_normalised',
    'look_at_matrix',
    'render_3d',
    'scale_about',
    'shoulder_pixel_2d',
    'split_mask',
    'two_views',
]

_LOG = logging.getLogger(__name__)

#: The verdict of a row whose thesis statement gives no figure or no claim to judge by.
NO_FIGURE = 'no figure to compare'
#: Verdicts of a claim row, in the report's order.
VERDICTS = ('yes', 'partly', 'no', NO_FIGURE)

#: Normalised command -> thesis degrees (shoulder, elbow).
DEG = 180.0
#: Normalised z -> millimetres of column travel.
Z_MM = 1000.0 * (commands.ZED_STROKE_3D[1] - commands.ZED_STROKE_3D[0])


@dataclass
class ExperimentConfig:
    """Settings shared by every experiment.

    Attributes
    ----------
    quick : bool
        Few poses and few classic epochs (for tests); the claims are then not meaningful.
    seed : int
        Seed of poses, imitation errors and weight initialisation.
    error_std_deg : float
        Imitation error of the 2D master (the person) per joint (deg), as the graph's
        default (4 deg).
    copy_error_std_deg : float
        Error (deg of the normalised command scale, 1 = 180 deg, on z as on the angles)
        with which the 3D master, a second RTX, copies the robot's commands.  Default 0:
        in the thesis' listing (Appendix, ``behavior == 6``, "a 'copy' program running on
        a second robot") the master runs the same stored command list as the apprentice,
        so it copies exactly and the 3D protocol has no human judgement in it (sec. 6.7).
    classic_epochs : int
        Batch epochs of the classic model (8000 in the thesis).
    n_poses_2d, n_test_2d : int
        Teaching poses and held-out poses in 2D (97 and 9 in the thesis).
    n_poses_3d, n_test_3d : int
        3D (175 training examples in the thesis: 190 poses, 15 held out).
    """

    quick: bool = False
    seed: int = 0
    error_std_deg: float = 4.0
    copy_error_std_deg: float = 0.0
    classic_epochs: int = 8000
    n_poses_2d: int = 97
    n_test_2d: int = 9
    n_poses_3d: int = 190
    n_test_3d: int = 15

    def __post_init__(self) -> None:
        """Shrink the sizes in quick mode and validate."""
        if self.quick:
            self.classic_epochs = min(self.classic_epochs, 300)
            self.n_poses_2d = min(self.n_poses_2d, 24)
            self.n_test_2d = min(self.n_test_2d, 4)
            self.n_poses_3d = min(self.n_poses_3d, 30)
            self.n_test_3d = min(self.n_test_3d, 5)
        for name in ('error_std_deg', 'copy_error_std_deg'):
            value = float(getattr(self, name))
            if not np.isfinite(value) or value < 0:
                raise ValueError(f'{name} must be a finite number >= 0, got '
                                 f'{getattr(self, name)}')
        for name in ('n_poses_2d', 'n_poses_3d'):
            if getattr(self, name) < 4:
                raise ValueError(f'{name} must be >= 4, got {getattr(self, name)}')
        for name, total in (('n_test_2d', self.n_poses_2d), ('n_test_3d', self.n_poses_3d)):
            if not 1 <= getattr(self, name) <= total - 2:
                raise ValueError(f'{name} must be in [1, {total - 2}], got '
                                 f'{getattr(self, name)}')
        if self.classic_epochs < 1:
            raise ValueError(f'classic_epochs must be >= 1, got {self.classic_epochs}')


@dataclass
class DataSet:
    """Image-command pairs of one condition.

    Attributes
    ----------
    X : numpy.ndarray, shape (p, m)
        Eye images, flattened, in [0, 1] (1 = black).
    Y : numpy.ndarray, shape (p, n)
        The robot's commands (the targets of the thesis protocol).
    H : numpy.ndarray, shape (p, n)
        The master's actual posture as commands (robot command plus imitation error).
    train : numpy.ndarray of bool, shape (p,)
        True for training pairs, False for held-out ones.
    shape : tuple of int
        Eye image shape (rows, cols).
    images : numpy.ndarray of uint8, shape (p, H, W)
        The camera images.
    joints : tuple of str
        Output names.
    """

    X: np.ndarray
    Y: np.ndarray
    H: np.ndarray
    train: np.ndarray
    shape: tuple[int, int]
    images: np.ndarray
    joints: tuple[str, ...] = ('shoulder', 'elbow')

    def subset(self, mask: np.ndarray) -> DataSet:
        """Return the pairs where ``mask`` is true (same fields)."""
        return DataSet(self.X[mask], self.Y[mask], self.H[mask], self.train[mask], self.shape,
                       self.images[mask], self.joints)


@dataclass
class Result:
    """One experiment's outcome, for the report.

    Attributes
    ----------
    name : str
        Short identifier (``--only`` name).
    title : str
        Section title.
    claims : list of dict
        Each ``{'claim', 'measured', 'agree', 'why'}``: the thesis' claim, our measurement
        (text generated from ``figures``), one of :data:`VERDICTS` (``'yes'``,
        ``'partly'``, ``'no'``, or :data:`NO_FIGURE` where the thesis gives nothing to judge
        the measurement by), and why.
    figures : dict
        Every number of the section (goes to ``figures.json``).
    images : list of str
        PNG file names written in the output folder.
    seconds : float
        Wall time of the experiment.
    """

    name: str
    title: str
    claims: list[dict] = field(default_factory=list)
    figures: dict = field(default_factory=dict)
    images: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def claim(self, claim: str, measured: str, agree: str, why: str = '') -> None:
        """Add a claim / measurement / verdict row."""
        if agree not in VERDICTS:
            raise ValueError(f'agree must be one of {VERDICTS}, got {agree!r}')
        self.claims.append({'claim': claim, 'measured': measured, 'agree': agree, 'why': why})


def split_mask(p: int, n_test: int) -> np.ndarray:
    """Training mask with ``n_test`` held-out pairs spread evenly through the pose list.

    Parameters
    ----------
    p : int
        Number of poses.
    n_test : int
        Held-out poses, ``0 <= n_test < p``.

    Returns
    -------
    numpy.ndarray of bool, shape (p,)
        True for training poses.

    Notes
    -----
    Same rule as TINMAN's ``split_poses`` (sec. 6.1.4: 9 of 97 pairs, about 10 %, spread
    over the workspace): test indices ``round(linspace(p/(2 t), p - p/(2 t), t))``.

    Examples
    --------
    >>> np.flatnonzero(~split_mask(10, 2)).tolist()
    [2, 8]
    """
    if not 0 <= n_test < p:
        raise ValueError(f'n_test must be in [0, {p - 1}] for {p} poses, got {n_test}')
    mask = np.ones(p, dtype=bool)
    if n_test:
        idx = np.round(np.linspace(p / (2 * n_test), p - p / (2 * n_test), n_test)).astype(int)
        mask[idx] = False
    return mask


def imitated_postures_2d(P: np.ndarray, error_std_deg: float, seed: int
                         ) -> tuple[np.ndarray, np.ndarray]:
    """The person's joint positions copying robot commands, and their actual commands.

    Parameters
    ----------
    P : numpy.ndarray, shape (p, 2)
        Robot commands.
    error_std_deg : float
        Imitation error (deg).
    seed : int
        Seed of the errors.

    Returns
    -------
    Q : numpy.ndarray, shape (p, 3)
        The person's joints (rad).
    H : numpy.ndarray, shape (p, 2)
        The person's posture as thesis commands.
    """
    person = HumanImitator(error_std_deg=error_std_deg, seed=seed)
    Q = person.imitate(P)
    return Q, commands.to_normalized('human', Q[:, :2])


def render_2d(Q: np.ndarray, arm: str = 'human', options: SceneOptions | None = None,
              eye_shape: tuple[int, int] = (12, 16)) -> tuple[np.ndarray, np.ndarray]:
    """Render an arm of the 2D scene in each posture and reduce with the eye.

    Parameters
    ----------
    Q : numpy.ndarray, shape (p, k)
        Joint positions of ``arm``: the person's (shoulder, elbow, wrist), or the RTX's
        (shoulder, elbow) (its zed and wrist stay at home).
    arm : {'human', 'apprentice'}
        Which arm (the person under ``human_overhead``, the robot's own arm under
        ``apprentice_overhead``).
    options : SceneOptions, optional
        Appearance, distractors, lighting.
    eye_shape : tuple of int
        Eye resolution.

    Returns
    -------
    images : numpy.ndarray of uint8, shape (p, 192, 256)
    X : numpy.ndarray, shape (p, rows * cols)
    """
    if arm not in ('human', 'apprentice'):
        raise ValueError(f"arm must be 'human' or 'apprentice', got {arm!r}")
    eye = Eye(rows=eye_shape[0], cols=eye_shape[1])
    camera = f'{arm}_overhead'
    world = World('scene_2d', options or SceneOptions())
    try:
        base = world.keyframe_positions(arm)
        names = world.joint_names(arm)
        idx = [names.index(f'{arm}_shoulder'), names.index(f'{arm}_elbow')]
        images = []
        for q in np.atleast_2d(Q):
            full = base.copy()
            if arm == 'human':
                full[:len(q)] = q
            else:
                full[idx] = q[:2]
            world.set_joint_positions(arm, full)
            images.append(world.render(camera))
    finally:
        world.close()
    images = np.stack(images)
    return images, np.stack([eye(img).ravel() for img in images])


def collect_2d(cfg: ExperimentConfig, n_poses: int | None = None, n_test: int | None = None,
               options: SceneOptions | None = None, eye_shape: tuple[int, int] = (12, 16),
               own_arm: bool = False, seed_offset: int = 0) -> DataSet:
    """Image-command pairs of the 2D "human imitates the robot" protocol.

    Parameters
    ----------
    cfg : ExperimentConfig
        Seed, imitation error, default sizes.
    n_poses, n_test : int, optional
        Teaching poses and held-out ones (default ``cfg.n_poses_2d``, ``cfg.n_test_2d``).
    options : SceneOptions, optional
        The person's appearance, distractors, lighting.
    eye_shape : tuple of int
        (12, 16) or (24, 32).
    own_arm : bool
        Learn from the robot's own arm (no imitation error, ``apprentice_overhead``).
    seed_offset : int
        Added to the seed of the poses and errors (an independent session).

    Returns
    -------
    DataSet
        Pairs in pose order with the train/test split of TINMAN.
    """
    n = cfg.n_poses_2d if n_poses is None else n_poses
    t = cfg.n_test_2d if n_test is None else n_test
    look = 'the robot arm' if own_arm else (options or SceneOptions()).appearance
    status(f'rendering {n} 2D poses ({look}, eye {eye_shape[0]} x {eye_shape[1]})')
    P = poses.teaching_poses('2d', n, seed=cfg.seed + seed_offset)
    if own_arm:
        Q, H = commands.to_joint('rtx', P), P.copy()
        images, X = render_2d(Q, 'apprentice', options, eye_shape)
    else:
        Q, H = imitated_postures_2d(P, cfg.error_std_deg, cfg.seed + seed_offset)
        images, X = render_2d(Q, 'human', options, eye_shape)
    return DataSet(X, P, H, split_mask(n, t), eye_shape, images)


def look_at_matrix(pos: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Camera axes (columns x right, y up, z backwards) of a camera looking at ``target``.

    Parameters
    ----------
    pos, target : numpy.ndarray, shape (3,)
        Camera position and the point it looks at (world frame, m).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        Rotation whose columns are the camera's axes in the world frame, with x horizontal
        (MuJoCo's convention for ``targetbody`` cameras: the camera looks along -z).

    Examples
    --------
    >>> look_at_matrix(np.array([0.0, -2.0, 1.0]), np.array([0.0, 0.0, 1.0])).round(6)
    array([[ 1.,  0.,  0.],
           [ 0.,  0., -1.],
           [ 0.,  1.,  0.]])
    """
    back = np.asarray(pos, dtype=float) - np.asarray(target, dtype=float)
    norm = np.linalg.norm(back)
    if norm == 0:
        raise ValueError('pos and target must differ')
    z = back / norm
    x = np.cross([0.0, 0.0, 1.0], z)
    if np.linalg.norm(x) < 1e-9:
        raise ValueError('a camera looking straight up or down has no horizontal x axis')
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z]) + 0.0     # no -0.0 entries


@dataclass(frozen=True)
class CameraView:
    """A placement of a ``targetbody`` camera of ``scene_3d``.

    Attributes
    ----------
    pos : tuple of float
        Camera position (m, world frame).
    target : tuple of float
        Point it looks at (m).
    fovy : float
        Vertical field of view (deg).
    """

    pos: tuple[float, float, float]
    target: tuple[float, float, float]
    fovy: float

    def apply(self, world: World, camera: str) -> None:
        """Move ``camera`` of ``world`` to this placement.

        Parameters
        ----------
        world : rtx_sim.World
            An open world of ``scene_3d``.
        camera : str
            A camera in ``targetbody`` mode (its look-at body is moved to ``target``) or a
            fixed one (its orientation is set to look at ``target`` with a horizontal x
            axis, :func:`look_at_matrix`).

        Examples
        --------
        >>> with World('scene_3d') as world:  # doctest: +SKIP
        ...     EARLIER_MASTER_VIEW.apply(world, 'master_oblique')
        """
        if not 1.0 <= float(self.fovy) < 180.0:
            raise ValueError(f'fovy must be in [1, 180) deg, got {self.fovy}')
        cid = world.model.camera(camera).id
        body = int(world.model.cam_targetbodyid[cid])
        mode = int(world.model.cam_mode[cid])
        if body < 0 and mode != int(mujoco.mjtCamLight.mjCAMLIGHT_FIXED):
            raise ValueError(f'camera {camera!r} is neither fixed nor a targetbody camera')
        world.model.cam_pos[cid] = np.asarray(self.pos, dtype=float)
        if body >= 0:
            world.model.body_pos[body] = np.asarray(self.target, dtype=float)
        else:
            quat = np.zeros(4)
            R = look_at_matrix(np.asarray(self.pos, float), np.asarray(self.target, float))
            mujoco.mju_mat2Quat(quat, R.ravel())
            world.model.cam_quat[cid] = quat
        world.model.cam_fovy[cid] = float(self.fovy)


#: The placement of ``master_oblique`` before the re-framing (1.8, 1.1, 2.0 m, fovy 31).
EARLIER_MASTER_VIEW = CameraView((1.8, 1.1, 2.0), (0.2, 0.0, 0.78), 31.0)


def collect_3d(cfg: ExperimentConfig, eye_shape: tuple[int, int] = (12, 16),
               view: CameraView | None = None, camera: str = 'master_oblique',
               n_poses: int | None = None) -> DataSet:
    """Image-command pairs of the 3D protocol: a second RTX copies the apprentice.

    Parameters
    ----------
    cfg : ExperimentConfig
        Seed, copy error, sizes.
    eye_shape : tuple of int
        Eye resolution.
    view : CameraView, optional
        Another placement of ``camera`` (diagnostics); default: the scene's.
    camera : str
        The camera of ``scene_3d`` that sees the master: ``master_oblique`` (the thesis'
        single view) or ``master_side`` (a second view, beyond the thesis).
    n_poses : int, optional
        Teaching poses (default ``cfg.n_poses_3d``; more only for diagnostics), ``>= 4``;
        ``cfg.n_test_3d`` of them are held out.

    Returns
    -------
    DataSet
        ``Y``, ``H`` are (shoulder, elbow, z) commands.

    Notes
    -----
    Sec. 6.7 and the listing's ``behavior == 6`` "copy" program: the master RTX runs the
    apprentice's stored command list, so its command is the robot's (``H = Y`` with the
    default ``copy_error_std_deg = 0``); a non-zero ``copy_error_std_deg`` adds
    ``N(0, (copy_error_std_deg / 180)^2)`` to each normalised command, clipped to [0, 1]
    (as ``master_arm`` does with its copy error).  The master is seen by ``camera``.

    Examples
    --------
    >>> data = collect_3d(ExperimentConfig(quick=True))  # doctest: +SKIP
    >>> bool(np.all(data.H == data.Y))  # doctest: +SKIP
    True
    """
    n = cfg.n_poses_3d if n_poses is None else int(n_poses)
    if not cfg.n_test_3d + 2 <= n:
        raise ValueError(f'n_poses must be >= n_test_3d + 2 = {cfg.n_test_3d + 2}, got {n}')
    status(f'rendering {n} 3D poses ({camera}{", another placement" if view else ""})')
    P = poses.teaching_poses('3d', n, seed=cfg.seed)
    H = P.copy()
    if cfg.copy_error_std_deg > 0:
        rng = np.random.default_rng(cfg.seed)
        H = np.clip(P + rng.normal(0.0, cfg.copy_error_std_deg / 180.0, P.shape), 0.0, 1.0)
    images, X = render_3d(H, eye_shape, camera=camera, view=view)
    return DataSet(X, P, H, split_mask(len(P), cfg.n_test_3d), eye_shape, images,
                   ('shoulder', 'elbow', 'z'))


def two_views(first: DataSet, second: DataSet) -> DataSet:
    """The pairs of two cameras that saw the same postures, one eye vector after the other.

    Parameters
    ----------
    first, second : DataSet
        The same poses, split and commands seen by two cameras with the same eye.

    Returns
    -------
    DataSet
        ``X`` of shape (p, 2 m): each row is ``first.X`` then ``second.X``; ``shape`` is
        ``(2 rows, cols)`` (the two eye images stacked, the first on top) and ``images`` the
        two camera images stacked the same way.

    Notes
    -----
    Beyond the thesis, which used one camera (sec. 6.7): every neuron reads both eye
    vectors, the same one-layer models of secs. 6.2-6.3 with twice the inputs.

    Examples
    --------
    >>> a = DataSet(np.zeros((2, 2)), np.ones((2, 1)), np.ones((2, 1)), np.ones(2, bool),
    ...             (1, 2), np.zeros((2, 1, 2), np.uint8), ('z',))
    >>> b = DataSet(np.ones((2, 2)), a.Y, a.H, a.train, (1, 2), a.images, ('z',))
    >>> two_views(a, b).X.tolist(), two_views(a, b).shape
    ([[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]], (2, 2))
    """
    if first.shape != second.shape or first.X.shape != second.X.shape:
        raise ValueError(f'both views need the same eye, got {first.shape} with X '
                         f'{first.X.shape} and {second.shape} with X {second.X.shape}')
    if not (np.array_equal(first.Y, second.Y) and np.array_equal(first.H, second.H)
            and np.array_equal(first.train, second.train)):
        raise ValueError('both views must hold the same poses, commands and split')
    rows, cols = first.shape
    return DataSet(np.hstack([first.X, second.X]), first.Y, first.H, first.train,
                   (2 * rows, cols), np.concatenate([first.images, second.images], axis=1),
                   first.joints)


def render_3d(H: np.ndarray, eye_shape: tuple[int, int] = (12, 16),
              camera: str = 'master_oblique', view: CameraView | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Render the 3D master RTX at each command and reduce the images with the eye.

    Parameters
    ----------
    H : numpy.ndarray, shape (p, 3)
        The master's normalised (shoulder, elbow, z) commands.
    eye_shape : tuple of int
        Eye resolution.
    camera : str
        A camera of ``scene_3d`` that sees the master.
    view : CameraView, optional
        Placement that replaces the scene's for ``camera`` (a ``targetbody`` camera: the
        look-at body is moved to ``view.target``).

    Returns
    -------
    images : numpy.ndarray of uint8, shape (p, 192, 256)
    X : numpy.ndarray, shape (p, rows * cols)

    Examples
    --------
    >>> images, X = render_3d(np.array([[0.5, 0.5, 0.5]]))  # doctest: +SKIP
    >>> images.shape, X.shape  # doctest: +SKIP
    ((1, 192, 256), (1, 192))
    """
    H = np.atleast_2d(np.asarray(H, dtype=float))
    if H.ndim != 2 or H.shape[1] != 3:
        raise ValueError(f'H must have shape (p, 3), got {H.shape}')
    eye = Eye(rows=eye_shape[0], cols=eye_shape[1])
    world = World('scene_3d')
    try:
        if view is not None:
            view.apply(world, camera)
        base = world.keyframe_positions('master')
        names = world.joint_names('master')
        idx = [names.index(f'master_{j}') for j in ('shoulder', 'elbow', 'zed')]
        limits = world.joint_limits('master')
        images = []
        for h in H:
            full = base.copy()
            full[idx] = commands.to_joint('rtx', h)
            world.set_joint_positions('master', np.clip(full, limits[:, 0], limits[:, 1]))
            images.append(world.render(camera))
    finally:
        world.close()
    images = np.stack(images)
    return images, np.stack([eye(img).ravel() for img in images])


def shoulder_pixel_2d() -> np.ndarray:
    """Image position (u, v) of the person's shoulder joint in ``human_overhead``.

    Returns
    -------
    numpy.ndarray, shape (2,)
        Pixel coordinates (u right, v down) of the fixed shoulder of every person.

    Examples
    --------
    >>> u, v = shoulder_pixel_2d()  # doctest: +SKIP
    >>> 0 < u < 256 and 0 < v < 192  # doctest: +SKIP
    True
    """
    with World('scene_2d') as world:
        point = world.data.xpos[world.model.body('human/shoulder').id]
        return np.asarray(world.project('human_overhead', point), dtype=float)


def arm_reach(images: np.ndarray, origin: np.ndarray, delta: float = 30.0,
              percentile: float = 90.0) -> float:
    """Reach of an arm in a session of camera images: how far from the shoulder it shows.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (p, H, W)
        Camera images of one person (no labels needed).
    origin : numpy.ndarray, shape (2,)
        The shoulder pixel (u, v).
    delta : float
        A pixel is arm when it is darker than the image's median (the table) by more
        than ``delta`` grey levels.
    percentile : float
        Percentile over the session of each image's farthest arm pixel, in (0, 100].

    Returns
    -------
    float
        Reach in pixels.

    Notes
    -----
    The teaching poses cover the workspace, so a session holds stretched postures and a
    high percentile of the per-image reach measures the arm's length as the camera sees
    it; it is robust to a few images where the arm is folded or a pixel is dark by noise.

    Examples
    --------
    >>> img = np.full((1, 8, 8), 200, np.uint8)
    >>> img[0, 7, 2:7] = 20                      # a dark bar from the origin to the right
    >>> round(arm_reach(img, np.array([2.0, 7.5])), 3)
    4.5
    """
    images = np.asarray(images)
    if images.ndim != 3 or images.shape[0] < 1:
        raise ValueError(f'images must have shape (p, H, W) with p >= 1, got {images.shape}')
    if not 0.0 < percentile <= 100.0:
        raise ValueError(f'percentile must be in (0, 100], got {percentile}')
    vv, uu = np.mgrid[0:images.shape[1], 0:images.shape[2]]
    dist = np.hypot(uu + 0.5 - origin[0], vv + 0.5 - origin[1])
    background = np.median(images.reshape(len(images), -1), axis=1)
    arm = images.astype(float) < (background - delta)[:, None, None]
    far = np.where(arm, dist[None], 0.0).max(axis=(1, 2))
    return float(np.percentile(far, percentile))


def scale_about(images: np.ndarray, origin: np.ndarray, factor: float) -> np.ndarray:
    """Shrink (factor > 1) or enlarge camera images about a pixel by ``1 / factor``.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (p, H, W)
        Camera images.
    origin : numpy.ndarray, shape (2,)
        Fixed point (u, v) of the scaling (the shoulder).
    factor : float
        > 0; the image content is divided in size by it.  Uncovered borders take the
        image's median (the table).

    Returns
    -------
    numpy.ndarray of uint8, shape (p, H, W)
        Rescaled images (area interpolation).

    Examples
    --------
    >>> img = np.full((1, 8, 8), 200, np.uint8)
    >>> np.array_equal(scale_about(img, np.array([4.0, 4.0]), 1.0), img)
    True
    """
    if not np.isfinite(factor) or factor <= 0:
        raise ValueError(f'factor must be a finite number > 0, got {factor}')
    import cv2

    s = 1.0 / float(factor)
    # pixel centres at half-integers: u' + 0.5 = s (u + 0.5 - o) + o
    M = np.array([[s, 0.0, (1.0 - s) * origin[0] - 0.5 + 0.5 * s],
                  [0.0, s, (1.0 - s) * origin[1] - 0.5 + 0.5 * s]])
    out = np.empty_like(images)
    for i, img in enumerate(images):
        out[i] = cv2.warpAffine(img, M, (img.shape[1], img.shape[0]), flags=cv2.INTER_AREA,
                                borderMode=cv2.BORDER_CONSTANT,
                                borderValue=float(np.median(img)))
    return out


def length_normalised(data: DataSet, reference_reach: float, origin: np.ndarray
                      ) -> tuple[DataSet, float]:
    """The thesis' "adjustment by scaling by a constant" for an arm of another length.

    Parameters
    ----------
    data : DataSet
        A session of the person to track (camera images kept in ``data.images``).
    reference_reach : float
        :func:`arm_reach` of the arm the model learned from (its training images).
    origin : numpy.ndarray, shape (2,)
        The shoulder pixel.

    Returns
    -------
    DataSet
        The same pairs with every camera image scaled about the shoulder by
        ``1 / k`` and reduced again by the eye.
    float
        ``k``: the session's reach over the reference reach (1 leaves it unchanged).

    Notes
    -----
    Sec. 6.5.3: a model learned on one arm tracks others "of similar length, while the
    arms of different length need adjustment by scaling by a constant".  The constant is
    measured on the new person's images alone (no commands, no test labels), so the rule is
    fixed before the test arm is seen.

    Examples
    --------
    >>> cfg = ExperimentConfig(quick=True)  # doctest: +SKIP
    >>> skin = collect_2d(cfg, options=SceneOptions(appearance='skin'))  # doctest: +SKIP
    >>> arm2 = collect_2d(cfg, options=SceneOptions(appearance='arm2'))  # doctest: +SKIP
    >>> origin = shoulder_pixel_2d()  # doctest: +SKIP
    >>> ref = arm_reach(skin.images[skin.train], origin)  # doctest: +SKIP
    >>> scaled, k = length_normalised(arm2, ref, origin)  # doctest: +SKIP
    >>> 1.04 < k < 1.16  # doctest: +SKIP
    True
    """
    k = arm_reach(data.images, origin) / float(reference_reach)
    if k == 1.0:
        return data, k
    images = scale_about(data.images, origin, k)
    eye = Eye(rows=data.shape[0], cols=data.shape[1])
    X = np.stack([eye(img).ravel() for img in images])
    return DataSet(X, data.Y, data.H, data.train, data.shape, images, data.joints), k


def errors_si(pred: np.ndarray, target: np.ndarray, joints: tuple[str, ...]) -> list[float]:
    """RMSE per joint in degrees (shoulder, elbow) or millimetres (z).

    Parameters
    ----------
    pred, target : numpy.ndarray, shape (p, n)
        Normalised commands.
    joints : tuple of str
        Names of the n outputs.

    Returns
    -------
    list of float
        One RMSE per joint.

    Examples
    --------
    >>> errors_si(np.array([[0.5, 0.5]]), np.array([[0.5, 0.6]]), ('shoulder', 'elbow'))
    [0.0, 18.0]
    """
    pred = np.asarray(pred, dtype=float)
    target = np.asarray(target, dtype=float)
    if pred.shape != target.shape or pred.ndim != 2 or pred.shape[1] != len(joints):
        raise ValueError(f'pred and target must both have shape (p, {len(joints)}), got '
                         f'{pred.shape} and {target.shape}')
    rmse = np.sqrt(np.mean((pred - target) ** 2, axis=0))
    scale = np.array([Z_MM if j == 'z' else DEG for j in joints])
    return [round(float(v), 4) for v in rmse * scale]


def fit_and_score(kind: str, data: DataSet, cfg: ExperimentConfig,
                  **options: Any) -> tuple[EyeArmModel, dict, list[float]]:
    """Fit one model on the training pairs and score it on both sets.

    Parameters
    ----------
    kind : str
        A :data:`fuzzy_core.eye_arm.MODEL_KINDS` entry.
    data : DataSet
        Pairs with their split.
    cfg : ExperimentConfig
        Classic epochs and seed.
    **options
        Model options (override the defaults set here).

    Returns
    -------
    model : EyeArmModel
        The fitted model.
    scores : dict
        ``train``/``test`` RMSE per joint against the robot's commands, ``test_vs_master``
        against the master's actual posture, ``epochs`` and ``fit_seconds``.
    history : list of float
        Training RMSE (normalised) after each epoch.
    """
    if kind == 'classic':
        options = {'epochs': cfg.classic_epochs, 'seed': cfg.seed, **options}
    model = make_model(kind, **options)
    tr, te = data.train, ~data.train
    status(f'fitting {_described(kind, options)} on {int(tr.sum())} pairs of '
           f'{data.X.shape[1]} inputs')
    t0 = time.perf_counter()
    summary = model.fit(data.X[tr], data.Y[tr])
    seconds = time.perf_counter() - t0
    scores = {
        'train': errors_si(model.predict(data.X[tr]), data.Y[tr], data.joints),
        'test': errors_si(model.predict(data.X[te]), data.Y[te], data.joints),
        'test_vs_master': errors_si(model.predict(data.X[te]), data.H[te], data.joints),
        'epochs': int(summary.epochs),
        'fit_seconds': round(seconds, 3),
    }
    return model, scores, list(summary.history)


def cross_validate(kind: str, data: DataSet, cfg: ExperimentConfig, k: int = 5,
                   **options: Any) -> list[float]:
    """k-fold cross-validated RMSE per joint on the training pairs only.

    Parameters
    ----------
    kind : str
        A :data:`fuzzy_core.eye_arm.MODEL_KINDS` entry.
    data : DataSet
        Pairs with their split; the held-out pairs are never used.
    cfg : ExperimentConfig
        Classic epochs and seed.
    k : int
        Folds, ``2 <= k <=`` number of training pairs.
    **options
        Model options.

    Returns
    -------
    list of float
        RMSE per joint (deg, z in mm) of the out-of-fold predictions against the robot's
        commands, over all training pairs.

    Notes
    -----
    Fold ``f`` holds the training pairs ``f, f + k, f + 2k, ...`` in pose order: the pose
    list is a serpentine over the workspace, so each fold is spread over all of it, as the
    held-out poses are (sec. 6.1.4).  Used to choose settings (camera, eye, model, weight
    decay) without looking at the held-out poses.  The folds and fits are those of
    :func:`fuzzy_core.eye_arm.cross_validate`, which the node graph's neuron uses too.

    Examples
    --------
    >>> X = np.tile(np.array([[0.9, 0.1], [0.1, 0.9]]), (4, 1))
    >>> Y = np.tile(np.array([[0.2, 0.2], [0.8, 0.8]]), (4, 1))
    >>> data = DataSet(X, Y, Y, np.ones(8, bool), (1, 2), np.zeros((8, 1, 2), np.uint8))
    >>> cross_validate('maxmin_alpha', data, ExperimentConfig(), k=3)
    [0.0, 0.0]
    """
    Xt, Yt = data.X[data.train], data.Y[data.train]
    if not 2 <= k <= len(Xt):
        raise ValueError(f'k must be in [2, {len(Xt)}] for {len(Xt)} training pairs, got {k}')
    if kind == 'classic':
        options = {'epochs': cfg.classic_epochs, 'seed': cfg.seed, **options}
    status(f'{k}-fold CV of {_described(kind, options)} on {len(Xt)} pairs of '
           f'{Xt.shape[1]} inputs')
    rmse = fuzzy_cross_validate(kind, Xt, Yt, k=k, **options)
    scale = np.array([Z_MM if j == 'z' else DEG for j in data.joints])
    return [round(float(v), 4) for v in rmse * scale]


def _described(kind: str, options: dict) -> str:
    """``kind`` with its options other than epochs and seed, for a status line."""
    extra = ', '.join(f'{k}={v}' for k, v in options.items() if k not in ('epochs', 'seed'))
    return f'{kind} ({extra})' if extra else kind


def fmt(values: list[float], joints: tuple[str, ...] = ('shoulder', 'elbow')) -> str:
    """Text like ``shoulder 2.10 deg, elbow 3.40 deg`` (z in mm)."""
    return ', '.join(f'{j} {v:.2f} {"mm" if j == "z" else "deg"}'
                     for j, v in zip(joints, values, strict=True))


def plot_outputs(panels: list[tuple[str, np.ndarray, np.ndarray]], joints: tuple[str, ...],
                 path: str) -> None:
    """Outputs against targets, one row per panel and one column per joint (Figs. 6.6-6.8).

    Parameters
    ----------
    panels : list of (title, targets (p, n), outputs (p, n))
        Normalised commands; plotted in example order as the thesis does.
    joints : tuple of str
        Output names.
    path : str
        PNG file.
    """
    fig, axes = plt.subplots(len(panels), len(joints), figsize=(4.2 * len(joints),
                                                                 2.6 * len(panels)),
                             squeeze=False)
    for r, (title, target, out) in enumerate(panels):
        for j, name in enumerate(joints):
            ax = axes[r][j]
            k = np.arange(len(target))
            ax.plot(k, target[:, j], 'o-', color='k', ms=3, lw=0.8, label='target')
            ax.plot(k, out[:, j], 'x--', color='tab:red', ms=4, lw=0.8, label='output')
            ax.set_ylim(-0.05, 1.05)
            ax.set_title(f'{title}: {name}', fontsize=9)
            ax.set_xlabel('example', fontsize=8)
            if r == 0 and j == 0:
                ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_maps(maps: list[tuple[str, np.ndarray]], shape: tuple[int, int], path: str,
              cols: int = 4) -> None:
    """Weight maps or images as grey pictures, dark = high (thesis convention).

    Parameters
    ----------
    maps : list of (title, values (rows * cols,))
        One map per panel.
    shape : tuple of int
        (rows, cols) of the eye.
    path : str
        PNG file.
    cols : int
        Panels per row.
    """
    n = len(maps)
    ncol = min(cols, n)
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 2.7 * nrow), squeeze=False)
    for ax in axes.ravel():
        ax.axis('off')
    for ax, (title, values) in zip(axes.ravel(), maps, strict=False):
        v = np.asarray(values, dtype=float).reshape(shape)
        signed = v.min() < 0
        im = ax.imshow(v, cmap='RdBu_r' if signed else 'gray_r', interpolation='nearest',
                       vmin=-np.abs(v).max() if signed else None,
                       vmax=np.abs(v).max() if signed else None)
        ax.set_title(title, fontsize=8)
        fig.colorbar(im, ax=ax, fraction=0.035)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_bars(groups: dict[str, dict[str, float]], ylabel: str, path: str,
              title: str = '') -> None:
    """Grouped bar chart: ``groups[group][series] = value``.

    Parameters
    ----------
    groups : dict
        Outer keys on the x axis, inner keys are the bars.
    ylabel : str
        Axis label.
    path : str
        PNG file.
    title : str
        Figure title.
    """
    names = list(groups)
    series = list(dict.fromkeys(s for g in groups.values() for s in g))
    width = 0.8 / max(1, len(series))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.3 * len(names) * max(1, len(series)) / 2),
                                    3.4))
    x = np.arange(len(names))
    for i, s in enumerate(series):
        ax.bar(x + i * width - 0.4 + width / 2, [groups[g].get(s, np.nan) for g in names],
               width, label=s)
    ax.set_xticks(x)
    ax.set_xticklabels(names, fontsize=8)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def learning_curve(datasets: list[DataSet], cfg: ExperimentConfig,
                   widths: tuple[float, ...]) -> list[dict]:
    """The RBF network at growing numbers of examples: held-out RMSE per joint.

    Parameters
    ----------
    datasets : list of DataSet
        The same protocol with more and more teaching poses (each with its own held-out
        poses).
    cfg : ExperimentConfig
        Seed and sizes.
    widths : tuple of float
        Widths of :class:`fuzzy_core.eye_arm.RBFModel` tried; each joint's neuron takes the
        width of lowest 5-fold CV error for that joint on the training poses.

    Returns
    -------
    list of dict
        One row per data set: ``train_pairs``, ``test_pairs``, and per joint (lists in
        ``joints`` order) the chosen ``width``, its ``cv5``, ``test`` (against the robot's
        commands), ``test_vs_master`` (against the master's posture) and ``floor`` (the
        master's posture itself scored against the commands: the imitation error).

    Notes
    -----
    Beyond the thesis, which taught 88 (2D) and 175 (3D) examples: the error left at those
    numbers is that of interpolating between too few taught postures, or not, as the curve
    shows.  The held-out poses are only scored, never used for a choice.
    """
    rows = []
    for data in datasets:
        tried = []
        for width in widths:
            scores = fit_and_score('rbf', data, cfg, width=width)[1]
            tried.append((width, cross_validate('rbf', data, cfg, width=width), scores))
        te = ~data.train
        row: dict[str, Any] = {'train_pairs': int(data.train.sum()),
                               'test_pairs': int(te.sum()), 'joints': list(data.joints),
                               'width': [], 'cv5': [], 'test': [], 'test_vs_master': [],
                               'floor': errors_si(data.H[te], data.Y[te], data.joints)}
        for j in range(len(data.joints)):
            width, cv, scores = min(tried, key=lambda t, j=j: t[1][j])
            row['width'].append(width)
            row['cv5'].append(cv[j])
            row['test'].append(scores['test'][j])
            row['test_vs_master'].append(scores['test_vs_master'][j])
        rows.append(row)
    return rows


def plot_learning_curve(rows: list[dict], goals: dict[str, float], path: str,
                        title: str, against_master: bool = True) -> None:
    """Held-out RMSE per joint against the number of training pairs, with the goals.

    Parameters
    ----------
    rows : list of dict
        :func:`learning_curve` rows.
    goals : dict
        ``{joint: goal}`` (deg, z in mm); drawn as dotted lines.
    path : str
        PNG file.
    title : str
        Figure title.
    against_master : bool
        Also draw the error against the master's posture (dashed) and the floor.
    """
    joints = rows[0]['joints']
    n = [r['train_pairs'] for r in rows]
    fig, axes = plt.subplots(1, len(joints), figsize=(3.4 * len(joints), 3.0), squeeze=False)
    for j, (ax, name) in enumerate(zip(axes[0], joints, strict=True)):
        unit = 'mm' if name == 'z' else 'deg'
        ax.plot(n, [r['test'][j] for r in rows], 'o-', label='test, vs commands')
        ax.plot(n, [r['cv5'][j] for r in rows], 's:', label='5-fold CV (train)')
        if against_master:
            ax.plot(n, [r['test_vs_master'][j] for r in rows], 'o--',
                    label='test, vs posture')
            ax.plot(n, [r['floor'][j] for r in rows], 'x', color='grey',
                    label='floor (imitation error)')
        if name in goals:
            ax.axhline(goals[name], color='k', lw=0.8, ls=':', label='goal')
        ax.set_xscale('log', base=2)
        ax.set_xticks(n)
        ax.set_xticklabels([str(v) for v in n])
        ax.set_xlabel('training pairs')
        ax.set_ylabel(f'RMSE ({unit})')
        ax.set_title(name, fontsize=9)
        ax.set_ylim(bottom=0)
        if j == 0:
            ax.legend(fontsize=6)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
