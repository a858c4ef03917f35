"""Experiment 11 (beyond the thesis): models that generalise from 88 examples (issue 18, item 3).

The sessions of experiment 8 (:mod:`eye_arm_nodes.experiments.pose_plans`: plans thesis,
covering and active; 22, 44 and 88 training examples; seeds ``cfg.seed`` to ``cfg.seed + 2``;
the same 60 held-out poses per seed, uniform over the range, imitated by the person with
the 4 deg error) are taught to every candidate below.  The training labels are the
robot's commands, which the person copied; the held-out poses only score, against the
person's posture (what the eye sees).  Every choice a candidate makes (its kind, width,
ridge, blur, features, weight decay, ensemble weights) is made by 5-fold
cross-validation on its training examples alone, with the folds of
:func:`fuzzy_core.eye_arm.cross_validate`.

Candidates, functions of the 12 x 16 eye (what the neuron has):

* ``rbf_cv``: experiment 8's RBF network (width 0.5, 1 or 2 per joint, ridge 1e-3);
* ``rbf_ridge_cv``: the same with width and ridge per joint by CV;
* ``rbf_blur_cv``: the library's ``rbf`` with ``select_by_cv``: each joint's Gaussian blur
  of the eye, width and ridge by CV (:class:`fuzzy_core.eye_arm.RBFModel`);
* ``fuzzy_rules_blur_cv``: the library's ``rbf`` with ``normalised``: one fuzzy rule per
  example (Gaussian membership of the blurred eye, weighted-mean readout), learned in one
  pass, blur and width by CV;
* ``fuzzy_best``: the thesis' one-pass fuzzy kinds (MAX-MIN alpha / alpha_m / alpha_0 /
  alpha x MBMS, MBMS, MAX-T Frank), kind, COAT margin and eye (raw or blurred by 1 pixel)
  by CV;
* ``inverse_cv``: a forward model (Gaussian kernel ridge from the two angles to the eye,
  smooth in a 2-D space where 88 examples are dense) inverted by search over the range;
  length scale, ridge and blur by CV;
* ``classic_hidden_cv``: the thesis' trainbpx architecture, a logsig hidden layer of
  :data:`HIDDEN` units and logsig outputs (trained to convergence by L-BFGS instead of
  trainbpx's adaptive-rate descent, for time), weight decay and eye (raw or blurred) by CV;
* ``ensemble_cv``: a blend of ``rbf_blur_cv``, ``inverse_cv`` and ``classic_hidden_cv``,
  the weights per joint (a grid of step 1/4 on the simplex) by their out-of-fold errors;
* ``follow_cv``: what the main job would follow: of the library's ``rbf`` variants
  (``rbf_cv``, ``rbf_ridge_cv``, ``rbf_blur_cv``, ``fuzzy_rules_blur_cv``), the one of the
  lowest nested 5-fold CV error (summed over the joints) per session.

Diagnostics at 88 examples (not functions of the 12 x 16 eye, or an exploration of one
kernel choice; none enters ``follow_cv``): the RBF network on experiment 10's normalised
eye (silhouette, thinning, fixed-width redraw, arm-length scale; it needs the camera
images), on a 24 x 32 eye blurred (the camera image at twice the resolution), on the
blurred eye with edge-orientation channels, Laplacian and Matern-3/2 kernels and a
Gaussian plus linear kernel (each with blur, width and ridge by CV), and the RBF network
at each fixed blur (width and ridge by CV) to show how the CV error and the held-out error
move together with the blur.

Goals of issue 18 at 88 examples, seeds 0-2, against the person's posture on held-out poses:
the model the main job follows at most 3.0 / 4.0 deg RMSE (shoulder / elbow) and at most
10 deg of error on any held-out pose; the best one-pass fuzzy model at most 6 / 8 deg.
"""
from __future__ import annotations

from collections.abc import Callable
from itertools import product
from pathlib import Path
import time
from typing import Any

import matplotlib.pyplot as plt
from matplotlib.ticker import ScalarFormatter
import numpy as np
from scipy.optimize import minimize

from eye_arm_nodes.experiments import pose_plans
from eye_arm_nodes.experiments.data import ExperimentConfig
from eye_arm_nodes.experiments.progress import status
from eye_arm_nodes.experiments.report import Result
from eye_arm_nodes.experiments.scoring import fmt
from eye_arm_nodes.report.plots import save
from fuzzy_core.eye_arm import FUZZY_KINDS, blur_eyes, make_model
from rtx_sim import Eye, poses

NAME = 'generalise_2d'
PLANS = pose_plans.PLANS
BUDGETS = (22, 44, 88)
QUICK_BUDGETS = (12,)
SEEDS, QUICK_SEEDS = 3, 1
EYE = (12, 16)
SPAN = 180.0
FOLDS = 5
#: Goals of issue 18 (deg): the followed model's RMSE and largest error, the fuzzy model's.
GOAL_RMSE = (3.0, 4.0)
GOAL_MAX = 10.0
GOAL_FUZZY = (6.0, 8.0)
#: The candidates of the main table, in its order.
MODELS = ('rbf_cv', 'rbf_ridge_cv', 'rbf_blur_cv', 'fuzzy_rules_blur_cv', 'fuzzy_best',
          'inverse_cv', 'classic_hidden_cv', 'ensemble_cv', 'follow_cv')
#: The library's ``rbf`` variants ``follow_cv`` picks from, with their options.
LIBRARY_RBF = {
    'rbf_cv': None,       # experiment 8's rule (a width per joint, ridge 1e-3)
    'rbf_ridge_cv': {'select_by_cv': True, 'cv_blurs': (0.0,)},
    'rbf_blur_cv': {'select_by_cv': True},
    'fuzzy_rules_blur_cv': {'select_by_cv': True, 'normalised': True},
}
RBF_WIDTHS = pose_plans.RBF_WIDTHS
#: The thesis' fuzzy kinds: the COAT margins and eye blurs their CV tries.
FUZZY_MARGINS = (0.0, 0.05, 0.2)
FUZZY_BLURS = (0.0, 1.0)
#: The forward model's length scales (normalised command units), ridges and eye blurs.
INVERSE_SCALES = (0.05, 0.08, 0.12, 0.18)
INVERSE_RIDGES = (1e-3, 1e-2, 1e-1)
INVERSE_BLURS = (0.0, 2.0)
INVERSE_GRID = 41
#: The hidden-layer net: units, weight decays and eye blurs its CV tries, L-BFGS iterations.
HIDDEN = 10
DECAYS = (0.0, 1e-6, 1e-5, 1e-4)
HIDDEN_BLURS = (0.0, 2.0)
HIDDEN_ITERATIONS = 3000
QUICK_HIDDEN_ITERATIONS = 100
#: Blend weights of the ensemble (step of the simplex grid).
BLEND_STEP = 0.25
#: Diagnostic kernels and the blurs of the fixed-blur rows.
KERNELS = ('laplacian', 'matern32', 'gauss_linear')
DIAG_BLURS = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0)
DIAG_WIDTHS = (0.5, 1.0, 2.0, 4.0)
DIAG_RIDGES = (1e-3, 1e-2, 1e-1)
DIAGNOSTICS = ('rbf_normalised_eye_cv', 'rbf_eye24_blur_cv', 'rbf_edges_cv',
               *(f'kernel_{k}_cv' for k in KERNELS), *(f'rbf_fixed_blur_{b:g}' for b in
                                                     DIAG_BLURS))


# -- shared helpers ----------------------------------------------------------------------
def _folds(n: int) -> np.ndarray:
    """Fold of each training example: ``i % 5``, as :func:`fuzzy_core.eye_arm.cross_validate`."""
    return np.arange(n) % min(FOLDS, n)


def _rmse_deg(pred: np.ndarray, target: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean((np.clip(pred, 0, 1) - target) ** 2, axis=0)) * SPAN


def _oof(fitpred: Callable, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Out-of-fold predictions of ``fitpred(X_train, Y_train, X_query)``."""
    fold, pred = _folds(len(X)), np.zeros_like(Y)
    for f in range(fold.max() + 1):
        tr = fold != f
        pred[~tr] = fitpred(X[tr], Y[tr], X[~tr])
    return np.clip(pred, 0, 1)


def _select(configs: dict[Any, Callable], X: np.ndarray, Y: np.ndarray
            ) -> tuple[list[Any], list[float], np.ndarray]:
    """Per joint, the config of lowest CV error: (choices, their CV RMSE, their OOF)."""
    oofs = {key: _oof(fp, X, Y) for key, fp in configs.items()}
    errs = {key: _rmse_deg(p, Y) for key, p in oofs.items()}
    choice, cv, oof = [], [], np.zeros_like(Y)
    for j in range(Y.shape[1]):
        key = min(errs, key=lambda k, j=j: errs[k][j])      # the first of equal errors
        choice.append(key)
        cv.append(round(float(errs[key][j]), 4))
        oof[:, j] = oofs[key][:, j]
    return choice, cv, oof


def _per_joint(configs: dict[Any, Callable], choice: list[Any], X: np.ndarray, Y: np.ndarray,
               Xq: np.ndarray) -> np.ndarray:
    out = np.zeros((len(Xq), Y.shape[1]))
    for key in set(choice):
        p = configs[key](X, Y, Xq)
        for j, k in enumerate(choice):
            if k == key:
                out[:, j] = p[:, j]
    return np.clip(out, 0, 1)


def _sq_dist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    return np.maximum((A * A).sum(1)[:, None] + (B * B).sum(1)[None] - 2 * A @ B.T, 0.0)


def _experiment8_rbf(X: np.ndarray, Y: np.ndarray, Xq: np.ndarray) -> np.ndarray:
    """Experiment 8's rule: each joint's width of :data:`RBF_WIDTHS` by CV, ridge 1e-3."""
    configs = {w: _fixed_rbf({'width': w}) for w in RBF_WIDTHS}
    choice, _, _ = _select(configs, X, Y)
    return _per_joint(configs, choice, X, Y, Xq)


def _fit_predict(options: dict, X: np.ndarray, Y: np.ndarray, Xq: np.ndarray) -> np.ndarray:
    model = make_model('rbf', **options)
    model.fit(X, Y)
    return model.predict(Xq)


def _fixed_rbf(options: dict) -> Callable:
    return lambda X, Y, Xq: _fit_predict(options, X, Y, Xq)


# -- candidates --------------------------------------------------------------------------
def library_rbf(name: str, X: np.ndarray, Y: np.ndarray, Xq: np.ndarray) -> dict[str, Any]:
    """One of :data:`LIBRARY_RBF`: held-out prediction, its choices and nested CV error.

    Parameters
    ----------
    name : str
        A key of :data:`LIBRARY_RBF`.
    X, Y : numpy.ndarray
        Training eyes and commands.
    Xq : numpy.ndarray
        Held-out eyes.

    Returns
    -------
    dict
        ``pred``, ``choice`` (per joint), ``cv`` (the chosen settings' CV RMSE, deg),
        ``nested_cv`` (deg: every fold's model made its own choices on the other folds) and
        ``oof`` (its out-of-fold predictions).
    """
    options = LIBRARY_RBF[name]
    if options is None:
        configs = {w: _fixed_rbf({'width': w}) for w in RBF_WIDTHS}
        choice, cv, _ = _select(configs, X, Y)
        pred = _per_joint(configs, choice, X, Y, Xq)
        choice_out: list = [{'width': w} for w in choice]
        fitpred: Callable = _experiment8_rbf
    else:
        model = make_model('rbf', **options)
        model.fit(X, Y)
        pred = model.predict(Xq)
        choice_out = [dict(zip(('blur', 'width', 'ridge'), (round(float(v), 6) for v in c),
                               strict=True)) for c in model.chosen]
        if options.get('normalised'):
            for c in choice_out:
                c.pop('ridge')
        cv = []
        fitpred = _fixed_rbf(options)
    oof = _oof(fitpred, X, Y)
    out = {'pred': pred, 'choice': choice_out, 'nested_cv': _rmse_deg(oof, Y).round(4).tolist(),
           'oof': oof}
    if cv:
        out['cv'] = cv
    return out


def fuzzy_best(X: np.ndarray, Y: np.ndarray, Xq: np.ndarray) -> dict[str, Any]:
    """The thesis' one-pass fuzzy kinds: kind, COAT margin and eye blur by CV (both joints).

    The blurred eye is rescaled by the largest training pixel so that it spans [0, 1] as
    the raw eye does (COAT's band is read from the images).
    """
    def feats(b: float, A: np.ndarray, scale: float) -> np.ndarray:
        return np.clip(blur_eyes(A, b, EYE) / scale, 0, 1)

    best, tried = None, {}
    for b in FUZZY_BLURS:
        scale = float(blur_eyes(X, b, EYE).max()) or 1.0
        F = feats(b, X, scale)
        for kind, margin in product(FUZZY_KINDS, FUZZY_MARGINS):
            def fp(A, B, Q, kind=kind, margin=margin):
                m = make_model(kind, coat_margin=margin)
                m.fit(A, B)
                return m.predict(Q)
            err = _rmse_deg(_oof(fp, F, Y), Y)
            key = f'{kind} margin {margin:g} blur {b:g}'
            tried[key] = err.round(4).tolist()
            if best is None or err.sum() < best[0].sum():
                best = (err, kind, margin, b, scale)
    assert best is not None
    err, kind, margin, b, scale = best
    model = make_model(kind, coat_margin=margin)
    model.fit(feats(b, X, scale), Y)
    return {'pred': model.predict(feats(b, Xq, scale)), 'cv': err.round(4).tolist(),
            'choice': {'kind': kind, 'coat_margin': margin, 'blur': b}, 'cv_all': tried}


class ForwardInverse:
    """A forward model, angles to eye, inverted by search: the eye's most likely posture.

    Parameters
    ----------
    scale : float
        Length scale of the Gaussian kernel in normalised command units.
    ridge : float
        Ridge of the kernel regression.
    grid : int
        Points per joint of the coarse search grid over the taught range (plus 5 %).

    Notes
    -----
    The forward map interpolates in the 2-D command space, where 88 examples lie about
    12 deg apart, instead of in the 192-D eye space; the inverse is the posture whose
    predicted eye is nearest the eye seen (a coarse grid, then two local grids of 11 x 11
    points at the grid step and a fifth of it).

    Examples
    --------
    >>> Y = np.random.default_rng(0).uniform(0.1, 0.9, (60, 2))
    >>> X = 0.5 + 0.5 * np.hstack([np.sin(3 * Y), np.cos(2 * Y)])    # a smooth 'eye'
    >>> model = ForwardInverse(0.15, 1e-6).fit(X, Y)
    >>> bool(np.abs(model.predict(X[:5]) - Y[:5]).max() < 0.01)
    True
    """

    def __init__(self, scale: float, ridge: float, grid: int = INVERSE_GRID) -> None:
        self.scale, self.ridge, self.grid = float(scale), float(ridge), int(grid)

    def fit(self, X: np.ndarray, Y: np.ndarray) -> ForwardInverse:
        """Fit the forward model on (commands -> eyes) and lay out the search grid."""
        self.Y = np.asarray(Y, float)
        K = np.exp(-_sq_dist(self.Y, self.Y) / (2 * self.scale ** 2))
        self.mu = X.mean(axis=0)
        self.A = np.linalg.solve(K + (self.ridge + 1e-12) * np.eye(len(Y)), X - self.mu)
        lo, hi = self.Y.min(axis=0), self.Y.max(axis=0)
        pad = 0.05 * (hi - lo)
        lo, hi = np.clip(lo - pad, 0, 1), np.clip(hi + pad, 0, 1)
        axes = [np.linspace(lo[j], hi[j], self.grid) for j in range(self.Y.shape[1])]
        self.G = np.stack(np.meshgrid(*axes, indexing='ij'), -1).reshape(-1, self.Y.shape[1])
        self.FG = self.forward(self.G)
        self.step = (hi - lo) / (self.grid - 1)
        return self

    def forward(self, T: np.ndarray) -> np.ndarray:
        """Predicted eyes at commands ``T``."""
        return self.mu + np.exp(-_sq_dist(T, self.Y) / (2 * self.scale ** 2)) @ self.A

    def predict(self, Xq: np.ndarray) -> np.ndarray:
        """The commands whose predicted eyes are nearest ``Xq``."""
        best = self.G[_sq_dist(Xq, self.FG).argmin(axis=1)]
        u = np.linspace(-1, 1, 11)
        local = np.stack(np.meshgrid(u, u, indexing='ij'), -1).reshape(-1, 2)
        out = []
        for x, t in zip(Xq, best, strict=True):
            for shrink in (1.0, 0.2):
                T = np.clip(t + local * self.step * shrink, 0, 1)
                t = T[((self.forward(T) - x) ** 2).sum(axis=1).argmin()]
            out.append(t)
        return np.array(out)


def inverse_cv(X: np.ndarray, Y: np.ndarray, Xq: np.ndarray) -> dict[str, Any]:
    """:class:`ForwardInverse` with scale, ridge and eye blur per joint by CV."""
    configs = {}
    for b, s, r in product(INVERSE_BLURS, INVERSE_SCALES, INVERSE_RIDGES):
        configs[(b, s, r)] = (lambda A, B, Q, b=b, s=s, r=r:
                              ForwardInverse(s, r).fit(blur_eyes(A, b, EYE), B)
                              .predict(blur_eyes(Q, b, EYE)))
    choice, cv, oof = _select(configs, X, Y)
    return {'pred': _per_joint(configs, choice, X, Y, Xq), 'cv': cv, 'oof': oof,
            'choice': [dict(zip(('blur', 'scale', 'ridge'), c, strict=True)) for c in choice]}


def _logsig(a: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * a))


def hidden_net(X: np.ndarray, Y: np.ndarray, Xq: np.ndarray, decay: float, seed: int,
               iterations: int) -> np.ndarray:
    """A logsig hidden layer and logsig outputs, L2 weight decay, trained by L-BFGS.

    Parameters
    ----------
    X, Y : numpy.ndarray
        Training eyes and commands in [0, 1].
    Xq : numpy.ndarray
        Query eyes.
    decay : float
        Weight decay on both weight matrices (not the biases): the loss is half the mean
        squared error plus ``decay / 2`` times their squared norm.
    seed : int
        Seed of the initial weights (uniform, +-1 / sqrt(fan-in)).
    iterations : int
        L-BFGS iterations.

    Returns
    -------
    numpy.ndarray
        Predicted commands of ``Xq``.

    Examples
    --------
    >>> X = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    >>> Y = np.array([[1.0], [1.0], [0.0], [0.0]])          # XOR
    >>> p = hidden_net(X, Y, X, 0.0, 0, 300)
    >>> bool(np.abs(p - Y).max() < 0.1)
    True
    """
    p, m = X.shape
    n = Y.shape[1]
    rng = np.random.default_rng(seed)
    shapes = [(m, HIDDEN), (HIDDEN,), (HIDDEN, n), (n,)]
    sizes = [int(np.prod(s)) for s in shapes]
    w0 = np.concatenate([rng.uniform(-1, 1, sizes[0]) / np.sqrt(m), np.zeros(HIDDEN),
                         rng.uniform(-1, 1, sizes[2]) / np.sqrt(HIDDEN), np.zeros(n)])

    def unpack(w: np.ndarray) -> list[np.ndarray]:
        parts, k = [], 0
        for s, size in zip(shapes, sizes, strict=True):
            parts.append(w[k:k + size].reshape(s))
            k += size
        return parts

    def loss(w: np.ndarray) -> tuple[float, np.ndarray]:
        W1, b1, W2, b2 = unpack(w)
        H = _logsig(X @ W1 + b1)
        out = _logsig(H @ W2 + b2)
        e = out - Y
        f = 0.5 * np.sum(e * e) / p + 0.5 * decay * (np.sum(W1 * W1) + np.sum(W2 * W2))
        d2 = e * out * (1 - out) / p
        d1 = (d2 @ W2.T) * H * (1 - H)
        grad = [X.T @ d1 + decay * W1, d1.sum(0), H.T @ d2 + decay * W2, d2.sum(0)]
        return f, np.concatenate([g.ravel() for g in grad])

    w = minimize(loss, w0, jac=True, method='L-BFGS-B',
                 options={'maxiter': iterations, 'gtol': 1e-10, 'ftol': 1e-15}).x
    W1, b1, W2, b2 = unpack(w)
    return _logsig(_logsig(Xq @ W1 + b1) @ W2 + b2)


def classic_hidden_cv(X: np.ndarray, Y: np.ndarray, Xq: np.ndarray, seed: int,
                      iterations: int) -> dict[str, Any]:
    """:func:`hidden_net` with weight decay and eye blur per joint by CV."""
    configs = {}
    for b, d in product(HIDDEN_BLURS, DECAYS):
        configs[(b, d)] = (lambda A, B, Q, b=b, d=d: hidden_net(
            blur_eyes(A, b, EYE), B, blur_eyes(Q, b, EYE), d, seed, iterations))
    choice, cv, oof = _select(configs, X, Y)
    return {'pred': _per_joint(configs, choice, X, Y, Xq), 'cv': cv, 'oof': oof,
            'choice': [dict(zip(('blur', 'decay'), c, strict=True)) for c in choice]}


def blend_weights(step: float = BLEND_STEP, members: int = 3) -> list[tuple[float, ...]]:
    """The simplex grid of ensemble weights.

    Examples
    --------
    >>> len(blend_weights(0.25, 3)), blend_weights(0.5, 2)
    (15, [(0.0, 1.0), (0.5, 0.5), (1.0, 0.0)])
    """
    k = round(1 / step)
    return [tuple(i * step for i in c) for c in product(range(k + 1), repeat=members)
            if sum(c) == k]


def ensemble_cv(members: dict[str, dict], Y: np.ndarray) -> dict[str, Any]:
    """A per-joint blend of ``members`` (each with ``oof`` and ``pred``), weights by CV."""
    names = list(members)
    weights = blend_weights(members=len(names))
    pred = np.zeros_like(members[names[0]]['pred'])
    choice, cv = [], []
    for j in range(Y.shape[1]):
        errs = [float(_rmse_deg(sum(w * members[n]['oof'][:, [j]] for w, n in
                                    zip(c, names, strict=True)), Y[:, [j]])[0])
                for c in weights]
        best = int(np.argmin(errs))
        choice.append(dict(zip(names, weights[best], strict=True)))
        cv.append(round(errs[best], 4))
        pred[:, j] = sum(w * members[n]['pred'][:, j] for w, n in
                         zip(weights[best], names, strict=True))
    return {'pred': np.clip(pred, 0, 1), 'cv': cv, 'choice': choice}


# -- diagnostics -------------------------------------------------------------------------
def _kernel(name: str, d2: np.ndarray, s: float) -> np.ndarray:
    if name == 'laplacian':
        return np.exp(-np.sqrt(d2) / s)
    if name == 'matern32':
        r = np.sqrt(3 * d2) / s
        return (1 + r) * np.exp(-r)
    return np.exp(-d2 / (2 * s * s))


def kernel_ridge(kernel: str, X: np.ndarray, Y: np.ndarray, Xq: np.ndarray, width: float,
                 ridge: float) -> np.ndarray:
    """Kernel ridge regression with the RBF model's width rule (times the median distance).

    ``gauss_linear`` adds the linear kernel of the centred inputs over the squared median
    distance to the Gaussian.
    """
    D = _sq_dist(X, X)
    upper = np.sqrt(D[np.triu_indices(len(X), 1)])
    s = width * float(np.median(upper[upper > 0]))
    K, Kq = _kernel(kernel, D, s), _kernel(kernel, _sq_dist(Xq, X), s)
    if kernel == 'gauss_linear':
        c = X.mean(axis=0)
        K = K + (X - c) @ (X - c).T / (s / width) ** 2
        Kq = Kq + (Xq - c) @ (X - c).T / (s / width) ** 2
    mu = Y.mean(axis=0)
    return mu + Kq @ np.linalg.solve(K + (ridge + 1e-12) * np.eye(len(X)), Y - mu)


def _grid_rbf(F: np.ndarray, Y: np.ndarray, Fq: np.ndarray, kernel: str = 'gauss',
              blurs: tuple[float, ...] = DIAG_BLURS, shape: tuple[int, int] = EYE
              ) -> dict[str, Any]:
    configs = {}
    for b, w, r in product(blurs, DIAG_WIDTHS, DIAG_RIDGES):
        configs[(b, w, r)] = (lambda A, B, Q, b=b, w=w, r=r: kernel_ridge(
            kernel, blur_eyes(A, b, shape), B, blur_eyes(Q, b, shape), w, r))
    choice, cv, _ = _select(configs, F, Y)
    return {'pred': _per_joint(configs, choice, F, Y, Fq), 'cv': cv,
            'choice': [dict(zip(('blur', 'width', 'ridge'), c, strict=True)) for c in choice]}


def edge_features(X: np.ndarray, blur: float) -> np.ndarray:
    """The blurred eye and four edge-orientation channels of it, in [0, 1].

    Each channel is the gradient magnitude of the blurred eye weighted by
    ``cos^2(theta - k pi / 4)`` (k = 0..3) of the gradient's direction, divided by the
    largest possible magnitude of a unit step (1); the blurred eye is kept as it is.

    Examples
    --------
    >>> edge_features(np.zeros((2, 192)), 1.0).shape
    (2, 960)
    """
    B = blur_eyes(X, blur, EYE).reshape(-1, *EYE)
    gy, gx = np.gradient(B, axis=(1, 2))
    mag, theta = np.hypot(gx, gy), np.arctan2(gy, gx)
    chans = [np.clip(mag * np.cos(theta - k * np.pi / 4) ** 2, 0, 1) for k in range(4)]
    return np.concatenate([B.reshape(len(X), -1)] + [c.reshape(len(X), -1) for c in chans],
                          axis=1)


def diagnostics(X: np.ndarray, Y: np.ndarray, Xq: np.ndarray, images: np.ndarray,
                images_q: np.ndarray, where: str = '') -> dict[str, dict]:
    """The diagnostic candidates of one session (module docstring)."""
    from eye_arm_nodes.experiments.self_taught_2d import Normaliser, _shoulder_pixel

    out: dict[str, dict] = {}
    status(f'{where}diagnostics: the normalised eye (silhouette, thinning, redraw, length scale)')
    norm = Normaliser(images, _shoulder_pixel('human'))     # the training images only
    out['rbf_normalised_eye_cv'] = _grid_rbf(norm(images), Y, norm(images_q))
    status(f'{where}diagnostics: the 24 x 32 eye, blurred')
    eye = Eye(rows=24, cols=32)
    E = np.stack([eye(i).ravel() for i in images])
    Eq = np.stack([eye(i).ravel() for i in images_q])
    out['rbf_eye24_blur_cv'] = _grid_rbf(E, Y, Eq, blurs=tuple(2 * b for b in DIAG_BLURS),
                                         shape=(24, 32))
    status(f'{where}diagnostics: edge orientations of the blurred eye')
    configs = {}
    for b, w, r in product((1.0, 2.0, 3.0), DIAG_WIDTHS, DIAG_RIDGES):
        configs[(b, w, r)] = (lambda A, B, Q, b=b, w=w, r=r: kernel_ridge(
            'gauss', edge_features(A, b), B, edge_features(Q, b), w, r))
    choice, cv, _ = _select(configs, X, Y)
    out['rbf_edges_cv'] = {'pred': _per_joint(configs, choice, X, Y, Xq), 'cv': cv,
                           'choice': [dict(zip(('blur', 'width', 'ridge'), c, strict=True))
                                      for c in choice]}
    for k in KERNELS:
        status(f'{where}diagnostics: {k} kernel')
        out[f'kernel_{k}_cv'] = _grid_rbf(X, Y, Xq, kernel=k)
    for b in DIAG_BLURS:
        out[f'rbf_fixed_blur_{b:g}'] = _grid_rbf(X, Y, Xq, blurs=(b,))
    return out


# -- one session -------------------------------------------------------------------------
def score_session(P: np.ndarray, X: np.ndarray, images: np.ndarray, test: dict,
                  cfg: ExperimentConfig, diagnose: bool, where: str = '') -> dict[str, dict]:
    """Every candidate taught one plan's examples, scored on the held-out poses.

    Parameters
    ----------
    P : numpy.ndarray, shape (p, 2)
        The commands taught (the labels).
    X : numpy.ndarray, shape (p, 192)
        The eyes of the person copying them.
    images : numpy.ndarray
        Their camera images (diagnostics only).
    test : dict
        Held-out ``X``, ``H`` (the person's postures) and ``images``.
    cfg : ExperimentConfig
        Seed and quick mode.
    diagnose : bool
        Also run the diagnostics.
    where : str
        The session, to begin each status line with (e.g. ``'seed 0, thesis, 88: '``).

    Returns
    -------
    dict
        Per candidate: ``test`` (RMSE per joint against the posture, deg), ``max`` (largest
        error per joint, deg), ``abs_err`` (per held-out pose, deg), its ``cv`` and choices.
    """
    Xq, Hq = test['X'], test['H']
    res: dict[str, dict] = {}
    for name in LIBRARY_RBF:
        status(f'{where}{name} (with its nested CV)')
        res[name] = library_rbf(name, X, P, Xq)
    status(f'{where}fuzzy kinds x COAT margins x eyes')
    res['fuzzy_best'] = fuzzy_best(X, P, Xq)
    status(f'{where}forward model inverted, {len(INVERSE_BLURS) * len(INVERSE_SCALES)} x '
           f'{len(INVERSE_RIDGES)} settings by CV')
    res['inverse_cv'] = inverse_cv(X, P, Xq)
    status(f'{where}hidden-layer net ({HIDDEN} units), decay and eye by CV')
    its = QUICK_HIDDEN_ITERATIONS if cfg.quick else HIDDEN_ITERATIONS
    res['classic_hidden_cv'] = classic_hidden_cv(X, P, Xq, cfg.seed, its)
    res['ensemble_cv'] = ensemble_cv({n: res[n] for n in ('rbf_blur_cv', 'inverse_cv',
                                                          'classic_hidden_cv')}, P)
    pick = min(LIBRARY_RBF, key=lambda n: sum(res[n]['nested_cv']))
    res['follow_cv'] = {'pred': res[pick]['pred'], 'choice': pick,
                        'nested_cv': res[pick]['nested_cv']}
    if diagnose:
        res.update(diagnostics(X, P, Xq, images, test['images'], where))
    for r in res.values():
        err = (np.clip(r.pop('pred'), 0, 1) - Hq) * SPAN
        r.pop('oof', None)
        r['test'] = np.sqrt(np.mean(err ** 2, axis=0)).round(4).tolist()
        r['max'] = np.abs(err).max(axis=0).round(3).tolist()
        r['abs_err'] = np.abs(err).round(2).tolist()
    return res


def _mean(rows: list) -> list[float]:
    return [round(float(v), 4) for v in np.mean(np.asarray(rows, dtype=float), axis=0)]


def _limits(cells: list[dict], tests: list[dict], trains: list[np.ndarray]) -> dict:
    """What limits the elbow of ``follow_cv``: where its worst held-out poses lie."""
    worst, near, far = [], [], []
    for cell, test, H in zip(cells, tests, trains, strict=True):
        e = np.asarray(cell['follow_cv']['abs_err'])
        nn = np.sqrt(_sq_dist(test['H'], H)).min(axis=1) * SPAN
        order = np.argsort(-e[:, 1])
        for i in order[:3]:
            worst.append({'posture': test['H'][i].round(3).tolist(),
                          'error_deg': e[i].round(2).tolist(),
                          'nearest_taught_posture_deg': round(float(nn[i]), 2)})
        cut = np.median(nn)
        near.append(float(np.sqrt(np.mean(e[nn <= cut, 1] ** 2))))
        far.append(float(np.sqrt(np.mean(e[nn > cut, 1] ** 2))))
    return {'worst_elbow': worst, 'elbow_rmse_near_half': round(float(np.mean(near)), 3),
            'elbow_rmse_far_half': round(float(np.mean(far)), 3)}


def _plot(curves: dict, budgets: tuple[int, ...], path: Path) -> None:
    f, axes = plt.subplots(1, 2, figsize=(7.4, 3.2))
    shown = ('rbf_cv', 'rbf_blur_cv', 'fuzzy_rules_blur_cv', 'fuzzy_best', 'inverse_cv',
             'classic_hidden_cv')
    for j, (ax, joint) in enumerate(zip(axes, ('shoulder', 'elbow'), strict=True)):
        for k, model in enumerate(shown):
            ax.plot(budgets, [curves['thesis'][model]['rmse_mean'][b][j]
                              for b in range(len(budgets))], 'o-', color=f'C{k}', ms=3,
                    label=model)
        ax.axhline(GOAL_RMSE[j], color='k', ls=':', lw=0.8)
        ax.set_xscale('log', base=2)
        ax.set_xticks(budgets)
        ax.set_xticklabels([str(b) for b in budgets])
        ax.set_yscale('log')
        ax.yaxis.set_major_formatter(ScalarFormatter())
        ax.yaxis.set_minor_formatter(ScalarFormatter())
        ax.set_xlabel('training examples (thesis plan)')
        ax.set_ylabel('held-out RMSE vs posture (deg)')
        ax.set_title(joint, fontsize=9)
        if j == 0:
            ax.legend(fontsize=6)
    f.suptitle('Models from few examples: mean of the seeds; dotted: the goal', fontsize=9)
    save(f, path)


def _verdict(ok: list[bool]) -> str:
    return 'yes' if all(ok) else ('partly' if any(ok) else 'no')


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Teach every candidate the sessions of experiment 8 and score them.

    Parameters
    ----------
    cfg : ExperimentConfig
        Seed (the first of the seeds run), imitation error, quick mode.
    out : pathlib.Path
        Output folder (PNG files).

    Returns
    -------
    Result
        Claims, verdicts and every number.
    """
    t0 = time.monotonic()
    res = Result(NAME, '11. Models that generalise from 88 examples (beyond the thesis)')
    q = cfg.quick
    budgets = QUICK_BUDGETS if q else BUDGETS
    seeds = [cfg.seed + i for i in range(QUICK_SEEDS if q else SEEDS)]
    sizes = {'held_out': pose_plans.QUICK_HELD_OUT if q else pose_plans.HELD_OUT,
             'pool': pose_plans.QUICK_POOL if q else pose_plans.POOL,
             'initial': pose_plans.QUICK_INITIAL if q else pose_plans.INITIAL,
             'members': pose_plans.QUICK_MEMBERS if q else pose_plans.MEMBERS}
    fig = res.figures
    fig.update(budgets=list(budgets), seeds=seeds, sizes=dict(sizes), models=list(MODELS),
               diagnostics=list(DIAGNOSTICS), goals={'rmse_deg': list(GOAL_RMSE),
                                                     'max_deg': GOAL_MAX,
                                                     'fuzzy_rmse_deg': list(GOAL_FUZZY)})
    cells: dict[str, dict[int, list]] = {p: {b: [] for b in budgets} for p in PLANS}
    tests, trains = [], {p: [] for p in PLANS}
    timing = {}
    for seed in seeds:
        ts = time.monotonic()
        scfg = ExperimentConfig(quick=cfg.quick, seed=seed, error_std_deg=cfg.error_std_deg)
        Pt = pose_plans.held_out_poses(sizes['held_out'], seed)
        Xt, Ht, It = pose_plans._session(Pt, cfg, seed * 10 + pose_plans._PERSON['held_out'])
        test = {'X': Xt, 'H': Ht, 'images': It}
        tests.append(test)
        active = pose_plans._active_orders(cfg, seed, max(budgets), sizes, ('combined',))
        Pa, Xa, Ha, Ia, _ = active['combined']
        for budget in budgets:
            plans = {}
            P = pose_plans.thesis_plan(budget, seed)
            X, H, images = pose_plans._session(P, cfg, seed * 10 + pose_plans._PERSON['thesis'])
            plans['thesis'] = (P, X, H, images)
            P = poses.teaching_poses('2d', budget, seed, plan='covering')
            plans['covering'] = (P, *pose_plans._session(
                P, cfg, seed * 10 + pose_plans._PERSON['covering']))
            plans['active'] = (Pa[:budget], Xa[:budget], Ha[:budget], Ia[:budget])
            for plan, (P, X, H, images) in plans.items():
                where = f'seed {seed}, {plan} plan, {budget} examples: '
                status(where + 'starting')
                cell = score_session(P, X, images, test, scfg, budget == max(budgets), where)
                cells[plan][budget].append(cell)
                if budget == max(budgets):
                    trains[plan].append(H)
        timing[f'seed_{seed}'] = round(time.monotonic() - ts, 2)
    fig['seconds'] = timing
    curves: dict[str, dict] = {}
    for plan in PLANS:
        curves[plan] = {}
        for model in MODELS + DIAGNOSTICS:
            rows = [cells[plan][b] for b in budgets]
            if model not in rows[-1][0]:
                continue
            c = {'rmse_mean': [], 'rmse_per_seed': [], 'max_all': [], 'max_per_seed': [],
                 'choices': [], 'cv_per_seed': []}
            for row in rows:
                if model not in row[0]:
                    for v in c.values():
                        v.append(None)
                    continue
                c['rmse_mean'].append(_mean([s[model]['test'] for s in row]))
                c['rmse_per_seed'].append([s[model]['test'] for s in row])
                c['max_per_seed'].append([s[model]['max'] for s in row])
                c['max_all'].append(np.max([s[model]['max'] for s in row], axis=0)
                                    .round(3).tolist())
                c['choices'].append([s[model].get('choice') for s in row])
                c['cv_per_seed'].append([s[model].get('nested_cv', s[model].get('cv'))
                                         for s in row])
            if model == 'fuzzy_best':
                c['cv_all'] = [[s[model]['cv_all'] for s in row] for row in rows]
            curves[plan][model] = c
        curves[plan]['limits'] = _limits(cells[plan][max(budgets)], tests, trains[plan])
        curves[plan]['floor_commands_vs_person'] = _mean([
            np.sqrt(np.mean((pose_plans.held_out_poses(sizes['held_out'], s) - t['H']) ** 2,
                            axis=0)) * SPAN for s, t in zip(seeds, tests, strict=True)])
    fig['curves'] = curves
    _plot(curves, budgets, out / 'generalise_2d_curves.png')
    res.images.append('generalise_2d_curves.png')
    _claims(res, curves, budgets, len(seeds))
    res.seconds = round(time.monotonic() - t0, 2)
    return res


def _claims(res: Result, curves: dict, budgets: tuple[int, ...], n_seeds: int) -> None:
    top = len(budgets) - 1
    b = budgets[top]
    counts = res.figures.setdefault('verdict_counts', {'n_seeds': n_seeds})
    for plan in PLANS:
        c = curves[plan]['follow_cv']
        rmse, mx = c['rmse_mean'][top], c['max_all'][top]
        ok = [rmse[j] <= GOAL_RMSE[j] for j in range(2)] + [m <= GOAL_MAX for m in mx]
        picks = ', '.join(c['choices'][top])
        lim = curves[plan]['limits']
        counts[f'follow_{plan}'] = {'met': sum(ok), 'of': len(ok)}
        res.claim(f'(Beyond the thesis; a goal of issue 18.) With {b} examples of the {plan} '
                  f'plan the model the main job follows (the library\'s rbf variant of lowest '
                  f'nested CV error) is within {GOAL_RMSE[0]:g} / {GOAL_RMSE[1]:g} deg RMSE '
                  f'and {GOAL_MAX:g} deg of error on every held-out pose, against the '
                  'person\'s posture.',
                  f'{fmt(rmse)} RMSE (mean of {n_seeds} seed(s)), largest errors {fmt(mx)} '
                  f'over all held-out poses; picked per seed: {picks}. Elbow RMSE on the '
                  f'held-out half nearest a taught posture {lim["elbow_rmse_near_half"]:g} '
                  f'deg, on the farther half {lim["elbow_rmse_far_half"]:g} deg.',
                  _verdict(ok),
                  '' if all(ok) else
                  f'{sum(ok)} of 4 conditions met (RMSE per joint, largest error per joint).')
    for model, what in (('fuzzy_best', 'the thesis\' one-pass fuzzy kinds (kind, COAT margin '
                                       'and eye by CV)'),
                        ('fuzzy_rules_blur_cv', 'a one-pass fuzzy rule base, one rule per '
                                                'example on the blurred eye (not one of the '
                                                'thesis\' kinds)')):
        ok = []
        text = []
        for plan in PLANS:
            rmse = curves[plan][model]['rmse_mean'][top]
            ok += [rmse[j] <= GOAL_FUZZY[j] for j in range(2)]
            text.append(f'{plan} {fmt(rmse)}')
        counts[model] = {'met': sum(ok), 'of': len(ok)}
        res.claim(f'(Beyond the thesis; a goal of issue 18.) With {b} examples the best '
                  f'one-pass fuzzy model, {what}, is within {GOAL_FUZZY[0]:g} / '
                  f'{GOAL_FUZZY[1]:g} deg RMSE against the person\'s posture, on each plan.',
                  '; '.join(text) + f' (mean of {n_seeds} seed(s)).', _verdict(ok),
                  '' if all(ok) else f'{sum(ok)} of {len(ok)} plan-joint cells met.')
    cells = []
    for plan in PLANS:
        for k in range(len(budgets)):
            a = curves[plan]['rbf_blur_cv']['rmse_mean'][k]
            r = curves[plan]['rbf_cv']['rmse_mean'][k]
            cells += [a[j] <= r[j] for j in range(2)]
    counts['blur_vs_rbf_cv'] = {'no_worse': sum(cells), 'of': len(cells)}
    res.claim('(Beyond the thesis.) Blurring the eye (blur, width and ridge per joint by CV) '
              'generalises better than experiment 8\'s RBF network on the raw eye, at every '
              'plan, budget and joint.',
              '; '.join(f'{plan} {budget}: {fmt(curves[plan]["rbf_blur_cv"]["rmse_mean"][k])}'
                        f' vs {fmt(curves[plan]["rbf_cv"]["rmse_mean"][k])}'
                        for plan in PLANS for k, budget in enumerate(budgets))
              + f'; no worse in {sum(cells)} of {len(cells)} cells.',
              _verdict(cells), '')
