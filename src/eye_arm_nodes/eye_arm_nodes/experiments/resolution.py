"""Experiment 3: resolution - 12 x 16 against 24 x 32 eyes, 88 against 140 examples.

Thesis sec. 6.3.5 (Fig. 6.26): a higher resolution must come with more examples, or the
weight matrix has "gaps" (pixels no training arm ever covered); 24 x 32 with 140 examples
shows "the increased approximation power of the high resolution model".  Sec. 6.5.3: "the
robot can learn also from images of low resolution and then use the determined weight space
as a good first approximation for an increased resolution solution" - here the classic
neuron at 24 x 32 trained by gradient descent from the 12 x 16 solution, beside the same
training from random weights.
"""
from __future__ import annotations

from pathlib import Path
import time

import numpy as np

from eye_arm_nodes.experiments.data import DataSet, ExperimentConfig, collect_2d
from eye_arm_nodes.experiments.progress import status
from eye_arm_nodes.experiments.report import Result
from eye_arm_nodes.experiments.scoring import errors_si, fit_and_score, fmt
from eye_arm_nodes.report.plots import plot_bars, plot_outputs
from fuzzy_core.classic import ClassicLayer
from fuzzy_core.eye_arm import ClassicModel

NAME = 'resolution'
KINDS = ('maxmin_alpha', 'maxmin_mbms', 'classic')
LOW, HIGH = (12, 16), (24, 32)


def upsample_weights(W: np.ndarray, low: tuple[int, int], high: tuple[int, int]
                     ) -> np.ndarray:
    """Spread the weights of a low-resolution eye over the pixels of a finer one.

    Parameters
    ----------
    W : numpy.ndarray, shape (low[0] * low[1], n)
        Weights of one input per low-resolution pixel, row-major.
    low, high : tuple of int
        Eye shapes (rows, cols); each dimension of ``high`` a multiple of ``low``'s.

    Returns
    -------
    numpy.ndarray, shape (high[0] * high[1], n)
        Each weight copied to the ``a x b`` block of fine pixels its coarse pixel covers and
        divided by ``a b``.

    Notes
    -----
    The eye averages blocks of camera pixels, so a coarse pixel is the mean of the ``a x b``
    fine pixels it covers; then ``x_high @ W_high = x_low @ W_low`` for every image, and a
    sum-product neuron with the spread weights and the same bias gives at the fine
    resolution exactly the output the coarse model gives: the first approximation of
    sec. 6.5.3, which gradient descent then refines.

    Examples
    --------
    >>> W = np.array([[4.0], [8.0]])                     # a 1 x 2 eye
    >>> upsample_weights(W, (1, 2), (2, 4)).ravel().tolist()
    [1.0, 1.0, 2.0, 2.0, 1.0, 1.0, 2.0, 2.0]
    """
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != low[0] * low[1]:
        raise ValueError(f'W must have shape ({low[0] * low[1]}, n) for a {low[0]} x {low[1]} '
                         f'eye, got {W.shape}')
    if high[0] % low[0] or high[1] % low[1] or high[0] < low[0] or high[1] < low[1]:
        raise ValueError(f'each dimension of {high} must be a multiple of {low}')
    a, b = high[0] // low[0], high[1] // low[1]
    grid = W.reshape(low[0], low[1], -1)
    fine = np.repeat(np.repeat(grid, a, axis=0), b, axis=1) / (a * b)
    return fine.reshape(high[0] * high[1], -1)


def refine_from_low(coarse: ClassicModel, data: DataSet, cfg: ExperimentConfig,
                    low: tuple[int, int] = LOW) -> tuple[dict, list[float]]:
    """Train the classic neuron at ``data``'s resolution starting from a coarse solution.

    Parameters
    ----------
    coarse : fuzzy_core.eye_arm.ClassicModel
        Fitted at resolution ``low`` on the same training poses.
    data : DataSet
        The pairs at the higher resolution.
    cfg : ExperimentConfig
        Epochs and seed (the same budget as a plain fit).
    low : tuple of int
        The coarse eye shape.

    Returns
    -------
    scores : dict
        ``start_train``/``start_test`` (the first approximation itself), ``train``/``test``
        after training (RMSE per joint, deg) and ``epochs``.
    history : list of float
        Training RMSE (normalised) before the first epoch and after each one.
    """
    if coarse.layer is None:
        raise ValueError('the coarse model is not fitted')
    status(f'refining the {low[0]} x {low[1]} classic solution at {data.shape[0]} x '
           f'{data.shape[1]} on {int(data.train.sum())} pairs')
    config = coarse.options.to_config()
    layer = ClassicLayer(data.X.shape[1], data.Y.shape[1], config)
    layer.weights = upsample_weights(coarse.layer.weights, low, data.shape)
    layer.bias = coarse.layer.bias.copy()
    tr, te = data.train, ~data.train
    scores = {'start_train': errors_si(layer.predict(data.X[tr]), data.Y[tr], data.joints),
              'start_test': errors_si(layer.predict(data.X[te]), data.Y[te], data.joints)}
    hist = layer.fit(data.X[tr], data.Y[tr])
    scale = 2.0 if config.compressed_output else 1.0
    history = [float(np.sqrt(v / data.Y[tr].size)) * scale for v in hist.sse]
    scores.update({'train': errors_si(layer.predict(data.X[tr]), data.Y[tr], data.joints),
                   'test': errors_si(layer.predict(data.X[te]), data.Y[te], data.joints),
                   'epochs': len(hist.sse) - 1})
    return scores, history


def _epochs_to(history: list[float], level: float) -> int | None:
    """First epoch whose training RMSE is at most ``level`` (``None``: never)."""
    hit = np.flatnonzero(np.asarray(history) <= level)
    return int(hit[0]) if hit.size else None


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run experiment 3 and write its figures into ``out``.

    Parameters
    ----------
    cfg : ExperimentConfig
        Sizes and seeds.
    out : pathlib.Path
        Output folder.

    Returns
    -------
    Result
        Claims, verdicts and numbers.

    Notes
    -----
    Every condition keeps 9 held-out poses (``cfg.n_test_2d``) spread over its own pose
    list.  A "gap" is a pixel whose alpha weight stayed 1 although it lies inside the arm's
    envelope (darkened above the floor in some test image but in no training image).
    """
    t0 = time.monotonic()
    res = Result(NAME, '3. Resolution: 12 x 16 against 24 x 32 (sec. 6.3.5, Fig. 6.26)')
    n_small = cfg.n_poses_2d - cfg.n_test_2d
    n_large = int(round(n_small * 140 / 88))
    table: dict[str, dict] = {}
    panels = []
    coarse: dict[int, ClassicModel] = {}
    first: dict[str, dict] = {}
    for shape in (LOW, HIGH):
        for n_train in (n_small, n_large):
            data = collect_2d(cfg, n_poses=n_train + cfg.n_test_2d, eye_shape=shape)
            key = f'{shape[0]}x{shape[1]}, {n_train} train'
            table[key] = {}
            for kind in KINDS:
                model, scores, history = fit_and_score(kind, data, cfg)
                table[key][kind] = scores
                if kind == 'classic' and shape == LOW:
                    coarse[n_train] = model
                if kind == 'classic' and shape == HIGH:
                    init, init_hist = refine_from_low(coarse[n_train], data, cfg)
                    plain_final = history[-1]
                    init['plain_start_train_rmse'] = round(float(history[0]), 5)
                    init['start_train_rmse'] = round(float(init_hist[0]), 5)
                    init['plain_final_train_rmse'] = round(float(plain_final), 5)
                    init['final_train_rmse'] = round(float(init_hist[-1]), 5)
                    init['epochs_to_plain_final'] = _epochs_to(init_hist, plain_final)
                    first[key] = {'plain': scores, 'from_low': init}
                if kind == 'maxmin_alpha':
                    floor = float(np.median(data.X))
                    seen = (data.X[data.train] > floor + 0.05).any(axis=0)
                    used = (data.X[~data.train] > floor + 0.05).any(axis=0)
                    table[key]['gaps'] = int(np.sum(used & ~seen))
                    if shape == (24, 32) and n_train == n_large:
                        te = ~data.train
                        panels.append(('Fig. 6.26 MAX-MIN 24x32, test', data.Y[te],
                                       model.predict(data.X[te])))
    fig = res.figures
    fig['conditions'] = table
    fig['low_to_high'] = first
    plot_bars({k: {kd: float(np.mean(v[kd]['test'])) for kd in KINDS} for k, v in table.items()},
              'test RMSE, mean of joints (deg)', str(out / 'fig6_26_resolution.png'),
              'Resolution and number of examples')
    plot_outputs(panels, ('shoulder', 'elbow'), str(out / 'fig6_26_outputs.png'))
    res.images = ['fig6_26_resolution.png', 'fig6_26_outputs.png']
    lo = table[f'12x16, {n_small} train']['maxmin_alpha']['test']
    hi = table[f'24x32, {n_large} train']['maxmin_alpha']['test']
    hi_few = table[f'24x32, {n_small} train']['maxmin_alpha']['test']
    res.claim('24 x 32 with 140 examples has a greater approximation power than 12 x 16 with '
              '88 (MAX-MIN, Fig. 6.26).',
              f'MAX-MIN alpha test: 12x16/{n_small} {fmt(lo)}; 24x32/{n_large} {fmt(hi)}.',
              'yes' if sum(hi) < sum(lo) else 'no',
              '' if sum(hi) < sum(lo) else 'Not explained here with certainty. At 24 x 32 a '
              'block is covered by fewer postures, so more test images have their darkest '
              'contour blocks only in training images of lower targets, and the greatest '
              'solution then under-estimates (MAX-MIN cannot interpolate, sec. 6.3.6); with '
              f'{cfg.n_test_2d} test poses the RMSE is also a noisy estimate.')
    g_few = table[f'24x32, {n_small} train']['gaps']
    g_many = table[f'24x32, {n_large} train']['gaps']
    res.claim('A higher resolution without more examples risks "gaps" in the weight matrix.',
              f'24x32 gaps (pixels dark in a test image, never in training): {g_few} with '
              f'{n_small} examples, {g_many} with {n_large}; MAX-MIN test with {n_small}: '
              f'{fmt(hi_few)}.',
              'yes' if g_few > g_many else ('partly' if g_few == g_many else 'no'),
              '' if g_few > g_many else 'The simulated teaching poses are a jittered grid '
              f'over the whole range, so even {n_small} postures darken nearly every block '
              'the test arms reach.')
    better = {k: sum(v['from_low']['test']) < sum(v['plain']['test']) for k, v in first.items()}
    better_train = {k: v['from_low']['final_train_rmse'] < v['from_low']['plain_final_train_rmse']
                    for k, v in first.items()}
    fig['low_to_high_lower_test'] = better
    res.claim('Sec. 6.5.3: the robot "can learn also from images of low resolution and then '
              'use the determined weight space as a good first approximation for an '
              'increased resolution solution". The thesis gives no figure and names no model; '
              'here the classic neuron at 24 x 32, trained by gradient descent for the same '
              'epochs from the 12 x 16 solution (each weight spread over its 2 x 2 block) or '
              'from random weights. Agreeing when the first approximation ends with the '
              'lower summed test RMSE on every number of examples; partly when only on some, '
              'or only with the lower training error.',
              '; '.join(f'{k}: from 12x16 start test {fmt(v["from_low"]["start_test"])}, after '
                        f'{v["from_low"]["epochs"]} epochs test {fmt(v["from_low"]["test"])} '
                        f'(training RMSE {v["from_low"]["final_train_rmse"]:.5f}, the plain '
                        f'run\'s level reached '
                        + (f'after {v["from_low"]["epochs_to_plain_final"]} epochs'
                           if v['from_low']['epochs_to_plain_final'] is not None else 'never')
                        + f'); from random weights test {fmt(v["plain"]["test"])} (training '
                        f'RMSE {v["from_low"]["plain_final_train_rmse"]:.5f})'
                        for k, v in first.items()) + '.',
              'yes' if all(better.values()) else
              ('partly' if any(better.values()) or any(better_train.values()) else 'no'),
              '' if all(better.values()) else
              'The first approximation starts at the coarse model\'s own error (training '
              'RMSE before the first epoch, normalised: '
              + '; '.join(f'{k} {v["from_low"]["start_train_rmse"]:.5f} against '
                          f'{v["from_low"]["plain_start_train_rmse"]:.5f} from random weights'
                          for k, v in first.items())
              + '); after the same epochs the held-out error is decided by what each '
              'solution does between the training poses, which the start does not fix.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
