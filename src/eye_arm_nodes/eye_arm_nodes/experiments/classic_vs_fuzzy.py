"""Experiment 1: classic against fuzzy neurons on the 2D human (thesis secs. 6.2-6.3).

97 pairs (88 train, 9 test), then double the examples (194: 176 + 18); beyond the thesis,
the RBF network also with four and eight times the examples (352 and 704 training pairs),
a learning curve.
Models: the classic sum-product-logsig neuron (batch GD, Fig. 6.5-6.9), MAX-MIN with alpha,
alpha_m and alpha_0 compositions (Figs. 6.11-6.15), alpha filtered by MBMS (Figs. 6.21-6.24),
raw MBMS (Fig. 6.20) and MAX-T Frank (sec. 6.3.7).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path
import time

import matplotlib.pyplot as plt
import numpy as np

from eye_arm_nodes.experiments.data import DataSet, ExperimentConfig, collect_2d
from eye_arm_nodes.experiments.report import Result
from eye_arm_nodes.experiments.scoring import (
    cross_validate,
    errors_si,
    fit_and_score,
    fmt,
    learning_curve,
)
from eye_arm_nodes.report.plots import plot_learning_curve, plot_maps, plot_outputs, save
from rtx_sim import commands

NAME = 'classic_vs_fuzzy'
KINDS = ('classic', 'maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0', 'maxmin_mbms', 'mbms',
         'maxt_frank')
FUZZY = tuple(k for k in KINDS if k != 'classic')
#: Options of the classic neuron tried by cross-validation (``classic_cv``): weight decay
#: (not in the thesis) and the compressed targets of footnote 4 of sec. 6.2.
CLASSIC_GRID = tuple({'weight_decay': wd, 'compressed_output': co}
                     for wd in (0.0, 0.001, 0.003) for co in (False, True))
#: Footnote 4 of sec. 6.2: accuracy gain of the compressed targets after 8000 steps.
THESIS_GAIN = {'train': 6.0, 'test': 3.5}
#: Relative tolerance on the thesis' "about 6 times" and "about 3.5 times".
GAIN_TOLERANCE = 0.25
#: "Satisfactory" (no thesis figure): test RMSE at most this fraction of the RMSE of the
#: constant model that predicts the training mean, on every joint (R^2 >= 0.75).
SATISFACTORY_FRACTION = 0.5
#: Widths of the RBF network (beyond the thesis, ``rbf_cv``) tried by cross-validation.
RBF_WIDTHS = (0.5, 1.0, 2.0)


def gain_verdict(gains: dict[str, float], thesis: dict[str, float] = THESIS_GAIN,
                 tolerance: float = GAIN_TOLERANCE) -> tuple[str, list[str]]:
    """Judge accuracy gains against the thesis' figures (footnote 4 of sec. 6.2).

    Parameters
    ----------
    gains : dict
        Measured ``{'train': g, 'test': g}`` (mean RMSE plain / compressed).
    thesis : dict
        The thesis' figures, same keys.
    tolerance : float
        Relative tolerance: a gain agrees when within ``thesis * (1 -+ tolerance)``.

    Returns
    -------
    verdict : str
        ``'yes'`` when every gain agrees, ``'partly'`` when some do, else ``'no'``.
    within : list of str
        The keys that agree.

    Examples
    --------
    >>> gain_verdict({'train': 5.2, 'test': 3.9})
    ('yes', ['train', 'test'])
    >>> gain_verdict({'train': 3.0, 'test': 2.0})
    ('no', [])
    """
    if set(gains) != set(thesis):
        raise ValueError(f'gains must have the keys {sorted(thesis)}, got {sorted(gains)}')
    within = [k for k in thesis
              if thesis[k] * (1.0 - tolerance) <= gains[k] <= thesis[k] * (1.0 + tolerance)]
    verdict = 'yes' if len(within) == len(thesis) else ('partly' if within else 'no')
    return verdict, within


def fraction_of_constant(test: list[float], constant: list[float]) -> list[float]:
    """Test RMSE per joint as a fraction of the constant model's (for "satisfactory").

    Parameters
    ----------
    test : list of float
        A model's test RMSE per joint.
    constant : list of float
        Test RMSE per joint of the constant model that predicts the training mean.

    Returns
    -------
    list of float
        ``test / constant`` per joint, rounded to 3 decimals (``inf`` where the constant
        model is exact); satisfactory when every entry is at most
        :data:`SATISFACTORY_FRACTION`.

    Examples
    --------
    >>> fraction_of_constant([5.0, 30.0], [20.0, 40.0])
    [0.25, 0.75]
    """
    if len(test) != len(constant):
        raise ValueError(f'test and constant must have the same length, got {len(test)} and '
                         f'{len(constant)}')
    return [round(a / b, 3) if b > 0 else float('inf')
            for a, b in zip(test, constant, strict=True)]


def _runs(data: DataSet, cfg: ExperimentConfig) -> tuple[dict, dict, dict]:
    models, scores, hist = {}, {}, {}
    for kind in KINDS:
        models[kind], scores[kind], hist[kind] = fit_and_score(kind, data, cfg)
    return models, scores, hist


def _select(data: DataSet, cfg: ExperimentConfig, scores: dict) -> dict:
    """Choose the best model by 5-fold cross-validation on the training poses only.

    Every kind of :data:`KINDS` with its defaults, ``classic_cv``: the classic neuron
    with the :data:`CLASSIC_GRID` options of lowest CV error, and ``rbf_cv`` (beyond the
    thesis): the RBF network with the :data:`RBF_WIDTHS` width of lowest CV error.  Adds the
    ``classic_cv`` and ``rbf_cv`` scores to ``scores`` and returns the CV table, the grids
    and the choice; the held-out poses are not looked at.
    """
    cv = {kind: cross_validate(kind, data, cfg) for kind in KINDS if kind != 'classic'}
    grid = []
    for opts in CLASSIC_GRID:
        grid.append({**opts, 'cv': cross_validate('classic', data, cfg, **opts)})
    cv['classic'] = next(g['cv'] for g in grid
                         if g['weight_decay'] == 0.0 and not g['compressed_output'])
    chosen = min(grid, key=lambda g: sum(g['cv']))
    opts = {k: chosen[k] for k in ('weight_decay', 'compressed_output')}
    scores['classic_cv'] = fit_and_score('classic', data, cfg, **opts)[1]
    scores['classic_cv']['options'] = opts
    cv['classic_cv'] = chosen['cv']
    rbf_grid = [{'width': w, 'cv': cross_validate('rbf', data, cfg, width=w)}
                for w in RBF_WIDTHS]
    rbf = min(rbf_grid, key=lambda g: sum(g['cv']))
    scores['rbf_cv'] = fit_and_score('rbf', data, cfg, width=rbf['width'])[1]
    scores['rbf_cv']['options'] = {'width': rbf['width']}
    cv['rbf_cv'] = rbf['cv']
    best = min(cv, key=lambda k: sum(cv[k]))
    return {'cv5_train_poses': cv, 'classic_grid': grid, 'rbf_grid': rbf_grid,
            'best_by_cv': best}


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run experiment 1 and write its figures into ``out``.

    Parameters
    ----------
    cfg : ExperimentConfig
        Sizes and seeds.
    out : pathlib.Path
        Output folder (PNG files).

    Returns
    -------
    Result
        Claims, verdicts and every number.

    Notes
    -----
    Thesis secs. 6.2 (classic, Figs. 6.5-6.9), 6.3.1-6.3.4 (MAX-MIN alpha, alpha_m (eq. 6.4),
    alpha_0, MBMS, Figs. 6.11-6.24) and 6.3.7 (MAX-T).  The goal of the issue: best 2D model
    RMSE <= 3 deg (shoulder) and <= 4 deg (elbow) on held-out poses.
    """
    t0 = time.monotonic()
    res = Result(NAME, '1. Classic against fuzzy neurons (2D human, secs. 6.2-6.3)')
    base = collect_2d(cfg)
    double = collect_2d(cfg, n_poses=2 * cfg.n_poses_2d, n_test=2 * cfg.n_test_2d)
    m1, s1, h1 = _runs(base, cfg)
    m2, s2, h2 = _runs(double, cfg)
    n_tr, n_te = int(base.train.sum()), int((~base.train).sum())
    n_tr2, n_te2 = int(double.train.sum()), int((~double.train).sum())
    fig = res.figures
    fig['pairs'] = {'base': [n_tr, n_te], 'double': [n_tr2, n_te2]}
    fig['imitation_error_std_deg'] = cfg.error_std_deg
    fig['base'] = s1
    fig['double'] = s2
    tr, te = base.train, ~base.train
    # equality of alpha / alpha_m / alpha_0 / alpha*MBMS outputs (secs. 6.3.2, 6.3.3)
    ref = m1['maxmin_alpha'].predict(base.X)
    same = {}
    for kind in ('maxmin_alpha_m', 'maxmin_alpha_0', 'maxmin_mbms'):
        diff = np.abs(m1[kind].predict(base.X) - ref) * commands.ANGLE_SPAN_DEG
        same[kind] = {'max_abs_diff_deg': round(float(diff.max()), 4),
                      'fraction_identical': round(float(np.mean(diff < 1e-9)), 4)}
    fig['same_output_as_alpha'] = same
    filt = m1['maxmin_mbms'].mbms_filter
    fig['mbms_filter_fraction_kept'] = round(float(filt.mean()), 4)
    band = m1['maxmin_alpha'].band
    fig['coat_band'] = [round(band[0], 4), round(band[1], 4)]
    hist = h1['classic']
    fig['classic_history_rmse'] = {'epochs': len(hist), 'first': round(hist[0], 5),
                                   'last': round(hist[-1], 5)}
    # the best model, chosen by cross-validation on the training poses (not the test set)
    fig['selection'] = {'base': _select(base, cfg, s1), 'double': _select(double, cfg, s2)}
    best1 = fig['selection']['base']['best_by_cv']
    best2 = fig['selection']['double']['best_by_cv']
    fig['best'] = {'base': best1, 'double': best2}
    goal = {'shoulder_max_deg': 3.0, 'elbow_max_deg': 4.0}
    fig['goal'] = goal

    # figures -----------------------------------------------------------------------
    figs = []
    f, ax = plt.subplots(figsize=(5, 3.2))
    ax.semilogy(np.arange(1, len(hist) + 1), hist, label=f'{n_tr} pairs')
    hist2 = h2['classic']
    ax.semilogy(np.arange(1, len(hist2) + 1), hist2, label=f'{n_tr2} pairs')
    ax.set_xlabel('epoch')
    ax.set_ylabel('training RMSE (normalised)')
    ax.set_title('Fig. 6.5: convergence of batch GD (classic)', fontsize=9)
    ax.legend(fontsize=8)
    save(f, out / 'fig6_5_classic_convergence.png')
    figs.append('fig6_5_classic_convergence.png')
    c = m1['classic']
    plot_outputs([('Fig. 6.6 classic, train', base.Y[tr], c.predict(base.X[tr])),
                  ('Fig. 6.7 classic, test', base.Y[te], c.predict(base.X[te])),
                  ('Fig. 6.8 classic x2 examples, test', double.Y[~double.train],
                   m2['classic'].predict(double.X[~double.train]))],
                 base.joints, str(out / 'fig6_6-8_classic_outputs.png'))
    figs.append('fig6_6-8_classic_outputs.png')
    a = m1['maxmin_alpha']
    plot_outputs([('Fig. 6.12 MAX-MIN alpha, train', base.Y[tr], a.predict(base.X[tr])),
                  ('Fig. 6.13 MAX-MIN alpha, test', base.Y[te], a.predict(base.X[te])),
                  ('Fig. 6.20 MBMS weights, test', base.Y[te],
                   m1['mbms'].predict(base.X[te])),
                  ('MAX-T Frank, test', base.Y[te], m1['maxt_frank'].predict(base.X[te]))],
                 base.joints, str(out / 'fig6_12-13_fuzzy_outputs.png'))
    figs.append('fig6_12-13_fuzzy_outputs.png')
    sh = base.shape
    arm = base.X[tr][len(base.X[tr]) // 2]
    # the 1's ("don't care") shown at the top compressed target, as Fig. 6.14 does
    w_mb = np.minimum(m1['maxmin_mbms'].weights, band[1])
    plot_maps([('Fig. 6.9 classic elbow', c.weights[:, 1]),
               ('Fig. 6.11 alpha shoulder', a.weights[:, 0]),
               ('Fig. 6.14 alpha_m shoulder', m1['maxmin_alpha_m'].weights[:, 0]),
               ('Fig. 6.15 alpha_0 shoulder', m1['maxmin_alpha_0'].weights[:, 0]),
               ('Fig. 6.20 MBMS shoulder', m1['mbms'].weights[:, 0]),
               ('Fig. 6.21 MBMS filter', filt),
               ('Fig. 6.22 alpha*filter shoulder', w_mb[:, 0]),
               ('Fig. 6.23 alpha*filter elbow', w_mb[:, 1]),
               ('Fig. 6.24 arm (black) on shoulder weights',
                np.where(arm > 0.3, band[1] * 1.2, w_mb[:, 0])),
               ('MAX-T Frank shoulder', m1['maxt_frank'].weights[:, 0]),
               ('MAX-T Frank elbow', m1['maxt_frank'].weights[:, 1]),
               ('an eye image (train)', arm)], sh, str(out / 'fig6_9-24_weights.png'))
    figs.append('fig6_9-24_weights.png')
    res.images = figs

    # claims ------------------------------------------------------------------------
    cb, cd = s1['classic']['test'], s2['classic']['test']
    res.claim('Classic model: "performance considered good" on train (Fig. 6.6) and test '
              '(Fig. 6.7); doubling the examples increases the accuracy (Fig. 6.8). The '
              'thesis gives no figure for "good"; judged here by the doubling: agreeing when '
              'the doubled set lowers the summed test RMSE.',
              f'classic train {fmt(s1["classic"]["train"])}; test {fmt(cb)} with {n_tr} '
              f'pairs, test {fmt(cd)} with {n_tr2}.',
              'yes' if sum(cd) < sum(cb) else 'no',
              '' if sum(cd) < sum(cb) else 'doubling did not lower the test error here.')
    mm = s1['maxmin_alpha']
    # "satisfactory" has no thesis figure: judged here against the constant model that
    # predicts the training mean, whose RMSE is the spread of the test targets about it
    mean_rmse = errors_si(np.tile(base.Y[tr].mean(axis=0), (int(te.sum()), 1)), base.Y[te],
                          base.joints)
    fig['mean_predictor_test'] = mean_rmse
    fig['satisfactory_max_fraction_of_mean_predictor'] = SATISFACTORY_FRACTION
    fraction = fraction_of_constant(mm['test'], mean_rmse)
    fig['maxmin_alpha_test_over_mean_predictor'] = fraction
    satisfactory = all(f <= SATISFACTORY_FRACTION for f in fraction)
    classic_better = sum(cb) < sum(mm['test'])
    res.claim('MAX-MIN by alpha-composition: one pass gives a "satisfactory" result '
              '(Figs. 6.12, 6.13), classic more accurate in general (sec. 6.6). The thesis '
              'gives no figure for "satisfactory"; counted as satisfactory here when the '
              f'test RMSE of each joint is at most {SATISFACTORY_FRACTION:g} of that of a '
              'constant model predicting the training mean (R^2 >= '
              f'{1 - SATISFACTORY_FRACTION ** 2:g}).',
              f'alpha train {fmt(mm["train"])}, test {fmt(mm["test"])} (1 pass, '
              f'{mm["fit_seconds"]:.3f} s), which is '
              + ', '.join(f'{f:.2f}' for f in fraction)
              + f' of the constant model\'s {fmt(mean_rmse)}; classic test {fmt(cb)} '
              f'({s1["classic"]["epochs"]} epochs, {s1["classic"]["fit_seconds"]:.1f} s). '
              f'Satisfactory: {"yes" if satisfactory else "no"}; classic more accurate: '
              f'{"yes" if classic_better else "no"}.',
              'yes' if satisfactory and classic_better else
              ('partly' if satisfactory or classic_better else 'no'),
              'The MAX-MIN output cannot interpolate: it takes only the compressed target '
              'values moulded in the weights, and the greatest solution under-estimates '
              'every training output it cannot reproduce; both limits are stated in '
              'sec. 6.3.6.')
    alike = [k for k, v in same.items() if v['max_abs_diff_deg'] < 1e-6]
    res.claim('alpha, alpha_m, alpha_0 and alpha filtered by MBMS "lead to the same output" '
              '(secs. 6.3.2, 6.3.3); counted as the same output when no output differs from '
              'alpha\'s on any of the training and test images.',
              '; '.join(f'{k}: max |difference| {v["max_abs_diff_deg"]:.4f} deg, identical '
                        f'on {100 * v["fraction_identical"]:.1f} % of outputs'
                        for k, v in same.items())
              + '; the same output: ' + (', '.join(alike) if alike else 'none') + '.',
              'yes' if len(alike) == len(same) else ('partly' if alike else 'no'),
              '' if len(alike) == len(same) else
              'alpha_m reproduces alpha exactly (a law: it changes only "don\'t care" '
              'weights). alpha_0 is not a general solver (sec. 6.3.2): a 1 of '
              'alpha sits where every training image was at most as dark as its target, and '
              'such a pixel can be the winner min(x, 1) = x of its image; set to 0 it drops '
              'out and the output falls. The MBMS filter zeroes pixels that changed fewer than '
              'twice or in every example (Fig. 6.18), a few of which carried a winner.')
    # the imitation error alone: a perfect reader of the person's posture, judged against
    # the robot's commands
    te2 = ~double.train
    fig['imitation_floor_test'] = {
        'base': errors_si(base.H[te], base.Y[te], base.joints),
        'double': errors_si(double.H[te2], double.Y[te2], double.joints)}
    # diagnostic: the same protocol with a person who copies exactly (error 0)
    exact_cfg = replace(cfg, error_std_deg=0.0)
    exact = collect_2d(exact_cfg, n_poses=2 * cfg.n_poses_2d, n_test=2 * cfg.n_test_2d)
    s0 = {kind: fit_and_score(kind, exact, exact_cfg)[1] for kind in ('classic',
                                                                      'maxmin_alpha')}
    fig['exact_imitation_double'] = s0
    lim = (goal['shoulder_max_deg'], goal['elbow_max_deg'])

    def meets(v: list[float]) -> bool:
        return v[0] <= lim[0] and v[1] <= lim[1]

    ok = {k: meets(s[best]['test']) for k, s, best in (('base', s1, best1),
                                                       ('double', s2, best2))}
    ok_h = {k: meets(s[best]['test_vs_master']) for k, s, best in (('base', s1, best1),
                                                                   ('double', s2, best2))}
    fig['goal_met'] = ok
    fig['goal_met_vs_person_posture'] = ok_h
    floor = fig['imitation_floor_test']
    # a joint whose floor exceeds its goal cannot meet it against the labels (in expectation:
    # the model sees the person's posture, the label error is independent of the image)
    fig['goal_below_floor'] = {k: [j for j, f, g in zip(base.joints, floor[k], lim, strict=True)
                                   if f > g] for k in floor}
    sel1, sel2 = fig['selection']['base'], fig['selection']['double']
    res.claim('Goal of the issue: best 2D model RMSE <= 3 deg (shoulder), <= 4 deg (elbow) on '
              'held-out poses.',
              f'best by 5-fold CV on the training poses, with {n_tr} pairs: {best1} (CV '
              f'{fmt(sel1["cv5_train_poses"][best1])}), test {fmt(s1[best1]["test"])} against '
              f'the commands, {fmt(s1[best1]["test_vs_master"])} against the person\'s actual '
              f'posture; with {n_tr2} pairs: {best2} (CV {fmt(sel2["cv5_train_poses"][best2])}'
              f'), test {fmt(s2[best2]["test"])} against the commands, '
              f'{fmt(s2[best2]["test_vs_master"])} against the posture. Floor (the person\'s '
              f'posture itself scored against the commands): {fmt(floor["base"])} on the {n_te} '
              f'test poses, {fmt(floor["double"])} on the {n_te2}; its expectation is the '
              f'imitation error, {cfg.error_std_deg:g} deg per joint. Diagnostic with an exact '
              f'imitator and {n_tr2} pairs: classic test {fmt(s0["classic"]["test"])}, MAX-MIN '
              f'alpha {fmt(s0["maxmin_alpha"]["test"])}.',
              'yes' if ok['double'] and ok['base'] else ('partly' if any(ok.values())
                                                          or any(ok_h.values()) else 'no'),
              '' if ok['double'] and ok['base'] else
              'Two causes, separated by the numbers above. (1) The floor: the targets are the '
              'robot\'s commands, which the simulated person copies with a '
              f'{cfg.error_std_deg:g} deg error per joint (the graph\'s default, not tuned '
              'here). The image shows the person\'s posture, and the error is independent '
              'of it, so even a perfect reader of the posture scores the floor against the '
              'commands: in expectation about the imitation error, '
              f'{cfg.error_std_deg:g} deg, against the goals of {lim[0]:g} deg (shoulder) and '
              f'{lim[1]:g} deg (elbow). A goal below that cannot be met against the labels in '
              'expectation, and one near it leaves the model little of its own error (errors '
              'add in squares). On these test poses the floor is above the goal for: '
              + '; '.join(f'{k} {", ".join(v) or "no joint"}'
                          for k, v in fig['goal_below_floor'].items())
              + f'. (2) The model\'s own error: with {n_tr} pairs for {base.X.shape[1]} '
              'inputs the classic neuron is under-determined (train and test errors in the '
              'first row); doubling the pairs takes its elbow test error from '
              f'{cb[1]:.2f} to {cd[1]:.2f} deg; weight decay and the compressed targets of '
              'footnote 4 are options cross-validation chooses among (classic_grid). With an '
              'exact imitator the remaining error is the model\'s own, '
              'largest at the elbow, whose angle is not a monotone function of a weighted sum '
              'of pixels. MAX-MIN cannot interpolate between the target values moulded in '
              'its weights (sec. 6.3.6); MAX-T Frank interpolates but its one-pass solution '
              'is far from the least-squares one.')
    # beyond the thesis: the RBF network with more examples of the same protocol
    more = [collect_2d(cfg, n_poses=f * cfg.n_poses_2d, n_test=f * cfg.n_test_2d)
            for f in (4, 8)]
    curve = learning_curve([base, double, *more], cfg, RBF_WIDTHS)
    fig['learning_curve_rbf'] = curve
    plot_learning_curve(curve, {'shoulder': lim[0], 'elbow': lim[1]},
                        str(out / 'learning_curve_2d.png'),
                        'RBF network (width by CV), 2D human, held-out poses')
    res.images.append('learning_curve_2d.png')
    curve_ok = {r['train_pairs']: meets(r['test_vs_master']) for r in curve}
    fig['learning_curve_goal_met_vs_person_posture'] = curve_ok
    enough = [n for n, met in curve_ok.items() if met]
    res.claim('(Beyond the thesis, which taught 88 and 176 pairs.) The goal of the issue '
              'with more examples of the same protocol: the RBF network, each joint\'s width '
              'chosen by 5-fold CV on the training poses.',
              '; '.join(f'{r["train_pairs"]} pairs: test {fmt(r["test"])} against the '
                        f'commands, {fmt(r["test_vs_master"])} against the posture, CV '
                        f'{fmt(r["cv5"])} (floor {fmt(r["floor"])}, {r["test_pairs"]} test '
                        f'poses)' for r in curve)
              + '. Goal met against the person\'s posture with: '
              + (', '.join(f'{n} pairs' for n in enough) if enough else 'none of them') + '.',
              'yes' if enough else 'no',
              'Against the posture, which the image shows, the error falls with the number '
              'of examples: with the thesis\' numbers of pairs the network interpolates '
              'between taught postures too far apart. Against the commands the floor (the '
              'imitation error, '
              f'{cfg.error_std_deg:g} deg per joint in expectation) stays, whatever the '
              'number of examples.')
    # footnote 4 of sec. 6.2: compressed output [0.25, 0.75] for the classic neuron
    _, sc, _ = fit_and_score('classic', base, cfg, compressed_output=True)
    fig['classic_compressed_output'] = sc
    r_tr = float(np.mean(s1['classic']['train'])) / float(np.mean(sc['train']))
    r_te = float(np.mean(s1['classic']['test'])) / float(np.mean(sc['test']))
    gains = {'train': round(r_tr, 3), 'test': round(r_te, 3)}
    fig['compressed_output_accuracy_gain'] = gains
    bounds = {k: [round(v * (1.0 - GAIN_TOLERANCE), 3), round(v * (1.0 + GAIN_TOLERANCE), 3)]
              for k, v in THESIS_GAIN.items()}
    fig['compressed_output_thesis_gain'] = {'thesis': THESIS_GAIN, 'tolerance': GAIN_TOLERANCE,
                                            'accepted': bounds}
    verdict, within = gain_verdict(gains)
    res.claim('Footnote 4 (sec. 6.2): with the classic targets compressed to [0.25, 0.75] the '
              'error falls faster; after 8000 steps the accuracy is "about 6 times" higher on '
              'the training set and "about 3.5 times" on the test set. Counted as agreeing '
              f'when each gain is within {100 * GAIN_TOLERANCE:g} % of the thesis\' figure '
              f'(train {bounds["train"][0]:g} to {bounds["train"][1]:g}, test '
              f'{bounds["test"][0]:g} to {bounds["test"][1]:g}).',
              f'compressed: train {fmt(sc["train"])}, test {fmt(sc["test"])}; accuracy '
              f'gain (mean RMSE plain / compressed) train {r_tr:.2f}, test {r_te:.2f} after '
              f'{sc["epochs"]} epochs; within the tolerance: '
              + (', '.join(within) if within else 'neither') + '.',
              verdict,
              '' if verdict == 'yes' else
              'Our batch GD adapts its learning rate and uses momentum (like trainbpx), so '
              'the plain model also reaches a low training error in the same epochs; the gain '
              'of keeping away from the flat ends of logsig is then small, and the test error '
              'is dominated by over-fitting, which compression does not cure.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
