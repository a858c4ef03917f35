"""Experiment 6: 3D - the robot imitates a second, identical robot (thesis sec. 6.7).

175 training examples (190 poses, 15 held out) seen by one oblique camera at 12 x 16;
shoulder, elbow and z neurons (Fig. 6.36).  The thesis: "a similar level of performance as
for the 2D case", "better than most of the 2D evaluations"; its figure came from classic
neurons, "which at this low resolution performed better than the fuzzy models".

The master runs the apprentice's command list (the listing's ``behavior == 6`` "copy"
program), so the pairs carry no imitation error (``copy_error_std_deg = 0``).  Every choice
(model, eye, camera) is made by 5-fold cross-validation on the training poses; the held-out
poses only give the final figures.

Beyond the thesis (issue 7, goal z <= 10 mm): a second camera, ``master_side``, looks
horizontally at the master's column, and the neurons read both eye vectors
(:func:`~eye_arm_nodes.experiments.data.two_views`).  The report keeps the single-camera
figures beside the two-camera ones.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
import time

import numpy as np

from eye_arm_nodes.experiments.camera_search import (
    OBLIQUE_RULE,
    SIDE_RULE,
    Candidate,
    oblique_candidates,
    pick,
    search,
    side_candidates,
    swept_points,
)
from eye_arm_nodes.experiments.data import (
    DataSet,
    ExperimentConfig,
    collect_2d,
    collect_3d,
    render_3d,
    split_mask,
    two_views,
)
from eye_arm_nodes.experiments.geometry import EARLIER_MASTER_VIEW
from eye_arm_nodes.experiments.report import Result
from eye_arm_nodes.experiments.scoring import (
    cross_validate,
    errors_si,
    fit_and_score,
    fmt,
    learning_curve,
    report_scale,
)
from eye_arm_nodes.report.plots import plot_learning_curve, plot_maps, plot_outputs
from rtx_sim import Eye, World, commands

NAME = 'three_d'
KINDS = ('classic', 'maxmin_alpha', 'maxmin_mbms', 'maxt_frank')
JOINTS = ('shoulder', 'elbow', 'z')
GOAL_Z_MM = 10.0
#: The second camera (beyond the thesis), placed in ``scene_3d.xml``.
SIDE = 'master_side'
#: Weight decays of the classic neuron tried on the two views (chosen by CV like the rest).
WEIGHT_DECAYS = (0.001, 0.01)
#: Widths (multiples of the median image distance) of the RBF network (beyond the thesis: a
#: Gaussian unit per taught image, :class:`fuzzy_core.eye_arm.RBFModel`) tried by CV.
RBF_WIDTHS = (0.5, 1.0, 2.0)
#: Finite-difference steps of :func:`eye_sensitivity` in normalised commands:
#: 1 deg of shoulder, 1 deg of elbow, 10 mm of z.
SENSITIVITY_STEPS = (1.0 / commands.ANGLE_SPAN_DEG, 1.0 / commands.ANGLE_SPAN_DEG,
                     10.0 / commands.joint_span('z'))


def _camera(name: str = 'master_oblique') -> dict:
    """Placement of a camera as the scene file sets it."""
    with World('scene_3d') as world:
        cid = world.model.camera(name).id
        return {'pos_m': [round(float(v), 3) for v in world.data.cam_xpos[cid]],
                'fovy_deg': round(float(world.model.cam_fovy[cid]), 2)}


def _linear_train(X: np.ndarray, Y: np.ndarray, joints: tuple[str, ...]) -> list[float]:
    """Training RMSE of the least-squares affine map of the pixels (no test data)."""
    A = np.column_stack([X, np.ones(len(X))])
    W, *_ = np.linalg.lstsq(A, Y, rcond=None)
    return errors_si(np.clip(A @ W, 0.0, 1.0), Y, joints)


def eye_sensitivity(render: Callable[[np.ndarray], np.ndarray], H: np.ndarray,
                    steps: tuple[float, float, float] = SENSITIVITY_STEPS) -> dict:
    """How much the eye vector changes for a small step of each command.

    Parameters
    ----------
    render : callable
        Maps commands, shape (p, 3) in [0, 1], to eye vectors, shape (p, m).
    H : numpy.ndarray, shape (p, 3)
        Postures (shoulder, elbow, z) at which to differentiate.
    steps : tuple of float
        Step of each command (normalised); a posture whose command would leave [0, 1] is
        stepped the other way.

    Returns
    -------
    dict
        ``per_step``: median over the postures of the Euclidean norm of the eye change for
        each command's step (shoulder, elbow, z); ``z_unexplained``: median of the part of
        the z change that no combination of the shoulder and elbow changes reproduces (norm
        of its least-squares residual on them), as a fraction of the z change;
        ``z_over_shoulder``: the z entry of ``per_step`` over the shoulder one (how many
        shoulder steps change the eye as much as one z step).

    Notes
    -----
    A diagnostic of the view (not in the thesis): if z moved the arm along the camera's
    line of sight, or like a small turn of the shoulder or elbow does, the eye vector would
    hardly change with z, or ``z_unexplained`` would be near 0.

    Examples
    --------
    >>> A = np.array([[1.0, 0.0], [0.0, 1.0], [3.0, 4.0]])   # eye = commands @ A
    >>> out = eye_sensitivity(lambda h: h @ A, np.full((2, 3), 0.5), (0.1, 0.1, 0.1))
    >>> [round(v, 3) for v in out['per_step']], out['z_unexplained'], out['z_over_shoulder']
    ([0.1, 0.1, 0.5], 0.0, 5.0)
    """
    H = np.asarray(H, dtype=float)
    if H.ndim != 2 or H.shape[1] != 3 or len(H) < 1:
        raise ValueError(f'H must have shape (p, 3) with p >= 1, got {H.shape}')
    if len(steps) != 3 or not all(0.0 < float(v) < 0.5 for v in steps):
        raise ValueError(f'steps must be 3 numbers in (0, 0.5), got {steps}')
    base = np.asarray(render(H), dtype=float)
    deltas = []
    for j, step in enumerate(steps):
        moved = H.copy()
        sign = np.where(H[:, j] + step <= 1.0, 1.0, -1.0)
        moved[:, j] = H[:, j] + sign * step
        deltas.append((np.asarray(render(moved), dtype=float) - base) * sign[:, None])
    norms = [float(np.median(np.linalg.norm(d, axis=1))) for d in deltas]
    unexplained = []
    for s, e, z in zip(*deltas, strict=True):
        B = np.column_stack([s, e])
        coef, *_ = np.linalg.lstsq(B, z, rcond=None)
        nz = np.linalg.norm(z)
        unexplained.append(np.linalg.norm(z - B @ coef) / nz if nz > 0 else 0.0)
    return {'per_step': [round(v, 4) for v in norms],
            'z_unexplained': round(float(np.median(unexplained)), 3),
            'z_over_shoulder': round(norms[2] / norms[0], 2) if norms[0] > 0 else float('inf')}


def _finer(data: DataSet, shape: tuple[int, int] = (24, 32)) -> DataSet:
    """The same camera images reduced by a finer eye (no second rendering)."""
    eye = Eye(rows=shape[0], cols=shape[1])
    X = np.stack([eye(img).ravel() for img in data.images])
    return DataSet(X, data.Y, data.H, data.train, shape, data.images, data.joints)


def _variant(kind: str, data: DataSet, cfg: ExperimentConfig, beyond: bool,
             **options: float) -> tuple[dict, object]:
    """CV on the training poses, then fit on all of them and score (one candidate)."""
    model, scores, _ = fit_and_score(kind, data, cfg, **options)
    row = {'cv5': cross_validate(kind, data, cfg, **options), 'train': scores['train'],
           'test': scores['test'], 'beyond_thesis': beyond}
    return row, model


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run experiment 6 and write its figures into ``out``.

    Parameters
    ----------
    cfg : ExperimentConfig
        Sizes, seeds and the master's copy error.
    out : pathlib.Path
        Output folder.

    Returns
    -------
    Result
        Claims, verdicts and numbers.

    Notes
    -----
    Goal of the issue: z RMSE <= 10 mm on held-out poses.  Candidates: the kinds of
    :data:`KINDS` on ``master_oblique`` (the thesis' view), on ``master_side`` and on both
    views (:func:`~eye_arm_nodes.experiments.data.two_views`) at 12 x 16, the classic
    model at 24 x 32 on one and on both views, the classic model with the weight decays
    of :data:`WEIGHT_DECAYS` on both views, and (beyond the thesis) the RBF network with the
    widths of :data:`RBF_WIDTHS` on one and on both views.  The configuration that answers
    the goal is the one with the lowest 5-fold cross-validated z RMSE on the training poses,
    among the single-camera thesis models (thesis-faithful) and among all candidates (beyond
    the thesis); shoulder and elbow are chosen the same way, each by its own CV error.
    """
    t0 = time.monotonic()
    res = Result(NAME, '6. 3D: the robot imitates a second robot (sec. 6.7, Fig. 6.36)')
    data = collect_3d(cfg)
    side = collect_3d(cfg, camera=SIDE)
    both = two_views(data, side)
    fine = _finer(data)
    fine_both = two_views(fine, _finer(side))
    earlier = collect_3d(cfg, view=EARLIER_MASTER_VIEW)
    tr = data.train
    scores, models, cv = {}, {}, {}
    for kind in KINDS:
        models[kind], scores[kind], _ = fit_and_score(kind, data, cfg)
        cv[kind] = cross_validate(kind, data, cfg)
    fig = res.figures
    fig['pairs'] = [int(tr.sum()), int((~tr).sum())]
    fig['copy_error_std_deg'] = cfg.copy_error_std_deg
    fig['camera'] = _camera()
    fig['camera_side'] = _camera(SIDE)
    fig['eye'] = {'thesis': list(data.shape), 'fine': list(fine.shape)}
    fig['cv_folds'] = 5
    fig['scores'] = scores
    fig['cv5_train_poses'] = cv
    spread = data.X.std(axis=0)
    fig['pixels_varying'] = {'count': int(np.sum(spread > 0.02)), 'of': int(data.X.shape[1]),
                             'side': int(np.sum(side.X.std(axis=0) > 0.02))}
    fig['linear_least_squares_train'] = _linear_train(data.X[tr], data.Y[tr], JOINTS)
    fig['linear_least_squares_train_side'] = _linear_train(side.X[tr], side.Y[tr], JOINTS)
    fig['scores_24x32'] = {k: fit_and_score(k, fine, cfg)[1] for k in ('classic', 'maxmin_mbms')}
    fig['cv5_24x32'] = {'classic': cross_validate('classic', fine, cfg)}
    fig['earlier_camera'] = {
        'pos_m': list(EARLIER_MASTER_VIEW.pos), 'fovy_deg': EARLIER_MASTER_VIEW.fovy,
        'classic': fit_and_score('classic', earlier, cfg)[1],
        'classic_cv5': cross_validate('classic', earlier, cfg)}

    # every candidate, CV on the training poses and the held-out figure
    variants: dict[str, dict] = {}
    for kind in KINDS:
        variants[f'{kind} oblique 12x16'] = {
            'cv5': cv[kind], 'train': scores[kind]['train'], 'test': scores[kind]['test'],
            'beyond_thesis': False}
    variants['classic oblique 24x32'] = {
        'cv5': fig['cv5_24x32']['classic'], 'train': fig['scores_24x32']['classic']['train'],
        'test': fig['scores_24x32']['classic']['test'], 'beyond_thesis': False}
    fitted: dict[str, tuple[object, DataSet]] = {}
    jobs = [(f'{kind} {view} 12x16', kind, d, {}) for view, d in
            (('side', side), ('oblique+side', both)) for kind in KINDS]
    jobs += [(f'classic decay {wd:g} oblique+side 12x16', 'classic', both,
              {'weight_decay': wd}) for wd in WEIGHT_DECAYS]
    jobs.append(('classic oblique+side 24x32', 'classic', fine_both, {}))
    jobs += [(f'rbf width {w:g} {view} 12x16', 'rbf', d, {'width': w}) for view, d in
             (('oblique', data), ('oblique+side', both)) for w in RBF_WIDTHS]
    for key, kind, d, options in jobs:
        variants[key], model = _variant(kind, d, cfg, True, **options)
        fitted[key] = (model, d)
    fig['variants'] = variants
    fig['candidates'] = len(variants)

    # where the cameras go: the search re-run (CV on the training poses only)
    points = swept_points(data.H[tr])
    scene_o, scene_s = 'scene master_oblique', f'scene {SIDE}'
    rows_o = search(cfg, 'master_oblique',
                    [Candidate(scene_o, None), Candidate('earlier placement',
                                                         EARLIER_MASTER_VIEW),
                     *oblique_candidates(points)],
                    known={scene_o: cv['classic'],
                           'earlier placement': fig['earlier_camera']['classic_cv5']})
    rows_s = search(cfg, SIDE, [Candidate(scene_s, None), *side_candidates(points)],
                    known={scene_s: variants['classic oblique+side 12x16']['cv5']},
                    first_view=data)
    pick_o, pick_s = pick(rows_o, 'score'), pick(rows_s, 'cv_z_mm')
    fig['camera_search'] = {
        'master_oblique': {'rule': OBLIQUE_RULE, 'candidates': rows_o, 'pick': pick_o,
                           'scene_is_pick': pick_o == scene_o},
        SIDE: {'rule': SIDE_RULE, 'candidates': rows_s, 'pick': pick_s,
               'scene_is_pick': pick_s == scene_s, 'first_view': 'master_oblique (scene)'}}

    def best(joint: int, beyond: bool) -> str:
        pool = [k for k, v in variants.items() if beyond or not v['beyond_thesis']]
        return min(pool, key=lambda k: variants[k]['cv5'][joint])

    chosen = {'thesis_one_camera': {j: best(i, False) for i, j in enumerate(JOINTS)},
              'two_cameras': {j: best(i, True) for i, j in enumerate(JOINTS)}}
    for rule in chosen.values():
        rule['test'] = [variants[rule[j]]['test'][i] for i, j in enumerate(JOINTS)]
        rule['cv5'] = [variants[rule[j]]['cv5'][i] for i, j in enumerate(JOINTS)]
    fig['chosen_by_cv'] = chosen
    fig['best_by_cv_z'] = chosen['thesis_one_camera']['z']
    fig['goal_z_max_mm'] = GOAL_Z_MM

    # what limits z: the views' sensitivity, and more poses of the same protocol
    probe = data.H[tr][::3]                 # the master's postures, as the cameras see
    fig['sensitivity'] = {
        'steps_deg_deg_mm': [1, 1, 10],
        'postures': int(len(probe)),
        'oblique': eye_sensitivity(lambda h: render_3d(h)[1], probe),
        'side': eye_sensitivity(lambda h: render_3d(h, camera=SIDE)[1], probe)}
    n_more = 4 * cfg.n_poses_3d
    more_o = collect_3d(cfg, n_poses=n_more)
    more_b = two_views(more_o, collect_3d(cfg, camera=SIDE, n_poses=n_more))
    fig['more_poses'] = {'poses': n_more, 'train': int(more_o.train.sum()),
                         'classic_cv5_oblique+side': cross_validate('classic', more_b, cfg)}
    # beyond the thesis: the RBF network on both views with more examples (learning curve),
    # each larger set with proportionally more held-out poses
    n_two = 2 * cfg.n_poses_3d
    twice = two_views(collect_3d(cfg, n_poses=n_two), collect_3d(cfg, camera=SIDE, n_poses=n_two))
    curve_sets = [both, replace(twice, train=split_mask(n_two, 2 * cfg.n_test_3d)),
                  replace(more_b, train=split_mask(n_more, 4 * cfg.n_test_3d))]
    curve = learning_curve(curve_sets, cfg, RBF_WIDTHS)
    fig['learning_curve_rbf_oblique+side'] = curve
    plot_learning_curve(curve, {'z': GOAL_Z_MM}, str(out / 'learning_curve_3d.png'),
                        f'RBF network (width by CV), master_oblique + {SIDE}, held-out poses',
                        against_master=False)

    te = ~tr
    zkey = chosen['two_cameras']['z']
    panels = [(f'Fig. 6.36 {k}, test', data.Y[te], models[k].predict(data.X[te]))
              for k in ('classic', 'maxmin_mbms')]
    if zkey in fitted:
        zmodel, zdata = fitted[zkey]
        panels.append((f'two cameras, z model: {zkey.split(" oblique")[0]}, test', data.Y[te],
                       zmodel.predict(zdata.X[te])))
    plot_outputs(panels, JOINTS, str(out / 'fig6_36_3d_outputs.png'))
    plot_maps([(f'classic {j}', models['classic'].weights[:, i]) for i, j in enumerate(JOINTS)]
              + [(f'MAX-MIN+MBMS {j}', models['maxmin_mbms'].weights[:, i])
                 for i, j in enumerate(JOINTS)]
              + [('Fig. 6.35 an eye image', data.X[len(data.X) // 2]),
                 (f'{SIDE} eye image (beyond the thesis)', side.X[len(side.X) // 2])],
              data.shape, str(out / 'fig6_35_3d_weights.png'), cols=3)
    res.images = ['fig6_36_3d_outputs.png', 'fig6_35_3d_weights.png', 'learning_curve_3d.png']
    cl = scores['classic']['test']
    mm = scores['maxmin_mbms']['test']
    res.claim('3D with 175 examples at 12 x 16: classic neurons "performed better than the '
              'fuzzy models" (Fig. 6.36).',
              f'classic test {fmt(cl, JOINTS)}; MAX-MIN+MBMS test {fmt(mm, JOINTS)}; MAX-T '
              f'Frank test {fmt(scores["maxt_frank"]["test"], JOINTS)}; 5-fold CV on the '
              f'training poses: classic {fmt(cv["classic"], JOINTS)}, MAX-MIN+MBMS '
              f'{fmt(cv["maxmin_mbms"], JOINTS)}.',
              'yes' if sum(cl) < sum(mm) else 'no')
    one, two = chosen['thesis_one_camera'], chosen['two_cameras']
    z1, z2 = one['test'][2], two['test'][2]
    lin = fig['linear_least_squares_train']
    ec = fig['earlier_camera']
    meets = [name for name, z in (('one camera', z1), ('two cameras', z2)) if z <= GOAL_Z_MM]
    mp = fig['more_poses']
    res.claim('Goal of the issue: 3D z RMSE <= 10 mm on held-out poses.',
              f'thesis-faithful, one camera (master_oblique), chosen by the lowest CV z: '
              f'{one["z"]} (CV {one["cv5"][2]:.1f} mm), test z {z1:.1f} mm; beyond the '
              f'thesis, the master also seen by {SIDE}, chosen the same way among all '
              f'{len(variants)} candidates: {two["z"]} (CV {two["cv5"][2]:.1f} mm), test z '
              f'{z2:.1f} mm. Configuration that meets the goal: '
              f'{" and ".join(meets) if meets else "none"}. The master copies exactly (copy '
              f'error {cfg.copy_error_std_deg:g} deg). Earlier placement of master_oblique: '
              f'classic test {fmt(ec["classic"]["test"], JOINTS)}, CV '
              f'{fmt(ec["classic_cv5"], JOINTS)}.',
              'yes' if meets else 'no',
              '' if meets else
              'The labels are exact, so the error is the map\'s own, and the view is not all '
              'that limits it (next rows: the side camera sees z directly, and two views with '
              f'the best model by CV, {two["z"]}, lower the CV z only to '
              f'{two["cv5"][2]:.1f} mm). A one-layer neuron is a monotone function of a '
              'weighted sum of pixels, and the height of a thin arm is a position in the '
              'image, not an amount of darkness: the weighted sum also grows with how much of '
              'the arm is in view (foreshortening, the column hiding it). Even the best affine '
              'map of the 12 x 16 pixels of master_oblique, fitted by least squares to the '
              f'training poses themselves, leaves z {lin[2]:.1f} mm on those very poses '
              f'(shoulder {lin[0]:.1f}, elbow {lin[1]:.1f} deg; of {SIDE}: z '
              f'{fig["linear_least_squares_train_side"][2]:.1f} mm). More examples of the same '
              f'protocol help but not enough: with {mp["poses"]} poses ({mp["train"]} '
              'training) the CV z of the classic neuron on both views is '
              f'{mp["classic_cv5_oblique+side"][2]:.1f} mm (with '
              f'{fig["pairs"][0]}: {variants["classic oblique+side 12x16"]["cv5"][2]:.1f} '
              'mm). At 24 x 32 '
              'the classic neuron fits the training poses (one camera: z '
              f'{fig["scores_24x32"]["classic"]["train"][2]:.1f} mm) but does not '
              f'generalise (CV z {fig["cv5_24x32"]["classic"][2]:.1f} mm; two cameras '
              f'{variants["classic oblique+side 24x32"]["cv5"][2]:.1f} mm). The thesis '
              'gives no 3D number to compare with (Fig. 6.36 is a plot).')
    so, ss = fig['sensitivity']['oblique'], fig['sensitivity']['side']
    sv = {k: variants[f'classic {k} 12x16'] for k in ('oblique', 'side', 'oblique+side')}
    res.claim('Beyond the thesis (issue 7): a second camera that sees the master\'s column '
              'from the side, where z moves the arm up and down the image, lowers the z '
              'error.',
              f'eye change (norm, median over {fig["sensitivity"]["postures"]} training '
              f'postures) per 10 mm of z / per degree of shoulder / per degree of elbow: '
              f'master_oblique {so["per_step"][2]:.3f} / {so["per_step"][0]:.3f} / '
              f'{so["per_step"][1]:.3f}, {SIDE} {ss["per_step"][2]:.3f} / '
              f'{ss["per_step"][0]:.3f} / {ss["per_step"][1]:.3f}; part of the z change that '
              f'no shoulder or elbow change reproduces: {so["z_unexplained"]:.2f} and '
              f'{ss["z_unexplained"]:.2f}; so 10 mm of z changes the oblique eye as much as '
              f'{so["z_over_shoulder"]:.2f} deg of shoulder, which the same neuron reads only '
              f'to {sv["oblique"]["cv5"][0]:.1f} deg (CV). Classic neuron at 12 x 16, CV on '
              'the training '
              f'poses (test): master_oblique {fmt(sv["oblique"]["cv5"], JOINTS)} '
              f'({fmt(sv["oblique"]["test"], JOINTS)}); {SIDE} alone '
              f'{fmt(sv["side"]["cv5"], JOINTS)} ({fmt(sv["side"]["test"], JOINTS)}); both '
              f'views {fmt(sv["oblique+side"]["cv5"], JOINTS)} '
              f'({fmt(sv["oblique+side"]["test"], JOINTS)}). Chosen per joint by CV among all '
              f'candidates: shoulder {two["shoulder"]}, elbow {two["elbow"]}, z {two["z"]}; '
              f'test {fmt(two["test"], JOINTS)} (one camera: {fmt(one["test"], JOINTS)}).',
              'yes' if two['cv5'][2] < one['cv5'][2] else 'no',
              'The side view is more sensitive to z and most of its z change is its own, '
              'yet alone it reads z no better than the oblique view and the angles worse; '
              'together the views lower every CV error of the classic neuron, but its z '
              'stays far above the goal: a one-layer map (previous row); the RBF network '
              '(next row) comes closer.')
    rbf = {view: min((k for k in variants if k.startswith('rbf ') and f' {view} ' in k),
                     key=lambda k: variants[k]['cv5'][2]) for view in ('oblique', 'oblique+side')}
    fig['rbf_best_by_cv_z'] = rbf
    ro, rb = variants[rbf['oblique']], variants[rbf['oblique+side']]
    res.claim('Beyond the thesis: a network that is not one monotone neuron per joint, a '
              'Gaussian RBF network over the taught images (width chosen by CV), reads z '
              'better than the classic neuron.',
              f'CV on the training poses (test), one camera: {rbf["oblique"]} '
              f'{fmt(ro["cv5"], JOINTS)} ({fmt(ro["test"], JOINTS)}) against classic '
              f'{fmt(sv["oblique"]["cv5"], JOINTS)}; two cameras: {rbf["oblique+side"]} '
              f'{fmt(rb["cv5"], JOINTS)} ({fmt(rb["test"], JOINTS)}) against classic '
              f'{fmt(sv["oblique+side"]["cv5"], JOINTS)}.',
              'yes' if rb['cv5'][2] < sv['oblique+side']['cv5'][2] and
              ro['cv5'][2] < sv['oblique']['cv5'][2] else
              ('partly' if min(rb['cv5'][2], ro['cv5'][2]) < sv['oblique+side']['cv5'][2]
               else 'no'),
              'An RBF network interpolates between the taught postures by image similarity, '
              'so the place of the arm in the image can carry z; it needs neighbours: the '
              'learning curve below shows its error with more poses of the same protocol.')
    enough = [r['train_pairs'] for r in curve if r['test'][2] <= GOAL_Z_MM]
    per_joint = curve[0]['train_pairs'] ** (1.0 / 3.0)
    z_spacing = commands.joint_span('z') / per_joint
    fig['taught_postures_per_joint'] = {'per_joint': round(per_joint, 3),
                                        'z_spacing_mm': round(z_spacing, 3)}
    labels = ('The labels are exact (the master copies), so' if cfg.copy_error_std_deg == 0
              else f'Besides the master\'s {cfg.copy_error_std_deg:g} deg copy error,')
    fig['learning_curve_goal_z_met'] = {r['train_pairs']: r['test'][2] <= GOAL_Z_MM
                                        for r in curve}
    res.claim('(Beyond the thesis, which taught 175 examples.) The z goal with more examples '
              'of the same protocol: the RBF network on both views, each joint\'s width '
              'chosen by 5-fold CV on the training poses.',
              '; '.join(f'{r["train_pairs"]} pairs: test {fmt(r["test"], JOINTS)}, CV '
                        f'{fmt(r["cv5"], JOINTS)} ({r["test_pairs"]} test poses)'
                        for r in curve)
              + '. z goal met with: '
              + (', '.join(f'{n} pairs' for n in enough) if enough else 'none of them') + '.',
              'yes' if enough else 'no',
              f'{labels} what is left at {curve[0]["train_pairs"]} examples is the '
              'interpolation between taught postures: over three joints they are about '
              f'{per_joint:.1f} a joint, some '
              f'{z_spacing:.0f} mm of z apart. More examples of the same protocol '
              'close the gap.')
    # the thesis compares 3D with 2D: errors as a percentage of each joint's teaching range
    span3 = np.ptp(np.asarray(commands.COMMAND_RANGE_3D), axis=1) * report_scale(JOINTS)
    span2 = np.ptp(np.asarray(commands.COMMAND_RANGE_2D), axis=1) * commands.ANGLE_SPAN_DEG
    two_d = fit_and_score('classic', collect_2d(cfg), cfg)[1]
    pct3 = [round(100.0 * e / r, 2) for e, r in zip(cl, span3, strict=True)]
    pct2 = [round(100.0 * e / r, 2) for e, r in zip(two_d['test'], span2, strict=True)]
    fig['percent_of_range'] = {'3d_classic_test': pct3, '2d_classic_test': pct2,
                               '2d_pairs': [cfg.n_poses_2d - cfg.n_test_2d, cfg.n_test_2d],
                               'goal_z_percent': round(100.0 * GOAL_Z_MM / span3[2], 2)}
    worst2 = max(pct2)
    res.claim('The 3D tests "have shown a similar level of performance as for the 2D case", '
              'even "better than most of the 2D evaluations" (sec. 6.7).',
              'classic test errors as a percentage of each joint\'s teaching range: 3D '
              f'shoulder {pct3[0]:.1f} %, elbow {pct3[1]:.1f} %, z {pct3[2]:.1f} %; 2D '
              f'({cfg.n_poses_2d - cfg.n_test_2d} pairs, the same neuron) shoulder '
              f'{pct2[0]:.1f} %, elbow {pct2[1]:.1f} %. The 10 mm goal is '
              f'{fig["percent_of_range"]["goal_z_percent"]:.1f} % of the z range.',
              'yes' if max(pct3) <= worst2 else ('partly' if pct3[2] <= worst2 else 'no'),
              '' if max(pct3) <= worst2 else
              'z is read about as well as the 2D angles, the 3D angles much worse: in the '
              'overhead 2D view the arm fills the eye and an angle moves it across many '
              'pixels, while from the oblique person\'s-eye view the horizontal rotations '
              'of a thin arm are foreshortened and cross the column (see the goal row).')
    for camera, rows, chosen_name, scene_name, rule, own in (
            ('master_oblique', rows_o, pick_o, scene_o, OBLIQUE_RULE, fig['camera']),
            (SIDE, rows_s, pick_s, scene_s, SIDE_RULE, fig['camera_side'])):
        chosen_row, scene_row = rows[chosen_name], rows[scene_name]
        if scene_row['sees_apprentice']:
            raise RuntimeError(f'the scene\'s {camera} sees the apprentice')
        gap = {'score': round(scene_row['score'] - chosen_row['score'], 4),
               'cv_z_mm': round(scene_row['cv_z_mm'] - chosen_row['cv_z_mm'], 4)}
        if chosen_row['pos_m'] is not None:
            gap['distance_m'] = round(float(np.linalg.norm(np.subtract(chosen_row['pos_m'],
                                                                       own['pos_m']))), 3)
            gap['fovy_deg'] = [chosen_row['fovy_deg'], own['fovy_deg']]
        fig['camera_search'][camera]['scene_minus_pick'] = gap
        res.claim(f'(Not a thesis claim: how the scene was built.) The scene\'s {camera} is '
                  'the placement that 5-fold CV of the classic neuron on the training poses '
                  f'picks ({rule}) among the candidates'
                  + (' (read with the scene\'s master_oblique)' if camera == SIDE else '')
                  + '; a camera that sees the apprentice is rejected.',
                  '; '.join(_candidate_text(name, row) for name, row in rows.items())
                  + f'. CV picks: {chosen_name}.',
                  'yes' if chosen_name == scene_name else 'no',
                  '' if chosen_name == scene_name else
                  f'This run\'s pick, {chosen_name}: score {chosen_row["score"]:.4f} and CV z '
                  f'{chosen_row["cv_z_mm"]:.2f} mm, against {scene_row["score"]:.4f} and '
                  f'{scene_row["cv_z_mm"]:.2f} mm for the scene\'s camera'
                  + (f'; it stands {gap["distance_m"]:.3f} m from the scene\'s camera, fovy '
                     f'{gap["fovy_deg"][0]:g} against {gap["fovy_deg"][1]:g}'
                     if 'distance_m' in gap else '')
                  + '. The experiments do not change the scene file (the node graph\'s 3D '
                  'runs and a system test depend on its cameras).')
    res.seconds = round(time.monotonic() - t0, 2)
    return res


def _candidate_text(name: str, row: dict) -> str:
    """One candidate of the camera search as report text."""
    where = ('as in the scene' if row['pos_m'] is None else
             f'at ({", ".join(f"{v:g}" for v in row["pos_m"])}) m looking at '
             f'({", ".join(f"{v:g}" for v in row["target_m"])}) m, fovy {row["fovy_deg"]:g}')
    if row['sees_apprentice']:
        return f'{name} ({where}): sees the apprentice'
    return f'{name} ({where}): CV {fmt(row["cv5"], JOINTS)}, score {row["score"]:.4f}'

