"""Sec. 3.5 'rules in weights': an 11x11 relation learned from the Appendix E data.

Thesis claim (sec. 3.5, Fig. 3.8, Table 3.2): trained by gradient descent on the five
sampled set-to-set mappings of Appendix E, the 11 fundamental fuzzy neurons (11 inputs
each) end with weights that form clusters, a distributed rule table reflecting the rules
of Table 3.2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.compositions import st
from fuzzy_core.fre import error_indices
from fuzzy_core.neurons import STLayer, STTrainConfig
from fuzzy_core.reproduce import agreement, figure_folder, verdict

TITLE = "Sec. 3.5: 'rules in weights' from the Appendix E data"
CLAIM = ('After GD training the 11x11 weights cluster into a distributed rule table that '
         'reflects Table 3.2.')

LABELS = ('VS', 'S', 'M', 'L', 'VL')
IN_E = np.array([[1, 0.7, 0.3, 0, 0, 0, 0, 0, 0, 0, 0],
                 [0, 0.3, 0.6, 1, 0.7, 0.3, 0, 0, 0, 0, 0],
                 [0, 0, 0, 0.2, 0.6, 1, 0.6, 0.4, 0.1, 0, 0],
                 [0, 0, 0, 0, 0, 0.1, 0.5, 1, 0.6, 0, 0],
                 [0, 0, 0, 0, 0, 0, 0, 0, 0.2, 0.7, 1]], dtype=float)
OUT_E = np.array([[1, 1, 0.5, 0.3, 0, 0, 0, 0, 0, 0, 0],
                  [0, 0.1, 0.4, 1, 0, 0, 0, 0, 0, 0, 0],
                  [0, 0, 0.1, 0.4, 1, 0.5, 0, 0, 0, 0, 0],
                  [0, 0, 0.1, 0.2, 0.4, 0.8, 1, 0.8, 0.6, 0.1, 0],
                  [0, 0, 0, 0, 0, 0, 0, 0, 0.1, 0.3, 1]], dtype=float)
#: Table 3.2 as printed: input set -> output set.
TABLE_3_2 = {'VS': 'S', 'S': 'VS', 'M': 'M', 'L': 'L', 'VL': 'VL'}

S = 0.01
LR = 0.1
EPOCHS = 500


def learn_relation() -> tuple[STLayer, list[float]]:
    """Train the 11-neuron layer on the Appendix E pairs (W0 = 0).

    Returns
    -------
    layer : STLayer
        The trained layer.
    sse : list of float
        SSE per epoch.
    """
    layer = STLayer(11, 11, s_T=S, s_S=S, weights=np.zeros((11, 11)))
    hist = layer.fit(IN_E, OUT_E, STTrainConfig(epochs=EPOCHS, lr=LR))
    return layer, hist.sse


def macro_table(W: np.ndarray, level: float = 0.5) -> np.ndarray:
    """Largest weight in each (input set, output set) block of the relation.

    Parameters
    ----------
    W : numpy.ndarray, shape (11, 11)
        Relation (rows: input points, columns: output points).
    level : float
        A point belongs to a set where its membership is at least ``level``.

    Returns
    -------
    numpy.ndarray, shape (5, 5)
        ``M[a, b] = max W[In_a >= level, Out_b >= level]``.
    """
    return np.array([[W[np.ix_(IN_E[a] >= level, OUT_E[b] >= level)].max() for b in range(5)]
                     for a in range(5)])


def run(outdir: Path) -> dict[str, Any]:
    """Learn the relation, locate the clusters and compare them with Table 3.2.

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
    layer, sse = learn_relation()
    W = layer.weights
    macro = macro_table(W)
    found = {LABELS[a]: LABELS[int(np.argmax(macro[a]))] for a in range(5)}
    data_map = {LABELS[a]: LABELS[a] for a in range(5)}        # In_k -> Out_k
    agrees_data = found == data_map
    agrees_table = {k: found[k] == TABLE_3_2[k] for k in LABELS}
    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    axes[0].imshow(W, cmap='gray_r', vmin=0, vmax=1, origin='lower')
    axes[0].set(title='Fig. 3.8: learned weights', xlabel='output point j',
                ylabel='input point i')
    axes[1].imshow(macro, cmap='gray_r', vmin=0, vmax=1, origin='lower')
    axes[1].set_xticks(range(5), LABELS)
    axes[1].set_yticks(range(5), LABELS)
    axes[1].set(title='largest weight per set block', xlabel='output set', ylabel='input set')
    fig.tight_layout()
    fig.savefig(outdir / 'rules_in_weights.png', dpi=90)
    plt.close(fig)
    P = st(IN_E, W, S, S)
    figures = {
        'W': W.round(3).tolist(),
        'macro_table_rows_in_cols_out': macro.round(3).tolist(),
        'cluster_of_each_input_set': found,
        'matches_appendix_e_mapping': agrees_data,
        'matches_table_3_2_per_rule': agrees_table,
        'sse_first_last': [round(sse[0], 4), round(sse[-1], 4)],
        'indices': {k: (np.round(np.asarray(v), 4).tolist() if np.ndim(v) else
                        round(float(v), 4)) for k, v in error_indices(OUT_E, P).items()},
    }
    same = [k for k in LABELS if TABLE_3_2[k] == data_map[k]]
    differ = [k for k in LABELS if TABLE_3_2[k] != data_map[k]]
    notes = (f'GD with s_S = s_T = {S}, rho = {LR}, {EPOCHS} epochs from W = 0 (settings not '
             'given in the thesis). Clusters are located by the largest weight in each '
             '(input set >= 0.5) x (output set >= 0.5) block. The Appendix E data map '
             'each In_k to Out_k, while Table 3.2 as printed maps '
             f"{', '.join(f'{k}->{TABLE_3_2[k]}' for k in differ)}: a discrepancy inside the "
             'thesis. Our clusters: '
             f"{', '.join(f'{k}->{v}' for k, v in found.items())}. The data are not an "
             f'exactly solvable system: SSE {sse[-1]:.4f} after {EPOCHS} epochs.')
    rows = [
        verdict('the weight clusters map each input set of the printed Appendix E data to its '
                'output set (largest weight per set block)', data_map, found, agrees_data),
        verdict(f"the clusters follow Table 3.2 as printed for the rules of input sets "
                f"{', '.join(same)}", {k: TABLE_3_2[k] for k in same},
                {k: found[k] for k in same}, all(agrees_table[k] for k in same)),
        verdict(f"the clusters follow Table 3.2 as printed for the rules of input sets "
                f"{', '.join(differ)} (where the table and the Appendix E data disagree)",
                {k: TABLE_3_2[k] for k in differ}, {k: found[k] for k in differ},
                all(agrees_table[k] for k in differ)),
    ]
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agreement(rows),
            'verdicts': rows, 'notes': notes, 'images': ['rules_in_weights.png']}
