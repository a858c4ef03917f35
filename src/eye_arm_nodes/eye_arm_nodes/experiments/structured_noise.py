"""Experiment 5: structured noise - objects outside and inside the envelope, lighting.

Thesis secs. 6.3.3-6.3.4 and 6.6: the alpha solution filtered by the MBMS filter "makes the
system insensitive to modifications of the image outside the arm's envelope"; "fuzzy
neural models have shown increased robustness to structured noise".  The models learn on
the clean scene; the same postures are then seen with objects in the image corners
(outside), objects under the arm (inside), and dim or bright lighting.
"""
from __future__ import annotations

from pathlib import Path
import time

import numpy as np

from eye_arm_nodes.experiments.data import ExperimentConfig, collect_2d
from eye_arm_nodes.experiments.report import NO_FIGURE, Result
from eye_arm_nodes.experiments.scoring import errors_si, fit_and_score, fmt
from eye_arm_nodes.report.plots import plot_bars, plot_maps
from fuzzy_core.eye_arm import make_model
from rtx_sim import Eye, SceneOptions

NAME = 'structured_noise'
KINDS = ('classic', 'maxmin_alpha', 'maxmin_mbms', 'maxt_frank')
#: "Independent of lighting" (no thesis figure): lowest weight correlation accepted.
INDEPENDENT_CORRELATION = 0.8
CONDITIONS = {
    'outside': SceneOptions(distractors='outside'),
    'inside': SceneOptions(distractors='inside'),
    'dim': SceneOptions(lighting='dim'),
    'bright': SceneOptions(lighting='bright'),
}


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run experiment 5 and write its figures into ``out``.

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
    The shift of a model's output is the RMSE (deg) between its outputs on the clean and
    on the perturbed image of the same posture, over all 97 postures (train and test).
    Goal of the issue: objects outside the envelope move the MBMS-filtered output by at
    most 0.5 deg.
    """
    t0 = time.monotonic()
    res = Result(NAME, '5. Structured noise: objects and lighting (secs. 6.3.4, 6.6)')
    clean = collect_2d(cfg)
    perturbed = {c: collect_2d(cfg, options=o) for c, o in CONDITIONS.items()}
    models = {k: fit_and_score(k, clean, cfg)[0] for k in KINDS}
    shift: dict[str, dict[str, list[float]]] = {}
    test_rmse: dict[str, dict[str, list[float]]] = {}
    te = ~clean.train
    for kind, model in models.items():
        ref = model.predict(clean.X)
        shift[kind] = {}
        test_rmse[kind] = {'clean': errors_si(ref[te], clean.Y[te], clean.joints)}
        for cond, data in perturbed.items():
            out_c = model.predict(data.X)
            shift[kind][cond] = errors_si(out_c, ref, clean.joints)
            test_rmse[kind][cond] = errors_si(out_c[te], clean.Y[te], clean.joints)
    fig = res.figures
    fig['output_shift_rmse_deg'] = shift
    fig['test_rmse'] = test_rmse
    filt = models['maxmin_mbms'].mbms_filter
    changed = {}
    for cond, data in perturbed.items():
        delta = np.abs(data.X - clean.X).max(axis=0)
        moved = delta > 0.02
        changed[cond] = {'pixels_changed': int(moved.sum()),
                         'changed_inside_filter': int((moved & (filt > 0)).sum())}
    fig['pixels_changed'] = changed
    fig['goal_outside_max_deg'] = 0.5
    # weight organisation under each lighting (sec. 6.6): learn under it, compare the maps
    organisation: dict[str, dict] = {}
    for cond in ('dim', 'bright'):
        organisation[cond] = {}
        for kind in ('classic', 'maxmin_mbms'):
            model, scores, _ = fit_and_score(kind, perturbed[cond], cfg)
            w0, w1 = models[kind].weights, model.weights
            organisation[cond][kind] = {
                'test_rmse_learned_under_it': scores['test'],
                'weight_correlation_with_normal': [
                    round(float(np.corrcoef(w0[:, j], w1[:, j])[0, 1]), 3) for j in range(2)]}
    fig['learned_under_lighting'] = organisation
    # an eye with automatic gain (rtx_sim.Eye background_level): the median grey of every
    # image is scaled to the clean scene's median floor level, measured on the clean images
    level = round(float(np.median(clean.X)), 4)
    agc = Eye(rows=clean.shape[0], cols=clean.shape[1], background_level=level)
    X_agc = {c: np.stack([agc(img).ravel() for img in d.images])
             for c, d in {'clean': clean, **perturbed}.items()}
    gain: dict[str, dict] = {'background_level': level}
    for kind in KINDS:
        opts = {'epochs': cfg.classic_epochs, 'seed': cfg.seed} if kind == 'classic' else {}
        model = make_model(kind, **opts)
        model.fit(X_agc['clean'][clean.train], clean.Y[clean.train])
        ref = model.predict(X_agc['clean'])
        gain[kind] = {'test': errors_si(ref[te], clean.Y[te], clean.joints)}
        for cond in ('dim', 'bright'):
            gain[kind][cond] = errors_si(model.predict(X_agc[cond]), ref, clean.joints)
    fig['auto_gain_eye'] = gain
    # objects inside the envelope with an arm darker than them (black sleeve)
    black = collect_2d(cfg, options=SceneOptions(appearance='black'))
    black_in = collect_2d(cfg, options=SceneOptions(appearance='black', distractors='inside'))
    fig['inside_black_arm_shift_deg'] = {}
    for kind in KINDS:
        model = fit_and_score(kind, black, cfg)[0]
        fig['inside_black_arm_shift_deg'][kind] = errors_si(
            model.predict(black_in.X), model.predict(black.X), clean.joints)
    plot_bars({c: {k: float(np.mean(shift[k][c])) for k in KINDS} for c in CONDITIONS},
              'output shift, mean of joints (deg)', str(out / 'structured_noise_shift.png'),
              'Output shift caused by objects and lighting')
    k = len(clean.X) // 2
    plot_maps([('clean eye', clean.X[k])]
              + [(f'{c} eye', perturbed[c].X[k]) for c in CONDITIONS]
              + [('MBMS filter (envelope)', filt)], clean.shape,
              str(out / 'structured_noise_eyes.png'), cols=3)
    res.images = ['structured_noise_shift.png', 'structured_noise_eyes.png']

    out_mb = max(shift['maxmin_mbms']['outside'])
    out_cl = max(shift['classic']['outside'])
    res.claim('The alpha solution filtered by MBMS is "insensitive to modifications of the '
              'image outside the arm\'s envelope" (sec. 6.3.3); goal: output moved by '
              '<= 0.5 deg.',
              f'objects outside: MAX-MIN+MBMS moved by {out_mb:.3f} deg (worst joint), '
              f'MAX-MIN alpha by {max(shift["maxmin_alpha"]["outside"]):.3f} deg, classic by '
              f'{out_cl:.3f} deg; {changed["outside"]["pixels_changed"]} eye pixels changed, '
              f'{changed["outside"]["changed_inside_filter"]} of them inside the filter.',
              'yes' if out_mb <= 0.5 else 'no',
              '' if out_mb <= 0.5 else 'Some changed pixels fall inside the MBMS envelope '
              '(see pixels_changed): the corner objects are outside the arm\'s reach but not '
              'outside every block the arm ever darkened.')
    ins = {kd: max(shift[kd]['inside']) for kd in KINDS}
    # grey levels behind the condition "the arm is darker than the object"
    moved_in = np.abs(perturbed['inside'].X - clean.X) > 0.02
    levels = {'arm_darkest_pixel_median': round(float(np.median(clean.X.max(axis=1))), 3),
              'object_pixels_max': round(float(perturbed['inside'].X[moved_in].max()), 3)
              if moved_in.any() else 0.0}
    fig['inside_levels'] = levels
    arm_lighter = levels['object_pixels_max'] > levels['arm_darkest_pixel_median']
    res.claim('"An object in the image has no influence on the output if the arm is darker '
              'than it" (sec. 6.3.4); fuzzy models more robust to structured noise than '
              'classic ones (sec. 6.6).',
              'objects inside the envelope, output shift (worst joint): '
              + ', '.join(f'{kd} {v:.2f} deg' for kd, v in ins.items()) + '.',
              'yes' if ins['maxmin_mbms'] < ins['classic'] else 'no',
              'Eye pixels changed by the objects reach '
              f'{levels["object_pixels_max"]:.3f}, the darkest pixel of the bare skin arm '
              f'{levels["arm_darkest_pixel_median"]:.3f} (median over the images), so the '
              'condition "arm darker than the object" '
              + ('fails in part; where an object is darker than the weights\' thresholds it '
                 'can win the MAX.' if arm_lighter else
                 'holds; the shifts come from objects in blocks the arm does not cover in '
                 'that posture.'))
    ib = {kd: max(v) for kd, v in fig['inside_black_arm_shift_deg'].items()}
    res.claim('The same, with an arm darker than the objects (black sleeve).',
              'objects inside, black arm, output shift (worst joint): '
              + ', '.join(f'{kd} {v:.2f} deg' for kd, v in ib.items()) + '.',
              'yes' if ib['maxmin_mbms'] < ib['classic'] else 'no',
              '' if ib['maxmin_mbms'] < ib['classic'] else 'Where an object lies in a block '
              'the arm does not cover in that posture, "the arm is darker" does not apply: '
              'the object\'s block can exceed a low-target threshold and win the MAX.')
    org = fig['learned_under_lighting']
    c_mm = min(min(org[c]['maxmin_mbms']['weight_correlation_with_normal']) for c in org)
    c_cl = min(min(org[c]['classic']['weight_correlation_with_normal']) for c in org)
    fig['independent_min_correlation'] = INDEPENDENT_CORRELATION
    res.claim('The weight organisation of MAX-MIN neurons is "independent of ... lighting" '
              '(sec. 6.6). The thesis gives no figure; counted as independent when the '
              'MAX-MIN weights learned under dim and under bright light correlate with the '
              f'normal-light ones above {INDEPENDENT_CORRELATION:g} and better than the '
              'classic weights do (partly: only better than classic).',
              'learned under dim / bright light, weight correlation with the normal-light '
              'weights (shoulder, elbow): '
              + '; '.join(f'{c}: MAX-MIN+MBMS '
                          + ', '.join(f'{v:.2f}' for v in
                                      org[c]['maxmin_mbms']['weight_correlation_with_normal'])
                          + ', classic '
                          + ', '.join(f'{v:.2f}' for v in
                                      org[c]['classic']['weight_correlation_with_normal'])
                          for c in org) + '.',
              'yes' if c_mm > INDEPENDENT_CORRELATION and c_mm > c_cl else
              ('partly' if c_mm > c_cl else 'no'),
              '' if c_mm > INDEPENDENT_CORRELATION and c_mm > c_cl else
              'See learned_under_lighting in the JSON.')
    light = {kd: max(max(shift[kd]['dim']), max(shift[kd]['bright'])) for kd in KINDS}
    res.claim('(Not a thesis claim.) A model learned under normal light, used under dim or '
              'bright light.',
              'output shift (worst joint and condition): '
              + ', '.join(f'{kd} {v:.2f} deg' for kd, v in light.items()) + '; MAX-MIN+MBMS '
              + ('moves less' if light['maxmin_mbms'] < light['classic'] else 'does not move '
                 'less') + ' than classic.',
              NO_FIGURE,
              'The outputs follow the grey levels: dim light darkens the floor above the '
              'lower end of the COAT band (pixels_changed: every pixel moves), so background '
              'pixels exceed the low thresholds and win the MAX; bright light lowers the arm '
              'below the high thresholds. The eye has no normalisation of the illumination '
              '(the thesis does not say how its camera handled it), and MBMS cannot filter '
              'pixels inside the envelope.'
              if light['maxmin_mbms'] >= light['classic'] else '')
    g = fig['auto_gain_eye']
    g_light = {kd: max(max(g[kd]['dim']), max(g[kd]['bright'])) for kd in KINDS}
    res.claim('(Not a thesis claim; a remedy.) The same with an eye that has an automatic '
              'gain (each image scaled so that its median grey reads the clean floor level).',
              f'gain to level {g["background_level"]:.4f}; output shift (worst joint) under '
              'dim light: ' + ', '.join(f'{kd} {max(g[kd]["dim"]):.2f} deg' for kd in KINDS)
              + '; under bright light: '
              + ', '.join(f'{kd} {max(g[kd]["bright"]):.2f} deg' for kd in KINDS)
              + f'; clean test MAX-MIN+MBMS {fmt(g["maxmin_mbms"]["test"])}, classic '
              f'{fmt(g["classic"]["test"])}; the gain '
              + ('lowers' if g_light['maxmin_mbms'] < light['maxmin_mbms'] else 'does not lower')
              + ' the worst MAX-MIN+MBMS shift.',
              NO_FIGURE,
              'A uniform change of illumination scales every grey level by about one '
              'factor; the gain undoes it except where bright light saturates the floor to '
              'white (nothing to scale back) and where the dim scene\'s tone curve is not '
              'linear.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
