"""Data sets of the chapter-6 experiments: settings, image-command pairs, their split.

The 2D and 3D image-command pairs are made as the node graph makes them, but without
processes: the robot takes each teaching pose (:func:`rtx_sim.poses.teaching_poses`), the
master copies it (a person with :class:`rtx_sim.HumanImitator` in 2D; in 3D a second RTX
running the same command list, exactly by default, as the thesis' "copy" program does), the
master camera renders and the eye (:class:`rtx_sim.Eye`) reduces the image.  The only difference
from the graph is that the master is placed kinematically at its imitated posture instead of
being driven there by its actuators (the graph waits until it is still, so the posture is
the same within the settle tolerance).  The camera placements and the image geometry are in
:mod:`eye_arm_nodes.experiments.geometry`, the scores in
:mod:`eye_arm_nodes.experiments.scoring`, the pictures in :mod:`eye_arm_nodes.report.plots`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eye_arm_nodes.experiments.geometry import CameraView, arm_reach, scale_about
from eye_arm_nodes.experiments.progress import status
from rtx_sim import Eye, HumanImitator, SceneOptions, World, commands, poses

__all__ = [
    'DataSet',
    'ExperimentConfig',
    'collect_2d',
    'collect_3d',
    'imitated_postures_2d',
    'length_normalised',
    'render_2d',
    'render_3d',
    'split_mask',
    'two_views',
]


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
        H = np.clip(P + rng.normal(0.0, cfg.copy_error_std_deg / commands.ANGLE_SPAN_DEG,
                                        P.shape), 0.0, 1.0)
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
              camera: str = 'master_oblique', view: CameraView | None = None,
              arm: str = 'master') -> tuple[np.ndarray, np.ndarray]:
    """Render a 3D RTX (the master by default) at each command and reduce the images.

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
    arm : {'master', 'apprentice'}
        The arm posed (``apprentice`` with its own cameras: the robot's self-taught examples).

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
        base = world.keyframe_positions(arm)
        names = world.joint_names(arm)
        idx = [names.index(f'{arm}_{j}') for j in ('shoulder', 'elbow', 'zed')]
        limits = world.joint_limits(arm)
        images = []
        for h in H:
            full = base.copy()
            full[idx] = commands.to_joint('rtx', h)
            world.set_joint_positions(arm, np.clip(full, limits[:, 0], limits[:, 1]))
            images.append(world.render(camera))
    finally:
        world.close()
    images = np.stack(images)
    return images, np.stack([eye(img).ravel() for img in images])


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
