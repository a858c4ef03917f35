"""Experiment 3: resolution - 12 x 16 against 24 x 32 eyes, 88 against 140 examples.

Thesis sec. 6.3.5 (Fig. 6.26): a higher resolution must come with more examples, or the
weight matrix has "gaps" (pixels no training arm ever covered); 24 x 32 with 140 examples
shows "the increased approximation power of the high resolution model".
"""
from __future__ import annotations

from pathlib import Path
import time

import numpy as np

from eye_arm_nodes.experiments.common import (
    ExperimentConfig,
    Result,
    collect_2d,
    fit_and_score,
    fmt,
    plot_bars,
    plot_outputs,
)

NAME = 'resolution'
KINDS = ('maxmin_alpha', 'maxmin_mbms', 'classic')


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
    for shape in ((12, 16), (24, 32)):
        for n_train in (n_small, n_large):
            data = collect_2d(cfg, n_poses=n_train + cfg.n_test_2d, eye_shape=shape)
            key = f'{shape[0]}x{shape[1]}, {n_train} train'
            table[key] = {}
            for kind in KINDS:
                model, scores, _ = fit_and_score(kind, data, cfg)
                table[key][kind] = scores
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
              '9 test poses the RMSE is also a noisy estimate.')
    g_few = table[f'24x32, {n_small} train']['gaps']
    g_many = table[f'24x32, {n_large} train']['gaps']
    res.claim('A higher resolution without more examples risks "gaps" in the weight matrix.',
              f'24x32 gaps (pixels dark in a test image, never in training): {g_few} with '
              f'{n_small} examples, {g_many} with {n_large}; MAX-MIN test with {n_small}: '
              f'{fmt(hi_few)}.',
              'yes' if g_few > g_many else ('partly' if g_few == g_many else 'no'),
              '' if g_few > g_many else 'The simulated teaching poses are a jittered grid '
              'over the whole range, so even 88 postures darken nearly every block the test '
              'arms reach.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
