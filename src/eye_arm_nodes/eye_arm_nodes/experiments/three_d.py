"""Experiment 6: 3D - the robot imitates a second, identical robot (thesis sec. 6.7).

175 training examples (190 poses, 15 held out) seen by one oblique camera at 12 x 16;
shoulder, elbow and z neurons (Fig. 6.36).  The thesis: "a similar level of performance as
for the 2D case", "better than most of the 2D evaluations"; its figure came from classic
neurons, "which at this low resolution performed better than the fuzzy models".

The master runs the apprentice's command list (the listing's ``behavior == 6`` "copy"
program), so the pairs carry no imitation error (``copy_error_std_deg = 0``).  Every choice
(model, eye) is made by 5-fold cross-validation on the training poses; the held-out poses
only give the final figures.
"""
from __future__ import annotations

from pathlib import Path
import time

import numpy as np

from eye_arm_nodes.experiments.common import (
    EARLIER_MASTER_VIEW,
    ExperimentConfig,
    Result,
    collect_2d,
    collect_3d,
    cross_validate,
    errors_si,
    fit_and_score,
    fmt,
    plot_maps,
    plot_outputs,
)
from rtx_sim import World, commands

NAME = 'three_d'
KINDS = ('classic', 'maxmin_alpha', 'maxmin_mbms', 'maxt_frank')
JOINTS = ('shoulder', 'elbow', 'z')
GOAL_Z_MM = 10.0


def _camera() -> dict:
    """Placement of ``master_oblique`` as the scene file sets it."""
    with World('scene_3d') as world:
        cid = world.model.camera('master_oblique').id
        return {'pos_m': [round(float(v), 3) for v in world.data.cam_xpos[cid]],
                'fovy_deg': round(float(world.model.cam_fovy[cid]), 2)}


def _linear_train(X: np.ndarray, Y: np.ndarray, joints: tuple[str, ...]) -> list[float]:
    """Training RMSE of the least-squares affine map of the pixels (no test data)."""
    A = np.column_stack([X, np.ones(len(X))])
    W, *_ = np.linalg.lstsq(A, Y, rcond=None)
    return errors_si(np.clip(A @ W, 0.0, 1.0), Y, joints)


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
    Goal of the issue: z RMSE <= 10 mm on held-out poses.  The model that answers it is the
    one with the lowest 5-fold cross-validated z RMSE on the training poses, among the
    kinds of :data:`KINDS` at 12 x 16 and the classic model at 24 x 32.
    """
    t0 = time.monotonic()
    res = Result(NAME, '6. 3D: the robot imitates a second robot (sec. 6.7, Fig. 6.36)')
    data = collect_3d(cfg)
    fine = collect_3d(cfg, eye_shape=(24, 32))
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
    fig['eye'] = {'thesis': list(data.shape), 'fine': list(fine.shape)}
    fig['cv_folds'] = 5
    fig['scores'] = scores
    fig['cv5_train_poses'] = cv
    spread = data.X.std(axis=0)
    fig['pixels_varying'] = {'count': int(np.sum(spread > 0.02)), 'of': int(data.X.shape[1])}
    fig['linear_least_squares_train'] = _linear_train(data.X[tr], data.Y[tr], JOINTS)
    fig['scores_24x32'] = {k: fit_and_score(k, fine, cfg)[1] for k in ('classic', 'maxmin_mbms')}
    fig['cv5_24x32'] = {'classic': cross_validate('classic', fine, cfg)}
    fig['earlier_camera'] = {
        'pos_m': list(EARLIER_MASTER_VIEW.pos), 'fovy_deg': EARLIER_MASTER_VIEW.fovy,
        'classic': fit_and_score('classic', earlier, cfg)[1],
        'classic_cv5': cross_validate('classic', earlier, cfg)}
    candidates = {f'{k} 12x16': (cv[k], scores[k]) for k in KINDS}
    candidates['classic 24x32'] = (fig['cv5_24x32']['classic'], fig['scores_24x32']['classic'])
    best = min(candidates, key=lambda c: candidates[c][0][2])
    best_cv, best_scores = candidates[best]
    fig['best_by_cv_z'] = best
    fig['goal_z_max_mm'] = GOAL_Z_MM
    te = ~tr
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
              f'Frank test {fmt(scores["maxt_frank"]["test"], JOINTS)}; 5-fold CV on the '
              f'training poses: classic {fmt(cv["classic"], JOINTS)}, MAX-MIN+MBMS '
              f'{fmt(cv["maxmin_mbms"], JOINTS)}.',
              'yes' if sum(cl) < sum(mm) else 'no')
    z = best_scores['test'][2]
    lin = fig['linear_least_squares_train']
    ec = fig['earlier_camera']
    res.claim('Goal of the issue: 3D z RMSE <= 10 mm on held-out poses.',
              f'model with the lowest cross-validated z: {best} (CV {best_cv[2]:.1f} mm); '
              f'test z {z:.1f} mm, train {best_scores["train"][2]:.1f} mm; its shoulder and '
              f'elbow test {fmt(best_scores["test"][:2])}. The master copies exactly '
              f'(copy error {cfg.copy_error_std_deg:g} deg). Earlier camera placement: '
              f'classic test {fmt(ec["classic"]["test"], JOINTS)}, CV '
              f'{fmt(ec["classic_cv5"], JOINTS)}.',
              'yes' if z <= GOAL_Z_MM else 'no',
              '' if z <= GOAL_Z_MM else
              'The labels are exact here, so the error is the map\'s own. From a person\'s '
              'eye position the thin black arm covers a small part of the eye and crosses '
              'the black column, which hides it (only '
              f'{fig["pixels_varying"]["count"]} of {fig["pixels_varying"]["of"]} eye '
              'pixels vary over the data set), and the height of the arm in the image '
              'depends on z and on how far the arm reaches towards or away from the camera '
              'alike. A one-layer neuron is a monotone function of a weighted sum of '
              'pixels: even the best affine map of the 12 x 16 pixels, fitted by least '
              f'squares to the training poses themselves, leaves z {lin[2]:.1f} mm on those '
              f'very poses (shoulder {lin[0]:.1f}, elbow {lin[1]:.1f} deg), before any '
              'generalisation; on unseen poses the one-layer models do several times worse '
              f'(classic CV z {cv["classic"][2]:.1f} mm). At 24 x 32 the classic neuron '
              f'fits the training poses (z {fig["scores_24x32"]["classic"]["train"][2]:.1f} '
              f'mm) but does not generalise (CV z {fig["cv5_24x32"]["classic"][2]:.1f} mm). '
              'Re-framing the camera on the arm\'s workspace lowered the CV errors (see the '
              'earlier placement above) but not by the factor needed. The thesis '
              'gives no 3D number to compare with (Fig. 6.36 is a plot).')
    # the thesis compares 3D with 2D: errors as a percentage of each joint's teaching range
    span3 = np.ptp(np.asarray(commands.COMMAND_RANGE_3D), axis=1) * np.array([180, 180, 600])
    span2 = np.ptp(np.asarray(commands.COMMAND_RANGE_2D), axis=1) * 180.0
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
              'of a thin arm are foreshortened and cross the column (see the previous row).')
    res.seconds = round(time.monotonic() - t0, 2)
    return res
