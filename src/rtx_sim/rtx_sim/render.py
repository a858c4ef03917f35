"""Cameras of a compiled scene: names and ids, the pinhole model, the offscreen grey renderer.

What lives here is what turns a model's state into pixels and back: :func:`camera_names`
and :func:`camera_id` (named look-up with a clear error), :func:`focal_length`,
:func:`project` and :func:`backproject` (MuJoCo's pinhole camera, pixel (0, 0) at the
top-left corner of the top-left pixel), and :class:`GreyRenderer`, which makes its
offscreen OpenGL context on the first frame and turns MuJoCo's colour image into luma.

:class:`rtx_sim.world.World` offers these per camera name (``World.project``,
``World.render``); the scene editing is in :mod:`rtx_sim.scene`.
"""

from __future__ import annotations

import math

import cv2
import mujoco
import numpy as np

__all__ = [
    'GreyRenderer',
    'backproject',
    'camera_id',
    'camera_names',
    'focal_length',
    'project',
]


def camera_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """Return the names of a model's cameras.

    Parameters
    ----------
    model : mujoco.MjModel
        A compiled scene.

    Returns
    -------
    tuple of str
        The camera names, in the order of their ids.
    """
    return tuple(model.camera(i).name for i in range(model.ncam))


def camera_id(model: mujoco.MjModel, camera: str) -> int:
    """Return the id of a named camera.

    Parameters
    ----------
    model : mujoco.MjModel
        A compiled scene.
    camera : str
        One of :func:`camera_names`.

    Returns
    -------
    int
        The camera's id.

    Raises
    ------
    ValueError
        For an unknown camera; the message lists the model's cameras.
    """
    names = camera_names(model)
    if camera not in names:
        raise ValueError(f'camera must be one of {names}, got {camera!r}')
    return model.camera(camera).id


def focal_length(model: mujoco.MjModel, cid: int, height: int) -> float:
    """Return a camera's focal length in pixels for an image height.

    Parameters
    ----------
    model : mujoco.MjModel
        A compiled scene.
    cid : int
        The camera's id.
    height : int
        Image height (pixels); MuJoCo's ``fovy`` is the vertical field of view.

    Returns
    -------
    float
        ``f = (height / 2) / tan(fovy / 2)``.

    Examples
    --------
    >>> model = mujoco.MjModel.from_xml_string(
    ...     '<mujoco><worldbody><camera name="c" fovy="90"/></worldbody></mujoco>')
    >>> round(focal_length(model, 0, 192), 9)   # tan 45 deg = 1: f = H / 2
    96.0
    """
    fovy = math.radians(float(model.cam_fovy[cid]))
    return 0.5 * height / math.tan(0.5 * fovy)


def project(model: mujoco.MjModel, data: mujoco.MjData, cid: int, width: int, height: int,
            points: np.ndarray) -> np.ndarray:
    """Project world points into a camera's image (pinhole model).

    Parameters
    ----------
    model : mujoco.MjModel
        A compiled scene (the camera's field of view and name).
    data : mujoco.MjData
        State whose camera poses (``cam_xpos``, ``cam_xmat``) are up to date.
    cid : int
        The camera's id.
    width, height : int
        Image size (pixels).
    points : numpy.ndarray, shape (n, 3)
        Points in the world frame (m).

    Returns
    -------
    numpy.ndarray, shape (n, 2)
        ``(u, v)``: u to the right, v down, (0, 0) at the top-left corner of the top-left
        pixel: ``u = W / 2 + f x_c / (-z_c)``, ``v = H / 2 - f y_c / (-z_c)`` with
        ``(x_c, y_c, z_c)`` the point in the camera frame (the camera looks along -z) and
        ``f`` the :func:`focal_length`.

    Raises
    ------
    ValueError
        For a point on or behind the camera's image plane.

    Examples
    --------
    A camera 1 m above the origin looks down (along its -z); with f = 96 px a point 0.5 m
    to its +x lands 48 px right of the image centre (128, 96):

    >>> model = mujoco.MjModel.from_xml_string(
    ...     '<mujoco><worldbody><camera name="c" pos="0 0 1" fovy="90"/></worldbody></mujoco>')
    >>> data = mujoco.MjData(model)
    >>> mujoco.mj_forward(model, data)
    >>> project(model, data, 0, 256, 192, np.array([[0.5, 0.0, 0.0]])).round(6).tolist()
    [[176.0, 96.0]]
    """
    pos = data.cam_xpos[cid]
    rot = data.cam_xmat[cid].reshape(3, 3)
    pc = (points - pos) @ rot
    if np.any(pc[:, 2] >= 0.0):
        raise ValueError(f'point3 must lie in front of camera {model.camera(cid).name!r}')
    f = focal_length(model, cid, height)
    u = 0.5 * width + f * pc[:, 0] / -pc[:, 2]
    v = 0.5 * height - f * pc[:, 1] / -pc[:, 2]
    return np.stack([u, v], axis=1)


def backproject(model: mujoco.MjModel, data: mujoco.MjData, cid: int, width: int,
                height: int, u: float, v: float, z: float) -> np.ndarray:
    """Return the world point at height ``z`` seen at pixel ``(u, v)`` (inverse of project).

    Parameters
    ----------
    model : mujoco.MjModel
        A compiled scene (the camera's field of view).
    data : mujoco.MjData
        State whose camera poses are up to date.
    cid : int
        The camera's id.
    width, height : int
        Image size (pixels).
    u, v : float
        Pixel coordinates, in the convention of :func:`project`.
    z : float
        Height (m, world frame) of the plane the ray meets.

    Returns
    -------
    numpy.ndarray, shape (3,)
        The point (m) where the pixel's ray meets the plane.
    """
    pos = data.cam_xpos[cid]
    rot = data.cam_xmat[cid].reshape(3, 3)
    f = focal_length(model, cid, height)
    ray_cam = np.array([(u - 0.5 * width) / f, -(v - 0.5 * height) / f, -1.0])
    ray = rot @ ray_cam
    s = (z - pos[2]) / ray[2]
    return pos + s * ray


class GreyRenderer:
    """Offscreen renderer of a model's cameras into grey images.

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled scene; its offscreen buffer must hold ``width`` x ``height``.
    width, height : int
        Image size (pixels).

    Notes
    -----
    The OpenGL context is made on the first :meth:`render`, so a process that only steps
    the physics never needs one.
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        self._model = model
        self._width = width
        self._height = height
        self._gl: mujoco.Renderer | None = None

    def _context(self) -> mujoco.Renderer:
        if self._gl is None:
            try:
                self._gl = mujoco.Renderer(self._model, height=self._height, width=self._width)
            except Exception as exc:  # noqa: BLE001 - any GL failure means the same thing
                raise RuntimeError(
                    'could not create an offscreen OpenGL context for rendering '
                    f'({type(exc).__name__}: {exc}); set MUJOCO_GL=egl (GPU or Mesa EGL) or '
                    'MUJOCO_GL=osmesa (software) in the environment before mujoco is '
                    'imported') from exc
        return self._gl

    def render(self, data: mujoco.MjData, cid: int) -> np.ndarray:
        """Render one camera's grey image.

        Parameters
        ----------
        data : mujoco.MjData
            The state to show.
        cid : int
            The camera's id.

        Returns
        -------
        numpy.ndarray, shape (height, width), dtype uint8
            Luma (ITU-R BT.601) of the rendered colour image.

        Raises
        ------
        RuntimeError
            Where no OpenGL context can be made (the message says to set ``MUJOCO_GL``).
        """
        gl = self._context()
        gl.update_scene(data, camera=cid)
        rgb = gl.render()
        return cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)

    def close(self) -> None:
        """Release the OpenGL context, if one was made; a later render makes a new one."""
        if self._gl is not None:
            self._gl.close()
            self._gl = None
