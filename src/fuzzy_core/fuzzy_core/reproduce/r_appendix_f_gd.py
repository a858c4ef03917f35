"""Appendix F examples 1-4: fundamental fuzzy neurons as FRE solvers (sec. 3.4).

Thesis claims (sec. 3.4, Appendix F):

* Example 1: the MAX-MIN system of [Blanco et al. 1994] (X = I) has an exact solution;
  "after a single step the solution was identified with an accuracy better than 0.0001
  per element", with s = 1e-9 and rho = 1.
* Example 2: the MAX-MIN system of [Pedrycz 1990a] has no exact solution; gradient
  descent in an S-T network with s = 1e-6, stopped after 200 steps, gives a good
  approximate solution (indices M, MM, SAE, SSE; the thesis' own numbers are withheld from
  the seed copy).
* Example 3: searching W together with the composition (adaptive composition) gives a
  better approximation than MAX-MIN (both figures withheld from the seed copy).
* Example 4: Y is the S-T composition (s = 10) of the printed X and W; gradient descent
  interleaved with a choice of s (same, higher or lower) recovers both W and s = 10, from
  smaller and from larger starting values of s (Figs. 3.4-3.6).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.compositions import alpha, maxmin, st
from fuzzy_core.fre import error_indices
from fuzzy_core.neurons import STHistory, STLayer, STTrainConfig
from fuzzy_core.reproduce import NOT_IN_SEED, agreement, figure_folder, verdict

_LOG = logging.getLogger(__name__)

TITLE = 'Appendix F examples 1-4: FRE resolution by fundamental fuzzy neurons'
CLAIM = ('Example 1: one GD step (s = 1e-9, rho = 1) solves the exact system to better than '
         '0.0001 per element. Example 2: GD at s = 1e-6 for 200 steps approximates the '
         'unsolvable MAX-MIN system. Example 3: adapting the composition fits better than '
         'MAX-MIN. Example 4: the printed Y is the S-T output (s = 10) of the printed X and '
         'W, and GD with a choice of s recovers W and s = 10 from smaller and larger s.')

X1 = np.eye(5)
Y1 = np.array([[0.6, 0.5, 0.8, 0.3, 0.2], [0.4, 0.1, 0.9, 0.6, 0.4],
               [0.1, 0.1, 0.9, 0.8, 0.5], [0.9, 0.2, 0.9, 0.1, 0.5],
               [0.4, 0.5, 0.3, 0.8, 0.9]])
X2 = np.array([[1.0, 0.4, 0.3, 0.1], [0.4, 1.0, 0.6, 0.4], [0.5, 0.5, 0.8, 0.9],
               [0.6, 0.4, 0.7, 1.0], [0.9, 0.6, 0.4, 0.3], [0.5, 0.6, 0.8, 1.0]])
Y2 = np.array([[0.5, 0.5, 0.7, 1.0], [0.3, 0.3, 1.0, 0.9], [0.4, 0.2, 0.2, 0.6],
               [0.5, 0.6, 1.0, 0.3], [0.4, 0.3, 0.5, 0.7], [1.0, 0.6, 0.3, 0.2]])
X4 = np.array([[0.21, 0.52, 0.52], [0.04, 0.67, 0.09], [0.67, 0.00, 0.65], [0.67, 0.38, 0.41],
               [0.93, 0.06, 0.70], [0.38, 0.41, 0.91], [0.51, 0.68, 0.76], [0.83, 0.58, 0.26],
               [0.03, 0.93, 0.04], [0.05, 0.84, 0.73]])
W4 = np.array([[0.32, 0.99, 0.98], [0.63, 0.36, 0.72], [0.75, 0.24, 0.75]])
Y4 = np.array([[0.58, 0.38, 0.72], [0.41, 0.22, 0.50], [0.56, 0.72, 0.86], [0.54, 0.73, 0.87],
               [0.69, 0.94, 0.97], [0.80, 0.59, 0.91], [0.81, 0.72, 0.94], [0.61, 0.87, 0.94],
               [0.58, 0.34, 0.68], [0.82, 0.42, 0.87]])

#: Example 1 as printed: s = 1e-9, rho = 1, one step, accuracy 1e-4 per element.
EX1_S = 1e-9
EX1_RHO = 1.0
EX1_ACCURACY = 1e-4
#: Example 1 starting weights: W0 = 0.5 and uniform random ones (the thesis gives none).
EX1_SEEDS = (0, 1, 2, 3)
#: Example 2 as printed: s = 1e-6, 200 steps.
EX2_S = 1e-6
EX2_EPOCHS = 200
#: Example 4 as printed: s = 10; the starting values of s (the thesis: "smaller" and
#: "larger" ones) and the recovery tolerances (1 % of s; W within 0.01, the last printed
#: digit of W).
EX4_S = 10.0
EX4_STARTS = (0.5, 1000.0)
EX4_S_RTOL = 0.01
EX4_W_TOL = 0.01
#: Unstated settings chosen here: rho on the full SSE of eq. (3.11), initial W.
LR = 0.25
W0_LEVEL = 0.5
EX4_LR = 0.1
#: Convergence rule of the open-ended runs (examples 3 and 4): stop when over WINDOW steps
#: the SSE stays within RTOL of its largest value and ln s within LOG_S_TOL; CAP steps at
#: most.  The gradient mode on ln s is slow where the SSE flattens towards a limit of the
#: Frank family (s -> 0 or inf), so it has its own cap and reports whether it reached it.
WINDOW = 500
RTOL = 1e-6
LOG_S_TOL = 1e-3
CAP = 20000
GRADIENT_CAP = 5000
#: ln s learning rate of the gradient mode: dSSE/d ln s is about 1e-4 to 1e-2 here, so ln s
#: moves by at most about 0.1-10 per step; the line search halves any step that raises SSE.
LR_LN_S = 1000.0


def truncate(values: np.ndarray, decimals: int = 2) -> np.ndarray:
    """Truncate (not round) to ``decimals`` decimals, as the thesis prints Y of example 4.

    Parameters
    ----------
    values : numpy.ndarray
        Non-negative values.
    decimals : int
        Decimals kept.

    Returns
    -------
    numpy.ndarray
        ``floor(v * 10**decimals) / 10**decimals`` (the product is first rounded to 9
        decimals, so that a value printed exactly, e.g. 0.58, is not cut to 0.57).

    Examples
    --------
    >>> truncate(np.array([0.5809, 0.599, 0.58])).tolist()
    [0.58, 0.59, 0.58]
    """
    k = 10.0 ** decimals
    return np.floor(np.round(np.asarray(values, dtype=float) * k, 9)) / k


def _indices(Y: np.ndarray, P: np.ndarray) -> dict[str, Any]:
    idx = error_indices(Y, P)
    return {k: (np.round(np.asarray(v), 4).tolist() if np.ndim(v) else round(float(v), 4))
            for k, v in idx.items()}


def _sse(Y: np.ndarray, P: np.ndarray) -> float:
    return float(np.sum((P - Y) ** 2))


def _run_record(h: STHistory, layer: STLayer) -> dict[str, Any]:
    return {'steps': h.steps, 'stopped': h.stopped, 'at_limit': h.at_limit,
            'ln_s_T': round(math.log(layer.s_T), 3), 'ln_s_S': round(math.log(layer.s_S), 3),
            'SSE': round(h.sse[-1], 6)}


def _limit_name(rec: dict[str, Any], which: int) -> str:
    """'0' or 'inf' for the limit recorded in a run's ``SSE_at_limit_s_T_s_S``."""
    return 'inf' if math.isinf(rec['SSE_at_limit_s_T_s_S'][which]) else '0'


def _example_1() -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """One step from several starts; rho = 1 on the listing's error gradient."""
    starts = {'W0=0.5': np.full((5, 5), W0_LEVEL)}
    for seed in EX1_SEEDS:
        starts[f'uniform seed {seed}'] = np.random.default_rng(seed).uniform(size=(5, 5))
    # the listing's frenodess steps by inc * e * dy/dw: rho = 1 there is lr = 1/2 on the
    # full SSE of eq. (3.11), whose gradient carries the factor 2 of eq. (3.13)
    errors, literal = {}, {}
    for name, W0 in starts.items():
        for lr, out in ((EX1_RHO / 2.0, errors), (EX1_RHO, literal)):
            layer = STLayer(5, 5, s_T=EX1_S, s_S=EX1_S, weights=W0)
            layer.fit(X1, Y1, STTrainConfig(epochs=1, lr=lr))
            out[name] = float(np.abs(layer.weights - Y1).max())
    worst = max(errors.values())
    fig = {'max_abs_error_after_one_step': {k: float(f'{v:.3g}') for k, v in errors.items()},
           'same_with_rho_1_on_the_full_SSE': {k: round(v, 4) for k, v in literal.items()}}
    rows = [verdict(f'after one step (s = {EX1_S:g}, rho = 1 as in the listing) every element '
                    f"of W is within {EX1_ACCURACY:g} of the exact solution (the thesis' "
                    "'accuracy better than 0.0001 per element'), worst of "
                    f'{len(starts)} starts', f'< {EX1_ACCURACY:g}', float(f'{worst:.3g}'),
                    worst < EX1_ACCURACY)]
    return fig, rows


def _example_2_3(plt: Any, outdir: Path) -> tuple[dict[str, Any], list[dict[str, Any]],
                                                   str]:
    """Example 2 (fixed s = 1e-6, 200 steps) and example 3 (adaptive composition)."""
    W_alpha = alpha(X2, Y2)
    gd = STLayer(4, 4, s_T=EX2_S, s_S=EX2_S, weights=np.full((4, 4), W0_LEVEL))
    h2 = gd.fit(X2, Y2, STTrainConfig(epochs=EX2_EPOCHS, lr=LR))
    ex2 = {'alpha': {'W': W_alpha.round(4).tolist(),
                     'indices': _indices(Y2, maxmin(X2, W_alpha))},
           f'gd_s{EX2_S:g}_{EX2_EPOCHS}': {
               'W': gd.weights.round(4).tolist(),
               'indices_maxmin': _indices(Y2, maxmin(X2, gd.weights)),
               'indices_st': _indices(Y2, st(X2, gd.weights, EX2_S, EX2_S)),
               'sse_first_last': [round(h2.sse[0], 4), round(h2.sse[-1], 4)]}}
    sse_mm_200 = _sse(Y2, maxmin(X2, gd.weights))
    ex2['checks'] = {'gd_beats_alpha': bool(sse_mm_200 < _sse(Y2, maxmin(X2, W_alpha)))}

    def open_run(adapt: str, corresponding: bool, cap: int) -> tuple[STLayer, STHistory]:
        layer = STLayer(4, 4, s_T=EX2_S, s_S=EX2_S, weights=np.full((4, 4), W0_LEVEL))
        cfg = STTrainConfig(epochs=cap, lr=LR, adapt_s=adapt, lr_s=LR_LN_S,
                            corresponding=corresponding, window=WINDOW, rtol=RTOL,
                            log_s_tol=LOG_S_TOL, line_search=True)
        return layer, layer.fit(X2, Y2, cfg)

    mm, h_mm = open_run('none', True, CAP)
    sse_mm_conv = _sse(Y2, maxmin(X2, mm.weights))
    ex3: dict[str, Any] = {'maxmin_s1e-6_to_convergence': {
        **_run_record(h_mm, mm), 'SSE_maxmin': round(sse_mm_conv, 6)}}
    runs = {}
    # the gradient mode is run only where the select runs find s_T != s_S: corresponding
    # norms head for MAX-MIN (s -> 0) in both modes
    for adapt, corresponding in (('select', False), ('select', True), ('gradient', False)):
        label = f"{adapt}_{'corresponding' if corresponding else 'non_corresponding'}"
        layer, h = open_run(adapt, corresponding, CAP if adapt == 'select' else GRADIENT_CAP)
        rec = _run_record(h, layer)
        # the limit of the Frank family in the direction each s moved, with the same W:
        # s -> 0 is MIN / MAX, s -> inf Lukasiewicz
        lim_T = math.inf if layer.s_T > EX2_S else 0.0
        lim_S = math.inf if layer.s_S > EX2_S else 0.0
        lim_sse = _sse(Y2, st(X2, layer.weights, lim_T, lim_S))
        rec['SSE_at_limit_s_T_s_S'] = [lim_T, lim_S, round(lim_sse, 6)]
        rec['W'] = layer.weights.round(4).tolist()
        ex3[label] = rec
        runs[label] = h
    best_label = min(runs, key=lambda k: ex3[k]['SSE'])
    best = ex3[best_label]['SSE']
    mm_ref = min(sse_mm_200, sse_mm_conv)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for label, h in runs.items():
        axes[0].semilogy(h.sse, label=label)
        axes[1].plot(np.log(h.s_T), label=f'{label}: ln s_T')
        if 'non' in label:
            axes[1].plot(np.log(h.s_S), ls='--', label=f'{label}: ln s_S')
    axes[0].axhline(mm_ref, color='k', lw=0.6, label='MAX-MIN (best of ex. 2 runs)')
    axes[0].set(title='Example 3: SSE, adaptive composition', xlabel='step', ylabel='SSE')
    axes[1].set(title='Example 3: ln s', xlabel='step', ylabel='ln s')
    axes[0].legend(fontsize=6)
    axes[1].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(outdir / 'appendix_f_ex3.png', dpi=90)
    plt.close(fig)

    rows = [
        verdict(f'example 2: indices M, MM, SAE, SSE of GD at s = {EX2_S:g} after '
                f'{EX2_EPOCHS} steps (Y_G by proper MAX-MIN)', NOT_IN_SEED,
                ex2[f'gd_s{EX2_S:g}_{EX2_EPOCHS}']['indices_maxmin'], None),
        verdict("example 3: the adaptive composition's SSE is below MAX-MIN's (the thesis' "
                "'better approximation'), best adaptive run against the lower of the "
                'MAX-MIN SSEs of the 200-step and the converged fixed-s runs',
                'better than MAX-MIN (both values not in the seed copy)',
                {'adaptive': best, 'run': best_label, 'maxmin': round(mm_ref, 6)},
                best < mm_ref),
        verdict('example 3: SSE of the adaptive composition and of MAX-MIN', NOT_IN_SEED,
                {'adaptive': best, 'maxmin': round(mm_ref, 6)}, None),
    ]
    figures = {'example_2': ex2, 'example_3': ex3}
    where = ex3[best_label]
    note = (f"Example 3's best run ({best_label}) ended by '{where['stopped']}' after "
            f"{where['steps']} steps at ln s_T = {where['ln_s_T']}, ln s_S = {where['ln_s_S']}"
            f" (SSE {where['SSE']}); with the same W, the limit of the Frank family in the "
            f"direction s moved (s_T -> {_limit_name(where, 0)}, s_S -> "
            f"{_limit_name(where, 1)}) gives SSE {where['SSE_at_limit_s_T_s_S'][2]}. "
            'All runs: ' + '; '.join(
                f"{k}: '{ex3[k]['stopped']}' after {ex3[k]['steps']} steps, ln s_T "
                f"{ex3[k]['ln_s_T']}, ln s_S {ex3[k]['ln_s_S']}, SSE {ex3[k]['SSE']}"
                for k in runs) + '.')
    return figures, rows, note


def _example_4(plt: Any, outdir: Path) -> tuple[dict[str, Any], list[dict[str, Any]], str]:
    """Example 4: the printed Y, the fixed-s runs (Fig. 3.4) and the recovery of s."""
    P = st(X4, W4, EX4_S, EX4_S)                      # the data generated with s = 10
    trunc_ok = int(np.sum(np.isclose(truncate(P), Y4, atol=1e-12)))
    round_ok = int(np.sum(np.isclose(np.round(P, 2), Y4, atol=1e-12)))
    figs: dict[str, Any] = {'printed_Y_vs_st_s10': {
        'entries': int(Y4.size), 'equal_after_truncation': trunc_ok,
        'equal_after_rounding': round_ok, 'max_abs_difference': round(float(
            np.abs(P - Y4).max()), 4)}}
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    fixed = {}
    for s in (0.01, 1.0, 10.0, 100.0):
        layer = STLayer(3, 3, s_T=s, s_S=s, weights=np.full((3, 3), W0_LEVEL))
        h = layer.fit(X4, P, STTrainConfig(epochs=300, lr=EX4_LR))
        fixed[f'{s:g}'] = float(f'{h.sse[-1]:.4g}')
        axes[0].semilogy(h.sse, label=f's = {s:g}')
    axes[0].set(title='Fig. 3.4: W only, fixed s', xlabel='iteration', ylabel='SSE')
    axes[0].legend()
    figs['fixed_s_final_sse_300_steps'] = fixed

    rec: dict[str, Any] = {}
    for data_name, data in (('generated_s10', P), ('printed_Y', Y4)):
        for s0 in EX4_STARTS:
            layer = STLayer(3, 3, s_T=s0, s_S=s0, weights=np.full((3, 3), W0_LEVEL))
            cfg = STTrainConfig(epochs=CAP, lr=EX4_LR, adapt_s='select', window=WINDOW,
                                rtol=RTOL, log_s_tol=LOG_S_TOL)
            h = layer.fit(X4, data, cfg)
            rec[f'{data_name}_from_s={s0:g}'] = {
                's': round(layer.s_T, 4), 'steps': h.steps, 'stopped': h.stopped,
                'max_abs_W_error': round(float(np.abs(layer.weights - W4).max()), 4),
                'SSE': float(f'{h.sse[-1]:.4g}'), 'W': layer.weights.round(3).tolist()}
            if data_name == 'generated_s10':
                axes[1].semilogy(h.sse, label=f'start s = {s0:g}')
                axes[2].semilogy(h.s_T, label=f'start s = {s0:g}')
    axes[1].set(title='Fig. 3.5: W and s', xlabel='iteration', ylabel='SSE')
    axes[2].axhline(EX4_S, color='k', lw=0.5)
    axes[2].set(title='Fig. 3.6: s', xlabel='iteration', ylabel='s')
    for ax in axes[1:]:
        ax.legend()
    fig.tight_layout()
    fig.savefig(outdir / 'appendix_f_ex4.png', dpi=90)
    plt.close(fig)
    figs['select_runs'] = rec
    sse_truth_printed = _sse(Y4, P)
    fit_sse = rec[f'printed_Y_from_s={EX4_STARTS[0]:g}']['SSE']
    figs['SSE_of_the_true_W_s10_on_printed_Y'] = round(sse_truth_printed, 6)

    others = [v for k, v in fixed.items() if k != f'{EX4_S:g}']
    rows = [verdict(f'the printed Y is the S-T output (s = {EX4_S:g}) of the printed X and W, '
                    'truncated to two decimals: entries equal', f'{Y4.size} of {Y4.size}',
                    f'{trunc_ok} of {Y4.size} (rounding: {round_ok})', trunc_ok == Y4.size),
            verdict('Fig. 3.4 caption: W-only GD fits accurately with s = 10 and with errors '
                    'otherwise: after 300 steps the SSE at s = 10 is the smallest of s = '
                    '0.01, 1, 10, 100 (the plot is not in the seed copy)',
                    'accurate only for s = 10', fixed,
                    fixed[f'{EX4_S:g}'] < min(others))]
    for s0 in EX4_STARTS:
        r = rec[f'generated_s10_from_s={s0:g}']
        ok = abs(r['s'] / EX4_S - 1.0) <= EX4_S_RTOL and r['max_abs_W_error'] <= EX4_W_TOL
        rows.append(verdict(f'Figs. 3.5-3.6: from s = {s0:g}, GD with s-selection on the data '
                            f'generated with s = {EX4_S:g} ends within {EX4_S_RTOL:.0%} of '
                            f's = {EX4_S:g} and within {EX4_W_TOL:g} of every printed weight',
                            f's = {EX4_S:g}', {'s': r['s'], 'max_abs_W_error':
                                               r['max_abs_W_error'], 'steps': r['steps']}, ok))
    note = ('Example 4: the thesis prints Y truncated, not rounded, to two decimals (all '
            f'{trunc_ok} entries equal the truncated S-T output, {round_ok} the rounded one). '
            'Figs. 3.4-3.6 use the data generated with s = 10 at full precision, as the '
            'thesis generated them. On the printed two-decimal Y the search also lands at one '
            's from both starts, ' + ', '.join(
                f"s = {rec[f'printed_Y_from_s={s0:g}']['s']} from {s0:g}"
                for s0 in EX4_STARTS)
            + f': the truncation lowers every value by up to 0.01, and least squares on the '
            f'printed digits prefers that s (SSE {fit_sse}) '
            f'to the true W and s = 10 (SSE {sse_truth_printed:.6f}), so the printed Y alone '
            'does not identify s = 10 more closely than that.')
    return figs, rows, note


def run(outdir: Path) -> dict[str, Any]:
    """Run examples 1 to 4 and write the convergence plots.

    Parameters
    ----------
    outdir : pathlib.Path
        Folder for the PNG files.

    Returns
    -------
    dict
        'title', 'claim', 'figures', 'agrees', 'verdicts', 'notes', 'images'.
    """
    outdir, plt = figure_folder(outdir)
    f1, rows1 = _example_1()
    f23, rows23, note3 = _example_2_3(plt, outdir)
    f4, rows4, note4 = _example_4(plt, outdir)
    figures = {'example_1': f1, **f23, 'example_4': f4}
    rows = rows1 + rows23 + rows4
    notes = (
        'Example 1: the listing (frenodess) steps by inc * e * dy/dw, without the factor 2 '
        'of eq. 3.13, so the thesis\' rho = 1 is lr = 0.5 on the full SSE; with lr = 1 on the '
        'full SSE one step lands on 2Y - W0 (clipped), see same_with_rho_1_on_the_full_SSE. '
        'With X = I each output is its own weight for every s, so the step is exact from any '
        'start. Examples 2-3: the thesis withholds its numbers, so only the printed claim '
        "'better than MAX-MIN' is judged. Sec. 3.4.2 says example 3 uses 'the same data as in "
        "Example 1', which is exactly solvable; we use the data of example 2, the unsolvable "
        f'one. Unstated settings chosen here: rho = {LR} on the full SSE, initial W = '
        f'{W0_LEVEL} everywhere, weights clipped to [0, 1]. The open-ended runs use ln s, '
        f'unbounded (s stays a finite double), stop when over {WINDOW} steps the SSE stays '
        f'within {RTOL:g} of its largest value and ln s within {LOG_S_TOL:g}, at most {CAP} '
        f'steps ({GRADIENT_CAP} for the gradient mode in example 3), with the steps of '
        'example 3 halved when they would raise the SSE. ' + note3 + ' ' + note4)
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agreement(rows),
            'verdicts': rows, 'notes': notes,
            'images': ['appendix_f_ex3.png', 'appendix_f_ex4.png']}
