"""Messages <-> numpy, with the checks that keep bad input out of the libraries.

Every function here raises ``ValueError`` with a message that says what was wrong and what
is accepted; nodes catch it, log it, count it and drop the message. Nothing here learns or
simulates: it only converts.
"""
from __future__ import annotations

from collections.abc import Sequence
import math

import numpy as np

#: Image encodings the eye accepts, with their channel counts.
IMAGE_ENCODINGS = {'mono8': 1, 'rgb8': 3, 'bgr8': 3, 'rgba8': 4, 'bgra8': 4}
#: Largest image the nodes accept (pixels per side), to refuse absurd allocations.
MAX_IMAGE_SIDE = 4096


def image_to_grey(msg, expected_shape: tuple[int, int] | None = None) -> np.ndarray:
    """Return the grey ``uint8`` array of a ``sensor_msgs/Image``, checked.

    Parameters
    ----------
    msg : sensor_msgs.msg.Image
        The image. Accepted encodings: mono8, rgb8, bgr8, rgba8, bgra8.
    expected_shape : tuple of int, optional
        (height, width) the caller needs; a different size is refused.

    Returns
    -------
    numpy.ndarray, shape (height, width), dtype uint8

    Raises
    ------
    ValueError
        For an unknown encoding, a zero or huge size, a step smaller than a row, data of the
        wrong length, or a size other than ``expected_shape``.
    """
    encoding = str(msg.encoding).lower()
    if encoding not in IMAGE_ENCODINGS:
        raise ValueError(f'image encoding {msg.encoding!r} is not accepted; accepted: '
                         + ', '.join(IMAGE_ENCODINGS))
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    if not (0 < height <= MAX_IMAGE_SIDE and 0 < width <= MAX_IMAGE_SIDE):
        raise ValueError(f'image size {width}x{height} is not accepted; width and height '
                         f'must be in 1..{MAX_IMAGE_SIDE}')
    if expected_shape is not None and (height, width) != tuple(expected_shape):
        raise ValueError(f'image size {width}x{height} (WxH) is not accepted; this node '
                         f'expects {expected_shape[1]}x{expected_shape[0]}')
    channels = IMAGE_ENCODINGS[encoding]
    if step < width * channels:
        raise ValueError(f'image step {step} is smaller than a row of {width} {encoding} '
                         f'pixels ({width * channels} bytes)')
    data = msg.data
    size = len(data)
    if size != step * height:
        raise ValueError(f'image data has {size} bytes; {encoding} {width}x{height} with step '
                         f'{step} needs {step * height}')
    buf = np.frombuffer(bytes(data) if not isinstance(data, (bytes, bytearray, memoryview))
                        else data, dtype=np.uint8)
    rows = buf.reshape(height, step)[:, :width * channels].reshape(height, width, channels)
    if channels == 1:
        return np.ascontiguousarray(rows[:, :, 0])
    red, blue = (0, 2) if encoding.startswith('rgb') else (2, 0)
    grey = (0.299 * rows[:, :, red] + 0.587 * rows[:, :, 1] + 0.114 * rows[:, :, blue])
    return np.clip(np.rint(grey), 0, 255).astype(np.uint8)


def grey_to_image(msg_type, grey: np.ndarray, stamp, frame_id: str):
    """Build a mono8 ``sensor_msgs/Image`` from a grey array."""
    if grey.dtype != np.uint8 or grey.ndim != 2:
        raise ValueError(f'grey image must be a 2-D uint8 array, got {grey.dtype} '
                         f'{grey.shape}')
    msg = msg_type()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.height, msg.width = grey.shape
    msg.encoding = 'mono8'
    msg.is_bigendian = 0
    msg.step = grey.shape[1]
    msg.data = grey.tobytes()
    return msg


def eye_to_array(msg) -> np.ndarray:
    """Return the ``(rows, cols)`` float array of an ``apprentice_msgs/EyeImage``, checked.

    Raises
    ------
    ValueError
        When rows or cols is 0, the data length is not rows * cols, or a value is NaN, inf
        or outside [0, 1].
    """
    rows, cols = int(msg.rows), int(msg.cols)
    if rows <= 0 or cols <= 0:
        raise ValueError(f'eye size {rows}x{cols} is not accepted; rows and cols must be > 0')
    data = np.asarray(msg.data, dtype=np.float64)
    if data.size != rows * cols:
        raise ValueError(f'eye data has {data.size} values; {rows}x{cols} needs {rows * cols}')
    if not np.all(np.isfinite(data)):
        raise ValueError('eye data holds NaN or inf; values must be finite in [0, 1]')
    if data.min() < 0.0 or data.max() > 1.0:
        raise ValueError(f'eye values must lie in [0, 1], got min {data.min():.4g} max '
                         f'{data.max():.4g}')
    return data.reshape(rows, cols)


def array_to_eye(msg_type, eye: np.ndarray, stamp, camera: str):
    """Build an ``apprentice_msgs/EyeImage`` from a ``(rows, cols)`` array in [0, 1]."""
    eye = np.asarray(eye, dtype=np.float32)
    msg = msg_type()
    msg.header.stamp = stamp
    msg.camera = camera
    msg.rows, msg.cols = eye.shape
    msg.data = eye.ravel().tolist()
    return msg


def command_to_array(msg, use_z: bool | None = None) -> np.ndarray:
    """Return the normalised command of an ``apprentice_msgs/ArmCommand`` as an array.

    Parameters
    ----------
    msg : apprentice_msgs.msg.ArmCommand
    use_z : bool, optional
        Force the 2-value (False) or 3-value (True) form; default: the message's ``use_z``.

    Returns
    -------
    numpy.ndarray, shape (2,) or (3,)
        (shoulder, elbow[, z]). Values are not range-checked here (the driver's safety gate
        does that, and counts refusals), but NaN and inf are refused.
    """
    with_z = bool(msg.use_z) if use_z is None else use_z
    values = [float(msg.shoulder), float(msg.elbow)] + ([float(msg.z)] if with_z else [])
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f'command holds NaN or inf: {values}; values must be finite in [0, 1]')
    return np.array(values)


def array_to_command(msg_type, cmd: Sequence[float], stamp=None):
    """Build an ``apprentice_msgs/ArmCommand`` from (shoulder, elbow[, z])."""
    msg = msg_type()
    if stamp is not None:
        msg.header.stamp = stamp
    msg.shoulder, msg.elbow = float(cmd[0]), float(cmd[1])
    if len(cmd) > 2:
        msg.z, msg.use_z = float(cmd[2]), True
    return msg


def joint_state(msg_type, names: Sequence[str], position, velocity, stamp):
    """Build a ``sensor_msgs/JointState`` (SI units: radians, metres)."""
    msg = msg_type()
    msg.header.stamp = stamp
    msg.name = list(names)
    msg.position = [float(v) for v in position]
    msg.velocity = [float(v) for v in velocity]
    return msg


def joint_state_positions(msg, names: Sequence[str]) -> np.ndarray:
    """Return the positions of ``names`` (in that order) from a ``sensor_msgs/JointState``.

    Raises
    ------
    ValueError
        When a name is missing, the position array is shorter than the names, or a value is
        not finite.
    """
    index = {name: i for i, name in enumerate(msg.name)}
    if len(msg.position) != len(msg.name):
        raise ValueError(f'joint state has {len(msg.name)} names and {len(msg.position)} '
                         'positions; they must match')
    missing = [n for n in names if n not in index]
    if missing:
        raise ValueError(f'joint state lacks {missing}; it has {list(msg.name)}')
    q = np.array([msg.position[index[n]] for n in names], dtype=np.float64)
    if not np.all(np.isfinite(q)):
        raise ValueError(f'joint state positions hold NaN or inf: {q.tolist()}')
    return q


def stamp_to_seconds(stamp) -> float:
    """Seconds of a ``builtin_interfaces/Time``."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def seconds_to_stamp(msg_type, seconds: float):
    """A ``builtin_interfaces/Time`` of ``msg_type`` for ``seconds`` >= 0 (nanoseconds rounded).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> stamp = seconds_to_stamp(SimpleNamespace, 12.25)
    >>> stamp.sec, stamp.nanosec, stamp_to_seconds(stamp)
    (12, 250000000, 12.25)
    """
    if not np.isfinite(seconds) or seconds < 0:
        raise ValueError(f'seconds must be a finite number >= 0, got {seconds}')
    ns = int(round(float(seconds) * 1e9))
    return msg_type(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def progress_to_msg(msg_type, progress, joints, spans_si, stamp, serving: str):
    """An apprentice_msgs/LearningProgress of the online learner's progress.

    ``msg_type`` is the message class, ``progress`` an
    :class:`eye_arm_nodes.cores.online.Progress`; the CV RMSE goes out in normalised units
    and, times ``spans_si``, in SI (rad, m), kinds x joints row-major.
    """
    msg = msg_type()
    msg.header.stamp = stamp
    msg.n_examples = int(progress.n_examples)
    msg.cv_folds = int(progress.cv_folds)
    msg.joints = list(joints)
    msg.model_kinds = list(progress.kinds)
    msg.n_fitted = [int(v) for v in progress.n_fitted]
    msg.current = [bool(v) for v in progress.current]
    msg.cv_rmse = [float(v) for v in progress.cv_rmse.ravel()]
    msg.cv_rmse_si = [float(v) for v in (progress.cv_rmse * np.asarray(spans_si)).ravel()]
    msg.serving = serving
    return msg
