"""Appendix F example 1 (exact MAX-MIN solution) and the alpha / alpha_m example of 6.3.2.

Thesis claims:

* Appendix F, example 1 (from Blanco et al. 1994), sec. 3.4.1: the MAX-MIN system with
  ``X = I_5`` admits an exact solution; the maximal solution (eq. 2.10) and the minimal one
  (eq. 2.13) coincide, so the solution is unique.
* Sec. 6.3.2: for ``X = [[0.3, 0.7], [0.5, 0.1]]`` and ``Y = (0.4, 0.9)``,
  ``W_alpha = (1, 0.4)`` and ``W_alpha_m = (0.9, 0.4)``; alpha_0 replaces the 1's by 0's.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.compositions import alpha, alpha_0, alpha_m, maxmin, sigma
from fuzzy_core.fre import check_solvable, greatest_solution, is_solution, minimal_solutions
from fuzzy_core.reproduce import agreement, figure_folder, verdict

TITLE = 'Appendix F example 1 and sec. 6.3.2: exact MAX-MIN solutions, alpha and alpha_m'
CLAIM = ('Example 1 has an exact solution whose maximal (2.10) and minimal (2.13) solutions '
         'coincide (unique); in sec. 6.3.2 W_alpha = (1, 0.4) and W_alpha_m = (0.9, 0.4).')

X1 = np.eye(5)
Y1 = np.array([[0.6, 0.5, 0.8, 0.3, 0.2],
               [0.4, 0.1, 0.9, 0.6, 0.4],
               [0.1, 0.1, 0.9, 0.8, 0.5],
               [0.9, 0.2, 0.9, 0.1, 0.5],
               [0.4, 0.5, 0.3, 0.8, 0.9]])
X632 = np.array([[0.3, 0.7], [0.5, 0.1]])
Y632 = np.array([[0.4], [0.9]])


def run(outdir: Path) -> dict[str, Any]:
    """Solve both systems and verify by substitution.

    Parameters
    ----------
    outdir : pathlib.Path
        Folder for ``fre_example1.png``.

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
    W_max = greatest_solution(X1, Y1)
    mins = minimal_solutions(X1, Y1)
    W_min = mins[0]
    union_min = np.minimum(sigma(X1, Y1), W_max)
    ex1_ok = (is_solution(X1, W_max, Y1) and len(mins) == 1
              and np.array_equal(W_min, W_max) and is_solution(X1, W_min, Y1))

    Wa = alpha(X632, Y632)
    Wm = alpha_m(X632, Y632)
    W0 = alpha_0(X632, Y632)
    rep = check_solvable(X632, Y632)

    fig, axes = plt.subplots(1, 3, figsize=(9, 3.2))
    for ax, M, name in zip(axes, (Y1, W_max, W_min), ('Y', 'greatest W (2.10)',
                                                      'minimal W (2.13)'), strict=True):
        ax.imshow(M, cmap='Greys', vmin=0, vmax=1)
        ax.set_title(name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(outdir / 'fre_example1.png', dpi=90)
    plt.close(fig)

    figures = {
        'example1': {
            'W_greatest': W_max.tolist(),
            'n_minimal_solutions': len(mins),
            'W_minimal': W_min.tolist(),
            'union_of_minimal_sigma_star': union_min.tolist(),
            'substitution_max_abs_error': float(np.abs(maxmin(X1, W_max) - Y1).max()),
            'unique': bool(len(mins) == 1 and np.array_equal(W_min, W_max)),
        },
        'sec_6_3_2': {
            'W_alpha': Wa[:, 0].tolist(),
            'W_alpha_m': Wm[:, 0].tolist(),
            'W_alpha_0': W0[:, 0].tolist(),
            'outputs_alpha': maxmin(X632, Wa)[:, 0].tolist(),
            'outputs_alpha_m': maxmin(X632, Wm)[:, 0].tolist(),
            'solvable': rep.solvable,
            'rows_failing_2_7': rep.rows_failing_2_7,
        },
    }
    rows = [
        verdict('example 1: the maximal (2.10) and the minimal (2.13) solutions coincide and '
                'solve the system (the thesis: "the solution being unique")',
                'unique: maximal = minimal',
                {'n_minimal_solutions': len(mins), 'maximal_equals_minimal':
                 bool(np.array_equal(W_min, W_max))}, bool(ex1_ok)),
        verdict('sec. 6.3.2: W_alpha equals the printed one', [1.0, 0.4], Wa[:, 0].tolist(),
                bool(np.allclose(Wa[:, 0], [1.0, 0.4], atol=1e-12))),
        verdict('sec. 6.3.2: W_alpha_m equals the printed one', [0.9, 0.4], Wm[:, 0].tolist(),
                bool(np.allclose(Wm[:, 0], [0.9, 0.4], atol=1e-12))),
    ]
    notes = ('Example 1: with X the identity, W_hat = Y and every equation k forces row k of '
             'W, so the greatest and the only minimal solution are Y itself. Sec. 6.3.2: the '
             f"example system is {'' if rep.solvable else 'not '}solvable (rows failing eq. "
             f'2.7: {rep.rows_failing_2_7}); alpha and alpha_m give the MAX-MIN outputs '
             f"({', '.join(f'{v:g}' for v in maxmin(X632, Wa)[:, 0])}) and "
             f"({', '.join(f'{v:g}' for v in maxmin(X632, Wm)[:, 0])}).")
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agreement(rows),
            'verdicts': rows, 'notes': notes, 'images': ['fre_example1.png']}
