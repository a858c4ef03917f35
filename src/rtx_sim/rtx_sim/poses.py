"""Teaching poses and demonstration trajectories, in normalised thesis commands.

Teaching poses (thesis sec. 6.1.4): the image-command pairs "were selected to
(approximately) uniformly cover the workspace" (97 pairs in 2D, 175 in 3D, sec. 6.7), and "it
was easier to have minimal arm posture changes in consecutive examples, so that the human
could track them". :func:`teaching_poses` lays a jittered grid over the teaching range and
visits it in a serpentine (boustrophedon) order: neighbours in the list are neighbours in
the workspace (``plan='thesis'``).

Beyond the thesis, ``plan='covering'`` chooses the poses uniformly in what the overhead camera
sees rather than in joint space (:func:`image_features`: the elbow and the wrist seen from
above), the extremes of every command included: the corners of the teaching range, then
farthest-point sampling in image space over a dense set of candidate commands within the
range, visited in a nearest-neighbour order.

Demonstrations: :func:`demo_trajectory` gives smooth task movements for the master (a wave
of the forearm, reaches to the front and to the back, a circle drawn by the hand), starting
and ending at rest.
"""

from __future__ import annotations

import math

import numpy as np

from rtx_sim.commands import ZED_STROKE_3D, command_range

__all__ = ['DEMOS', 'PLANS', 'covering_radius', 'demo_trajectory', 'image_features',
           'teaching_poses']

DEMOS = ('wave', 'reach', 'circle')
_DEFAULT_N = {'2d': 97, '3d': 175}
#: RTX link lengths (m) used to draw the circle demonstration.
_LINK = 0.2535
#: Pose plans of :func:`teaching_poses`.
PLANS = ('thesis', 'covering')
#: Person's upper arm (shoulder to elbow) and forearm (elbow to wrist) in the arm plane (m),
#: as in ``models/human_arm/human_arm.xml``.
_HUMAN_LINKS = (0.29, 0.25)
#: Candidate commands of the covering plan: a full grid of ``_GRID_POINTS`` per command
#: (its boundary holds the extremes) and ``max(_MIN_CANDIDATES, _CANDIDATES_PER_POSE * n)``
#: uniform random points of the teaching range.
_GRID_POINTS = {'2d': 41, '3d': 15}
_CANDIDATES_PER_POSE = 40
_MIN_CANDIDATES = 3000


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


def image_features(scenario: str, cmds: object) -> np.ndarray:
    """Where the arm is seen from above: elbow and wrist positions for normalised commands.

    Parameters
    ----------
    scenario : {'2d', '3d'}
        2D: the person's right arm (upper arm 0.29 m, forearm 0.25 m), seen by the straight-down
        ``human_overhead`` camera; 3D: the master RTX (links 0.2535 m) on its column.
    cmds : array_like, shape (p, 2) or (p, 3)
        Normalised (shoulder, elbow[, z]) commands.

    Returns
    -------
    numpy.ndarray, shape (p, 4) or (p, 6)
        2D: (elbow x, elbow y, wrist x, wrist y) relative to the shoulder, in metres of the
        arm plane; 3D: (elbow x, y, z, wrist x, y, z), z the column height above the bottom
        of the stroke.

    Notes
    -----
    The upper arm points along ``pi/2 - pi c_s`` and the forearm along
    ``pi/2 - pi c_s + pi - pi c_e`` (:mod:`rtx_sim.commands`). An overhead camera looking
    straight down images the arm plane by a similarity (pixel = scale x metres + offset), so
    Euclidean distances between these features are, up to one factor, distances between the
    elbow and wrist pixels: the elbow and the forearm's direction, what the eye sees of the
    arm. The hand beyond the wrist follows the wrist joint, which the commands do not set.

    Examples
    --------
    >>> image_features('2d', [[0.5, 1.0]]).round(3).tolist()   # arm straight to the side
    [[0.29, 0.0, 0.54, 0.0]]
    """
    limits = command_range(scenario)
    c = np.atleast_2d(np.asarray(cmds, dtype=float))
    if c.ndim != 2 or c.shape[1] != len(limits):
        raise ValueError(f'cmds must have shape (p, {len(limits)}) for {scenario!r}, got '
                         f'{np.shape(cmds)}')
    if not np.all(np.isfinite(c)):
        raise ValueError('cmds must be finite')
    upper, fore = _HUMAN_LINKS if scenario == '2d' else (_LINK, _LINK)
    a1 = 0.5 * np.pi - np.pi * c[:, 0]
    a2 = a1 + np.pi - np.pi * c[:, 1]
    ex, ey = upper * np.cos(a1), upper * np.sin(a1)
    wx, wy = ex + fore * np.cos(a2), ey + fore * np.sin(a2)
    if scenario == '2d':
        return np.column_stack([ex, ey, wx, wy])
    z = c[:, 2] * (ZED_STROKE_3D[1] - ZED_STROKE_3D[0])
    return np.column_stack([ex, ey, z, wx, wy, z])


def covering_radius(points: np.ndarray, probe: np.ndarray) -> float:
    """Largest distance from a probe point to its nearest point: the largest empty gap.

    Parameters
    ----------
    points : numpy.ndarray, shape (n, d)
        The set (e.g. :func:`image_features` of a plan).
    probe : numpy.ndarray, shape (m, d)
        Dense sample of the region to cover.

    Returns
    -------
    float
        ``max_i min_j |probe_i - points_j|``.

    Examples
    --------
    >>> covering_radius(np.array([[0.0], [1.0]]), np.linspace(0, 1, 5)[:, None])
    0.5
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    probe = np.atleast_2d(np.asarray(probe, dtype=float))
    if points.shape[1] != probe.shape[1] or len(points) == 0:
        raise ValueError(f'points and probe must be non-empty with the same number of columns, '
                         f'got {points.shape} and {probe.shape}')
    near = np.full(len(probe), np.inf)
    for start in range(0, len(points), 256):
        block = points[start:start + 256]
        d2 = ((probe[:, None, :] - block[None, :, :]) ** 2).sum(axis=-1)
        near = np.minimum(near, d2.min(axis=1))
    return float(np.sqrt(near.max()))


def _candidates(scenario: str, n: int, rng: np.random.Generator) -> np.ndarray:
    """Candidate commands of the covering plan: a full grid and uniform random points."""
    limits = command_range(scenario)
    axes = [np.linspace(lo, hi, _GRID_POINTS[scenario]) for lo, hi in limits]
    grid = np.stack(np.meshgrid(*axes, indexing='ij'), axis=-1).reshape(-1, len(limits))
    m = max(_MIN_CANDIDATES, _CANDIDATES_PER_POSE * n)
    inside = rng.uniform(limits[:, 0], limits[:, 1], (m, len(limits)))
    return np.concatenate([grid, inside], axis=0)


def _corners(limits: np.ndarray) -> np.ndarray:
    """The 2^d corners of a box, shape (2^d, d)."""
    d = len(limits)
    bits = (np.arange(2 ** d)[:, None] >> np.arange(d)[None, :]) & 1
    return np.where(bits == 1, limits[:, 1], limits[:, 0])


def _farthest_points(features: np.ndarray, first: list[int], n: int) -> list[int]:
    """Greedy farthest-point sampling: ``first``, then each next the farthest from the chosen."""
    chosen = list(first[:n])
    near = np.full(len(features), np.inf)
    for i in chosen:
        near = np.minimum(near, ((features - features[i]) ** 2).sum(axis=1))
    while len(chosen) < n:
        i = int(np.argmax(near))
        chosen.append(i)
        near = np.minimum(near, ((features - features[i]) ** 2).sum(axis=1))
    return chosen


def _nearest_neighbour_order(points: np.ndarray, start: int) -> np.ndarray:
    """Visit order: from ``start``, always the nearest pose not yet visited."""
    left = np.ones(len(points), dtype=bool)
    order = [start]
    left[start] = False
    while left.any():
        d = np.linalg.norm(points - points[order[-1]], axis=1)
        d[~left] = np.inf
        order.append(int(np.argmin(d)))
        left[order[-1]] = False
    return np.array(order)


def _covering(scenario: str, n: int, rng: np.random.Generator) -> np.ndarray:
    """The covering plan: corners, then farthest points in image space, in an easy order."""
    limits = command_range(scenario)
    corners = _corners(limits)
    cand = np.concatenate([corners, _candidates(scenario, n, rng)], axis=0)
    feats = image_features(scenario, cand)
    # the corners first (every command at both ends of its range), in farthest-point order
    # from a corner chosen by the seed; then farthest-point sampling over all candidates
    start = int(rng.integers(len(corners)))
    corner_order = _farthest_points(feats[:len(corners)], [start], len(corners))
    chosen = _farthest_points(feats, corner_order, n)
    pts = cand[chosen]
    # visit from the pose nearest the lower corner of the range (as the serpentine starts)
    first = int(np.argmin(np.linalg.norm((pts - limits[:, 0]) / np.ptp(limits, axis=1),
                                         axis=1)))
    return pts[_nearest_neighbour_order(pts / np.ptp(limits, axis=1), first)]


def teaching_poses(scenario: str = '2d', n: int | None = None, seed: int = 0,
                   jitter: float = 0.5, plan: str = 'thesis') -> np.ndarray:
    """Return teaching poses that cover the workspace, ordered for easy imitation.

    Parameters
    ----------
    scenario : {'2d', '3d'}
        2D: (shoulder, elbow) over :data:`rtx_sim.commands.COMMAND_RANGE_2D`; 3D:
        (shoulder, elbow, z) over :data:`rtx_sim.commands.COMMAND_RANGE_3D`.
    n : int, optional
        Number of poses; default 97 in 2D and 175 in 3D (thesis secs. 6.1.4 and 6.7).
    seed : int, optional
        Seed of the jitter (thesis plan) or of the candidates (covering plan).
    jitter : float, optional
        Random displacement of each grid point, as a fraction of the grid spacing, in [0, 1)
        (thesis plan only).
    plan : {'thesis', 'covering'}
        ``'thesis'``: a jittered grid in joint space, visited in a serpentine;
        ``'covering'`` (beyond the thesis): uniform in what the camera sees, extremes
        included (Notes).

    Returns
    -------
    numpy.ndarray, shape (n, 2) or (n, 3)
        Normalised commands within the teaching range.

    Notes
    -----
    Thesis plan: a grid of about ``sqrt(n h / w)`` rows over the (shoulder, elbow) rectangle
    of width ``w`` and height ``h``, the points of each row evenly spaced and jittered,
    visited row by row in alternating directions. In 3D, ``round((n dz^2 / (w h))^(1/3))``
    layers in z each hold such a serpentine, consecutive layers run in opposite directions so
    that each starts where the previous ended.

    Covering plan: the candidates are a full grid over the range (41 points per command in
    2D, 15 in 3D; its boundary holds the extremes) and ``max(3000, 40 n)`` uniform random
    commands within the range, drawn with ``seed``. The plan takes the ``2^d`` corners of the
    range first (each command at both ends of its range, jointly), then greedy farthest-point
    sampling in the space of :func:`image_features` (elbow and wrist as seen from above):
    each next pose is the candidate farthest from every pose taken, which keeps the largest
    empty gap of the image space small. With ``n < 2^d`` only ``n`` corners are taken, in
    farthest-point order from a corner chosen by ``seed``. The poses are then visited in a
    nearest-neighbour order in command space from the one nearest the lower corner, so that
    consecutive poses are near each other, as the thesis asks.

    Examples
    --------
    >>> p = teaching_poses('2d')
    >>> p.shape
    (97, 2)
    >>> c = teaching_poses('2d', 22, plan='covering')
    >>> float(c[:, 0].min()), float(c[:, 0].max())
    (0.05, 0.7)
    """
    if plan not in PLANS:
        raise ValueError(f'plan must be one of {PLANS}, got {plan!r}')
    rng_range = command_range(scenario)
    if n is None:
        n = _DEFAULT_N[scenario]
    n = _check_int('n', n, 1)
    seed = _check_int('seed', seed, 0)
    jitter = float(jitter)
    if not 0.0 <= jitter < 1.0:
        raise ValueError(f'jitter must be in [0, 1), got {jitter}')
    rng = np.random.default_rng(seed)
    if plan == 'covering':
        return _covering(scenario, n, rng)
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
