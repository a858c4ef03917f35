"""Sec. 4.3: any Boolean function is one fuzzy neuron with shared weights; XOR in one step.

Thesis claim (sec. 4.3, Tables 4.3-4.4, Fig. 4.7): after the T* preprocessing
``{x1 T x2, x1 T not x2, not x1 T x2, not x1 T not x2}`` a single FNSW learns XOR in one
gradient step (it only has to learn an OR of minterms), and its characteristic for
s = 0.01 is a fuzzy XOR surface.  Every Boolean function follows from its DNF with 0/1
weights, under any fuzzy logic.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np

from fuzzy_core.neurons import STTrainConfig
from fuzzy_core.reproduce import agreement, figure_folder, verdict
from fuzzy_core.shared import (
    SharedWeightLayer,
    boolean_inputs,
    boolean_training_set,
    synthesize_dnf,
)

TITLE = 'Sec. 4.3: XOR learned in one step by one shared-weight neuron'
CLAIM = ('One FNSW learns XOR in one GD step from the T*-preprocessed inputs of Table 4.4; any '
         'Boolean function is an FNSW with 0/1 weights.')

S = 0.01
CRISP = np.array(list(itertools.product((0.0, 1.0), repeat=2)))


def run(outdir: Path) -> dict[str, Any]:
    """Learn XOR in one step, check all 16 two-variable functions, plot the fuzzy XOR.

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
    Z, y = boolean_training_set([0, 1, 1, 0])
    layer = SharedWeightLayer([2, 2], 1, s_T=S, s_S=S, seed=0)
    w_before = layer.weights[:, 0].copy()
    hist = layer.fit(boolean_inputs(CRISP), y, STTrainConfig(epochs=1, lr=0.5))
    out = layer.forward(boolean_inputs(CRISP))[:, 0]
    xor_ok = bool(np.allclose(out, [0, 1, 1, 0], atol=1e-6))
    all16 = 0
    for truth in itertools.product((0, 1), repeat=4):
        terms = [tuple(int(b) for b in f'{i:02b}') for i, t in enumerate(truth) if t]
        got = synthesize_dnf(terms, 2, s=S).forward(boolean_inputs(CRISP))[:, 0]
        all16 += int(np.allclose(got, truth, atol=1e-9))
    g = np.linspace(0, 1, 41)
    G1, G2 = np.meshgrid(g, g, indexing='ij')
    surf = layer.forward(boolean_inputs(np.column_stack([G1.ravel(), G2.ravel()])))
    surf = surf.reshape(G1.shape)
    fig = plt.figure(figsize=(5, 4))
    ax = fig.add_subplot(projection='3d')
    ax.plot_surface(G1, G2, surf, cmap='viridis')
    ax.set(title=f'Fig. 4.7: fuzzy XOR, s = {S}', xlabel='x1', ylabel='x2', zlabel='y')
    fig.tight_layout()
    fig.savefig(outdir / 'fuzzy_xor.png', dpi=90)
    plt.close(fig)
    figures = {
        'training_inputs_table_4_4': Z.tolist(),
        'weights_before': w_before.round(4).tolist(),
        'weights_after_one_step': layer.weights[:, 0].round(6).tolist(),
        'outputs_00_01_10_11': out.round(6).tolist(),
        'sse_before_after': [round(hist.sse[0], 6), float(f'{hist.sse[-1]:.3g}')],
        'boolean_functions_exact_of_16': all16,
        'fuzzy_xor_at_0.5_0.5': round(float(surf[20, 20]), 4),
    }
    notes = ('One step uses rho = 0.5 on the full SSE (rho = 1 with the 1/2 SSE convention): '
             'with crisp inputs the T* inputs are the identity (Table 4.4), so the step lands '
             'exactly on w = (0, 1, 1, 0) from any start. Minterm order here is binary '
             '(not x1 not x2, not x1 x2, x1 not x2, x1 x2), as the columns of Table 4.4.')
    w_after = layer.weights[:, 0]
    rows = [
        verdict('after one GD step the neuron outputs XOR on the crisp inputs (within 1e-6 of '
                'Table 4.3)', [0, 1, 1, 0], out.round(6).tolist(), xor_ok),
        verdict('after one GD step the weights are the printed w1 = w4 = 0, w2 = w3 = 1 '
                '(within 1e-6)', [0, 1, 1, 0], w_after.round(6).tolist(),
                bool(np.allclose(w_after, [0, 1, 1, 0], atol=1e-6))),
        verdict('any Boolean function of two variables is an FNSW with 0/1 weights (its DNF): '
                'exact on the crisp inputs', '16 of 16', f'{all16} of 16', all16 == 16),
    ]
    return {'title': TITLE, 'claim': CLAIM, 'figures': figures, 'agrees': agreement(rows),
            'verdicts': rows, 'notes': notes, 'images': ['fuzzy_xor.png']}
