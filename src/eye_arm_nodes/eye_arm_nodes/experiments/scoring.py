"""Scores of the experiments: errors in report units, fits, cross-validation, learning curves.

Errors are RMSE per joint in the report units of :func:`rtx_sim.commands.joint_span`
(degrees for shoulder and elbow, millimetres for z).
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np

from eye_arm_nodes.experiments.data import DataSet, ExperimentConfig
from eye_arm_nodes.experiments.progress import status
from fuzzy_core.eye_arm import EyeArmModel, make_model
from fuzzy_core.eye_arm import cross_validate as fuzzy_cross_validate
from rtx_sim import commands

__all__ = [
    'cross_validate',
    'errors_si',
    'fit_and_score',
    'fmt',
    'learning_curve',
    'report_scale',
]


def report_scale(joints: tuple[str, ...]) -> np.ndarray:
    """Normalised command -> report units, per joint (180 deg; z: the column stroke in mm).

    Examples
    --------
    >>> report_scale(('shoulder', 'z')).tolist()
    [180.0, 600.0]
    """
    return np.array([commands.joint_span(j) for j in joints])


def errors_si(pred: np.ndarray, target: np.ndarray, joints: tuple[str, ...]) -> list[float]:
    """RMSE per joint in degrees (shoulder, elbow) or millimetres (z).

    Parameters
    ----------
    pred, target : numpy.ndarray, shape (p, n)
        Normalised commands.
    joints : tuple of str
        Names of the n outputs.

    Returns
    -------
    list of float
        One RMSE per joint.

    Examples
    --------
    >>> errors_si(np.array([[0.5, 0.5]]), np.array([[0.5, 0.6]]), ('shoulder', 'elbow'))
    [0.0, 18.0]
    """
    pred = np.asarray(pred, dtype=float)
    target = np.asarray(target, dtype=float)
    if pred.shape != target.shape or pred.ndim != 2 or pred.shape[1] != len(joints):
        raise ValueError(f'pred and target must both have shape (p, {len(joints)}), got '
                         f'{pred.shape} and {target.shape}')
    rmse = np.sqrt(np.mean((pred - target) ** 2, axis=0))
    return [round(float(v), 4) for v in rmse * report_scale(joints)]


def fit_and_score(kind: str, data: DataSet, cfg: ExperimentConfig,
                  **options: Any) -> tuple[EyeArmModel, dict, list[float]]:
    """Fit one model on the training pairs and score it on both sets.

    Parameters
    ----------
    kind : str
        A :data:`fuzzy_core.eye_arm.MODEL_KINDS` entry.
    data : DataSet
        Pairs with their split.
    cfg : ExperimentConfig
        Classic epochs and seed.
    **options
        Model options (override the defaults set here).

    Returns
    -------
    model : EyeArmModel
        The fitted model.
    scores : dict
        ``train``/``test`` RMSE per joint against the robot's commands, ``test_vs_master``
        against the master's actual posture, ``epochs`` and ``fit_seconds``.
    history : list of float
        Training RMSE (normalised) after each epoch.
    """
    if kind == 'classic':
        options = {'epochs': cfg.classic_epochs, 'seed': cfg.seed, **options}
    model = make_model(kind, **options)
    tr, te = data.train, ~data.train
    status(f'fitting {_described(kind, options)} on {int(tr.sum())} pairs of '
           f'{data.X.shape[1]} inputs')
    t0 = time.perf_counter()
    summary = model.fit(data.X[tr], data.Y[tr])
    seconds = time.perf_counter() - t0
    scores = {
        'train': errors_si(model.predict(data.X[tr]), data.Y[tr], data.joints),
        'test': errors_si(model.predict(data.X[te]), data.Y[te], data.joints),
        'test_vs_master': errors_si(model.predict(data.X[te]), data.H[te], data.joints),
        'epochs': int(summary.epochs),
        'fit_seconds': round(seconds, 3),
    }
    return model, scores, list(summary.history)


def cross_validate(kind: str, data: DataSet, cfg: ExperimentConfig, k: int = 5,
                   **options: Any) -> list[float]:
    """k-fold cross-validated RMSE per joint on the training pairs only.

    Parameters
    ----------
    kind : str
        A :data:`fuzzy_core.eye_arm.MODEL_KINDS` entry.
    data : DataSet
        Pairs with their split; the held-out pairs are never used.
    cfg : ExperimentConfig
        Classic epochs and seed.
    k : int
        Folds, ``2 <= k <=`` number of training pairs.
    **options
        Model options.

    Returns
    -------
    list of float
        RMSE per joint (deg, z in mm) of the out-of-fold predictions against the robot's
        commands, over all training pairs.

    Notes
    -----
    Fold ``f`` holds the training pairs ``f, f + k, f + 2k, ...`` in pose order: the pose
    list is a serpentine over the workspace, so each fold is spread over all of it, as the
    held-out poses are (sec. 6.1.4).  Used to choose settings (camera, eye, model, weight
    decay) without looking at the held-out poses.  The folds and fits are those of
    :func:`fuzzy_core.eye_arm.cross_validate`, which the node graph's neuron uses too.

    Examples
    --------
    >>> X = np.tile(np.array([[0.9, 0.1], [0.1, 0.9]]), (4, 1))
    >>> Y = np.tile(np.array([[0.2, 0.2], [0.8, 0.8]]), (4, 1))
    >>> data = DataSet(X, Y, Y, np.ones(8, bool), (1, 2), np.zeros((8, 1, 2), np.uint8))
    >>> cross_validate('maxmin_alpha', data, ExperimentConfig(), k=3)
    [0.0, 0.0]
    """
    Xt, Yt = data.X[data.train], data.Y[data.train]
    if not 2 <= k <= len(Xt):
        raise ValueError(f'k must be in [2, {len(Xt)}] for {len(Xt)} training pairs, got {k}')
    if kind == 'classic':
        options = {'epochs': cfg.classic_epochs, 'seed': cfg.seed, **options}
    status(f'{k}-fold CV of {_described(kind, options)} on {len(Xt)} pairs of '
           f'{Xt.shape[1]} inputs')
    rmse = fuzzy_cross_validate(kind, Xt, Yt, k=k, **options)
    return [round(float(v), 4) for v in rmse * report_scale(data.joints)]


def _described(kind: str, options: dict) -> str:
    """``kind`` with its options other than epochs and seed, for a status line."""
    extra = ', '.join(f'{k}={v}' for k, v in options.items() if k not in ('epochs', 'seed'))
    return f'{kind} ({extra})' if extra else kind


def fmt(values: list[float], joints: tuple[str, ...] = ('shoulder', 'elbow')) -> str:
    """Text like ``shoulder 2.10 deg, elbow 3.40 deg`` (z in mm)."""
    return ', '.join(f'{j} {v:.2f} {commands.joint_unit(j)}'
                     for j, v in zip(joints, values, strict=True))


def learning_curve(datasets: list[DataSet], cfg: ExperimentConfig,
                   widths: tuple[float, ...]) -> list[dict]:
    """The RBF network at growing numbers of examples: held-out RMSE per joint.

    Parameters
    ----------
    datasets : list of DataSet
        The same protocol with more and more teaching poses (each with its own held-out
        poses).
    cfg : ExperimentConfig
        Seed and sizes.
    widths : tuple of float
        Widths of :class:`fuzzy_core.eye_arm.RBFModel` tried; each joint's neuron takes the
        width of lowest 5-fold CV error for that joint on the training poses.

    Returns
    -------
    list of dict
        One row per data set: ``train_pairs``, ``test_pairs``, and per joint (lists in
        ``joints`` order) the chosen ``width``, its ``cv5``, ``test`` (against the robot's
        commands), ``test_vs_master`` (against the master's posture) and ``floor`` (the
        master's posture itself scored against the commands: the imitation error).

    Notes
    -----
    Beyond the thesis, which taught 88 (2D) and 175 (3D) examples: the error left at those
    numbers is that of interpolating between too few taught postures, or not, as the curve
    shows.  The held-out poses are only scored, never used for a choice.
    """
    rows = []
    for data in datasets:
        tried = []
        for width in widths:
            scores = fit_and_score('rbf', data, cfg, width=width)[1]
            tried.append((width, cross_validate('rbf', data, cfg, width=width), scores))
        te = ~data.train
        row: dict[str, Any] = {'train_pairs': int(data.train.sum()),
                               'test_pairs': int(te.sum()), 'joints': list(data.joints),
                               'width': [], 'cv5': [], 'test': [], 'test_vs_master': [],
                               'floor': errors_si(data.H[te], data.Y[te], data.joints)}
        for j in range(len(data.joints)):
            width, cv, scores = min(tried, key=lambda t, j=j: t[1][j])
            row['width'].append(width)
            row['cv5'].append(cv[j])
            row['test'].append(scores['test'][j])
            row['test_vs_master'].append(scores['test_vs_master'][j])
        rows.append(row)
    return rows
