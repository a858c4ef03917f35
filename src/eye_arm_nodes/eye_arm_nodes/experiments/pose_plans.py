"""Experiment 8 (beyond the thesis): which teaching poses - the thesis', covering, or active.

Learning curves of the 2D human protocol for three pose plans on the same budgets (22, 44
and 88 training examples; the thesis taught 88), three seeds (``cfg.seed`` to
``cfg.seed + 2``):

* ``thesis``: :func:`rtx_sim.poses.teaching_poses` (a jittered serpentine in joint space),
  ``round(B * 97 / 88)`` poses of which TINMAN's split holds ``round(B * 9 / 88)`` out, so that
  the 88-example case is exactly the thesis' 97-pose session;
* ``covering``: ``teaching_poses(plan='covering')``, uniform in what the camera sees,
  the corners of the range included;
* ``active``: :func:`eye_arm_nodes.cores.pose_planning.active_plan`: from a covering start of
  8 poses, each next pose is the candidate of a pool (uniform random commands) with the
  highest bootstrap disagreement of an RBF ensemble plus eye-space novelty.  The planner
  ranks candidates by the eye it expects (the person rendered at the commanded posture);
  a taught pose gives the eye the person actually shows (with the imitation error).  Its
  prefixes are the plans of the smaller budgets.

Every plan is scored on the same held-out poses of each seed, drawn uniformly over the
teaching range independently of every plan, against the person's posture (what the image
shows), with the RBF network (each joint's width by 5-fold CV on the training examples) and
the best one-pass fuzzy model (the kind of lowest 5-fold CV error).  The goal of issue 18:
44 examples of the active plan no worse than 88 of the thesis' plan.
"""
from __future__ import annotations

from pathlib import Path
import time
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from eye_arm_nodes.cores.pose_planning import active_plan
from eye_arm_nodes.experiments.data import (
    DataSet,
    ExperimentConfig,
    imitated_postures_2d,
    render_2d,
    split_mask,
)
from eye_arm_nodes.experiments.progress import status
from eye_arm_nodes.experiments.report import Result
from eye_arm_nodes.experiments.scoring import cross_validate, errors_si, fit_and_score, fmt
from eye_arm_nodes.report.plots import plot_learning_curve, save
from fuzzy_core.eye_arm import FUZZY_KINDS
from rtx_sim import commands, poses

NAME = 'pose_plans'
PLANS = ('thesis', 'covering', 'active')
#: Diagnostics (not in the claims, not chosen on the held-out poses): the active plan with
#: one score only (:data:`eye_arm_nodes.cores.pose_planning.RULES`).
DIAGNOSTIC_RULES = ('novelty', 'disagreement')
ALL_PLANS = PLANS + tuple(f'active_{r}' for r in DIAGNOSTIC_RULES)
MODELS = ('rbf_cv', 'fuzzy_best')
#: Training examples per plan (the thesis taught 88) and, in quick mode, a small stand-in.
BUDGETS = (22, 44, 88)
QUICK_BUDGETS = (6, 9, 12)
#: Seeds run: ``cfg.seed`` and the next ones.
SEEDS = 3
QUICK_SEEDS = 1
#: Held-out poses per seed, uniform over the teaching range.
HELD_OUT = 60
QUICK_HELD_OUT = 8
#: Candidates of the active plan (uniform random commands) and its covering start.
POOL = 400
QUICK_POOL = 40
INITIAL = 8
QUICK_INITIAL = 4
#: Bootstrap replicas of the active plan's RBF ensemble and the width of its RBF models.
MEMBERS = 8
QUICK_MEMBERS = 3
ENSEMBLE_WIDTH = 1.0
#: Widths of the RBF network tried by CV (as ``classic_vs_fuzzy.RBF_WIDTHS``).
RBF_WIDTHS = (0.5, 1.0, 2.0)
#: The thesis' session: 97 poses, 9 held out (sec. 6.1.4).
THESIS_POSES, THESIS_TEST = 97, 9
#: Offsets of the seeds of each independent draw (poses, imitation errors) from the run seed.
_SEED_HELD_OUT, _SEED_POOL = 1000, 2000
_PERSON = {'thesis': 1, 'covering': 2, 'active': 3, 'held_out': 4}


def held_out_poses(n: int, seed: int) -> np.ndarray:
    """Held-out commands: uniform over the 2D teaching range, independent of every plan.

    Parameters
    ----------
    n : int
        Number of poses.
    seed : int
        Run seed (offset internally so that no plan draws the same numbers).

    Returns
    -------
    numpy.ndarray, shape (n, 2)

    Examples
    --------
    >>> p = held_out_poses(5, 0)
    >>> p.shape, bool(np.all(p >= commands.command_range('2d')[:, 0]))
    ((5, 2), True)
    """
    lim = commands.command_range('2d')
    return np.random.default_rng(seed + _SEED_HELD_OUT).uniform(lim[:, 0], lim[:, 1],
                                                                (n, len(lim)))


def thesis_plan(budget: int, seed: int) -> np.ndarray:
    """The thesis' session scaled to ``budget`` training examples.

    ``round(budget * 97 / 88)`` serpentine poses minus TINMAN's ``round(budget * 9 / 88)``
    held out (not used here: every plan is scored on the same held-out poses).

    Examples
    --------
    >>> thesis_plan(88, 0).shape
    (88, 2)
    """
    t = round(budget * THESIS_TEST / (THESIS_POSES - THESIS_TEST))
    P = poses.teaching_poses('2d', budget + t, seed=seed)
    return P[split_mask(budget + t, t)]


def _session(P: np.ndarray, cfg: ExperimentConfig, person_seed: int
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The person copies each command; the camera and eye see it: (X, H, images)."""
    Q, H = imitated_postures_2d(P, cfg.error_std_deg, person_seed)
    images, X = render_2d(Q, 'human')
    return X, H, images


def _score(P: np.ndarray, X: np.ndarray, H: np.ndarray, images: np.ndarray,
           test: dict, cfg: ExperimentConfig) -> dict[str, Any]:
    """Fit both models on one plan's examples, score on the held-out poses."""
    data = DataSet(np.vstack([X, test['X']]), np.vstack([P, test['P']]),
                   np.vstack([H, test['H']]),
                   np.r_[np.ones(len(P), bool), np.zeros(len(test['P']), bool)], (12, 16),
                   np.concatenate([images, test['images']]))
    te = ~data.train
    out: dict[str, Any] = {}
    # RBF: each joint's width by 5-fold CV on the training examples
    tried = []
    for width in RBF_WIDTHS:
        model, scores, _ = fit_and_score('rbf', data, cfg, width=width)
        tried.append((width, cross_validate('rbf', data, cfg, width=width),
                      model.predict(data.X[te]), scores))
    pred = np.zeros_like(data.H[te])
    row: dict[str, Any] = {'width': [], 'cv5': [], 'test': []}
    for j in range(2):
        width, cv, p, scores = min(tried, key=lambda t, j=j: t[1][j])
        pred[:, j] = p[:, j]
        row['width'].append(width)
        row['cv5'].append(cv[j])
        row['test'].append(scores['test'][j])
    out['rbf_cv'] = row
    # the best one-pass fuzzy model by 5-fold CV
    cvs = {kind: cross_validate(kind, data, cfg) for kind in FUZZY_KINDS}
    best = min(cvs, key=lambda k: sum(cvs[k]))
    model, scores, _ = fit_and_score(best, data, cfg)
    out['fuzzy_best'] = {'kind': best, 'cv5': cvs[best], 'test': scores['test'],
                         'cv5_all': cvs}
    for name, p in (('rbf_cv', pred), ('fuzzy_best', model.predict(data.X[te]))):
        out[name]['test_vs_person'] = errors_si(p, data.H[te], data.joints)
        out[name]['max_vs_person'] = [
            round(float(v), 3) for v in np.abs(p - data.H[te]).max(axis=0)
            * commands.ANGLE_SPAN_DEG]
    lim = commands.command_range('2d')
    out['coverage'] = {
        'shoulder_span': [round(float(P[:, 0].min()), 3), round(float(P[:, 0].max()), 3)],
        'elbow_span': [round(float(P[:, 1].min()), 3), round(float(P[:, 1].max()), 3)],
        # largest distance of a held-out pose to its nearest taught pose, as the camera sees
        # the arm (elbow and wrist, mm of the arm plane)
        'largest_gap_mm': round(1000.0 * poses.covering_radius(
            poses.image_features('2d', P), poses.image_features('2d', test['P'])), 1),
        'range': lim.round(3).tolist(),
    }
    return out


def _active_orders(cfg: ExperimentConfig, seed: int, n: int, sizes: dict,
                   rules: tuple[str, ...]) -> dict[str, tuple]:
    """Active plans of ``n`` poses from one pool, one per rule.

    Returns, per rule, the taught commands, eyes, postures, images and the pool order.
    """
    lim = commands.command_range('2d')
    start = poses.teaching_poses('2d', sizes['initial'], seed, plan='covering')
    rng = np.random.default_rng(seed + _SEED_POOL)
    pool = np.vstack([start, rng.uniform(lim[:, 0], lim[:, 1], (sizes['pool'], 2))])
    status(f'rendering the active plan\'s pool of {len(pool)} candidates (expected and seen)')
    _, expected = render_2d(commands.to_joint('human', pool), 'human')
    X, H, images = _session(pool, cfg, seed * 10 + _PERSON['active'])
    out = {}
    for rule in rules:
        status(f'active plan ({rule}): {n} poses from {len(pool)} candidates')
        order, _, _ = active_plan(expected, lambda k: (X[k], pool[k]), n,
                                  list(range(sizes['initial'])), rule=rule, model='rbf',
                                  members=sizes['members'], seed=seed, width=ENSEMBLE_WIDTH)
        idx = np.array(order)
        out[rule] = (pool[idx], X[idx], H[idx], images[idx], order)
    return out


def _mean(rows: list[list[float]]) -> list[float]:
    return [round(float(v), 4) for v in np.mean(np.asarray(rows, dtype=float), axis=0)]


def _plot(fig: dict, budgets: tuple[int, ...], path: Path) -> None:
    f, axes = plt.subplots(1, 2, figsize=(7.4, 3.2))
    styles = {'rbf_cv': '-', 'fuzzy_best': '--'}
    marks = {'thesis': 'o', 'covering': 's', 'active': '^'}
    for j, (ax, joint) in enumerate(zip(axes, ('shoulder', 'elbow'), strict=True)):
        for plan in PLANS:
            for model in MODELS:
                c = fig['curves'][plan][model]
                mean = np.array([m[j] for m in c['rmse_mean']])
                per = np.array([[s[j] for s in b] for b in c['rmse_per_seed']])
                ax.errorbar(budgets, mean, yerr=[mean - per.min(axis=1), per.max(axis=1) - mean],
                            fmt=marks[plan] + styles[model], color=f'C{PLANS.index(plan)}',
                            ms=4, capsize=2, label=f'{plan}, {model}')
        ax.set_xscale('log', base=2)
        ax.set_xticks(budgets)
        ax.set_xticklabels([str(b) for b in budgets])
        ax.set_xlabel('training examples')
        ax.set_ylabel('held-out RMSE vs posture (deg)')
        ax.set_title(joint, fontsize=9)
        ax.set_ylim(bottom=0)
        if j == 0:
            ax.legend(fontsize=6)
    f.suptitle('Pose plans: mean of the seeds, bars min-max', fontsize=9)
    save(f, path)


def _verdict(hits: int, total: int) -> str:
    return 'yes' if hits == total else ('partly' if hits else 'no')


def run(cfg: ExperimentConfig, out: Path) -> Result:
    """Run the pose-plan learning curves and write their figures into ``out``.

    Parameters
    ----------
    cfg : ExperimentConfig
        Seed (the first of the seeds run), imitation error, quick mode.
    out : pathlib.Path
        Output folder (PNG files).

    Returns
    -------
    Result
        Claims, verdicts and every number.
    """
    t0 = time.monotonic()
    res = Result(NAME, '8. Teaching poses: the thesis\' plan, a covering plan and an active '
                       'plan (beyond the thesis)')
    q = cfg.quick
    budgets = QUICK_BUDGETS if q else BUDGETS
    seeds = [cfg.seed + i for i in range(QUICK_SEEDS if q else SEEDS)]
    sizes = {'held_out': QUICK_HELD_OUT if q else HELD_OUT, 'pool': QUICK_POOL if q else POOL,
             'initial': QUICK_INITIAL if q else INITIAL,
             'members': QUICK_MEMBERS if q else MEMBERS}
    fig = res.figures
    fig['budgets'] = list(budgets)
    fig['seeds'] = seeds
    fig['sizes'] = dict(sizes)
    fig['rbf_widths'] = list(RBF_WIDTHS)
    fig['ensemble_width'] = ENSEMBLE_WIDTH
    fig['active_rule'] = 'combined'
    runs: dict[str, dict[str, list]] = {p: {m: [[] for _ in budgets] for m in MODELS}
                                        for p in ALL_PLANS}
    runs_cov: dict[str, list] = {p: [[] for _ in budgets] for p in ALL_PLANS}
    lc_rows: dict[str, list] = {p: [[] for _ in budgets] for p in ALL_PLANS}
    timing: dict[str, float] = {}
    fig['per_seed'] = {}
    for seed in seeds:
        t_seed = time.monotonic()
        Pt = held_out_poses(sizes['held_out'], seed)
        Xt, Ht, It = _session(Pt, cfg, seed * 10 + _PERSON['held_out'])
        test = {'P': Pt, 'X': Xt, 'H': Ht, 'images': It}
        floor = errors_si(Ht, Pt, ('shoulder', 'elbow'))
        ta = time.monotonic()
        active = _active_orders(cfg, seed, max(budgets), sizes, ('combined', *DIAGNOSTIC_RULES))
        timing[f'active_plans_seed_{seed}'] = round(time.monotonic() - ta, 2)
        seed_fig: dict[str, Any] = {'floor_commands_vs_person': floor,
                                    'active_pool_order': active['combined'][4]}
        for b, budget in enumerate(budgets):
            plans = {}
            P = thesis_plan(budget, seed)
            plans['thesis'] = (P, *_session(P, cfg, seed * 10 + _PERSON['thesis']))
            P = poses.teaching_poses('2d', budget, seed, plan='covering')
            plans['covering'] = (P, *_session(P, cfg, seed * 10 + _PERSON['covering']))
            for rule, (Pa, Xa, Ha, Ia, _) in active.items():
                name = 'active' if rule == 'combined' else f'active_{rule}'
                plans[name] = (Pa[:budget], Xa[:budget], Ha[:budget], Ia[:budget])
            for plan, (P, X, H, images) in plans.items():
                status(f'seed {seed}, {plan} plan, {budget} examples: fits and CV')
                s = _score(P, X, H, images, test, cfg)
                seed_fig.setdefault(plan, []).append(s)
                for m in MODELS:
                    runs[plan][m][b].append(s[m])
                runs_cov[plan][b].append(s['coverage'])
                lc_rows[plan][b].append((s['rbf_cv'], floor))
        fig['per_seed'][str(seed)] = seed_fig
        timing[f'seed_{seed}'] = round(time.monotonic() - t_seed, 2)
    fig['seconds'] = timing
    curves: dict[str, Any] = {}
    for plan in ALL_PLANS:
        curves[plan] = {}
        for m in MODELS:
            cells = runs[plan][m]
            curves[plan][m] = {
                'rmse_mean': [_mean([s['test_vs_person'] for s in c]) for c in cells],
                'rmse_per_seed': [[s['test_vs_person'] for s in c] for c in cells],
                'max_mean': [_mean([s['max_vs_person'] for s in c]) for c in cells],
            }
            if m == 'fuzzy_best':
                curves[plan][m]['kinds'] = [[s['kind'] for s in c] for c in cells]
        curves[plan]['largest_gap_mm_mean'] = [
            round(float(np.mean([c['largest_gap_mm'] for c in cov])), 1)
            for cov in runs_cov[plan]]
        curves[plan]['shoulder_span_mean'] = [
            _mean([c['shoulder_span'] for c in cov]) for cov in runs_cov[plan]]
        curves[plan]['elbow_span_mean'] = [
            _mean([c['elbow_span'] for c in cov]) for cov in runs_cov[plan]]
    fig['curves'] = curves

    # figures ---------------------------------------------------------------------
    _plot(fig, budgets, out / 'pose_plans_curves.png')
    res.images.append('pose_plans_curves.png')
    for plan in PLANS:
        rows = []
        for budget, cell in zip(budgets, lc_rows[plan], strict=True):
            rows.append({'train_pairs': budget, 'test_pairs': sizes['held_out'],
                         'joints': ['shoulder', 'elbow'],
                         'cv5': _mean([r['cv5'] for r, _ in cell]),
                         'test': _mean([r['test'] for r, _ in cell]),
                         'test_vs_master': _mean([r['test_vs_person'] for r, _ in cell]),
                         'floor': _mean([f for _, f in cell])})
        fig.setdefault('learning_curve_rbf', {})[plan] = rows
        name = f'pose_plans_rbf_{plan}.png'
        plot_learning_curve(rows, {}, str(out / name),
                            f'RBF (width by CV), {plan} plan, mean of {len(seeds)} seed(s)')
        res.images.append(name)

    # claims ----------------------------------------------------------------------
    mid, top = budgets[1], budgets[2]
    n_seeds = len(seeds)
    gaps = ('Largest empty gap in image space between a held-out pose and the taught ones '
            '(elbow and wrist seen from above, mm, mean of the seeds, per budget): '
            + '; '.join(f'{p} ' + ', '.join(f'{v:g}' for v in curves[p]['largest_gap_mm_mean'])
                        for p in PLANS) + '. Diagnostics (one score only, not used for any '
            'choice): with ' + str(mid) + ' examples the active plan by '
            + '; by '.join(f'{r}: ' + ', '.join(
                f'{m} {fmt(curves[f"active_{r}"][m]["rmse_mean"][1])}' for m in MODELS)
                for r in DIAGNOSTIC_RULES) + '.')
    goal = {}
    for m in MODELS:
        act = curves['active'][m]['rmse_mean'][1]
        the = curves['thesis'][m]['rmse_mean'][2]
        hits = [j for j in range(2) if act[j] <= the[j]]
        goal[m] = {'active': act, 'thesis': the, 'joints_no_worse': len(hits)}
        res.claim(f'(Beyond the thesis; a goal of the issue.) {mid} examples of the active plan '
                  f'no worse than {top} of the thesis\' plan, with the {m} model; counted per '
                  'joint on the mean over the seeds of the held-out RMSE against the '
                  'person\'s posture.',
                  f'{m}: active plan with {mid} examples {fmt(act)}; thesis plan with {top} '
                  f'examples {fmt(the)} (mean of {n_seeds} seed(s), {sizes["held_out"]} '
                  f'held-out poses each); no worse on {len(hits)} of 2 joints.',
                  _verdict(len(hits), 2),
                  '' if len(hits) == 2 else gaps)
    fig['goal_active_vs_thesis'] = goal
    for other, base, why in (
            ('covering', 'thesis', 'the sec. 6.1.4 rule "uniformly cover the workspace" '
                                   'taken in image space instead of joint space'),
            ('active', 'covering', 'choosing each pose from what the model knows instead '
                                   'of fixing the plan in advance')):
        cells = []
        for m in MODELS:
            for b in range(len(budgets)):
                a = curves[other][m]['rmse_mean'][b]
                c = curves[base][m]['rmse_mean'][b]
                cells.extend(a[j] <= c[j] for j in range(2))
        hits = int(sum(cells))
        fig[f'{other}_no_worse_than_{base}'] = {'cells': len(cells), 'no_worse': hits}
        res.claim(f'(Beyond the thesis.) The {other} plan no worse than the {base} plan at '
                  f'the same budget ({why}); counted over budgets, joints and both models on '
                  'the mean held-out RMSE against the person\'s posture.',
                  f'{other} vs {base}: '
                  + '; '.join(f'{budget} examples: {m} {fmt(curves[other][m]["rmse_mean"][b])} '
                              f'vs {fmt(curves[base][m]["rmse_mean"][b])}'
                              for b, budget in enumerate(budgets) for m in MODELS)
                  + f'; no worse in {hits} of {len(cells)} cells.',
                  _verdict(hits, len(cells)),
                  '' if hits == len(cells) else gaps)
    res.seconds = round(time.monotonic() - t0, 2)
    return res
