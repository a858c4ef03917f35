"""Where the 3D cameras go: a small search by cross-validation on the training poses.

The scene file ``scene_3d.xml`` fixes ``master_oblique`` (the thesis' single view) and
``master_side`` (a second view, beyond the thesis).  This module re-runs the choice: each
candidate placement renders the same teaching poses, a camera that sees the apprentice is
rejected, the others are scored by the 5-fold cross-validation of the classic neuron (the
thesis' 3D model) on the training poses only, and the lowest score is CV's pick.  Whether the
scene's own camera is that pick is a verdict the report can answer with no.

Oblique candidates stand at a person's eye height, at several azimuths and distances from
the middle of the master's workspace, look at the middle of the volume the arm sweeps over
the teaching poses, and take the smallest field of view that keeps all of it in view (with a
margin).  Side candidates look horizontally at the master's column.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from eye_arm_nodes.experiments.data import DataSet, ExperimentConfig, collect_3d, two_views
from eye_arm_nodes.experiments.geometry import CameraView, look_at_matrix
from eye_arm_nodes.experiments.progress import status
from eye_arm_nodes.experiments.scoring import cross_validate
from rtx_sim import World, commands

__all__ = [
    'Candidate',
    'SIDE_RULE',
    'OBLIQUE_RULE',
    'cv_score',
    'frame',
    'oblique_candidates',
    'pick',
    'search',
    'sees_apprentice',
    'side_candidates',
    'swept_points',
]

#: The rule that picks ``master_oblique``: lowest :func:`cv_score` (all three joints).
#: The joints of the 3D commands (the CV errors' order).
JOINTS_3D = ('shoulder', 'elbow', 'z')
OBLIQUE_RULE = ('lowest CV score ('
                + ' + '.join(f'{j} / {commands.joint_span(j):g} {commands.joint_unit(j)}'
                             for j in JOINTS_3D) + ')')
#: The rule that picks the second camera: lowest CV z on both views (its purpose is z).
SIDE_RULE = 'lowest CV z reading both views'
#: Person's eye height (m) of the oblique candidates.
EYE_HEIGHT = 1.8
#: Azimuths (deg from +x about the workspace middle) and distances (m) of the oblique grid.
AZIMUTHS_DEG = (0.0, 30.0, 60.0)
DISTANCES_M = (1.2, 1.7)
#: Relative margin of the framing: the field of view is this much wider than the sweep.
MARGIN = 0.08
#: Image aspect ratio (width / height) of the cameras.
ASPECT = 256.0 / 192.0


@dataclass(frozen=True)
class Candidate:
    """A camera placement to try.

    Attributes
    ----------
    name : str
        Label in the report.
    view : CameraView or None
        The placement; ``None`` is the scene's own camera.
    """

    name: str
    view: CameraView | None


def swept_points(H: np.ndarray) -> np.ndarray:
    """Corners of the master arm's moving parts over postures (world frame, m).

    Parameters
    ----------
    H : numpy.ndarray, shape (p, 3)
        Normalised (shoulder, elbow, z) commands of the master.

    Returns
    -------
    numpy.ndarray, shape (k, 3)
        The 8 corners of the bounding box of every geom that moves between the postures,
        in every posture.
    """
    H = np.atleast_2d(np.asarray(H, dtype=float))
    if H.ndim != 2 or H.shape[1] != 3 or len(H) < 2:
        raise ValueError(f'H must have shape (p, 3) with p >= 2, got {H.shape}')
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    with World('scene_3d') as world:
        m = world.model
        names = world.joint_names('master')
        idx = [names.index(f'master_{j}') for j in ('shoulder', 'elbow', 'zed')]
        base = world.keyframe_positions('master')
        limits = world.joint_limits('master')
        geoms = [g for g in range(m.ngeom)
                 if m.body(int(m.geom_bodyid[g])).name.startswith('master/')]
        centres, frames = [], []
        for h in H:
            q = base.copy()
            q[idx] = commands.to_joint('rtx', h)
            world.set_joint_positions('master', np.clip(q, limits[:, 0], limits[:, 1]))
            centres.append(world.data.geom_xpos[geoms].copy())
            frames.append(world.data.geom_xmat[geoms].reshape(-1, 3, 3).copy())
        centres_a = np.stack(centres)
        moving = np.ptp(centres_a, axis=0).max(axis=1) > 1e-3
        aabb = m.geom_aabb[geoms]
        points = []
        for c, R in zip(centres_a, frames, strict=True):
            for g in np.flatnonzero(moving):
                local = aabb[g, :3] + signs * aabb[g, 3:]
                points.append(c[g] + local @ R[g].T)
    return np.concatenate(points)


def frame(pos: np.ndarray, points: np.ndarray, target: np.ndarray | None = None,
          margin: float = MARGIN, aspect: float = ASPECT) -> CameraView:
    """The placement at ``pos`` that sees all ``points`` with the smallest field of view.

    Parameters
    ----------
    pos : numpy.ndarray, shape (3,)
        Camera position (m).
    points : numpy.ndarray, shape (k, 3)
        What must be in view (:func:`swept_points`).
    target : numpy.ndarray, shape (3,), optional
        Point to look at; default the middle of the points' bounding box.
    margin : float
        Relative widening of the field of view.
    aspect : float
        Image width over height.

    Returns
    -------
    CameraView
        ``pos``, the target, and the vertical field of view (deg).

    Notes
    -----
    With the camera axes of :func:`look_at_matrix`, a point at camera coordinates
    ``(u, v, -d)`` is in view when ``|v| / d <= tan(fovy / 2)`` and
    ``|u| / d <= aspect tan(fovy / 2)``.

    Examples
    --------
    >>> pts = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])   # 2 m tall, 2 m away
    >>> round(frame(np.array([2.0, 0.0, 0.0]), pts, margin=0.0).fovy, 3)
    53.13
    """
    pos = np.asarray(pos, dtype=float)
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 1:
        raise ValueError(f'points must have shape (k, 3) with k >= 1, got {points.shape}')
    if target is None:
        target = 0.5 * (points.min(axis=0) + points.max(axis=0))
    R = look_at_matrix(pos, np.asarray(target, dtype=float))
    local = (points - pos) @ R
    depth = -local[:, 2]
    if np.any(depth <= 0):
        raise ValueError('some points are behind the camera')
    half = max(float(np.max(np.abs(local[:, 1]) / depth)),
               float(np.max(np.abs(local[:, 0]) / depth)) / aspect)
    fovy = 2.0 * np.degrees(np.arctan(half * (1.0 + margin)))
    return CameraView(tuple(round(float(v), 3) for v in pos),
                      tuple(round(float(v), 3) for v in target), round(float(fovy), 2))


def sees_apprentice(view: CameraView | None, camera: str) -> bool:
    """Whether ``camera`` at ``view`` sees any part of the apprentice RTX.

    The apprentice is rendered at home and at a posture far from it; any changed pixel
    means the apprentice is in view (it would then see itself beside the master).
    """
    with World('scene_3d') as world:
        if view is not None:
            view.apply(world, camera)
        world.set_joint_positions('apprentice', world.keyframe_positions('apprentice'))
        home = world.render(camera)
        q = world.keyframe_positions('apprentice')
        names = world.joint_names('apprentice')
        far = {'apprentice_shoulder': 0.9, 'apprentice_elbow': 0.8, 'apprentice_zed': -1.2}
        for name, value in far.items():
            q[names.index(name)] = value
        limits = world.joint_limits('apprentice')
        world.set_joint_positions('apprentice', np.clip(q, limits[:, 0], limits[:, 1]))
        return not np.array_equal(world.render(camera), home)


def cv_score(cv: list[float]) -> float:
    """Errors of the three joints as fractions of the normalised command scale, summed.

    Examples
    --------
    >>> cv_score([18.0, 36.0, 60.0])
    0.4
    """
    if len(cv) != 3:
        raise ValueError(f'cv must hold 3 errors (shoulder, elbow, z), got {len(cv)}')
    spans = [commands.joint_span(j) for j in JOINTS_3D]
    return round(float(sum(e / s for e, s in zip(cv, spans, strict=True))), 4)


def oblique_candidates(points: np.ndarray, azimuths: tuple[float, ...] = AZIMUTHS_DEG,
                       distances: tuple[float, ...] = DISTANCES_M,
                       height: float = EYE_HEIGHT) -> list[Candidate]:
    """Placements at a person's eye height around the workspace, each framing the sweep.

    Parameters
    ----------
    points : numpy.ndarray, shape (k, 3)
        The master's sweep (:func:`swept_points`).
    azimuths : tuple of float
        Degrees from +x about the middle of the sweep.
    distances : tuple of float
        Horizontal distances (m) from the middle.
    height : float
        Camera height (m).

    Returns
    -------
    list of Candidate
        One per azimuth and distance, named ``az A, d D, h H``.
    """
    middle = 0.5 * (points.min(axis=0) + points.max(axis=0))
    out = []
    for d in distances:
        for az in azimuths:
            a = np.radians(az)
            pos = np.array([middle[0] + d * np.cos(a), middle[1] + d * np.sin(a), height])
            out.append(Candidate(f'az {az:g}, d {d:g}, h {height:g}', frame(pos, points)))
    return out


def side_candidates(points: np.ndarray, column: tuple[float, float] = (0.15, 0.0)
                    ) -> list[Candidate]:
    """Views of the master's column from the side, 2 m away, each framing the sweep.

    Parameters
    ----------
    points : numpy.ndarray, shape (k, 3)
        The master's sweep (:func:`swept_points`).
    column : tuple of float
        (x, y) of the vertical line the cameras look at (m), at the middle height of the
        sweep.

    Returns
    -------
    list of Candidate
        Facing +y from 1.2 m high (looking down at the column), and at the middle height
        facing -x and from azimuth -45 deg (horizontal views).
    """
    cx, cy = column
    mid = 0.5 * float(points[:, 2].min() + points[:, 2].max())
    az = np.radians(-45.0)
    specs = (('facing +y, d 2, h 1.2', (cx, cy - 2.0, 1.2)),
             (f'facing -x, d 2, h {mid:.2f}', (cx + 2.0, cy, mid)),
             (f'azimuth -45, d 2, h {mid:.2f}', (cx + 2.0 * np.cos(az), cy + 2.0 * np.sin(az),
                                                 mid)))
    return [Candidate(name, frame(np.array(pos), points, target=np.array([cx, cy, mid])))
            for name, pos in specs]


def pick(rows: dict[str, dict], key: str) -> str:
    """Name of the row with the lowest ``key`` among those that do not see the apprentice."""
    pool = [n for n, r in rows.items() if not r['sees_apprentice'] and r.get(key) is not None]
    if not pool:
        raise ValueError('no candidate is usable (every one sees the apprentice)')
    return min(pool, key=lambda n: rows[n][key])


def search(cfg: ExperimentConfig, camera: str, candidates: list[Candidate],
           known: dict[str, list[float]] | None = None,
           first_view: DataSet | None = None) -> dict[str, Any]:
    """Score camera placements by 5-fold CV of the classic neuron on the training poses.

    Parameters
    ----------
    cfg : ExperimentConfig
        Poses, epochs and seed (the 3D protocol).
    camera : str
        The scene camera re-placed by each candidate.
    candidates : list of Candidate
        Placements; a ``view`` of ``None`` is the scene's own camera.
    known : dict, optional
        CV errors already computed (same protocol), by candidate name: not computed again.
    first_view : DataSet, optional
        When given, each candidate is the second view and the neuron reads both
        (:func:`~eye_arm_nodes.experiments.data.two_views`).

    Returns
    -------
    dict
        ``{name: row}`` with ``pos_m``, ``target_m``, ``fovy_deg`` (``None`` for the
        scene's own), ``sees_apprentice``, ``cv5`` (deg, deg, mm; ``None`` when it sees the
        apprentice), ``score`` (:func:`cv_score`) and ``cv_z_mm``.
    """
    known = known or {}
    rows: dict[str, dict] = {}
    for cand in candidates:
        status(f'camera search ({camera}): {cand.name}')
        view = cand.view
        row: dict[str, Any] = {
            'pos_m': list(view.pos) if view else None,
            'target_m': list(view.target) if view else None,
            'fovy_deg': view.fovy if view else None,
            'sees_apprentice': sees_apprentice(view, camera)}
        if row['sees_apprentice']:
            row.update({'cv5': None, 'score': None, 'cv_z_mm': None})
        else:
            if cand.name in known:
                cv = list(known[cand.name])
            else:
                data = collect_3d(cfg, view=view, camera=camera)
                if first_view is not None:
                    data = two_views(first_view, data)
                cv = cross_validate('classic', data, cfg)
            row.update({'cv5': cv, 'score': cv_score(cv), 'cv_z_mm': cv[2]})
        rows[cand.name] = row
    return rows
