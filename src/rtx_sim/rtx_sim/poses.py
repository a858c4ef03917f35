"""Teaching poses and demonstration trajectories, in normalised thesis commands.

Teaching poses (thesis sec. 6.1.4): the image-command pairs "were selected to
(approximately) uniformly cover the workspace" (97 pairs in 2D, 175 in 3D, sec. 6.7), and "it
was easier to have minimal arm posture changes in consecutive examples, so that the human
could track them". :func:`teaching_poses` lays a jittered grid over the teaching range and
visits it in a serpentine (boustrophedon) order: neighbours in the list are neighbours in
the workspace.

Demonstrations: :func:`demo_trajectory` gives smooth task movements for the master (a wave
of the forearm, reaches to the front and to the back, a circle drawn by the hand), starting
and ending at rest.
"""

from __future__ import annotations

import math

import numpy as np

from rtx_sim.commands import command_range

__all__ = ['DEMOS', 'demo_trajectory', 'teaching_poses']

DEMOS = ('wave', 'reach', 'circle')
_DEFAULT_N = {'2d': 97, '3d': 175}
#: RTX link lengths (m) used to draw the circle demonstration.
_LINK = 0.2535


def _check_int(name: str, value: object, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f'{name} must be an int, got {type(value).__name__}')
    if value < low:
        raise ValueError(f'{name} must be >= {low}, got {value}')
    return int(value)


def _split(n: int, parts: int) -> list[int]:
    """Split n into ``parts`` counts differing by at most one, extras spread evenly."""
    base, extra = divmod(n, parts)
    counts = [base] * parts
    if extra:
        for k in np.linspace(0, parts - 1, extra).round().astype(int):
            counts[k] += 1
    return counts


def _serpentine(n: int, lo: np.ndarray, hi: np.ndarray, jitter: float,
                rng: np.random.Generator) -> np.ndarray:
    """Return n jittered grid points over the rectangle [lo, hi] in serpentine order."""
    span = hi - lo
    rows = max(1, min(n, round(math.sqrt(n * span[1] / span[0]))))
    counts = [c for c in _split(n, rows) if c > 0]
    rows = len(counts)
    pts = []
    dy = span[1] / rows
    for r, k in enumerate(counts):
        dx = span[0] / k
        x = lo[0] + (np.arange(k) + 0.5) * dx + jitter * dx * rng.uniform(-0.5, 0.5, k)
        y = lo[1] + (r + 0.5) * dy + jitter * dy * rng.uniform(-0.5, 0.5, k)
        row = np.stack([x, y], axis=1)
        pts.append(row if r % 2 == 0 else row[::-1])
    return np.clip(np.concatenate(pts, axis=0), lo, hi)


def teaching_poses(scenario: str = '2d', n: int | None = None, seed: int = 0,
                   jitter: float = 0.5) -> np.ndarray:
    """Return teaching poses that cover the workspace, ordered for easy imitation.

    Parameters
    ----------
    scenario : {'2d', '3d'}
        2D: (shoulder, elbow) over :data:`rtx_sim.commands.COMMAND_RANGE_2D`; 3D:
        (shoulder, elbow, z) over :data:`rtx_sim.commands.COMMAND_RANGE_3D`.
    n : int, optional
        Number of poses; default 97 in 2D and 175 in 3D (thesis secs. 6.1.4 and 6.7).
    seed : int, optional
        Seed of the jitter.
    jitter : float, optional
        Random displacement of each grid point, as a fraction of the grid spacing, in [0, 1).

    Returns
    -------
    numpy.ndarray, shape (n, 2) or (n, 3)
        Normalised commands within the teaching range.

    Notes
    -----
    A grid of about ``sqrt(n h / w)`` rows over the (shoulder, elbow) rectangle of width
    ``w`` and height ``h``, the points of each row evenly spaced and jittered, visited row by
    row in alternating directions. In 3D, ``round((n dz^2 / (w h))^(1/3))`` layers in z each
    hold such a serpentine, consecutive layers run in opposite directions so that each starts
    where the previous ended.

    Examples
    --------
    >>> p = teaching_poses('2d')
    >>> p.shape
    (97, 2)
    """
    rng_range = command_range(scenario)
    if n is None:
        n = _DEFAULT_N[scenario]
    n = _check_int('n', n, 1)
    seed = _check_int('seed', seed, 0)
    jitter = float(jitter)
    if not 0.0 <= jitter < 1.0:
        raise ValueError(f'jitter must be in [0, 1), got {jitter}')
    rng = np.random.default_rng(seed)
    lo, hi = rng_range[:, 0], rng_range[:, 1]
    if scenario == '2d':
        return _serpentine(n, lo, hi, jitter, rng)
    span = hi - lo
    layers = max(1, min(n, round((n * span[2] ** 2 / (span[0] * span[1])) ** (1.0 / 3.0))))
    counts = [c for c in _split(n, layers) if c > 0]
    layers = len(counts)
    dz = span[2] / layers
    out = []
    for layer, k in enumerate(counts):
        plane = _serpentine(k, lo[:2], hi[:2], jitter, rng)
        if layer % 2 == 1:
            plane = plane[::-1]
        z = lo[2] + (layer + 0.5) * dz + jitter * dz * rng.uniform(-0.5, 0.5, k)
        out.append(np.column_stack([plane, np.clip(z, lo[2], hi[2])]))
    return np.concatenate(out, axis=0)


def _minjerk(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk profile 10 s^3 - 15 s^4 + 6 s^5 on [0, 1], at rest at both ends."""
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def _through(waypoints: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Minimum-jerk segments of equal duration through the waypoints, s in [0, 1]."""
    segs = waypoints.shape[0] - 1
    x = np.clip(s, 0.0, 1.0) * segs
    k = np.minimum(x.astype(int), segs - 1)
    a = _minjerk(x - k)[:, None]
    return waypoints[k] * (1.0 - a) + waypoints[k + 1] * a


def _circle_cmds(phi: np.ndarray) -> np.ndarray:
    """Thesis commands putting the RTX hand on a circle (centre (0.25, 0.25), r 0.1 m)."""
    px = 0.25 + 0.10 * np.cos(phi)
    py = 0.25 + 0.10 * np.sin(phi)
    d2 = px**2 + py**2
    cos_flex = np.clip((d2 - 2.0 * _LINK**2) / (2.0 * _LINK**2), -1.0, 1.0)
    flex = np.arccos(cos_flex)  # elbow flexion >= 0: forearm turns towards the front
    upper = np.arctan2(py, px) - np.arctan2(np.sin(flex), 1.0 + np.cos(flex))
    theta_s = 0.5 * np.pi - upper
    theta_e = np.pi - flex
    return np.stack([theta_s / np.pi, theta_e / np.pi], axis=1)


def demo_trajectory(name: str = 'wave', scenario: str = '2d', duration: float = 10.0,
                    rate: float = 30.0) -> tuple[np.ndarray, np.ndarray]:
    """Return a smooth task trajectory for the master to demonstrate.

    Parameters
    ----------
    name : {'wave', 'reach', 'circle'}
        'wave': the forearm waves at 0.5 Hz with the upper arm slightly to the front;
        'reach': reach to the front, back to the start, reach to the back-side, back (the
        column goes down at each reach in 3D, as for picking); 'circle': the hand draws a
        circle of 0.1 m radius (one per 5 s; in 3D the column rises and falls with it).
    scenario : {'2d', '3d'}
        2 commands (shoulder, elbow) or 3 (shoulder, elbow, z).
    duration : float, optional
        Length (s), > 0.
    rate : float, optional
        Samples per second, > 0.

    Returns
    -------
    t : numpy.ndarray, shape (m,)
        Sample times from 0 (s), spaced 1 / rate, the last one <= duration.
    cmds : numpy.ndarray, shape (m, 2) or (m, 3)
        Normalised commands within the scenario's teaching range; speed and acceleration
        zero at both ends.

    Examples
    --------
    >>> t, c = demo_trajectory('circle', '3d', duration=5.0, rate=10.0)
    >>> t.shape, c.shape
    ((51,), (51, 3))
    """
    if name not in DEMOS:
        raise ValueError(f'name must be one of {DEMOS}, got {name!r}')
    limits = command_range(scenario)
    duration = float(duration)
    rate = float(rate)
    if not math.isfinite(duration) or duration <= 0.0:
        raise ValueError(f'duration must be a finite number > 0 s, got {duration}')
    if not math.isfinite(rate) or rate <= 0.0:
        raise ValueError(f'rate must be a finite number > 0 Hz, got {rate}')
    m = math.floor(duration * rate + 1e-9) + 1
    t = np.arange(m) / rate
    s = t / duration
    three = scenario == '3d'
    if name == 'wave':
        envelope = np.sin(np.pi * s) ** 2
        shoulder = 0.35 + 0.05 * np.sin(np.pi * s) ** 2
        elbow = 0.65 + 0.22 * envelope * np.sin(2.0 * np.pi * 0.5 * t)
        cmds = np.column_stack([shoulder, elbow])
        if three:
            cmds = np.column_stack([cmds, 0.6 + 0.2 * np.sin(np.pi * s) ** 2])
    elif name == 'reach':
        if three:
            way = np.array([[0.45, 0.55, 0.8], [0.12, 0.95, 0.2], [0.45, 0.55, 0.8],
                            [0.68, 0.9, 0.3], [0.45, 0.55, 0.8]])
        else:
            way = np.array([[0.45, 0.55], [0.12, 0.95], [0.45, 0.55], [0.66, 0.9],
                            [0.45, 0.55]])
        cmds = _through(way, s)
    else:
        cycles = max(1, round(duration / 5.0))
        phi = 2.0 * np.pi * cycles * _minjerk(s)
        cmds = _circle_cmds(phi)
        if three:
            cmds = np.column_stack([cmds, 0.5 + 0.3 * np.sin(phi)])
    if np.any(cmds < limits[:, 0] - 1e-12) or np.any(cmds > limits[:, 1] + 1e-12):
        raise AssertionError(f'demo {name!r} left the teaching range')  # a bug, not an input
    return t, cmds
