"""Experiment 4: arms of a different appearance (thesis sec. 6.5, Figs. 6.29-6.33).

(a) learn on bare skin, test on skin, grey, black and the second arm (Fig. 6.30);
(b) learn on grey, black and arm2, test on those and on the unseen skin arm (Fig. 6.31);
(c) learn on the robot's own arm, track the person (Figs. 6.32, 6.33);
(d) the thesis' "adjustment by scaling by a constant" for an arm of another length
(sec. 6.5.3): each session's images are scaled about the shoulder by the ratio of the arm's
reach to the training arm's, measured on its images alone.
The same imitated postures are rendered for every appearance, so the comparison is paired.
"""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
import time
from typing import Any

import numpy as np

from eye_arm_nodes.experiments.data import DataSet, ExperimentConfig, collect_2d, length_normalised
from eye_arm_nodes.experiments.geometry import arm_reach, shoulder_pixel_2d
from eye_arm_nodes.experiments.report import Result
from eye_arm_nodes.experiments.scoring import errors_si, fit_and_score, fmt
from eye_arm_nodes.report.plots import plot_bars, plot_maps
from fuzzy_core.eye_arm import make_model
from rtx_sim import SceneOptions, commands
from rtx_sim import world as rtx_world

NAME = 'appearance'
ARMS = ('skin', 'grey', 'black', 'arm2')
KINDS = ('classic', 'maxmin_alpha', 'maxmin_mbms', 'maxt_frank')
#: Models of the arm2 decomposition (the thesis' two kinds).
DECOMPOSITION_KINDS = ('maxmin_alpha', 'classic')
#: Goal of the issue: RMSE on an unseen appearance at most this times that on the arm learned.
GOAL_RATIO = 1.25
#: "Didn't affect the fuzzy" (Fig. 6.31, no thesis figure): change of the MAX-MIN mean test
#: RMSE on skin, learned on the variety instead of skin, below this (deg).
UNAFFECTED_DEG = 2.0
#: "Can track a different arm" (sec. 6.5.3, no thesis figure): worst joint RMSE on the person
#: at most this times the worst on the robot's own arm.
TRACK_RATIO = 1.5
#: "Show the same representation" (Figs. 6.32, 6.33, no thesis figure): weight correlation of
#: the robot's and the person's models above this on every joint.
SAME_MAP_CORRELATION = 0.5


def arm2_factors() -> dict[str, Any]:
    """How rtx_sim's second arm differs from the bare skin arm, factor by factor.

    Returns
    -------
    dict
        ``length`` and ``girth`` (factors on the skin arm's), ``skin`` and ``sleeve``
        (linear RGB, ``sleeve`` ``None`` for bare skin) of ``arm2``, and ``sleeve_geoms``.

    Notes
    -----
    Read from rtx_sim's appearance table (``rtx_sim.world``), the one the scene is built
    from, so the decomposition always follows the arm that is rendered.
    """
    look = rtx_world._APPEARANCE['arm2']
    return {'length': float(look['length']), 'girth': float(look['girth']),
            'skin': list(look['skin']), 'sleeve': None if look['sleeve'] is None
            else list(look['sleeve']), 'sleeve_geoms': list(look['sleeve_geoms'])}


def decomposition_looks() -> dict[str, dict[str, Any]]:
    """Arms that differ from bare skin in one of arm2's factors at a time.

    Returns
    -------
    dict
        ``{name: look}`` in the format of rtx_sim's appearance table: ``length`` (arm2's
        length, the skin arm's girth and colours), ``girth``, ``length_girth`` (arm2's shape
        in skin colours) and ``colour`` (arm2's skin tint and sleeve on the skin arm's
        shape); ``all`` has every factor of arm2 and renders as arm2 (a check).
    """
    skin = dict(rtx_world._APPEARANCE['skin'])
    arm2 = dict(rtx_world._APPEARANCE['arm2'])
    return {
        'length': {**skin, 'length': arm2['length']},
        'girth': {**skin, 'girth': arm2['girth']},
        'length_girth': {**skin, 'length': arm2['length'], 'girth': arm2['girth']},
        'colour': {**arm2, 'length': skin['length'], 'girth': skin['girth']},
        'all': arm2,
    }


@contextmanager
def extra_appearances(looks: dict[str, dict[str, Any]]) -> Iterator[tuple[str, ...]]:
    """Make rtx_sim render more arm appearances for the duration of a ``with`` block.

    Parameters
    ----------
    looks : dict
        ``{name: look}`` entries in the format of rtx_sim's appearance table; each name
        becomes ``'decomp_' + name``, usable as ``SceneOptions(appearance=...)``.

    Yields
    ------
    tuple of str
        The appearance names, in the order of ``looks``.

    Notes
    -----
    rtx_sim offers the four appearances of thesis Fig. 6.29; the decomposition needs arms
    between skin and arm2.  They are added to its table in this process only and removed
    on leaving the block (also on error), so nothing else sees them.

    Examples
    --------
    >>> with extra_appearances({'tint': decomposition_looks()['colour']}) as names:
    ...     SceneOptions(appearance=names[0]).appearance
    'decomp_tint'
    >>> 'decomp_tint' in rtx_world.APPEARANCES
    False
    """
    names = tuple(f'decomp_{n}' for n in looks)
    clash = [n for n in names if n in rtx_world._APPEARANCE]
    if clash:
        raise ValueError(f'appearances {clash} already exist')
    for key in ('skin', 'sleeve', 'sleeve_geoms', 'length', 'girth'):
        missing = [n for n, look in looks.items() if key not in look]
        if missing:
            raise ValueError(f'looks {missing} lack {key!r}')
    saved = rtx_world.APPEARANCES
    try:
        for name, look in zip(names, looks.values(), strict=True):
            rtx_world._APPEARANCE[name] = dict(look)
        rtx_world.APPEARANCES = (*saved, *names)
        yield names
    finally:
        rtx_world.APPEARANCES = saved
        for name in names:
            rtx_world._APPEARANCE.pop(name, None)


def _score(model, data: DataSet) -> list[float]:
    te = ~data.train
    return errors_si(model.predict(data.X[te]), data.Y[te], data.joints)


def _rms(values: list[float]) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def _winners_dont_care(model, data: DataSet) -> dict:
    """On held-out images: how often the MAX-MIN winner is a "don't care" weight (= 1).

    Such a pixel was never darker than its target in training (outside the training arm's
    reach for that output); when a new arm darkens it, ``min(x, 1) = x`` wins and the
    output follows the pixel's grey level instead of the weights.
    """
    te = ~data.train
    X, W = data.X[te], model.weights
    mins = np.minimum(X[:, :, None], W[None, :, :])
    win = mins.argmax(axis=1)                                   # (p, n)
    ones = np.take_along_axis(W, win, axis=0) >= 1.0 - 1e-12
    signed = (model.predict(X) - data.Y[te]) * commands.ANGLE_SPAN_DEG
    return {'fraction': [round(float(v), 3) for v in ones.mean(axis=0)],
            'mean_signed_error_deg': [round(float(v), 3) for v in signed.mean(axis=0)]}


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run experiment 4 and write its figures into ``out``.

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
    Thesis sec. 6.5: the MAX-MIN model "is insensitive to the color of the arm", the
    classic one "greatly affected"; training on a variety helps the classic model and does
    not affect the fuzzy one; a model learned on the robot's own arm tracks the person.
    Goal of the issue: MAX-MIN RMSE on unseen appearances <= 1.25 x its RMSE on the arm it
    learned from.
    """
    t0 = time.monotonic()
    res = Result(NAME, '4. Arms of a different appearance (sec. 6.5)')
    data = {a: collect_2d(cfg, options=SceneOptions(appearance=a)) for a in ARMS}
    fig = res.figures
    # (a) learn on skin -------------------------------------------------------------
    a_tab: dict[str, dict[str, list[float]]] = {}
    ratio: dict[str, dict[str, float]] = {}
    models_skin = {}
    for kind in KINDS:
        model, scores, _ = fit_and_score(kind, data['skin'], cfg)
        models_skin[kind] = model
        a_tab[kind] = {a: _score(model, data[a]) for a in ARMS}
        base = float(np.sqrt(np.mean(np.square(a_tab[kind]['skin']))))
        ratio[kind] = {a: round(float(np.sqrt(np.mean(np.square(a_tab[kind][a])))) / base, 3)
                       for a in ARMS if a != 'skin'}
    fig['learn_skin_test_rmse'] = a_tab
    fig['learn_skin_ratio_to_skin'] = ratio
    # arm2, one factor at a time: the same postures on arms between skin and arm2
    looks = decomposition_looks()
    with extra_appearances(looks) as names:
        parts = {part: collect_2d(cfg, options=SceneOptions(appearance=name))
                 for part, name in zip(looks, names, strict=True)}
    base_rmse = {k: _rms(a_tab[k]['skin']) for k in DECOMPOSITION_KINDS}
    decomposition = {'factors': arm2_factors(), 'renders_as_arm2': bool(
        np.array_equal(parts['all'].images, data['arm2'].images))}
    for kind in DECOMPOSITION_KINDS:
        decomposition[kind] = {part: round(_rms(_score(models_skin[kind], d)) / base_rmse[kind],
                                           3) for part, d in parts.items()}
    fig['arm2_decomposition'] = decomposition
    plot_bars({a: {k: float(np.mean(a_tab[k][a])) for k in KINDS} for a in ARMS},
              'test RMSE, mean of joints (deg)', str(out / 'fig6_30_learn_skin.png'),
              'Fig. 6.30: learned on skin, tested on every arm')
    # (d) length normalisation (sec. 6.5.3), fixed before any test arm is seen -------
    origin = shoulder_pixel_2d()
    tr_skin = data['skin'].train
    reference = arm_reach(data['skin'].images[tr_skin], origin)
    scaled, k_arm = {}, {}
    for a in ARMS:
        scaled[a], k_arm[a] = length_normalised(data[a], reference, origin)
    d_tab = {kind: {a: _score(models_skin[kind], scaled[a]) for a in ARMS} for kind in KINDS}
    d_ratio = {kind: {a: round(_rms(d_tab[kind][a]) / _rms(a_tab[kind]['skin']), 3)
                      for a in ARMS if a != 'skin'} for kind in KINDS}
    fig['length_normalisation'] = {
        'reference_reach_px': round(reference, 3),
        'shoulder_px': [round(float(v), 3) for v in origin],
        'k_estimated': {a: round(v, 4) for a, v in k_arm.items()},
        # rtx_sim's appearance table (arm2_factors), not measured here
        'arm2_true_length_factor': decomposition['factors']['length'],
        'learn_skin_test_rmse': d_tab,
        'ratio_to_skin': d_ratio,
        'maxmin_alpha_dont_care_winners_arm2': {
            'raw': _winners_dont_care(models_skin['maxmin_alpha'], data['arm2']),
            'normalised': _winners_dont_care(models_skin['maxmin_alpha'], scaled['arm2']),
            'skin': _winners_dont_care(models_skin['maxmin_alpha'], data['skin'])}}
    # (b) learn on a variety --------------------------------------------------------
    variety = ('grey', 'black', 'arm2')
    tr = data['skin'].train
    Xv = np.vstack([data[a].X[tr] for a in variety])
    Yv = np.vstack([data[a].Y[tr] for a in variety])
    b_tab: dict[str, dict[str, list[float]]] = {}
    for kind in KINDS:
        opts = {'epochs': cfg.classic_epochs, 'seed': cfg.seed} if kind == 'classic' else {}
        model = make_model(kind, **opts)
        model.fit(Xv, Yv)
        b_tab[kind] = {a: _score(model, data[a]) for a in ARMS}
    fig['learn_variety_test_rmse'] = b_tab
    plot_bars({a: {k: float(np.mean(b_tab[k][a])) for k in KINDS} for a in ARMS},
              'test RMSE, mean of joints (deg)', str(out / 'fig6_31_learn_variety.png'),
              'Fig. 6.31: learned on grey, black, arm2; skin unseen')
    # (c) learn on its own arm ------------------------------------------------------
    own = collect_2d(cfg, own_arm=True)
    c_tab: dict[str, dict[str, list[float]]] = {}
    own_models = {}
    for kind in KINDS:
        model, scores, _ = fit_and_score(kind, own, cfg)
        own_models[kind] = model
        c_tab[kind] = {'own_arm': scores['test']}
        c_tab[kind].update({f'human_{a}': _score(model, data[a]) for a in ARMS})
    fig['learn_own_arm_test_rmse'] = c_tab
    w_robot = own_models['maxmin_mbms'].weights
    w_human = models_skin['maxmin_mbms'].weights
    corr = [round(float(np.corrcoef(w_robot[:, j], w_human[:, j])[0, 1]), 3) for j in range(2)]
    fig['robot_human_weight_correlation'] = {'shoulder': corr[0], 'elbow': corr[1]}
    fig['eye_max_level'] = {a: round(float(np.median(data[a].X.max(axis=1))), 3)
                            for a in ARMS}
    fig['eye_max_level']['robot'] = round(float(np.median(own.X.max(axis=1))), 3)
    sh = own.shape
    plot_maps([('Fig. 6.32 robot: shoulder', w_robot[:, 0]),
               ('Fig. 6.32 robot: elbow', w_robot[:, 1]),
               ('Fig. 6.33 human: shoulder', w_human[:, 0]),
               ('Fig. 6.33 human: elbow', w_human[:, 1])]
              + [(f'Fig. 6.29 {a}', data[a].X[len(data[a].X) // 2]) for a in ARMS]
              + [('robot arm', own.X[len(own.X) // 2])], sh,
              str(out / 'fig6_29_32_33_appearance.png'))
    res.images = ['fig6_30_learn_skin.png', 'fig6_31_learn_variety.png',
                  'fig6_29_32_33_appearance.png']

    # claims ------------------------------------------------------------------------
    f2 = decomposition['factors']
    shape = f'arm2 has {f2["length"]:g} times the length and {f2["girth"]:g} times the girth'
    worst_mm = max(ratio['maxmin_alpha'].values())
    worst_cl = max(ratio['classic'].values())
    res.claim('Learned on skin: the classic model "is greatly affected by the color of the '
              'arm", the MAX-MIN neurons "are insensitive" (Fig. 6.30). The thesis gives no '
              'figure; counted as agreeing when the worst MAX-MIN alpha ratio (RMSE on an '
              f'arm / RMSE on skin) is at most {GOAL_RATIO:g} (the goal of the issue) and '
              'below the classic one; partly when it is only below the classic one.',
              'RMSE on each arm / RMSE on skin: MAX-MIN alpha '
              + ', '.join(f'{a} {v:.2f}' for a, v in ratio['maxmin_alpha'].items())
              + '; MAX-MIN+MBMS '
              + ', '.join(f'{a} {v:.2f}' for a, v in ratio['maxmin_mbms'].items())
              + '; classic ' + ', '.join(f'{a} {v:.2f}' for a, v in ratio['classic'].items())
              + '.',
              'yes' if worst_mm < worst_cl and worst_mm <= GOAL_RATIO else
              ('partly' if worst_mm < worst_cl else 'no'),
              'Colour: a MAX-MIN output is max_i min(x_i, w_i); a darker sleeve only raises '
              'pixels already above the weights\' thresholds, so the winning pixel and the '
              'output hardly move, whereas the classic neuron sums every grey level times a '
              f'signed weight. Shape: {shape} of the skin arm; the MAX-MIN model works on the '
              'contour and the tip (sec. 6.3.6), so a longer arm reads as another posture - '
              'the thesis limits the transfer to arms of similar length (sec. 6.5.3).')
    fig['goal_ratio_max'] = GOAL_RATIO
    fig['goal_met'] = bool(worst_mm <= GOAL_RATIO)
    ln = fig['length_normalisation']
    worst_mm_n = max(d_ratio['maxmin_alpha'].values())
    worst_mb_n = max(d_ratio['maxmin_mbms'].values())
    worst_cl_n = max(d_ratio['classic'].values())
    fig['goal_met_length_normalised'] = bool(worst_mm_n <= GOAL_RATIO)
    dc = ln['maxmin_alpha_dont_care_winners_arm2']
    met = [a for a, v in ratio['maxmin_alpha'].items() if v <= GOAL_RATIO]
    missed = [a for a in ratio['maxmin_alpha'] if a not in met]
    dec_a, dec_c = decomposition['maxmin_alpha'], decomposition['classic']
    parts = ('length', 'girth', 'length_girth', 'colour')
    largest = max(('length', 'girth', 'colour'), key=lambda p: dec_a[p])
    res.claim(f'Goal of the issue: MAX-MIN RMSE on unseen appearances <= {GOAL_RATIO:g} x its '
              'RMSE on the arm it learned from (classic beside it).',
              f'worst ratio MAX-MIN alpha {worst_mm:.2f}, classic {worst_cl:.2f}. With the '
              'length adjustment of sec. 6.5.3 (images scaled about the shoulder by the '
              'reach ratio k measured on each session\'s images, no labels: arm2 k '
              f'{ln["k_estimated"]["arm2"]:.3f}, its true factor '
              f'{ln["arm2_true_length_factor"]:g}): worst ratio MAX-MIN alpha '
              f'{worst_mm_n:.2f}, MAX-MIN+MBMS {worst_mb_n:.2f}, classic {worst_cl_n:.2f}; '
              'arm2 ' + ', '.join(f'{k} {v:.2f}' for k, v in
                                  ((k, d_ratio[k]['arm2']) for k in KINDS)) + '. '
              'arm2 decomposed (each of its factors alone on the skin arm, the same '
              'postures, learned on skin; ratio to skin, MAX-MIN alpha / classic): '
              + ', '.join(f'{p.replace("_", " and ")} {dec_a[p]:.2f} / {dec_c[p]:.2f}'
                          for p in parts)
              + f'; every factor together renders as arm2: '
              f'{"yes" if decomposition["renders_as_arm2"] else "no"}.',
              'yes' if worst_mm <= GOAL_RATIO else
              ('partly' if worst_mm_n <= GOAL_RATIO else 'no'),
              '' if worst_mm <= GOAL_RATIO else
              f'Met for {", ".join(met) if met else "no arm"}, not for {", ".join(missed)} as '
              f'rendered. {shape} of the skin arm; a longer hand reaches eye pixels that the '
              'skin arm darkened only in postures further out, or never (weights 1, "don\'t '
              'care"). On the arm2 test images the winning pixel of MAX-MIN alpha is such a '
              f'"don\'t care" weight for {100 * dc["raw"]["fraction"][0]:.0f} % of the shoulder '
              f'outputs (skin arm {100 * dc["skin"]["fraction"][0]:.0f} %); the mean signed '
              f'shoulder error is {dc["raw"]["mean_signed_error_deg"][0]:+.1f} deg, '
              f'{dc["normalised"]["mean_signed_error_deg"][0]:+.1f} after the adjustment. Of '
              f'arm2\'s factors alone, its {largest} moves the MAX-MIN error most (the '
              'decomposition above). The thesis restricts direct transfer to arms "of similar '
              'length" and adjusts the others "by scaling by a constant" (sec. 6.5.3), which '
              'this row does with a constant measured without labels.')
    skin_b = {k: b_tab[k]['skin'] for k in KINDS}
    skin_a = {k: a_tab[k]['skin'] for k in KINDS}
    cl_gain = float(np.mean(a_tab['classic']['skin'])) - float(np.mean(b_tab['classic']['skin']))
    mm_change = float(np.mean(b_tab['maxmin_alpha']['skin'])) - float(np.mean(
        a_tab['maxmin_alpha']['skin']))
    fig['variety_effect_deg'] = {'classic_unseen_skin_vs_own_skin_model': round(cl_gain, 3),
                                 'maxmin_alpha_change_on_skin': round(mm_change, 3)}
    fig['unaffected_max_change_deg'] = UNAFFECTED_DEG
    mean_unseen_cl_a = float(np.mean([np.mean(a_tab['classic'][a]) for a in variety]))
    mean_seen_cl_b = float(np.mean([np.mean(b_tab['classic'][a]) for a in variety]))
    fig['classic_mean_rmse_on_grey_black_arm2'] = {'learned_skin': round(mean_unseen_cl_a, 3),
                                                   'learned_variety': round(mean_seen_cl_b, 3)}
    improves = mean_seen_cl_b < mean_unseen_cl_a
    unaffected = abs(mm_change) < UNAFFECTED_DEG
    res.claim('Learning from a variety of arms "improves the performance of the classic '
              'model, while it didn\'t affect the fuzzy" one (Fig. 6.31). The thesis gives no '
              'figure; counted as "improves" when the classic mean RMSE on the variety\'s arms '
              'falls, and as "didn\'t affect" when the MAX-MIN alpha mean RMSE on skin changes '
              f'by less than {UNAFFECTED_DEG:g} deg; partly when one of the two holds.',
              f'classic mean RMSE on grey/black/arm2: {mean_unseen_cl_a:.2f} deg learned on '
              f'skin, {mean_seen_cl_b:.2f} deg learned on them; on the unseen skin arm: '
              f'classic {fmt(skin_b["classic"])}, MAX-MIN alpha {fmt(skin_b["maxmin_alpha"])} '
              f'(learned on skin itself: classic {fmt(skin_a["classic"])}, MAX-MIN '
              f'{fmt(skin_a["maxmin_alpha"])}); MAX-MIN alpha mean change on skin '
              f'{mm_change:+.2f} deg.',
              'yes' if improves and unaffected else ('partly' if improves or unaffected
                                                      else 'no'),
              '' if unaffected else
              'The variety changes the MAX-MIN model too: its weights are the minimum over '
              'three times more equations, and the COAT band is set by the lightest arm.')
    own_mm = c_tab['maxmin_mbms']
    h = own_mm['human_skin']
    dark = own_mm['human_black']
    tracks_skin = max(h) <= TRACK_RATIO * max(own_mm['own_arm'])
    tracks_dark = max(dark) <= TRACK_RATIO * max(own_mm['own_arm'])
    same_map = min(corr) > SAME_MAP_CORRELATION
    fig['track_max_ratio'] = TRACK_RATIO
    fig['same_map_min_correlation'] = SAME_MAP_CORRELATION
    lv = fig['eye_max_level']
    res.claim('A model learned on the robot\'s own arm can track a different arm; robot and '
              'human weight maps "show the same representation" (Figs. 6.32, 6.33). The '
              'thesis gives no figure; counted as tracking when the worst joint RMSE on the '
              f'person is at most {TRACK_RATIO:g} x that on its own arm, and as the same '
              f'representation when the weights correlate above {SAME_MAP_CORRELATION:g} on '
              'both joints; yes for the bare skin arm and both, partly when only the black '
              'sleeve is tracked.',
              f'learned on its own arm, MAX-MIN+MBMS test on own arm {fmt(own_mm["own_arm"])}; '
              f'on the person: skin {fmt(h)}, grey {fmt(own_mm["human_grey"])}, black '
              f'{fmt(dark)}, arm2 {fmt(own_mm["human_arm2"])}; classic on the skin arm '
              f'{fmt(c_tab["classic"]["human_skin"])}; correlation of robot and human (skin) '
              f'weights shoulder {corr[0]:.2f}, elbow {corr[1]:.2f}; median darkest eye '
              f'pixel: robot {lv["robot"]:.3f}, skin {lv["skin"]:.3f}, black {lv["black"]:.3f}.',
              'yes' if tracks_skin and same_map else ('partly' if tracks_dark else 'no'),
              '' if tracks_skin and same_map else
              'A MAX-MIN output can never exceed the darkest pixel of the image (a law, '
              'tested). The simulated RTX is '
              + ('darker' if lv['robot'] > lv['skin'] else 'not darker')
              + ' than the bare skin arm (median darkest eye pixel above), and its thresholds '
              'span the band up to its own grey level, so on a lighter arm the outputs are '
              'capped below the high commands; an arm at least as dark as the robot is not '
              'capped. The thesis needed "adjustment by scaling by a constant" for arms of '
              'other lengths; an arm of other darkness needs the same for its grey levels. '
              'The two arms also differ in shape (RTX links against a human arm and hand), '
              'which lowers the weight correlation.')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
