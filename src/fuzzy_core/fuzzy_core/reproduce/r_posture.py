"""Section 2.4: a new arm posture described through MAX-MIN and through S-T composition.

Thesis claim: with postures ``W(q1) = (0.3, 0.8, 0)`` and ``W(q2) = (0, 0.8, 0.3)`` over
(left, front, right) and a new posture resembling both to 0.8, MAX-MIN gives
(0.3, 0.8, 0.3) and no MAX-T composition gives more than 0.8 on *front*, while the S-T
composition with ``S^12, T^12`` at ``s = 1e6`` gives (0.1, 1, 0.1).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.compositions import maxmin, maxt, st
from fuzzy_core.reproduce import agreement, figure_folder, verdict

TITLE = 'Section 2.4: posture example, MAX-MIN vs S-T (s = 1e6)'
CLAIM = ('MAX-MIN gives (0.3, 0.8, 0.3); no MAX-T gives more than 0.8 for front; S-T with '
         'Frank S^12, T^12 at s = 1e6 gives (0.1, 1, 0.1).')

X = np.array([0.8, 0.8])
W = np.array([[0.3, 0.8, 0.0], [0.0, 0.8, 0.3]])
LABELS = ('left', 'front', 'right')


def run(outdir: Path) -> dict[str, Any]:
    """Compute both descriptions, sweep s, and plot them.

    Parameters
    ----------
    outdir : pathlib.Path
        Folder for ``posture.png``.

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
    y_mm = maxmin(X, W)
    y_st = st(X, W, 1e6, 1e6)
    s_grid = np.logspace(-6, 12, 73)
    front_maxt = np.array([maxt(X, W, s)[1] for s in s_grid])
    front_st = np.array([st(X, W, s, s)[1] for s in s_grid])
    front_maxt_max = float(max(front_maxt.max(), maxt(X, W, 0.0)[1], maxt(X, W, np.inf)[1]))
    st_1dp = np.round(y_st, 1)
    rows = [
        verdict('MAX-MIN description of the new posture equals the printed one',
                [0.3, 0.8, 0.3], np.round(y_mm, 6).tolist(),
                bool(np.allclose(y_mm, [0.3, 0.8, 0.3], atol=1e-12))),
        verdict('no MAX-T composition gives more than 0.8 on front (Frank T over s = 0, '
                '1e-6 ... 1e12 and inf)', '<= 0.8', round(front_maxt_max, 12),
                front_maxt_max <= 0.8 + 1e-12),
        verdict('S-T (Frank S^12, T^12, s = 1e6) equals the printed description at its '
                'one-decimal precision', [0.1, 1.0, 0.1], st_1dp.tolist(),
                bool(np.allclose(st_1dp, [0.1, 1.0, 0.1], atol=1e-12))),
    ]
    agrees = agreement(rows)

    fig, (a0, a1) = plt.subplots(1, 2, figsize=(9, 3.4))
    pos = np.arange(3)
    a0.bar(pos - 0.2, y_mm, 0.4, label='MAX-MIN')
    a0.bar(pos + 0.2, y_st, 0.4, label='S-T, s = 1e6')
    a0.set_xticks(pos, LABELS)
    a0.set_ylim(0, 1.05)
    a0.set_title('Y(q_new, l)')
    a0.legend(fontsize=8)
    a1.semilogx(s_grid, front_st, label='S-T (s_S = s_T = s)')
    a1.semilogx(s_grid, front_maxt, label='MAX-T (Frank T_s)')
    a1.axhline(0.8, color='grey', lw=0.8, ls='--')
    a1.set_xlabel('s')
    a1.set_ylabel('membership of front')
    a1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(outdir / 'posture.png', dpi=90)
    plt.close(fig)

    figures = {
        'maxmin': np.round(y_mm, 6).tolist(),
        'st_s1e6': np.round(y_st, 6).tolist(),
        'st_s1e6_rounded_1dp': np.round(y_st, 1).tolist(),
        'max_front_over_maxt_s0_sweep_inf': round(front_maxt_max, 12),
        'front_st_at_s': {f'{s:.0e}': round(float(st(X, W, s, s)[1]), 6)
                          for s in (1.0, 1e2, 1e4, 1e6, 1e9)},
    }
    notes = (f"S-T at s = 1e6 gives ({', '.join(f'{v:.4f}' for v in y_st)}), i.e. "
             f"({', '.join(f'{v:g}' for v in st_1dp)}) at the thesis' one-decimal precision; "
             'the MAX-T sweep covers s from 1e-6 to 1e12 and inf (MAX-T front is MIN(0.8, '
             '0.8) at s = 0 and decreases with s, eq. 3.26).')
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agrees,
            'verdicts': rows, 'notes': notes, 'images': ['posture.png']}
