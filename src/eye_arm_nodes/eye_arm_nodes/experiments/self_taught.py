"""Experiment 9 (beyond the thesis): 3D, learning from the robot's own arm (issue 19).

A person's (here: the master RTX's) examples cost time; the robot's own arm is free and its
labels are exact. In ``scene_3d`` the apprentice's two cameras (``apprentice_oblique``,
``apprentice_side``) see it as the master's two cameras see the master, so an image of its own
arm in a posture is an image of the master in that posture. This experiment measures what
self-taught examples are worth: held-out error on the master's 15 test poses against the
number of the master's examples (0, 22, 44, 88 and the thesis' 175), with and without
:data:`N_SELF` examples of the robot's own arm at poses of their own (another seed of the
thesis' 3D serpentine), for seeds ``cfg.seed`` to ``cfg.seed + 2``.

Both views are read (2 x 12 x 16 cells, as the node graph's 3D neuron); the model is the RBF
network with each joint's width chosen by 5-fold CV on the training examples (the held-out
poses never choose). The master copies exactly (``copy_error_std_deg = 0``, sec. 6.7), so the
commands are the master's posture. The node graph does the same with ``apprentice_scenario
--scenario 3d --self-taught N`` (TINMAN's ``learn``).

Goals (issue 19): self-taught only <= 8 / 10 deg shoulder / elbow; 22 of the master's examples
plus the self-taught <= 4 / 5 deg; z <= 10 mm with the thesis' 175.
"""
from __future__ import annotations

from pathlib import Path
import time
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from eye_arm_nodes.experiments.data import DataSet, ExperimentConfig, render_3d, split_mask
from eye_arm_nodes.experiments.progress import status
from eye_arm_nodes.experiments.report import Result
from eye_arm_nodes.experiments.scoring import cross_validate, errors_si, fit_and_score, fmt
from eye_arm_nodes.report.plots import save
from rtx_sim import poses

NAME = 'self_taught'
JOINTS = ('shoulder', 'elbow', 'z')
#: Self-taught examples (the robot's own arm at poses of their own).
N_SELF = 350
#: The master's training examples tried (the thesis taught 175).
BUDGETS = (0, 22, 44, 88, 175)
#: RBF widths (multiples of the median image distance) chosen per joint by 5-fold CV.
RBF_WIDTHS = (0.5, 1.0, 2.0)
#: Seed offset of the self-taught poses (as the main job's ``--self-taught``).
SELF_SEED = 1000
GOALS = {'self_only_deg': (8.0, 10.0), 'with_22_deg': (4.0, 5.0), 'z_175_mm': 10.0}


def _two_views(H: np.ndarray, arm: str) -> tuple[np.ndarray, np.ndarray]:
    """Eyes of both views of ``arm`` at the commands ``H``: (X, images)."""
    cams = ('master_oblique', 'master_side') if arm == 'master' else \
        ('apprentice_oblique', 'apprentice_side')
    rendered = [render_3d(H, camera=cam, arm=arm) for cam in cams]
    return (np.hstack([X for _, X in rendered]),
            np.concatenate([images for images, _ in rendered], axis=1))


def _rbf_cv(train_X: np.ndarray, train_Y: np.ndarray, test_X: np.ndarray, test_Y: np.ndarray,
            images: np.ndarray, cfg: ExperimentConfig) -> dict[str, Any]:
    """RBF network, each joint's width by 5-fold CV on the training examples; held-out RMSE."""
    data = DataSet(np.vstack([train_X, test_X]), np.vstack([train_Y, test_Y]),
                   np.vstack([train_Y, test_Y]),
                   np.r_[np.ones(len(train_X), bool), np.zeros(len(test_X), bool)], (24, 16),
                   images, JOINTS)
    te = ~data.train
    tried = []
    for width in RBF_WIDTHS:
        model, _, _ = fit_and_score('rbf', data, cfg, width=width)
        tried.append((width, cross_validate('rbf', data, cfg, width=width),
                      model.predict(data.X[te])))
    pred = np.zeros_like(test_Y)
    widths, cv = [], []
    for j in range(len(JOINTS)):
        width, cvj, p = min(tried, key=lambda t, j=j: t[1][j])
        pred[:, j] = p[:, j]
        widths.append(width)
        cv.append(cvj[j])
    return {'width': widths, 'cv5': cv, 'test': errors_si(pred, test_Y, JOINTS)}


def _mean(rows: list[list[float]]) -> list[float]:
    return [round(float(v), 3) for v in np.mean(np.asarray(rows, dtype=float), axis=0)]


def _plot(curves: dict, budgets: tuple[int, ...], path: Path) -> None:
    f, axes = plt.subplots(1, 3, figsize=(9.6, 3.0))
    units = ('deg', 'deg', 'mm')
    for j, (ax, joint) in enumerate(zip(axes, JOINTS, strict=True)):
        for c, (name, label) in enumerate((('with_self', f'+ {N_SELF} self-taught'),
                                           ('master_only', "the master's only"))):
            xs = [b for b in budgets if str(b) in curves[name]]
            per = np.array([[s[j] for s in curves[name][str(b)]['per_seed']] for b in xs])
            mean = per.mean(axis=1)
            x = [max(b, 1) for b in xs]     # 0 on a log axis: drawn at 1
            ax.errorbar(x, mean, yerr=[mean - per.min(axis=1), per.max(axis=1) - mean],
                        fmt='o-', color=f'C{c}', ms=4, capsize=2, label=label)
        ax.set_xscale('log')
        ax.set_xticks([max(b, 1) for b in budgets])
        ax.set_xticklabels([str(b) for b in budgets])
        ax.set_xlabel("the master's training examples")
        ax.set_ylabel(f'held-out RMSE ({units[j]})')
        ax.set_title(joint, fontsize=9)
        ax.set_ylim(bottom=0)
        if j == 0:
            ax.legend(fontsize=7)
    f.suptitle('3D, RBF on both views: mean of 3 seeds, bars min-max', fontsize=9)
    save(f, path)


def _verdict(values: list[float], goals: tuple[float, ...]) -> str:
    hits = sum(v <= g for v, g in zip(values, goals, strict=True))
    return 'yes' if hits == len(goals) else ('partly' if hits else 'no')


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run the experiment; write ``self_taught_3d.png`` into ``out``.

    Returns
    -------
    Result
        Claims (each goal of issue 19 judged against its figure) and every number.
    """
    t0 = time.time()
    res = Result(NAME, "9. 3D: learning from the robot's own arm (beyond the thesis)")
    n_poses, n_test = cfg.n_poses_3d, cfg.n_test_3d
    n_self = 40 if cfg.quick else N_SELF
    budgets = tuple(b for b in BUDGETS if b <= n_poses - n_test)
    if budgets[-1] != n_poses - n_test:
        budgets = budgets + (n_poses - n_test,)
    seeds = (cfg.seed, cfg.seed + 1, cfg.seed + 2)
    curves: dict[str, dict] = {'with_self': {}, 'master_only': {}}
    for seed in seeds:
        status(f'seed {seed}: the master at {n_poses} poses, the robot at {n_self} of its own')
        P = poses.teaching_poses('3d', n_poses, seed=seed)
        train = split_mask(n_poses, n_test)
        X, images = _two_views(P, 'master')
        S = poses.teaching_poses('3d', n_self, seed=seed + SELF_SEED)
        XS, images_s = _two_views(S, 'apprentice')
        order = np.random.default_rng(seed).permutation(np.flatnonzero(train))
        test_X, test_Y, test_images = X[~train], P[~train], images[~train]
        for b in budgets:
            pick = order[:b]
            for name, (tx, ty, im) in (
                    ('with_self', (np.vstack([XS, X[pick]]), np.vstack([S, P[pick]]),
                                   np.concatenate([images_s, images[pick]]))),
                    ('master_only', (X[pick], P[pick], images[pick]))):
                if len(tx) < 10:
                    continue                 # no model from fewer than 10 examples
                status(f'seed {seed}: {b} of the master\'s examples, {name}')
                row = _rbf_cv(tx, ty, test_X, test_Y, np.concatenate([im, test_images]), cfg)
                cell = curves[name].setdefault(str(b), {'per_seed': [], 'width': []})
                cell['per_seed'].append(row['test'])
                cell['width'].append(row['width'])
    for name in curves:
        for cell in curves[name].values():
            cell['mean'] = _mean(cell['per_seed'])
    full = str(budgets[-1])
    fig = {'n_self': n_self, 'budgets': list(budgets), 'seeds': list(seeds),
           'n_test_per_seed': n_test, 'curves': curves, 'goals': GOALS}
    res.figures = fig
    _plot(curves, budgets, out / 'self_taught_3d.png')
    res.images = ['self_taught_3d.png']

    self_only = curves['with_self']['0']['mean']
    res.claim("(Beyond the thesis; a goal of issue 19.) Learned from the robot's own arm alone "
              f"({n_self} examples, no example of the master): held-out <= "
              f"{GOALS['self_only_deg'][0]:g} / {GOALS['self_only_deg'][1]:g} deg shoulder / "
              'elbow on the master.',
              f'{fmt(self_only[:2])}, z {self_only[2]:.2f} mm (mean of {len(seeds)} seeds, '
              f'{n_test} held-out poses each).',
              _verdict(self_only[:2], GOALS['self_only_deg']),
              "The apprentice's cameras see it as the master's see the master, so its own "
              'examples serve the master\'s images.')
    if '22' in curves['with_self']:
        w22 = curves['with_self']['22']['mean']
        m22 = curves['master_only']['22']['mean']
        res.claim("(Beyond the thesis; a goal of issue 19.) 22 of the master's examples plus "
                  f"the self-taught ones: held-out <= {GOALS['with_22_deg'][0]:g} / "
                  f"{GOALS['with_22_deg'][1]:g} deg shoulder / elbow.",
                  f'{fmt(w22[:2])}, z {w22[2]:.2f} mm; the master\'s 22 alone '
                  f'{fmt(m22[:2])}, z {m22[2]:.2f} mm.',
                  _verdict(w22[:2], GOALS['with_22_deg']))
    wf, mf = curves['with_self'][full]['mean'], curves['master_only'][full]['mean']
    res.claim(f"(A goal of issue 19.) 3D with the thesis' {full} examples of the master: z <= "
              f"{GOALS['z_175_mm']:g} mm held-out.",
              f'with the {n_self} self-taught examples: z {wf[2]:.2f} mm ({fmt(wf[:2])}); '
              f'the master\'s {full} alone: z {mf[2]:.2f} mm ({fmt(mf[:2])}).',
              'yes' if wf[2] <= GOALS['z_175_mm'] else 'no',
              'Judged with the self-taught examples added (the master\'s alone is the row '
              'beside it).')
    res.seconds = round(time.time() - t0, 1)
    return res
