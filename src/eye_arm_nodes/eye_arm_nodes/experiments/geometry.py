"""Image and camera geometry of the experiments.

Camera placements (a look-at rotation, :class:`CameraView`), the shoulder's pixel, an
arm's reach in the images and the scaling that adjusts for another arm's length.
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from rtx_sim import World

__all__ = [
    'EARLIER_MASTER_VIEW',
    'CameraView',
    'arm_reach',
    'look_at_matrix',
    'scale_about',
    'shoulder_pixel_2d',
]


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
