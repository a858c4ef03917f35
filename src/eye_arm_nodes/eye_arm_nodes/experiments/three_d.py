"""Experiment 6: 3D - the robot imitates a second, identical robot (thesis sec. 6.7).

175 training examples (190 poses, 15 held out) seen by one oblique camera at 12 x 16;
shoulder, elbow and z neurons (Fig. 6.36).  The thesis: "a similar level of performance as
for the 2D case", "better than most of the 2D evaluations"; its figure came from classic
neurons, "which at this low resolution performed better than the fuzzy models".
"""
from __future__ import annotations

from pathlib import Path
import time

import numpy as np

from eye_arm_nodes.experiments.common import (
    ExperimentConfig,
    Result,
    collect_3d,
    fit_and_score,
    fmt,
    plot_maps,
    plot_outputs,
)

NAME = 'three_d'
KINDS = ('classic', 'maxmin_alpha', 'maxmin_mbms', 'maxt_frank')
JOINTS = ('shoulder', 'elbow', 'z')


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run experiment 6 and write its figures into ``out``.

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
    Goal of the issue: z RMSE <= 10 mm on held-out poses.
    """
    t0 = time.monotonic()
    res = Result(NAME, '6. 3D: the robot imitates a second robot (sec. 6.7, Fig. 6.36)')
    data = collect_3d(cfg)
    scores, models = {}, {}
    for kind in KINDS:
        models[kind], scores[kind], _ = fit_and_score(kind, data, cfg)
    fig = res.figures
    fig['pairs'] = [int(data.train.sum()), int((~data.train).sum())]
    fig['scores'] = scores
    spread = data.X.std(axis=0)
    fig['pixels_varying'] = {'count': int(np.sum(spread > 0.02)), 'of': int(data.X.shape[1])}
    fine = collect_3d(cfg, eye_shape=(24, 32))
    fig['scores_24x32'] = {k: fit_and_score(k, fine, cfg)[1] for k in ('classic', 'maxmin_mbms')}
    best = min(KINDS, key=lambda k: scores[k]['test'][2])
    fig['best_z'] = best
    fig['goal_z_max_mm'] = 10.0
    te = ~data.train
    plot_outputs([(f'Fig. 6.36 {k}, test', data.Y[te], models[k].predict(data.X[te]))
                  for k in ('classic', 'maxmin_mbms')], JOINTS,
                 str(out / 'fig6_36_3d_outputs.png'))
    plot_maps([(f'classic {j}', models['classic'].weights[:, i]) for i, j in enumerate(JOINTS)]
              + [(f'MAX-MIN+MBMS {j}', models['maxmin_mbms'].weights[:, i])
                 for i, j in enumerate(JOINTS)]
              + [('Fig. 6.35 an eye image', data.X[len(data.X) // 2])], data.shape,
              str(out / 'fig6_35_3d_weights.png'), cols=3)
    res.images = ['fig6_36_3d_outputs.png', 'fig6_35_3d_weights.png']
    cl = scores['classic']['test']
    mm = scores['maxmin_mbms']['test']
    res.claim('3D with 175 examples at 12 x 16: classic neurons "performed better than the '
              'fuzzy models" (Fig. 6.36).',
              f'classic test {fmt(cl, JOINTS)}; MAX-MIN+MBMS test {fmt(mm, JOINTS)}; MAX-T '
              f'Frank test {fmt(scores["maxt_frank"]["test"], JOINTS)}.',
              'yes' if sum(cl) < sum(mm) else 'no')
    z = scores[best]['test'][2]
    res.claim('Goal of the issue: 3D z RMSE <= 10 mm on held-out poses.',
              f'best z: {best}, {z:.1f} mm (train {scores[best]["train"][2]:.1f} mm; '
              f'against the master\'s actual posture '
              f'{scores[best]["test_vs_master"][2]:.1f} mm).',
              'yes' if z <= 10.0 else 'no',
              '' if z <= 10.0 else 'The master copies z with the same normalised error as '
              f'the angles ({cfg.error_std_deg:g}/180 of the 600 mm stroke, about '
              f'{cfg.error_std_deg / 180 * 600:.0f} mm), and one oblique camera sees a '
              'column translation mostly as a small shift and scale of the arm: only '
              f'{fig["pixels_varying"]["count"]} of {fig["pixels_varying"]["of"]} eye pixels '
              'vary over the data set (std > 0.02), the column and the far background take '
              'the rest. A 24 x 32 eye (diagnostic, not the thesis setting) gives classic z '
              f'{fig["scores_24x32"]["classic"]["test"][2]:.1f} mm.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
