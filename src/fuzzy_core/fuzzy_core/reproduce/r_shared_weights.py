"""Sec. 4.2 example 1: the two-input system of Table 4.1 as a 121-input shared-weight layer.

Thesis claim (sec. 4.2, Figs. 4.2-4.6, Tables 4.1-4.2): with 11 points per domain, 11
fuzzy neurons with shared weights (121 synapses each, one per pair of input points)
trained on the 15 rules of Table 4.1 (inputs: the 2-D sets 'In1 AND In2' flattened row by
row; outputs: the 11-point output sets) hold in their weight 'slices' distributed rule
tables that reflect the per-output rule tables of Table 4.2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.neurons import STTrainConfig
from fuzzy_core.reproduce import agreement, figure_folder, verdict
from fuzzy_core.shared import SharedWeightLayer

TITLE = 'Sec. 4.2: two-input system (Table 4.1) in one layer of shared-weight neurons'
CLAIM = ('Weight slices of the 121-input FNSW layer form distributed rule tables that reflect '
         'Table 4.2.')

IN1 = ('N', 'Z', 'P')
OUT5 = ('NB', 'NS', 'Z', 'PS', 'PB')
#: Table 4.1: (In1, In2) -> output.
RULES = {('N', 'NB'): 'NB', ('Z', 'NB'): 'NB', ('P', 'NB'): 'NS',
         ('N', 'NS'): 'NB', ('Z', 'NS'): 'NS', ('P', 'NS'): 'Z',
         ('N', 'Z'): 'NS', ('Z', 'Z'): 'Z', ('P', 'Z'): 'PS',
         ('N', 'PS'): 'Z', ('Z', 'PS'): 'PS', ('P', 'PS'): 'PB',
         ('N', 'PB'): 'PS', ('Z', 'PB'): 'PB', ('P', 'PB'): 'PB'}

S = 0.01
LR = 0.1
EPOCHS = 200
_POINTS = np.arange(11.0)


def memberships() -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Triangular sets on 11 points (our reading of Fig. 4.2, which is not in the text).

    Returns
    -------
    in1 : dict of str to numpy.ndarray
        N, Z, P: centres 0, 5, 10, half-width 5.
    five : dict of str to numpy.ndarray
        NB, NS, Z, PS, PB (In2 and output): centres 0, 2.5, 5, 7.5, 10, half-width 2.5.
    """
    in1 = {name: np.clip(1 - np.abs(_POINTS - c) / 5.0, 0, 1)
           for name, c in zip(IN1, (0.0, 5.0, 10.0), strict=True)}
    five = {name: np.clip(1 - np.abs(_POINTS - c) / 2.5, 0, 1)
            for name, c in zip(OUT5, (0.0, 2.5, 5.0, 7.5, 10.0), strict=True)}
    return in1, five


def training_set() -> tuple[np.ndarray, np.ndarray, np.ndarray, list[tuple[str, str]]]:
    """Class inputs and targets of the 15 rules.

    Returns
    -------
    A : numpy.ndarray, shape (15, 11)
        In1 sets.
    B : numpy.ndarray, shape (15, 11)
        In2 sets.
    Y : numpy.ndarray, shape (15, 11)
        Output sets.
    keys : list of tuple
        (In1, In2) of each row.
    """
    in1, five = memberships()
    keys = list(RULES)
    A = np.array([in1[a] for a, _ in keys])
    B = np.array([five[b] for _, b in keys])
    Y = np.array([five[RULES[k]] for k in keys])
    return A, B, Y, keys


def run(outdir: Path) -> dict[str, Any]:
    """Train the layer and compare its slices with Table 4.2.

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
    A, B, Y, keys = training_set()
    layer = SharedWeightLayer([11, 11], 11, s_T=S, s_S=S, weights=np.zeros((121, 11)))
    hist = layer.fit([A, B], Y, STTrainConfig(epochs=EPOCHS, lr=LR))
    slices = layer.weight_slices()                  # (In1 point, In2 point, output point)
    in1, five = memberships()
    tables = {}
    margins = {}
    raw_margins = {}
    for out in ('NB', 'NS', 'Z'):
        neurons = five[out] >= 0.5
        sl = slices[:, :, neurons].mean(axis=2)
        M = np.array([[sl[np.ix_(in1[a] >= 0.5, five[b] >= 0.5)].max() for a in IN1]
                      for b in OUT5])                # rows In2, columns In1 as Table 4.2
        expected = np.array([[RULES[(a, b)] == out for a in IN1] for b in OUT5])
        tables[out] = {'macro_rows_In2_cols_In1': M.round(3).tolist(),
                       'rule_cells': [f'{b}/{a}' for b in OUT5 for a in IN1
                                      if RULES[(a, b)] == out]}
        margin = float(M[expected].min() - M[~expected].max())
        margins[out] = round(margin, 3)
        raw_margins[out] = margin
    fig, axes = plt.subplots(1, 6, figsize=(15, 2.8))
    for j, ax in enumerate(axes):
        ax.imshow(slices[:, :, j].T, cmap='gray_r', vmin=0, vmax=1, origin='lower')
        ax.set(title=f'neuron {j + 1}', xlabel='In1 point', ylabel='In2 point')
    fig.tight_layout()
    fig.savefig(outdir / 'shared_weights_slices.png', dpi=90)
    plt.close(fig)
    active = int(np.count_nonzero(layer.weights > 0.05))
    figures = {
        'sse_first_last': [round(hist.sse[0], 4), round(hist.sse[-1], 4)],
        'table_4_2_check': tables,
        'margin_rule_cells_minus_other_cells': margins,
        'active_synapses_over_0.05_of_1331': active,
    }
    notes = ('Fig. 4.2 (membership functions) is not in the text: we use triangles on 11 '
             'points (N, Z, P centred at 0, 5, 10; NB..PB at 0, 2.5, 5, 7.5, 10). Settings '
             f'chosen: s_T = s_S = {S} for both T* and the neurons, rho = {LR}, {EPOCHS} '
             'epochs from W = 0. A slice cell is the largest mean weight of the neurons of the '
             'output set over the (In1 >= 0.5) x (In2 >= 0.5) block; agreement means every '
             'rule cell of Table 4.2 is above every other cell. Table 4.2 lost its column '
             'positions in the text copy, so the expected cells are derived from Table 4.1. '
             'The thesis says the relation is (121, 15); with 11 output points it is '
             '(121, 11).')
    rows = [verdict(f'slice of output {out}: every rule cell of Table 4.2 (from Table 4.1) '
                    'holds a larger weight than every other cell (margin > 0)',
                    tables[out]['rule_cells'], {'margin': margins[out]}, raw_margins[out] > 0)
            for out in ('NB', 'NS', 'Z')]
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agreement(rows),
            'verdicts': rows, 'notes': notes, 'images': ['shared_weights_slices.png']}
