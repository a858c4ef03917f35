"""Experiment 2: COAT - solvability of the MAX-MIN system before and after compression.

Thesis sec. 6.3.1: with the raw targets in [0, 1] the system of MAX-MIN FRE ``X o W = Y``
of the training set "does not have solutions"; scaling the outputs into the band between
the noise level ``MAX_k MIN_i X`` and the information level ``MIN_k MAX_i X`` (eq. 6.3,
"Compressed Output As a Threshold") is necessary for solvability, not sufficient.
"""
from __future__ import annotations

from pathlib import Path
import time

import matplotlib.pyplot as plt
import numpy as np

from eye_arm_nodes.experiments.data import ExperimentConfig, collect_2d
from eye_arm_nodes.experiments.report import NO_FIGURE, Result
from eye_arm_nodes.experiments.scoring import fit_and_score, fmt
from eye_arm_nodes.report.plots import save
from fuzzy_core.compositions import alpha, maxmin
from fuzzy_core.fre import check_solvable, coat

NAME = 'coat'


def _status(X: np.ndarray, Y: np.ndarray) -> dict:
    rep = check_solvable(X, Y)
    W = alpha(X, Y)
    err = np.abs(maxmin(X, W) - Y)
    return {
        'solvable': bool(rep.solvable),
        'columns_solvable': [bool(v) for v in rep.columns_solvable],
        'equations': int(Y.size),
        'equations_met': int(np.sum(err < 1e-12)),
        'rows_failing_2_7': len(rep.rows_failing_2_7),
        'columns_failing_6_1': len(rep.columns_failing_6_1),
        'columns_failing_6_3': {k: len(v) for k, v in rep.columns_failing_6_3.items()},
        'band': [round(float(v), 4) for v in rep.band],
        'greatest_solution_rmse': round(float(np.sqrt(np.mean(err ** 2))), 5),
    }


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run experiment 2 and write its figure into ``out``.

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
    Eqs. 2.7, 2.8 (solvability), 6.1 and 6.3 (necessary condition, COAT band).  An
    equation is "met" when the greatest solution ``X^T alpha Y`` reproduces it exactly.
    """
    t0 = time.monotonic()
    res = Result(NAME, '2. COAT: solvability of the MAX-MIN system (sec. 6.3.1)')
    data = collect_2d(cfg)
    X, Y = data.X[data.train], data.Y[data.train]
    before = _status(X, Y)
    Yc, tr = coat(Y, X, margin=0.05)
    after = _status(X, Yc)
    Yc0, _ = coat(Y, X, margin=0.0)
    after0 = _status(X, Yc0)
    fig = res.figures
    fig['raw'] = before
    fig['compressed_margin_0.05'] = after
    fig['compressed_margin_0'] = after0
    fig['band'] = [round(tr.band_low, 4), round(tr.band_high, 4)]
    fig['target_band'] = [round(tr.lo, 4), round(tr.hi, 4)]
    fig['eye_levels'] = {'min_pixel_max_over_examples': round(float(X.min(axis=1).max()), 4),
                         'max_pixel_min_over_examples': round(float(X.max(axis=1).min()), 4),
                         'median_of_darkest_pixel': round(float(np.median(X.max(axis=1))), 4)}
    # does the place of the targets inside the band matter?  Narrower bands near the noise
    # level (fraction f of the band, 5 % margins), MAX-MIN alpha
    sweep: dict[str, dict] = {}
    double = collect_2d(cfg, n_poses=2 * cfg.n_poses_2d, n_test=2 * cfg.n_test_2d)
    for key, ds in ((f'{int(data.train.sum())} pairs', data),
                    (f'{int(double.train.sum())} pairs', double)):
        Xd = ds.X[ds.train]
        lo_b, hi_b = float(Xd.min(axis=1).max()), float(Xd.max(axis=1).min())
        sweep[key] = {}
        for frac in (1.0, 0.5, 0.2):
            width = (hi_b - lo_b) * frac
            band = (lo_b + 0.05 * width, lo_b + 0.95 * width)
            sweep[key][f'{frac:g}'] = fit_and_score('maxmin_alpha', ds, cfg, band=band)[1]
    fig['band_fraction_sweep'] = sweep
    f, ax = plt.subplots(figsize=(6, 3.2))
    ax.plot(np.sort(X.max(axis=1)), 'k-', label='MAX_i X(k,i) (information), sorted')
    ax.plot(np.sort(X.min(axis=1)), 'b-', label='MIN_i X(k,i) (noise), sorted')
    ax.axhspan(tr.lo, tr.hi, color='tab:orange', alpha=0.3, label='compressed outputs')
    ax.set_xlabel('example (sorted)')
    ax.set_ylabel('level')
    ax.set_title('Fig. 6.10: the output band that allows solvability', fontsize=9)
    ax.legend(fontsize=7)
    save(f, out / 'fig6_10_coat_band.png')
    res.images = ['fig6_10_coat_band.png']
    res.claim('With the raw targets the MAX-MIN system "does not have solutions" (eqs. 2.7, '
              '2.8, 6.1).',
              f'raw targets: solvable {before["solvable"]}, {before["equations_met"]} of '
              f'{before["equations"]} equations met by the greatest solution, '
              f'{before["rows_failing_2_7"]} rows fail eq. 2.7, '
              f'{before["columns_failing_6_1"]} columns fail eq. 6.1.',
              'yes' if not before['solvable'] else 'no')
    res.claim('COAT (outputs compressed into the band of eq. 6.3) is necessary for '
              'solvability but "does not guarantee that the system of equations has a '
              'solution". Agreeing when the compressed targets meet eq. 6.3 in every column '
              'and the greatest solution meets more equations than with the raw targets.',
              f'band [{fig["band"][0]:.3f}, {fig["band"][1]:.3f}], targets mapped to '
              f'[{tr.lo:.3f}, {tr.hi:.3f}]: eq. 6.3 failures '
              f'{after["columns_failing_6_3"]}, solvable {after["solvable"]}, '
              f'{after["equations_met"]} of {after["equations"]} equations met (without '
              f'margin: {after0["equations_met"]}); greatest-solution RMSE '
              f'{before["greatest_solution_rmse"]:.4f} raw, '
              f'{after["greatest_solution_rmse"]:.4f} compressed (compressed scale).',
              'yes' if (after['equations_met'] > before['equations_met']
                        and sum(after['columns_failing_6_3'].values()) == 0) else 'no',
              ('Compression meets every per-equation condition but not the system: many '
               'examples share their dark pixels with examples of lower targets, so the '
               'minimum over examples in the alpha solution caps their outputs, as the '
               'thesis says ("approximate solution", Fig. 6.11).'
               if not after['solvable'] else '')
              if sum(after['columns_failing_6_3'].values()) == 0 else
              'Some compressed targets still violate eq. 6.3 (columns_failing_6_3): the '
              'band between the noise and the information level is empty or crossed.')
    bests = {k: min(v, key=lambda f: sum(v[f]['test'])) for k, v in sweep.items()}
    fig['band_fraction_best'] = bests
    res.claim('(Design check, no thesis claim.) Where inside the band of eq. 6.3 the targets '
              'go: the whole band (as implemented) or a narrower band near the noise level.',
              'MAX-MIN alpha test RMSE with the targets over a fraction of the band: '
              + ' | '.join(f'{key}: ' + '; '.join(f'{f}: {fmt(v["test"])}'
                                                  for f, v in sw.items())
                           for key, sw in sweep.items()) + '.',
              NO_FIGURE,
              'The whole band is best on both data sets (band_fraction_best).'
              if all(b == '1' for b in bests.values()) else
              'The whole band is not best on both data sets (band_fraction_best); it stays '
              'the default: a narrower band lets partly covered blocks pass the high '
              'thresholds but packs the targets closer together.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
