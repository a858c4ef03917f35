"""Appendix C: resemblance of Chernoff faces, a relation MAX-MIN cannot model but S-T can.

Thesis claim: children A, B resemble brothers C, D (``Q``), who resemble the parents F, M
(``R``); the children resemble the parents (``P``) more than MAX-MIN infers. ``P`` has
entries above the heights of the rows of ``Q``, so by eq. 2.7 no MAX-T composition can
model it, while an S-T composition can.

We show it by solving ``Q o W = P`` for W: (1) MAX-MIN / MAX-T: no solution (eq. 2.7
fails in both rows); (2) S-T with the Frank pair: no solution either, for any W and any
``s_T, s_S`` -- Frank t-norms and t-conorms are 1-Lipschitz in each argument, so
``|Y[0, j] - Y[1, j]| <= sum_i |Q[0, i] - Q[1, i]| = 0.2`` while P needs 0.3 in both
columns; (3) S-T with the Sugeno-Weber pair of Table 3.1 (``T^11``, ``S^11``, lambda = 5,
a De Morgan pair) solves it exactly (Newton from a grid start, checked by substitution).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.compositions import maxmin, maxt, st
from fuzzy_core.fre import check_solvable
from fuzzy_core.norms import TNormPair, get_pair
from fuzzy_core.reproduce import NO_FIGURE, agreement, figure_folder, verdict

TITLE = 'Appendix C: Chernoff-face resemblance, MAX-MIN cannot reach P, S-T can'
CLAIM = ('P has elements above the heights of Q, so (eq. 2.7) no MAX-T composition models it; '
         'an S-T composition does.')

Q = np.array([[0.3, 0.7], [0.4, 0.6]])
R = np.array([[0.5, 0.5], [0.5, 0.7]])
P = np.array([[0.8, 0.6], [0.5, 0.9]])
PAIR = 11
LAM = 5.0


def st_pair(X: np.ndarray, W: np.ndarray, pair: TNormPair, p_t: float | None,
            p_s: float | None) -> np.ndarray:
    """S-T composition with any pair of Table 3.1: ``S_i T(X[k, i], W[i, j])``.

    Parameters
    ----------
    X : numpy.ndarray
        Shape (p, m).
    W : numpy.ndarray
        Shape (m, n).
    pair : TNormPair
        The pair.
    p_t, p_s : float or None
        Parameters of its t-norm and t-conorm.

    Returns
    -------
    numpy.ndarray
        Shape (p, n).

    Examples
    --------
    >>> st_pair(np.array([[0.5]]), np.array([[1.0]]), get_pair(1), None, None).tolist()
    [[0.5]]
    """
    t = np.asarray(pair.t(X[:, :, None], W[None, :, :], p_t))
    return np.asarray(pair.s_reduce(t, p_s, axis=1))


def _solve_column(pair: TNormPair, p: float, target: np.ndarray) -> tuple[np.ndarray, float]:
    """Newton iteration for ``st_pair(Q, w) = target`` from the best point of a grid."""
    g = np.linspace(0.0, 1.0, 41)
    cand = np.stack(np.meshgrid(g, g, indexing='ij')).reshape(2, -1)  # (2, N) columns
    Y = st_pair(Q, cand, pair, p, p)
    w = cand[:, int(np.abs(Y - target[:, None]).max(axis=0).argmin())].copy()
    for _ in range(60):
        f = st_pair(Q, w[:, None], pair, p, p)[:, 0] - target
        if np.abs(f).max() < 1e-14:
            break
        J = np.empty((2, 2))
        for i in range(2):
            h = np.zeros(2)
            h[i] = 1e-7
            wp, wm = np.clip(w + h, 0, 1), np.clip(w - h, 0, 1)
            J[:, i] = (st_pair(Q, wp[:, None], pair, p, p)[:, 0]
                       - st_pair(Q, wm[:, None], pair, p, p)[:, 0]) / (wp[i] - wm[i])
        w = np.clip(w - np.linalg.lstsq(J, f, rcond=None)[0], 0.0, 1.0)
    res = float(np.abs(st_pair(Q, w[:, None], pair, p, p)[:, 0] - target).max())
    return w, res


def _best_frank_error() -> dict[str, float]:
    """Smallest max-abs error of Frank S-T over a grid of W columns and of (s_T, s_S)."""
    g = np.linspace(0.0, 1.0, 51)
    cand = np.stack(np.meshgrid(g, g, indexing='ij')).reshape(2, -1)
    best = {0: np.inf, 1: np.inf}
    for s_t in np.logspace(-6, 6, 7):
        for s_s in np.logspace(-6, 9, 11):
            Y = st(Q, cand, s_t, s_s)
            for j in (0, 1):
                best[j] = min(best[j], float(np.abs(Y - P[:, [j]]).max(axis=0).min()))
    return {f'column_{j}': round(v, 6) for j, v in best.items()}


def run(outdir: Path) -> dict[str, Any]:
    """Solve ``Q o W = P`` with MAX-MIN, Frank S-T and the Sugeno-Weber S-T.

    Parameters
    ----------
    outdir : pathlib.Path
        Folder for ``appendix_c.png``.

    Returns
    -------
    dict
        ``title``, ``claim``, ``figures``, ``agrees``, ``verdicts``, ``notes``, ``images``.

    Examples
    --------
    >>> import tempfile
    >>> run(Path(tempfile.mkdtemp()))['agrees']
    True
    """
    outdir, plt = figure_folder(outdir)
    rep = check_solvable(Q, P)
    maxt_heights_ok = all(float(maxt(Q, np.ones((2, 2)), s).max()) <= 0.7 + 1e-12
                          for s in (0.0, 1.0, 1e3, np.inf))
    lipschitz_bound = float(np.abs(Q[0] - Q[1]).sum())
    needed = np.abs(P[0] - P[1]).tolist()
    frank_best = _best_frank_error()
    pair = get_pair(PAIR)
    cols = [_solve_column(pair, LAM, P[:, j]) for j in range(2)]
    W = np.stack([c[0] for c in cols], axis=1)
    P_st = st_pair(Q, W, pair, LAM, LAM)
    residual = float(np.abs(P_st - P).max())
    rows = [
        verdict('P has entries above the heights of the rows of Q, so no MAX-T composition '
                'reaches it: eq. 2.7 fails in both rows of the printed P, and MAX-T with W = 1 '
                'stays at or below the height 0.7 for s = 0, 1, 1e3, inf',
                'no MAX-T composition models P',
                {'rows_failing_2_7': rep.rows_failing_2_7, 'maxt_at_or_below_0.7':
                 bool(maxt_heights_ok)},
                bool(not rep.solvable and rep.rows_failing_2_7 == [0, 1] and maxt_heights_ok)),
        verdict(f'an S-T composition reproduces the printed P exactly: T^{PAIR}/S^{PAIR} at '
                f'lambda = {LAM}, largest substitution residual below 1e-10',
                P.tolist(), np.round(P_st, 12).tolist(), residual < 1e-10),
        verdict('the Frank S-T pair (the thesis\' choice elsewhere) cannot reach P: best '
                'largest error over a grid of W and s_T, s_S', NO_FIGURE, frank_best, None),
    ]
    agrees = agreement(rows)

    fig, axes = plt.subplots(1, 4, figsize=(10, 2.8))
    for ax, M, name in zip(axes, (P, maxmin(Q, R), W, P_st),
                           ('P (thesis)', 'Q o R, MAX-MIN', 'W solving S-T (T11/S11)',
                            'Q o W, S-T'), strict=True):
        ax.imshow(M, cmap='Greys', vmin=0, vmax=1)
        for (i, j), v in np.ndenumerate(M):
            ax.text(j, i, f'{v:.2f}', ha='center', va='center', color='tab:red', fontsize=9)
        ax.set_title(name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(outdir / 'appendix_c.png', dpi=90)
    plt.close(fig)

    figures = {
        'maxmin_Q_o_R': maxmin(Q, R).tolist(),
        'maxmin_solvable': rep.solvable,
        'rows_failing_2_7': rep.rows_failing_2_7,
        'frank_st_lipschitz_bound': round(lipschitz_bound, 12),
        'frank_st_needed_difference': [round(v, 12) for v in needed],
        'frank_st_best_max_error_on_grid': frank_best,
        'st_pair': f'T^{PAIR}/S^{PAIR} ({pair.name}), lambda = {LAM}',
        'st_W': np.round(W, 6).tolist(),
        'st_Q_o_W': np.round(P_st, 12).tolist(),
        'st_substitution_residual': residual,
    }
    notes = ('The thesis does not say which S-T composition it has in mind. With the Frank '
             'pair (its choice elsewhere) P is not reachable by any W, s_T, s_S: the rows of '
             f'Q differ by {lipschitz_bound:g} in sum while the columns of P need differences '
             f"of {', '.join(f'{v:g}' for v in needed)}, and Frank norms are 1-Lipschitz. "
             'The claim holds with a non-Lipschitz S-T pair of Table 3.1: the Sugeno-Weber '
             f'T^{PAIR}/S^{PAIR} at lambda = {LAM:g} solves it to a residual of '
             f'{residual:.1e}.')
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agrees,
            'verdicts': rows, 'notes': notes, 'images': ['appendix_c.png']}
