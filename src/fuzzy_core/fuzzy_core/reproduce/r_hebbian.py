"""Appendix D: fuzzy Hebbian learning compared with the FRE solution (Fig. D.1 vs Fig. 3.8).

Thesis claim (Appendix D): the relation built by fuzzy Hebbian learning, ``R = X^T o Y``,
is close to the solution of the fuzzy relational equation (compare Fig. D.1 with Fig.
3.8) and is a good initial approximation, further tuned by gradient descent; it grows
with every example and saturates for large s_S and small s_T.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.compositions import alpha, maxmin, st
from fuzzy_core.hebbian import hebbian_relation
from fuzzy_core.neurons import STLayer, STTrainConfig
from fuzzy_core.reproduce import NO_FIGURE, NOT_IN_SEED, agreement, figure_folder, verdict
from fuzzy_core.reproduce.r_rules_in_weights import IN_E, LR, OUT_E, S, learn_relation

TITLE = 'Appendix D: fuzzy Hebbian relation vs the FRE solution (Appendix E data)'
CLAIM = ('The Hebbian relation X^T o Y is close to the FRE solution and a good starting point '
         'for gradient descent.')

TUNE_EPOCHS = 100


def _sse(P: np.ndarray) -> float:
    return float(np.sum((P - OUT_E) ** 2))


def run(outdir: Path) -> dict[str, Any]:
    """Compare Hebbian, alpha and GD relations on the Appendix E data.

    Parameters
    ----------
    outdir : pathlib.Path
        Folder for the PNG file.

    Returns
    -------
    dict
        'title', 'claim', 'figures', 'agrees', 'verdicts', 'notes', 'images'.
    """
    outdir, plt = figure_folder(outdir)
    R_h = hebbian_relation(IN_E, OUT_E, 0.0, 0.0)                 # MAX-MIN Hebb
    R_h_st = hebbian_relation(IN_E, OUT_E, S, S)
    W_a = alpha(IN_E, OUT_E)
    gd, _ = learn_relation()
    W_gd = gd.weights
    corr = float(np.corrcoef(R_h.ravel(), W_gd.ravel())[0, 1])
    mad = float(np.mean(np.abs(R_h - W_gd)))
    # GD tuning from the Hebbian relation vs from zero, same budget
    tuned, zero = (STLayer(11, 11, s_T=S, s_S=S, weights=w0) for w0 in (R_h, np.zeros((11, 11))))
    h_t = tuned.fit(IN_E, OUT_E, STTrainConfig(epochs=TUNE_EPOCHS, lr=LR))
    h_z = zero.fit(IN_E, OUT_E, STTrainConfig(epochs=TUNE_EPOCHS, lr=LR))
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for ax, (W, title) in zip(axes, ((R_h, 'Fig. D.1: Hebbian X^T o Y (MAX-MIN)'),
                                     (W_gd, 'Fig. 3.8: GD solution'),
                                     (W_a, 'greatest solution (alpha)')), strict=True):
        ax.imshow(W, cmap='gray_r', vmin=0, vmax=1, origin='lower')
        ax.set(title=title, xlabel='output point', ylabel='input point')
    fig.tight_layout()
    fig.savefig(outdir / 'hebbian_vs_fre.png', dpi=90)
    plt.close(fig)
    figures = {
        'sse_maxmin_hebbian': round(_sse(maxmin(IN_E, R_h)), 4),
        'sse_st_hebbian_s': round(_sse(st(IN_E, R_h_st, S, S)), 4),
        'sse_maxmin_alpha': round(_sse(maxmin(IN_E, W_a)), 4),
        'sse_st_gd': round(_sse(gd.forward(IN_E)), 4),
        'corr_hebbian_vs_gd_weights': round(corr, 4),
        'mean_abs_diff_hebbian_vs_gd': round(mad, 4),
        f'sse_after_{TUNE_EPOCHS}_gd_epochs_from_hebbian': round(h_t.sse[-1], 4),
        f'sse_after_{TUNE_EPOCHS}_gd_epochs_from_zero': round(h_z.sse[-1], 4),
        'sse_curve_from_hebbian_every_10': [round(v, 4) for v in h_t.sse[::10]],
        'sse_curve_from_zero_every_10': [round(v, 4) for v in h_z.sse[::10]],
        'hebbian_weights_ge_alpha_fraction': round(float(np.mean(R_h >= W_a - 1e-12)), 4),
    }
    figures['checks'] = {'corr_over_0.5': bool(corr > 0.5),
                         'hebbian_start_below_zero_start': bool(h_t.sse[0] < h_z.sse[0])}
    rows = [
        verdict('the Hebbian relation is close to the FRE solution (Fig. D.1 against Fig. '
                '3.8): correlation and mean absolute difference of the weights', NOT_IN_SEED,
                {'corr': round(corr, 4), 'mean_abs_diff': round(mad, 4)}, None),
        verdict('the Hebbian relation is a good initial approximation for GD: starting and '
                f'final SSE after {TUNE_EPOCHS} epochs from it and from W = 0', NO_FIGURE,
                {'from_hebbian': [round(h_t.sse[0], 4), round(h_t.sse[-1], 4)],
                 'from_zero': [round(h_z.sse[0], 4), round(h_z.sse[-1], 4)]}, None),
    ]
    later = 'lower' if h_t.sse[-1] < h_z.sse[-1] else 'higher'
    notes = ('Closeness is measured by the correlation and mean absolute difference between '
             'the Hebbian relation and our GD solution of sec. 3.5 (same data, Fig. 3.8); '
             "'good initial approximation' by the starting SSE of GD from the Hebbian relation "
             f'vs from W = 0 (s = {S}, rho = {LR}). With the same '
             f'budget of {TUNE_EPOCHS} epochs the Hebbian start ends {later} than the zero '
             f'start ({h_t.sse[-1]:.4f} vs {h_z.sse[-1]:.4f}): its head start does not last '
             'on this data. The thesis gives no numbers and its Figs. D.1 and 3.8 are not '
             'in the seed copy, so nothing is judged against it; the checks are ours.')
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agreement(rows),
            'verdicts': rows, 'notes': notes, 'images': ['hebbian_vs_fre.png']}
