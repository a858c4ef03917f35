"""Normalised thesis commands <-> joint angles of the RTX and of the human arm.

The thesis (sec. 6.1.3, Fig. 6.3) describes a posture by two angles seen from above:

* the shoulder angle ``theta_s`` in [0, 180] deg, measured from the frontal direction:
  0 = arm pointing to the front, 90 = arm held to the side ('home'), 180 = arm to the back
  (right arm in a horizontal plane);
* the elbow angle ``theta_e`` in [0, 180] deg between the upper arm and the lower arm,
  180 = fully extended;

each mapped linearly onto [0, 1]. In 3D a third command is the height of the RTX column (zed)
over the stroke used by the experiments, :data:`ZED_STROKE_3D`, mapped onto [0, 1].

Both arm models share one base frame (see the model READMEs): +x is "to the side", +y is
"front", +z up, and every joint turns counter-clockwise seen from above. With that frame the
upper arm points along the angle ``pi/2 - theta_s`` and the forearm along
``pi/2 - theta_s + (pi - theta_e)``, so for both the RTX and the human

``shoulder = pi/2 - pi * c_s``, ``elbow = pi - pi * c_e``, ``zed = z0 + c_z * (z1 - z0)``.

Equal commands then give the same link directions seen from above, i.e. similar-looking
postures of the robot and of the person (only the link lengths differ).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    'ANGLE_SPAN_DEG',
    'COMMAND_JOINTS',
    'COMMAND_RANGE_2D',
    'COMMAND_RANGE_3D',
    'KINDS',
    'ZED_2D',
    'ZED_SPAN_M',
    'ZED_STROKE_3D',
    'command_range',
    'joint_span',
    'joint_unit',
    'to_joint',
    'to_normalized',
]

KINDS = ('rtx', 'human')

#: Column stroke (m) that the 3D command z in [0, 1] spans.
ZED_STROKE_3D: tuple[float, float] = (0.25, 0.85)
#: Column height (m) at which the apprentice works in the 2D experiments (z command 1.0).
ZED_2D: float = 0.85

#: Degrees spanned by a normalised angle command (shoulder, elbow): 1 is 180 deg (sec. 6.1.3).
ANGLE_SPAN_DEG: float = 180.0
#: Metres spanned by the normalised z command: the column stroke :data:`ZED_STROKE_3D`.
ZED_SPAN_M: float = ZED_STROKE_3D[1] - ZED_STROKE_3D[0]
#: Names of the normalised command components, in command order (z only in 3D).
COMMAND_JOINTS: tuple[str, ...] = ('shoulder', 'elbow', 'z')

#: Sub-range of the normalised (shoulder, elbow) commands used for teaching in 2D: reachable
#: by the RTX (elbow <= 151 deg, so c_e >= 0.161) and by a person's right arm (horizontal
#: extension behind the side <= 40 deg, so c_s <= 0.72; elbow flexion <= 145 deg, so
#: c_e >= 0.194), with margins that keep the RTX hand clear of its column.
COMMAND_RANGE_2D: tuple[tuple[float, float], ...] = ((0.05, 0.70), (0.25, 1.0))
#: Sub-range of (shoulder, elbow, z) used for teaching in 3D (robot master: the full shoulder
#: range minus a margin, the same elbow range as in 2D, the whole used column stroke).
COMMAND_RANGE_3D: tuple[tuple[float, float], ...] = ((0.05, 0.95), (0.25, 1.0), (0.0, 1.0))


def command_range(scenario: str) -> np.ndarray:
    """Return the teaching command range of a scenario.

    Parameters
    ----------
    scenario : {'2d', '3d'}
        The experiment.

    Returns
    -------
    numpy.ndarray, shape (2, 2) or (3, 2)
        Lower and upper bound of each normalised command.

    Examples
    --------
    >>> command_range('2d').shape
    (2, 2)
    """
    if scenario == '2d':
        return np.array(COMMAND_RANGE_2D, dtype=float)
    if scenario == '3d':
        return np.array(COMMAND_RANGE_3D, dtype=float)
    raise ValueError(f"scenario must be one of '2d', '3d', got {scenario!r}")


def joint_span(joint: str, unit: str = 'report') -> float:
    """What a normalised command of 1 spans, for one command component.

    Parameters
    ----------
    joint : {'shoulder', 'elbow', 'z'}
        The command component (:data:`COMMAND_JOINTS`).
    unit : {'report', 'si'}
        ``'report'``: degrees for shoulder and elbow, millimetres for z (the units of the
        thesis' figures and of every report); ``'si'``: radians and metres.

    Returns
    -------
    float
        The span: 180 deg or pi rad for an angle, :data:`ZED_SPAN_M` in mm or m for z.

    Raises
    ------
    ValueError
        For an unknown joint or unit.

    Examples
    --------
    >>> joint_span('elbow'), joint_span('z'), joint_span('z', 'si')
    (180.0, 600.0, 0.6)
    """
    if joint not in COMMAND_JOINTS:
        raise ValueError(f'joint must be one of {COMMAND_JOINTS}, got {joint!r}')
    if unit == 'report':
        return 1000.0 * ZED_SPAN_M if joint == 'z' else ANGLE_SPAN_DEG
    if unit == 'si':
        return ZED_SPAN_M if joint == 'z' else math.pi
    raise ValueError(f"unit must be 'report' or 'si', got {unit!r}")


def joint_unit(joint: str) -> str:
    """The report unit of a command component: ``'mm'`` for z, ``'deg'`` for the angles.

    Examples
    --------
    >>> joint_unit('shoulder'), joint_unit('z')
    ('deg', 'mm')
    """
    if joint not in COMMAND_JOINTS:
        raise ValueError(f'joint must be one of {COMMAND_JOINTS}, got {joint!r}')
    return 'mm' if joint == 'z' else 'deg'


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise ValueError(f'kind must be one of {KINDS}, got {kind!r}')


def _as_last_dim(x: object, name: str, kind: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    allowed = (2, 3) if kind == 'rtx' else (2,)
    if arr.ndim not in (1, 2) or arr.shape[-1] not in allowed:
        raise ValueError(
            f'{name} for kind {kind!r} must have shape (k,) or (n, k) with k in {allowed}, '
            f'got shape {arr.shape}'
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name} must be finite, got {arr.tolist()}')
    return arr


def to_joint(kind: str, cmd: object) -> np.ndarray:
    """Map normalised thesis commands to joint positions (SI).

    Parameters
    ----------
    kind : {'rtx', 'human'}
        Which arm the joint positions are for.
    cmd : array_like, shape (k,) or (n, k)
        Normalised commands in [0, 1]: (shoulder, elbow) with k = 2, or (shoulder, elbow, z)
        with k = 3 (RTX only).

    Returns
    -------
    numpy.ndarray, shape (k,) or (n, k)
        Joint positions: shoulder and elbow in radians, then zed in metres when k = 3.

    Raises
    ------
    ValueError
        For a wrong shape, a non-finite value or a command outside [0, 1].

    Notes
    -----
    Thesis sec. 6.1.3 (Fig. 6.3): ``theta_s = 180 c_s`` deg, ``theta_e = 180 c_e`` deg; the
    joints are ``shoulder = pi/2 - theta_s``, ``elbow = pi - theta_e`` and
    ``zed = z0 + c_z (z1 - z0)`` with ``(z0, z1) =`` :data:`ZED_STROKE_3D`.

    Examples
    --------
    >>> to_joint('rtx', [0.5, 1.0]).round(6).tolist()
    [0.0, 0.0]
    >>> to_joint('human', [0.0, 0.5]).round(4).tolist()
    [1.5708, 1.5708]
    """
    _check_kind(kind)
    c = _as_last_dim(cmd, 'cmd', kind)
    if np.any((c < 0.0) | (c > 1.0)):
        raise ValueError(f'cmd values must lie in [0, 1], got {c.tolist()}')
    q = np.empty_like(c)
    q[..., 0] = 0.5 * np.pi - np.pi * c[..., 0]
    q[..., 1] = np.pi - np.pi * c[..., 1]
    if c.shape[-1] == 3:
        z0, z1 = ZED_STROKE_3D
        q[..., 2] = z0 + c[..., 2] * (z1 - z0)
    return q


def to_normalized(kind: str, q: object) -> np.ndarray:
    """Map joint positions (SI) to normalised thesis commands, the inverse of :func:`to_joint`.

    Parameters
    ----------
    kind : {'rtx', 'human'}
        Which arm the joint positions come from.
    q : array_like, shape (k,) or (n, k)
        (shoulder, elbow) in radians, and zed in metres when k = 3 (RTX only).

    Returns
    -------
    numpy.ndarray, shape (k,) or (n, k)
        Normalised commands. They are not clipped: a posture outside the thesis' ranges
        (e.g. the RTX elbow bent backwards, elbow < 0) gives values outside [0, 1].

    Notes
    -----
    Thesis sec. 6.1.3: ``c_s = (pi/2 - shoulder) / pi``, ``c_e = (pi - elbow) / pi``,
    ``c_z = (zed - z0) / (z1 - z0)``.

    Examples
    --------
    >>> to_normalized('rtx', [0.0, np.pi / 2]).tolist()
    [0.5, 0.5]
    """
    _check_kind(kind)
    qq = _as_last_dim(q, 'q', kind)
    c = np.empty_like(qq)
    c[..., 0] = (0.5 * np.pi - qq[..., 0]) / np.pi
    c[..., 1] = (np.pi - qq[..., 1]) / np.pi
    if qq.shape[-1] == 3:
        z0, z1 = ZED_STROKE_3D
        c[..., 2] = (qq[..., 2] - z0) / (z1 - z0)
    return c
