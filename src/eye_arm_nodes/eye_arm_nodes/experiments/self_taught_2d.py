"""Experiment 10 (beyond the thesis): 2D, the robot's own arm teaches it the person's (issue 19).

In 2D the master is a person: the robot's own arm (an RTX under ``apprentice_overhead``)
looks nothing like a human arm under ``human_overhead`` - darker, thicker, a column at the
shoulder, other proportions, seen from another height (experiment 4's own-arm row). Before
self-taught examples can serve the person's images, both are put into one appearance from
the images alone, without labels (:func:`normalised_eyes`):

* colour: each camera image is binarised into the arm's silhouette (darker than the
  image's median, the table or floor, by :data:`DELTA` grey levels), so skin, sleeve or
  painted metal read alike;
* the fixed parts: pixels that are arm in at least :data:`FIXED_FRACTION` of a session's
  images (the RTX's column, the person's deltoid) are removed;
* the length scale of sec. 6.5.3: each session's reach (:func:`geometry.arm_reach`, a high
  percentile over the session of the farthest arm pixel from the shoulder) is measured on
  its images alone, and the silhouettes are scaled about the shoulder to :data:`REACH_PX`;
* thickness: the scaled silhouette is thinned to a one-pixel skeleton
  (:func:`thin`, Zhang-Suen) and redrawn with a fixed width (:data:`STROKE_RADIUS`), so
  girth no longer matters;
* the eye: block averages of the redrawn arm (12 x 16), 1 where a block is all arm.

The shoulder pixel is camera geometry (the projection of each arm's fixed shoulder, as
experiment 4's length adjustment uses), not a label.

The robot's self-taught examples (its own arm at :data:`N_SELF` poses of their own: another
seed of the thesis' pose plan, ``SELF_SEED`` as experiment 9; exact labels) are then
combined with the first ``b`` of the person's 88 training examples (a random order of the
thesis' 97-pose session minus TINMAN's 9), ``b`` in :data:`BUDGETS`, by one of
:data:`METHODS`, each joint's method and RBF width chosen by k-fold cross-validation on the
person's ``b`` training examples only (the self-taught ones are in every fold's training
part). The held-out poses (:data:`N_HELD_OUT` per seed, uniform over the range, imitated by
the person) only score, against the person's posture. Without the self-taught examples the
person's examples alone are fitted (RBF, width by 5-fold CV), as experiment 9 does.

Goals (issue 19): self-taught only (0 person examples) <= 8 / 10 deg shoulder / elbow; 22 of
the person's examples plus the self-taught <= 4 / 5 deg.
"""
from __future__ import annotations

from pathlib import Path
import time
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from eye_arm_nodes.experiments.data import (
    ExperimentConfig,
    imitated_postures_2d,
    render_2d,
    split_mask,
)
from eye_arm_nodes.experiments.geometry import arm_reach
from eye_arm_nodes.experiments.pose_plans import held_out_poses
from eye_arm_nodes.experiments.progress import status
from eye_arm_nodes.experiments.report import NO_FIGURE, Result
from eye_arm_nodes.experiments.scoring import errors_si, fmt
from eye_arm_nodes.report.plots import save
from rtx_sim import SceneOptions, World, commands, poses

NAME = 'self_taught_2d'
JOINTS = ('shoulder', 'elbow')
#: Self-taught examples (the robot's own arm at poses of their own).
N_SELF = 350
#: The person's training examples tried (the thesis' session has 88).
BUDGETS = (0, 11, 22, 44, 88)
#: Held-out poses per seed (uniform over the range, the person imitating each).
N_HELD_OUT = 60
#: RBF widths (multiples of the median image distance), chosen per joint by CV.
RBF_WIDTHS = (0.5, 1.0, 2.0)
#: Ridge of the RBF network (that of ``fuzzy_core``'s ``rbf`` model).
RIDGE = 1e-3
#: Seed offset of the self-taught poses (as experiment 9 and the main job's ``--self-taught``).
SELF_SEED = 1000
#: Seed offset of the person's imitation errors on the held-out poses.
HELD_OUT_PERSON_SEED = 4
#: Ways of combining the two sources (chosen per joint by CV on the person's examples):
#: the self-taught model alone, the person's alone, mixed training with the person's examples
#: weighted 1, 4 or 16 times a self-taught one, and a residual model (an RBF network fitted
#: on the person's examples to the residual of the self-taught model).
METHODS = ('self', 'person', 'mixed_1', 'mixed_4', 'mixed_16', 'residual')
#: Folds of the CV on the person's examples (at most their number).
CV_FOLDS = 5
GOALS = {'self_only_deg': (8.0, 10.0), 'with_22_deg': (4.0, 5.0)}

#: Silhouette: darker than the image's median by more than this (grey levels).
DELTA = 30.0
#: Pixels that are arm in at least this fraction of a session's images are fixed parts.
FIXED_FRACTION = 0.9
#: Percentile of :func:`geometry.arm_reach` (the session's length scale).
REACH_PERCENTILE = 90.0
#: The normalised frame: the reach every session is scaled to (pixels of the 192 x 256
#: camera image), the resolution of the thinning (the camera's divided by THIN_SCALE), the
#: redrawn stroke's radius and an optional Gaussian blur of it (pixels of that resolution).
REACH_PX = 120.0
THIN_SCALE = 2
STROKE_RADIUS = 2
STROKE_BLUR = 0.0
#: Two-constant option of :class:`Normaliser` (off by default): the session's reach at this
#: low percentile (its most folded postures) goes to INNER_PX.
INNER_PERCENTILE = 5.0
INNER_PX = 66.0
#: The normalised eye.
EYE_SHAPE = (12, 16)
#: These settings were fixed on a development seed (100) outside the seeds scored (0-2):
#: stroke radii 1, 3, 5, blurs 2-8, a 24 x 32 eye and two constants each gave a larger
#: self-taught-only error on the person there.


# ---------------------------------------------------------------- normalisation
def silhouettes(images: np.ndarray, delta: float = DELTA) -> np.ndarray:
    """The arm's silhouette in each camera image: darker than the image's median.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (p, H, W)
        Camera images (the arm on a lighter table or floor).
    delta : float
        Grey levels below the image's median (the background) that make a pixel arm.

    Returns
    -------
    numpy.ndarray of bool, shape (p, H, W)

    Examples
    --------
    >>> img = np.full((1, 3, 3), 200, np.uint8); img[0, 1, 1] = 120
    >>> silhouettes(img)[0].astype(int).tolist()
    [[0, 0, 0], [0, 1, 0], [0, 0, 0]]
    """
    images = np.asarray(images)
    if images.ndim != 3:
        raise ValueError(f'images must have shape (p, H, W), got {images.shape}')
    background = np.median(images.reshape(len(images), -1), axis=1)
    return images.astype(float) < (background - float(delta))[:, None, None]


def fixed_parts(sil: np.ndarray, fraction: float = FIXED_FRACTION) -> np.ndarray:
    """Pixels that are arm in at least ``fraction`` of a session's silhouettes.

    Parameters
    ----------
    sil : numpy.ndarray of bool, shape (p, H, W)
        Silhouettes of one session.
    fraction : float
        In (0, 1].

    Returns
    -------
    numpy.ndarray of bool, shape (H, W)
        The parts that do not move with the posture (the RTX's column, the shoulder).
    """
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f'fraction must be in (0, 1], got {fraction}')
    return np.asarray(sil, bool).mean(axis=0) >= fraction


def thin(mask: np.ndarray) -> np.ndarray:
    """Zhang-Suen thinning of binary images to one-pixel-wide skeletons.

    Parameters
    ----------
    mask : numpy.ndarray of bool, shape (..., H, W)
        Binary images (one or a stack); pixels on the border are treated as background.

    Returns
    -------
    numpy.ndarray of bool, same shape
        The skeletons (a subset of ``mask``).

    Notes
    -----
    T. Y. Zhang and C. Y. Suen (1984): two sub-iterations, each deleting the contour pixels
    with 2 to 6 neighbours, exactly one 0 -> 1 transition around them and the sub-iteration's
    two products of neighbours zero, until nothing changes.  Every image of a stack is
    thinned at once.

    Examples
    --------
    >>> bar = np.zeros((7, 9), bool); bar[2:5, 1:8] = True
    >>> int(thin(bar).sum(axis=0).max()), thin(bar)[3].astype(int).tolist()
    (1, [0, 0, 1, 1, 1, 1, 0, 0, 0])
    """
    m = np.asarray(mask, bool)
    if m.ndim < 2:
        raise ValueError(f'mask must have at least 2 dimensions, got {m.shape}')
    img = np.zeros(m.shape[:-2] + (m.shape[-2] + 2, m.shape[-1] + 2), np.uint8)
    img[..., 1:-1, 1:-1] = m
    img[..., 1, :] = img[..., -2, :] = 0
    img[..., :, 1] = img[..., :, -2] = 0
    while True:
        changed = False
        for step in (0, 1):
            c = img[..., 1:-1, 1:-1]
            p2, p3 = img[..., :-2, 1:-1], img[..., :-2, 2:]
            p4, p5 = img[..., 1:-1, 2:], img[..., 2:, 2:]
            p6, p7 = img[..., 2:, 1:-1], img[..., 2:, :-2]
            p8, p9 = img[..., 1:-1, :-2], img[..., :-2, :-2]
            ring = (p2, p3, p4, p5, p6, p7, p8, p9, p2)
            b = sum(r.astype(np.int16) for r in ring[:-1])
            a = sum(((ring[i] == 0) & (ring[i + 1] == 1)).astype(np.int16) for i in range(8))
            if step == 0:
                cond = (p2 * p4 * p6 == 0) & (p4 * p6 * p8 == 0)
            else:
                cond = (p2 * p4 * p8 == 0) & (p2 * p6 * p8 == 0)
            delete = (c == 1) & (b >= 2) & (b <= 6) & (a == 1) & cond
            if delete.any():
                changed = True
                c[delete] = 0
        if not changed:
            break
    return img[..., 1:-1, 1:-1].astype(bool)


def _disk(radius: int) -> np.ndarray:
    yy, xx = np.mgrid[-radius:radius + 1, -radius:radius + 1]
    return (xx * xx + yy * yy <= radius * radius + radius).astype(np.uint8)


def _shoulder_pixel(arm: str) -> np.ndarray:
    """The fixed shoulder of ``arm`` ('human' or 'apprentice') in its overhead camera."""
    with World('scene_2d') as world:
        body = 'human/shoulder' if arm == 'human' else 'apprentice/upper_arm'
        point = world.data.xpos[world.model.body(body).id]
        return np.asarray(world.project(f'{arm}_overhead', point), dtype=float)


def session_scale(images: np.ndarray, origin: np.ndarray,
                  percentile: float = REACH_PERCENTILE) -> float:
    """A session's length scale: its reach in pixels, from its images alone.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (p, H, W)
        Camera images of one arm, no labels.
    origin : numpy.ndarray, shape (2,)
        The shoulder pixel.
    percentile : float
        Percentile over the session of each image's farthest arm pixel.

    Returns
    -------
    float
        :func:`geometry.arm_reach` with :data:`DELTA` (sec. 6.5.3's constant is the ratio of
        two sessions' scales).
    """
    return arm_reach(images, origin, delta=DELTA, percentile=percentile)


def radial_map(r: np.ndarray, scales: tuple[float, float]) -> np.ndarray:
    """Radius in the normalised frame of a radius ``r`` of a session of ``scales``.

    Parameters
    ----------
    r : numpy.ndarray
        Distances from the shoulder (pixels of the session's images).
    scales : tuple of float
        The session's (inner, reach) scales, ``0 < inner < reach``; ``inner`` may be 0 for
        one constant (``r REACH_PX / reach``).

    Returns
    -------
    numpy.ndarray
        Piecewise linear in ``r``: ``inner -> INNER_PX``, ``reach -> REACH_PX``, 0 -> 0, and
        beyond ``reach`` the slope of the outer piece.

    Examples
    --------
    >>> radial_map(np.array([0.0, 50.0, 100.0]), (0.0, 100.0)).tolist() == [0.0, REACH_PX / 2,
    ...                                                                        REACH_PX]
    True
    """
    inner, reach = float(scales[0]), float(scales[1])
    r = np.asarray(r, float)
    if not inner:
        return r * (REACH_PX / reach)
    if not 0.0 < inner < reach:
        raise ValueError(f'scales must be 0 < inner < reach, got {scales}')
    outer = INNER_PX + (r - inner) * (REACH_PX - INNER_PX) / (reach - inner)
    return np.where(r <= inner, r * (INNER_PX / inner), outer)


def _inverse_radial(rn: np.ndarray, scales: tuple[float, float]) -> np.ndarray:
    inner, reach = float(scales[0]), float(scales[1])
    if not inner:
        return rn * (reach / REACH_PX)
    outer = inner + (rn - INNER_PX) * (reach - inner) / (REACH_PX - INNER_PX)
    return np.where(rn <= INNER_PX, rn * (inner / INNER_PX), outer)


def normalised_eyes(images: np.ndarray, origin: np.ndarray, scales: tuple[float, float],
                    fixed: np.ndarray | None = None, eye_shape: tuple[int, int] = (12, 16),
                    thickness: bool = True) -> np.ndarray:
    """Eyes of an arm's images in one appearance: binarised, scaled, thinned, redrawn.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (p, H, W)
        Camera images of one arm.
    origin : numpy.ndarray, shape (2,)
        The shoulder pixel (u, v); it stays where it is (the cameras of both arms see their
        shoulders at the same pixel).
    scales : tuple of float
        The session's (inner, reach) length scales (:class:`Normaliser`): the silhouettes
        are warped radially about the shoulder by :func:`radial_map`; ``(0, reach)``
        scales by one constant, as sec. 6.5.3.
    fixed : numpy.ndarray of bool, shape (H, W), optional
        Fixed parts to remove (:func:`fixed_parts` of the session); default none.
    eye_shape : tuple of int
        Eye resolution (rows, cols); H and W must be multiples of it times
        :data:`THIN_SCALE`.
    thickness : bool
        Thin and redraw at a fixed width (default); False keeps the warped silhouette.

    Returns
    -------
    numpy.ndarray, shape (p, rows * cols)
        Fraction of each eye block covered by the redrawn arm (1 = all arm).
    """
    import cv2

    images = np.asarray(images)
    p, H, W = images.shape
    if not all(np.isfinite(v) and v >= 0 for v in scales) or not scales[1] > 0:
        raise ValueError(f'scales must be finite, >= 0, reach > 0, got {scales}')
    rows, cols = eye_shape
    h, w = H // THIN_SCALE, W // THIN_SCALE
    if h % rows or w % cols or H % THIN_SCALE or W % THIN_SCALE:
        raise ValueError(f'images {H} x {W} do not reduce to a {rows} x {cols} eye')
    sil = silhouettes(images)
    if fixed is not None:
        sil &= ~np.asarray(fixed, bool)[None]
    # each pixel of the normalised frame reads the session's image at the inverse radius
    o = np.asarray(origin, float)
    vv, uu = np.mgrid[0:H, 0:W].astype(float)
    du, dv = uu + 0.5 - o[0], vv + 0.5 - o[1]
    rn = np.hypot(du, dv)
    ratio = np.divide(_inverse_radial(rn, scales), rn, out=np.ones_like(rn), where=rn > 0)
    map_u = (o[0] + du * ratio - 0.5).astype(np.float32)
    map_v = (o[1] + dv * ratio - 0.5).astype(np.float32)
    warped = np.stack([cv2.remap(m.astype(np.float32), map_u, map_v, cv2.INTER_LINEAR,
                                 borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
                       for m in sil])
    small = warped.reshape(p, h, THIN_SCALE, w, THIN_SCALE).mean(axis=(2, 4)) >= 0.5
    if thickness:
        skeleton = thin(small)
        disk = _disk(STROKE_RADIUS)
        small = np.stack([cv2.dilate(k.astype(np.uint8), disk) for k in skeleton]) > 0
    small = small.astype(np.float32)
    if STROKE_BLUR > 0:
        small = np.stack([cv2.GaussianBlur(k, (0, 0), STROKE_BLUR) for k in small])
    blocks = small.reshape(p, rows, h // rows, cols, w // cols).mean(axis=(2, 4))
    return blocks.reshape(p, -1)


class Normaliser:
    """The appearance normalisation of one session, fixed from its images alone.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (p, H, W)
        The session's camera images (no labels; the held-out images are not among them).
    origin : numpy.ndarray, shape (2,)
        The shoulder pixel of that camera.
    thickness : bool
        Thin and redraw at a fixed width.
    two_scales : bool
        Warp by two constants (:data:`INNER_PERCENTILE` and :data:`REACH_PERCENTILE` of the
        session's reach) instead of one (the reach only, sec. 6.5.3; the default: on a
        development seed outside those the experiment scores, two constants did not lower
        the transfer error).

    Attributes
    ----------
    reach : float
        The session's length scale (pixels).
    inner : float
        The low percentile of its reach (the most folded postures: about the elbow), or 0.
    fixed : numpy.ndarray of bool
        Its fixed parts.
    """

    def __init__(self, images: np.ndarray, origin: np.ndarray, thickness: bool = True,
                 two_scales: bool = False) -> None:
        self.origin = np.asarray(origin, float)
        self.reach = session_scale(images, self.origin)
        self.inner = session_scale(images, self.origin, INNER_PERCENTILE) if two_scales \
            else 0.0
        self.fixed = fixed_parts(silhouettes(images))
        self.thickness = bool(thickness)

    def __call__(self, images: np.ndarray) -> np.ndarray:
        """Normalised eyes of ``images`` (of this session's arm and camera)."""
        return normalised_eyes(images, self.origin, (self.inner, self.reach), self.fixed,
                               eye_shape=EYE_SHAPE, thickness=self.thickness)


# ---------------------------------------------------------------- models
def _sq_dist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    d = (A * A).sum(1)[:, None] + (B * B).sum(1)[None, :] - 2.0 * A @ B.T
    return np.maximum(d, 0.0)


class WeightedRBF:
    """Gaussian RBF network with a weight per training example (weighted kernel ridge).

    Parameters
    ----------
    width : float
        Gaussian width as a multiple of the median distance between the training images.
    ridge : float
        Regularisation; an example of weight ``w`` is fitted as ``w`` copies would be.

    Notes
    -----
    Minimises ``sum_i w_i |y_i - f(x_i)|^2 + ridge |f|^2`` with ``f = m + sum_j a_j phi_j``,
    ``m`` the weighted mean: ``(Phi + ridge W^-1) A = Y - m``.  With every weight 1 it is
    ``fuzzy_core``'s ``rbf`` model.
    """

    def __init__(self, width: float = 1.0, ridge: float = RIDGE) -> None:
        self.width, self.ridge = float(width), float(ridge)

    def fit(self, X: np.ndarray, Y: np.ndarray, w: np.ndarray | None = None) -> WeightedRBF:
        """Fit on ``X`` (p, m), ``Y`` (p, n) with weights ``w`` (p,) > 0 (default 1)."""
        X, Y = np.asarray(X, float), np.asarray(Y, float)
        w = np.ones(len(X)) if w is None else np.asarray(w, float)
        D = _sq_dist(X, X)
        upper = np.sqrt(D[np.triu_indices(len(X), 1)])
        positive = upper[upper > 0]
        self._sigma = self.width * (float(np.median(positive)) if positive.size else 1.0)
        Phi = np.exp(-D / (2.0 * self._sigma ** 2))
        self._mean = (w[:, None] * Y).sum(0) / w.sum()
        self._coef = np.linalg.solve(Phi + np.diag((self.ridge + 1e-12) / w), Y - self._mean)
        self._centres = X
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Outputs at ``X`` (q, m)."""
        Phi = np.exp(-_sq_dist(np.asarray(X, float), self._centres) / (2.0 * self._sigma ** 2))
        return self._mean + Phi @ self._coef


def combined_predict(method: str, width: float, self_X: np.ndarray, self_Y: np.ndarray,
                     person_X: np.ndarray, person_Y: np.ndarray, X: np.ndarray,
                     self_width: float = 1.0) -> np.ndarray:
    """Fit one way of combining the two sources and predict at ``X``.

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.
    width : float
        RBF width of the model fitted (for ``residual``: of the residual model).
    self_X, self_Y : numpy.ndarray
        The self-taught examples (normalised eyes, commands).
    person_X, person_Y : numpy.ndarray
        The person's training examples (normalised eyes, the robot's commands).
    X : numpy.ndarray
        Eyes to predict.
    self_width : float
        Width of the self-taught model under ``residual``.

    Returns
    -------
    numpy.ndarray, shape (len(X), n)
        Clipped to [0, 1], as ``fuzzy_core``'s models clip their outputs.
    """
    return np.clip(_combined(method, width, self_X, self_Y, person_X, person_Y, X,
                             self_width), 0.0, 1.0)


def _combined(method, width, self_X, self_Y, person_X, person_Y, X, self_width):
    if method == 'self':
        return WeightedRBF(width).fit(self_X, self_Y).predict(X)
    if method == 'person':
        return WeightedRBF(width).fit(person_X, person_Y).predict(X)
    if method.startswith('mixed_'):
        weight = float(method.split('_', 1)[1])
        w = np.r_[np.ones(len(self_X)), np.full(len(person_X), weight)]
        return WeightedRBF(width).fit(np.vstack([self_X, person_X]),
                                      np.vstack([self_Y, person_Y]), w).predict(X)
    if method == 'residual':
        base = WeightedRBF(self_width).fit(self_X, self_Y)
        res = WeightedRBF(width).fit(person_X, person_Y - base.predict(person_X))
        return base.predict(X) + res.predict(X)
    raise ValueError(f'method must be one of {METHODS}, got {method!r}')


def _folds(n: int, k: int) -> list[np.ndarray]:
    return [np.arange(f, n, k) for f in range(k)]


def self_width_by_cv(self_X: np.ndarray, self_Y: np.ndarray) -> list[float]:
    """Each joint's width of the self-taught model: 5-fold CV on the self-taught examples."""
    cv = []
    for width in RBF_WIDTHS:
        err = np.zeros(self_Y.shape)
        for f in _folds(len(self_X), CV_FOLDS):
            tr = np.setdiff1d(np.arange(len(self_X)), f)
            err[f] = combined_predict('self', width, self_X[tr], self_Y[tr], self_X[:0],
                                      self_Y[:0], self_X[f]) - self_Y[f]
        cv.append(np.sqrt(np.mean(err ** 2, axis=0)))
    cv = np.array(cv)
    return [RBF_WIDTHS[int(i)] for i in cv.argmin(axis=0)]


def choose_by_cv(self_X: np.ndarray, self_Y: np.ndarray, person_X: np.ndarray,
                 person_Y: np.ndarray, methods: tuple[str, ...] = METHODS,
                 self_width: list[float] | None = None) -> dict[str, Any]:
    """Each joint's method and width by k-fold CV on the person's training examples.

    Parameters
    ----------
    self_X, self_Y : numpy.ndarray
        Self-taught examples: in the training part of every fold.
    person_X, person_Y : numpy.ndarray
        The person's training examples, split into ``min(CV_FOLDS, len)`` folds (fold f:
        examples f, f + k, ...); the only ones scored.
    methods : tuple of str
        Candidates (:data:`METHODS`).
    self_width : list of float, optional
        Width per joint of the self-taught model (default :func:`self_width_by_cv`).

    Returns
    -------
    dict
        ``method`` and ``width`` per joint, ``cv_deg`` (per candidate ``'method@width'``,
        the CV RMSE per joint in deg) and ``folds``.
    """
    n = len(person_X)
    if n < 2:
        raise ValueError(f'CV needs at least 2 person examples, got {n}')
    if self_width is None:
        self_width = self_width_by_cv(self_X, self_Y)
    k = min(CV_FOLDS, n)
    scale = np.array([commands.joint_span(j) for j in JOINTS[:person_Y.shape[1]]])
    table = {}
    for method in methods:
        for width in RBF_WIDTHS:
            if method == 'self' and width != RBF_WIDTHS[0]:
                continue             # the self-taught model does not depend on this width
            err = np.zeros(person_Y.shape)
            for f in _folds(n, k):
                tr = np.setdiff1d(np.arange(n), f)
                if method == 'person' and len(tr) < 2:
                    err[f] = np.nan
                    continue
                for j in range(person_Y.shape[1]):
                    wj = self_width[j] if method == 'self' else width
                    pred = combined_predict(method, wj, self_X, self_Y[:, [j]], person_X[tr],
                                            person_Y[tr][:, [j]], person_X[f],
                                            self_width=self_width[j])
                    err[f, j] = pred[:, 0] - person_Y[f, j]
            table[f'{method}@{width:g}'] = [round(float(v), 4) for v in
                                            np.sqrt(np.mean(err ** 2, axis=0)) * scale]
    best_m, best_w = [], []
    for j in range(person_Y.shape[1]):
        key = min((kk for kk in table if np.isfinite(table[kk][j])),
                  key=lambda kk, j=j: table[kk][j])
        m, wdt = key.split('@')
        best_m.append(m)
        best_w.append(self_width[j] if m == 'self' else float(wdt))
    return {'method': best_m, 'width': best_w, 'cv_deg': table, 'folds': k,
            'self_width': list(self_width)}


def _person_only(person_X: np.ndarray, person_Y: np.ndarray) -> list[float]:
    """Widths per joint of the person-only model: CV on the person's examples."""
    return choose_by_cv(person_X[:0], person_Y[:0], person_X, person_Y, ('person',),
                        self_width=[1.0] * person_Y.shape[1])['width']


def _predict(methods: list[str], widths: list[float], self_width: list[float],
             self_X, self_Y, person_X, person_Y, X) -> np.ndarray:
    out = np.zeros((len(X), len(methods)))
    for j, (m, w) in enumerate(zip(methods, widths, strict=True)):
        out[:, j] = combined_predict(m, w, self_X, self_Y[:, [j]], person_X,
                                     person_Y[:, [j]], X, self_width=self_width[j])[:, 0]
    return out


# ---------------------------------------------------------------- the experiment
def _mean(rows: list[list[float]]) -> list[float]:
    return [round(float(v), 3) for v in np.mean(np.asarray(rows, dtype=float), axis=0)]


def _plot(curves: dict, budgets: tuple[int, ...], n_self: int, path: Path) -> None:
    f, axes = plt.subplots(1, 2, figsize=(8.0, 3.0))
    for j, (ax, joint) in enumerate(zip(axes, JOINTS, strict=True)):
        for c, (name, label) in enumerate((('with_self', f'+ {n_self} self-taught'),
                                           ('person_only', "the person's only"))):
            xs = [b for b in budgets if str(b) in curves[name]]
            if not xs:
                continue
            per = np.array([[s[j] for s in curves[name][str(b)]['per_seed']] for b in xs])
            mean = per.mean(axis=1)
            x = [max(b, 1) for b in xs]
            ax.errorbar(x, mean, yerr=[mean - per.min(axis=1), per.max(axis=1) - mean],
                        fmt='o-', color=f'C{c}', ms=4, capsize=2, label=label)
        goal = (GOALS['self_only_deg'][j], GOALS['with_22_deg'][j])
        ax.plot([1, 22], goal, 'k+', ms=10, mew=1.5, label='goals')
        ax.set_xscale('log')
        ax.set_xticks([max(b, 1) for b in budgets])
        ax.set_xticklabels([str(b) for b in budgets])
        ax.set_xlabel("the person's training examples")
        ax.set_ylabel('held-out RMSE vs posture (deg)')
        ax.set_title(joint, fontsize=9)
        ax.set_ylim(bottom=0)
        if j == 0:
            ax.legend(fontsize=7)
    f.suptitle('2D, normalised eyes, RBF: mean of 3 seeds, bars min-max', fontsize=9)
    save(f, path)


def _verdict(values: list[float], goals: tuple[float, ...]) -> str:
    hits = sum(v <= g for v, g in zip(values, goals, strict=True))
    return 'yes' if hits == len(goals) else ('partly' if hits else 'no')


def _self_only(train_X: np.ndarray, S: np.ndarray, test_X: np.ndarray,
               test_H: np.ndarray) -> list[float]:
    """RBF fitted on ``(train_X, S)``, widths by CV on them; held-out RMSE against ``test_H``."""
    widths = self_width_by_cv(train_X, S)
    pred = np.column_stack([combined_predict('self', w, train_X, S[:, [j]], train_X[:0],
                                             S[:0, [j]], test_X)[:, 0]
                            for j, w in enumerate(widths)])
    return errors_si(pred, test_H, JOINTS)


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run the experiment; write ``self_taught_2d.png`` into ``out``.

    Returns
    -------
    Result
        Claims (each goal of issue 19 judged against its figure) and every number.
    """
    t0 = time.time()
    res = Result(NAME, "10. 2D: the robot's own arm teaches it the person's (beyond the "
                       'thesis)')
    n_poses, n_test = cfg.n_poses_2d, cfg.n_test_2d
    n_train = n_poses - n_test
    n_self = 40 if cfg.quick else N_SELF
    n_held = 8 if cfg.quick else N_HELD_OUT
    budgets = tuple(b for b in BUDGETS if b <= n_train)
    if budgets[-1] != n_train:
        budgets = budgets + (n_train,)
    seeds = (cfg.seed, cfg.seed + 1, cfg.seed + 2)
    o_person, o_robot = _shoulder_pixel('human'), _shoulder_pixel('apprentice')
    curves: dict[str, Any] = {'with_self': {}, 'person_only': {}}
    scales, raw, chosen, looks = [], [], {}, {}
    label_error, own, raw_person = [], [], []
    for seed in seeds:
        status(f'seed {seed}: the robot at {n_self} poses of its own, the person at '
               f'{n_poses} + {n_held} held out')
        S = poses.teaching_poses('2d', n_self, seed=seed + SELF_SEED)
        images_s, Xs_raw = render_2d(commands.to_joint('rtx', S), 'apprentice')
        P = poses.teaching_poses('2d', n_poses, seed=seed)
        train = split_mask(n_poses, n_test)
        Pt = P[train]
        Q, Ht = imitated_postures_2d(Pt, cfg.error_std_deg, seed)
        label_error.append(errors_si(Pt, Ht, JOINTS))
        images_p, _ = render_2d(Q, 'human')
        Ph = held_out_poses(n_held, seed)
        Qh, Hh = imitated_postures_2d(Ph, cfg.error_std_deg, seed * 10 + HELD_OUT_PERSON_SEED)
        images_h, Xh_raw = render_2d(Qh, 'human')
        # normalisation fixed from each session's images alone (the held-out ones unused)
        status(f'seed {seed}: normalising the eyes')
        norm_s = Normaliser(images_s, o_robot)
        norm_p = Normaliser(images_p, o_person)
        Xs, Xp, Xh = norm_s(images_s), norm_p(images_p), norm_p(images_h)
        scales.append({'robot_reach_px': round(norm_s.reach, 3),
                       'person_reach_px': round(norm_p.reach, 3),
                       'k_person_over_robot': round(norm_p.reach / norm_s.reach, 4),
                       # the most folded postures' reach over the reach: proportions
                       'robot_inner_over_reach': round(session_scale(
                           images_s, o_robot, INNER_PERCENTILE) / norm_s.reach, 4),
                       'person_inner_over_reach': round(session_scale(
                           images_p, o_person, INNER_PERCENTILE) / norm_p.reach, 4),
                       'robot_fixed_px': int(norm_s.fixed.sum()),
                       'person_fixed_px': int(norm_p.fixed.sum())})
        raw.append(_self_only(Xs_raw, S, Xh_raw, Hh))
        # the self-taught model on its own arm at the held-out poses (no appearance gap)
        images_rh, _ = render_2d(commands.to_joint('rtx', Ph), 'apprentice')
        own.append(_self_only(Xs, S, norm_s(images_rh), Ph))
        # the self-taught model without the thinning (length and colour only)
        nt_s = Normaliser(images_s, o_robot, thickness=False)
        nt_p = Normaliser(images_p, o_person, thickness=False)
        looks.setdefault('no_thinning', []).append(
            _self_only(nt_s(images_s), S, nt_p(images_h), Hh))
        self_width = self_width_by_cv(Xs, S)
        order = np.random.default_rng(seed).permutation(n_train)
        for b in budgets:
            pick = order[:b]
            status(f'seed {seed}: {b} of the person\'s examples, CV of {len(METHODS)} '
                   'combinations')
            if b >= 2:
                choice = choose_by_cv(Xs, S, Xp[pick], Pt[pick], self_width=self_width)
            else:
                choice = {'method': ['self'] * 2, 'width': list(self_width), 'cv_deg': {},
                          'folds': 0, 'self_width': list(self_width)}
            pred = _predict(choice['method'], choice['width'], self_width, Xs, S, Xp[pick],
                            Pt[pick], Xh)
            cell = curves['with_self'].setdefault(str(b), {'per_seed': [], 'method': [],
                                                           'width': []})
            cell['per_seed'].append(errors_si(pred, Hh, JOINTS))
            cell['method'].append(choice['method'])
            cell['width'].append(choice['width'])
            chosen.setdefault(str(b), []).append({'seed': seed, **choice})
            if b >= 10:
                widths = _person_only(Xp[pick], Pt[pick])
                pred = _predict(['person'] * 2, widths, widths, Xs, S, Xp[pick], Pt[pick], Xh)
                cell = curves['person_only'].setdefault(str(b), {'per_seed': [],
                                                                 'width': []})
                cell['per_seed'].append(errors_si(pred, Hh, JOINTS))
                cell['width'].append(widths)
            if b == budgets[-1]:
                # the person's examples alone on the raw eyes: what the normalisation loses
                _, Xp_raw = render_2d(Q[pick], 'human')
                widths = self_width_by_cv(Xp_raw, Pt[pick])
                pred = _predict(['person'] * 2, widths, widths, Xs_raw, S, Xp_raw, Pt[pick],
                                Xh_raw)
                raw_person.append(errors_si(pred, Hh, JOINTS))
        if seed == seeds[0]:
            # the self-taught model on other appearances of the person (same held-out poses)
            for look in ('grey', 'black', 'arm2'):
                status(f'seed {seed}: the self-taught model on the {look} arm')
                im_p, _ = render_2d(Q, 'human', SceneOptions(appearance=look))
                im_h, _ = render_2d(Qh, 'human', SceneOptions(appearance=look))
                nl = Normaliser(im_p, o_person)
                pred = _predict(['self'] * 2, self_width, self_width, Xs, S, Xp[:0], Pt[:0],
                                nl(im_h))
                looks.setdefault('appearances_seed0', {})[look] = {
                    'test_deg': errors_si(pred, Hh, JOINTS), 'reach_px': round(nl.reach, 3)}
    for name in ('with_self', 'person_only'):
        for cell in curves[name].values():
            cell['mean'] = _mean(cell['per_seed'])
    fig = {'n_self': n_self, 'budgets': list(budgets), 'seeds': list(seeds),
           'n_held_out_per_seed': n_held, 'n_person_train': n_train, 'curves': curves,
           'choices': chosen, 'scales': scales, 'goals': GOALS,
           'self_only_raw_eyes_deg': {'per_seed': raw, 'mean': _mean(raw)},
           'self_only_on_own_arm_deg': {'per_seed': own, 'mean': _mean(own)},
           'person_only_raw_eyes_deg': {'budget': budgets[-1], 'per_seed': raw_person,
                                        'mean': _mean(raw_person)},
           'person_label_error_deg': {'per_seed': label_error, 'mean': _mean(label_error)},
           'self_only_no_thinning_deg': {'per_seed': looks['no_thinning'],
                                         'mean': _mean(looks['no_thinning'])},
           'self_only_other_appearances_seed0': looks.get('appearances_seed0', {}),
           'shoulder_px': {'person': [round(float(v), 3) for v in o_person],
                           'robot': [round(float(v), 3) for v in o_robot]},
           'settings': {'delta': DELTA, 'fixed_fraction': FIXED_FRACTION,
                        'reach_percentile': REACH_PERCENTILE, 'reach_px': REACH_PX,
                        'thin_scale': THIN_SCALE, 'stroke_radius': STROKE_RADIUS,
                        'widths': list(RBF_WIDTHS), 'methods': list(METHODS),
                        'cv_folds': CV_FOLDS}}
    fig['goal_met'] = {
        'self_only': bool(all(v <= g for v, g in zip(
            curves['with_self']['0']['mean'], GOALS['self_only_deg'], strict=True))),
        'with_22': bool('22' in curves['with_self'] and all(v <= g for v, g in zip(
            curves['with_self']['22']['mean'], GOALS['with_22_deg'], strict=True)))}
    res.figures = fig
    _plot(curves, budgets, n_self, out / 'self_taught_2d.png')
    res.images = ['self_taught_2d.png']
    _claims(res, fig, seeds)
    res.seconds = round(time.time() - t0, 1)
    return res


def _claims(res: Result, fig: dict, seeds: tuple[int, ...]) -> None:
    curves = fig['curves']
    n_self, n_held = fig['n_self'], fig['n_held_out_per_seed']
    self_only = curves['with_self']['0']['mean']
    raw = fig['self_only_raw_eyes_deg']['mean']
    nothin = fig['self_only_no_thinning_deg']['mean']
    own = fig['self_only_on_own_arm_deg']['mean']
    k = [s['k_person_over_robot'] for s in fig['scales']]
    g0 = GOALS['self_only_deg']
    v0 = _verdict(self_only, g0)
    res.claim("(Beyond the thesis; a goal of issue 19.) Learned from the robot's own arm alone "
              f'({n_self} examples, no example of the person), on eyes normalised from the '
              f'images alone: held-out <= {g0[0]:g} / {g0[1]:g} deg shoulder / elbow on the '
              "person's posture.",
              f'{fmt(self_only)} (mean of {len(seeds)} seeds, {n_held} held-out poses each): '
              f'goal {"met" if fig["goal_met"]["self_only"] else "not met"}; '
              f'on the raw eyes {fmt(raw)}; normalised without the thinning {fmt(nothin)}; '
              f'the same model on its own arm at the held-out poses {fmt(own)}; the length '
              'constant k (person reach / robot reach, sec. 6.5.3) '
              + ', '.join(f'{v:.3f}' for v in k) + '.',
              v0,
              '' if v0 == 'yes' else
              'The model reads its own arm at the held-out poses to within the figure above, '
              'so what is left is the appearance gap the normalisation does not remove: after '
              'one length constant, thinning and a fixed-width redraw, the arms still differ '
              "in proportions (the person's long hand against the RTX's short gripper): the "
              f'reach of the most folded postures ({INNER_PERCENTILE:g}th percentile, about the '
              'elbow) over the reach is '
              + ', '.join(f'{s["robot_inner_over_reach"]:.3f}' for s in fig['scales'])
              + ' for the robot and '
              + ', '.join(f'{s["person_inner_over_reach"]:.3f}' for s in fig['scales'])
              + ' for the person, which one constant cannot scale away.')
    if '22' in curves['with_self']:
        w22 = curves['with_self']['22']['mean']
        p22 = curves['person_only']['22']['mean']
        full = str(fig['budgets'][-1])
        wf = curves['with_self'][full]['mean']
        pf = curves['person_only'][full]['mean']
        pr = fig['person_only_raw_eyes_deg']['mean']
        lab = fig['person_label_error_deg']['mean']
        methods = sorted({m for ms in curves['with_self']['22']['method'] for m in ms})
        g = GOALS['with_22_deg']
        v22 = _verdict(w22, g)
        res.claim("(Beyond the thesis; a goal of issue 19.) 22 of the person's examples plus "
                  f'the self-taught ones: held-out <= {g[0]:g} / {g[1]:g} deg shoulder / '
                  'elbow.',
                  f'{fmt(w22)}: goal {"met" if fig["goal_met"]["with_22"] else "not met"}; '
                  f'the person\'s 22 alone {fmt(p22)}; chosen by CV on the 22: '
                  + ', '.join(methods) + f'. With all {full} of the person\'s: '
                  f'{fmt(wf)} with the self-taught, {fmt(pf)} without, {fmt(pr)} without on '
                  f'the raw eyes; the person\'s labels (the commands copied) against their '
                  f'posture {fmt(lab)}.',
                  v22,
                  '' if v22 == 'yes' else
                  f'Even all {full} of the person\'s examples alone on the raw eye '
                  f'({fmt(pr)}) are above the goal for 22: the protocol limits it, as the '
                  'person\'s labels are the commands they copied, off their posture by '
                  f'{fmt(lab)}, and the 12 x 16 eye blurs the arm. The normalised eye, the '
                  'common ground of both arms, carries less than the raw eye for the elbow '
                  f'({fmt(pf)} with the person\'s {full} alone on it).')
    rows = []
    for b in fig['budgets']:
        w = curves['with_self'][str(b)]['mean']
        p = curves['person_only'].get(str(b), {}).get('mean')
        rows.append(f'{b}: {w[0]:.2f} / {w[1]:.2f}'
                    + (f' ({p[0]:.2f} / {p[1]:.2f} without)' if p else ''))
    res.claim("(Not a thesis claim: the curve.) Held-out RMSE on the person's posture, shoulder "
              "/ elbow (deg), against the number of the person's examples, with the "
              f'{n_self} self-taught examples (and without them, from 10 examples on).',
              '; '.join(rows) + f' (mean of {len(seeds)} seeds; each seed in the JSON).',
              NO_FIGURE)
