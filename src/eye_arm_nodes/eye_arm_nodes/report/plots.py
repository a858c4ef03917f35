"""The one plotting module of the reports: weight maps, outputs, curves, bars, tracking.

Both the main job's report (:mod:`eye_arm_nodes.report.run_report`) and the chapter-6
experiments (:mod:`eye_arm_nodes.experiments`) draw with these functions, so their pictures
follow one convention:

* a weight map (or an eye image) is a grey picture with dark = high (the thesis'
  convention, Figs. 6.9, 6.11, 6.14); a signed map (classic weights, RBF gradients, a
  difference) is red for positive and blue for negative, on a scale symmetric about 0;
  maps have no ticks and a colour bar each;
* outputs are drawn against their targets, one row of panels per model or condition and
  one column per joint, titled ``'<title>: <joint>'``, normalised commands on the axes;
* errors are in the report units of :func:`rtx_sim.commands.joint_unit` (deg, z in mm);
* every figure is a PNG at :data:`DPI` dots per inch (matplotlib's Agg backend).
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rtx_sim import commands  # noqa: E402

__all__ = [
    'DPI',
    'draw_map',
    'plot_bars',
    'plot_history',
    'plot_learning_curve',
    'plot_maps',
    'plot_outputs',
    'plot_outputs_against_targets',
    'plot_tracking',
    'plot_weight_grid',
    'save',
]

#: Resolution of every report figure (dots per inch).
DPI = 100


def save(fig: Any, path: str | Path) -> None:
    """Lay out ``fig``, write it as a PNG at :data:`DPI` and close it."""
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def draw_map(fig: Any, ax: Any, values: np.ndarray, title: str,
             signed: bool | None = None, value_range: tuple[float, float] | None = None
             ) -> None:
    """Draw one weight map or eye image on ``ax`` (the convention of the module).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (for the colour bar).
    ax : matplotlib.axes.Axes
        The panel.
    values : numpy.ndarray, shape (rows, cols)
        The map.
    title : str
        Panel title.
    signed : bool, optional
        Draw as signed (red positive, blue negative, symmetric about 0); default: when a
        value is negative.
    value_range : tuple of float, optional
        Fixed (low, high) of an unsigned map (e.g. (0, 1) for fuzzy weights); default: the
        map's own range.

    Raises
    ------
    ValueError
        If ``values`` is not a 2-D array of finite numbers.
    """
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or not np.all(np.isfinite(v)):
        raise ValueError(f'a map must be a 2-D array of finite numbers, got shape {v.shape}')
    if signed is None:
        signed = bool(v.min() < 0)
    if signed:
        top = np.abs(v).max()
        im = ax.imshow(v, cmap='RdBu_r', interpolation='nearest', vmin=-top, vmax=top)
    else:
        low, high = value_range if value_range is not None else (None, None)
        im = ax.imshow(v, cmap='gray_r', interpolation='nearest', vmin=low, vmax=high)
    ax.set_title(title, fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)


def plot_maps(maps: list[tuple[str, np.ndarray]], shape: tuple[int, int], path: str | Path,
              cols: int = 4) -> None:
    """Weight maps or images as pictures, ``cols`` panels a row (:func:`draw_map`).

    Parameters
    ----------
    maps : list of (title, values (rows * cols,))
        One map per panel; signed when a value is negative.
    shape : tuple of int
        (rows, cols) of the eye.
    path : str or pathlib.Path
        PNG file.
    cols : int
        Panels per row.
    """
    n = len(maps)
    if n == 0:
        raise ValueError('plot_maps needs at least one map')
    ncol = min(cols, n)
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 2.7 * nrow), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.axis('off')
    for ax, (title, values) in zip(axes.ravel(), maps, strict=False):
        draw_map(fig, ax, np.asarray(values, dtype=float).reshape(shape), title)
    save(fig, path)


def plot_weight_grid(rows: list[tuple[str, np.ndarray, bool]], joints: Sequence[str],
                     cols: int, path: str | Path, suptitle: str = '') -> None:
    """Weight maps of several models, one row per model and one column per joint.

    Parameters
    ----------
    rows : list of (name, weights (m, n), fuzzy)
        Each model's weights (one column per joint); fuzzy weights are drawn on [0, 1],
        the others as signed maps (:func:`draw_map`).
    joints : sequence of str
        The n joint names.
    cols : int
        Eye columns: each weight column is shown as ``m / cols`` rows (two master views
        are stacked, the first on top).
    path : str or pathlib.Path
        PNG file.
    suptitle : str
        Figure title.
    """
    n_j = len(joints)
    fig, axes = plt.subplots(len(rows), n_j, figsize=(3.2 * n_j, 2.6 * len(rows)),
                             squeeze=False)
    for r, (name, weights, fuzzy) in enumerate(rows):
        w = np.asarray(weights)
        for c, joint in enumerate(joints):
            draw_map(fig, axes[r][c], w[:, c].reshape(-1, cols), f'{name}: {joint}',
                     signed=not fuzzy, value_range=(0.0, 1.0) if fuzzy else None)
    if suptitle:
        fig.suptitle(suptitle, fontsize=9)
    save(fig, path)


def _joint_panels(n_rows: int, joints: Sequence[str]) -> tuple[Any, Any]:
    """A figure of ``n_rows`` x ``len(joints)`` output panels."""
    return plt.subplots(n_rows, len(joints), figsize=(4.2 * len(joints), 2.6 * n_rows),
                        squeeze=False)


def plot_outputs(panels: list[tuple[str, np.ndarray, np.ndarray]], joints: Sequence[str],
                 path: str | Path) -> None:
    """Outputs and targets in example order, as the thesis draws them (Figs. 6.6-6.8).

    Parameters
    ----------
    panels : list of (title, targets (p, n), outputs (p, n))
        Normalised commands, one row of panels each.
    joints : sequence of str
        Output names.
    path : str or pathlib.Path
        PNG file.
    """
    fig, axes = _joint_panels(len(panels), joints)
    for r, (title, target, out) in enumerate(panels):
        for j, name in enumerate(joints):
            ax = axes[r][j]
            k = np.arange(len(target))
            ax.plot(k, target[:, j], 'o-', color='k', ms=3, lw=0.8, label='target')
            ax.plot(k, out[:, j], 'x--', color='tab:red', ms=4, lw=0.8, label='output')
            ax.set_ylim(-0.05, 1.05)
            ax.set_title(f'{title}: {name}', fontsize=9)
            ax.set_xlabel('example', fontsize=8)
            ax.set_ylabel('command (normalised)', fontsize=8)
            if r == 0 and j == 0:
                ax.legend(fontsize=7)
    save(fig, path)


def plot_outputs_against_targets(panels: list[tuple[str, dict[str, tuple[np.ndarray,
                                                                          np.ndarray]]]],
                                 joints: Sequence[str], path: str | Path) -> None:
    """Outputs over targets (one point per example, the diagonal is exact), train and test.

    Parameters
    ----------
    panels : list of (title, {which: (targets (p, n), outputs (p, n))})
        Normalised commands of each set (``'train'`` small dots, ``'test'`` circles), one
        row of panels per title.
    joints : sequence of str
        Output names.
    path : str or pathlib.Path
        PNG file.
    """
    fig, axes = _joint_panels(len(panels), joints)
    for r, (title, sets) in enumerate(panels):
        for c, joint in enumerate(joints):
            ax = axes[r][c]
            for which, (target, out) in sets.items():
                ax.plot(target[:, c], out[:, c], '.' if which == 'train' else 'o',
                        ms=3 if which == 'train' else 5, label=which, alpha=0.8)
            ax.plot([0, 1], [0, 1], 'k-', lw=0.5)
            ax.set_ylim(-0.05, 1.05)
            ax.set_title(f'{title}: {joint}', fontsize=9)
            ax.set_xlabel('target (normalised)', fontsize=8)
            ax.set_ylabel('output (normalised)', fontsize=8)
            if r == 0 and c == 0:
                ax.legend(fontsize=7)
    save(fig, path)


def plot_bars(groups: dict[str, dict[str, float]], ylabel: str, path: str | Path,
              title: str = '') -> None:
    """Grouped bar chart: ``groups[group][series] = value``.

    Parameters
    ----------
    groups : dict
        Outer keys on the x axis, inner keys are the bars.
    ylabel : str
        Axis label.
    path : str or pathlib.Path
        PNG file.
    title : str
        Figure title.
    """
    names = list(groups)
    series = list(dict.fromkeys(s for g in groups.values() for s in g))
    width = 0.8 / max(1, len(series))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.3 * len(names) * max(1, len(series)) / 2),
                                    3.4))
    x = np.arange(len(names))
    for i, s in enumerate(series):
        ax.bar(x + i * width - 0.4 + width / 2, [groups[g].get(s, np.nan) for g in names],
               width, label=s)
    ax.set_xticks(x)
    ax.set_xticklabels(names, fontsize=8)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    save(fig, path)


def plot_learning_curve(rows: list[dict], goals: dict[str, float], path: str | Path,
                        title: str, against_master: bool = True) -> None:
    """Held-out RMSE per joint against the number of training pairs, with the goals.

    Parameters
    ----------
    rows : list of dict
        :func:`eye_arm_nodes.experiments.scoring.learning_curve` rows.
    goals : dict
        ``{joint: goal}`` (deg, z in mm); drawn as dotted lines.
    path : str or pathlib.Path
        PNG file.
    title : str
        Figure title.
    against_master : bool
        Also draw the error against the master's posture (dashed) and the floor.
    """
    joints = rows[0]['joints']
    n = [r['train_pairs'] for r in rows]
    fig, axes = plt.subplots(1, len(joints), figsize=(3.4 * len(joints), 3.0), squeeze=False)
    for j, (ax, name) in enumerate(zip(axes[0], joints, strict=True)):
        ax.plot(n, [r['test'][j] for r in rows], 'o-', label='test, vs commands')
        ax.plot(n, [r['cv5'][j] for r in rows], 's:', label='5-fold CV (train)')
        if against_master:
            ax.plot(n, [r['test_vs_master'][j] for r in rows], 'o--',
                    label='test, vs posture')
            ax.plot(n, [r['floor'][j] for r in rows], 'x', color='grey',
                    label='floor (imitation error)')
        if name in goals:
            ax.axhline(goals[name], color='k', lw=0.8, ls=':', label='goal')
        ax.set_xscale('log', base=2)
        ax.set_xticks(n)
        ax.set_xticklabels([str(v) for v in n])
        ax.set_xlabel('training pairs')
        ax.set_ylabel(f'RMSE ({commands.joint_unit(name)})')
        ax.set_title(name, fontsize=9)
        ax.set_ylim(bottom=0)
        if j == 0:
            ax.legend(fontsize=6)
    fig.suptitle(title, fontsize=9)
    save(fig, path)


def plot_live_learning(curves: dict[str, tuple[np.ndarray, np.ndarray]],
                       joints: Sequence[str], folds: int, path: str | Path) -> None:
    """The live learning curve: running CV RMSE per joint against the examples learned.

    Parameters
    ----------
    curves : dict
        ``{model kind: (n, rmse)}``: examples learned, shape (p,), and the cross-validated
        RMSE in report units (deg, z in mm), shape (p, joints).
    joints : sequence of str
        Joint names (one panel each).
    folds : int
        Folds of the cross-validation (for the axis label).
    path : str or pathlib.Path
        PNG file.
    """
    fig, axes = plt.subplots(1, len(joints), figsize=(3.6 * len(joints), 3.0), squeeze=False)
    for j, (ax, name) in enumerate(zip(axes[0], joints, strict=True)):
        for kind, (n, rmse) in curves.items():
            ax.plot(n, np.asarray(rmse)[:, j], '.-' if len(n) < 30 else '-', ms=3, lw=1,
                    label=kind)
        ax.set_xlabel('training examples learned')
        ax.set_ylabel(f'{folds}-fold CV RMSE ({commands.joint_unit(name)})')
        ax.set_title(name, fontsize=9)
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        if j == 0:
            ax.legend(fontsize=6)
    fig.suptitle('Learning online during the watch', fontsize=9)
    save(fig, path)


def plot_history(histories: dict[str, list[float]], path: str | Path) -> bool:
    """Training curves of the models that iterate (Fig. 6.5); False when there is none.

    Parameters
    ----------
    histories : dict
        ``{model: training RMSE (normalised) after each epoch}``.
    path : str or pathlib.Path
        PNG file (not written when no model has more than one epoch).

    Returns
    -------
    bool
        Whether the figure was written.
    """
    curves = {k: v for k, v in histories.items() if len(v) > 1}
    if not curves:
        return False
    fig, ax = plt.subplots(figsize=(5, 3))
    for kind, values in curves.items():
        ax.semilogy(np.arange(1, len(values) + 1), values, label=kind)
    ax.set_xlabel('epoch')
    ax.set_ylabel('training RMSE (normalised)')
    ax.legend(fontsize=7)
    ax.grid(True, which='both', alpha=0.3)
    save(fig, path)
    return True


def plot_tracking(tracks: dict[str, tuple[np.ndarray, np.ndarray]],
                  segments: list[tuple[str, float, float]], joints: Sequence[str],
                  path: str | Path) -> None:
    """Postures over time in the follow and repeat segments (angles in deg, z normalised).

    Parameters
    ----------
    tracks : dict
        ``{label: (times (s), normalised commands (t, n))}``; a label containing
        ``'replayed'`` is drawn only inside the ``'repeat'`` segment, where it is the
        reference.
    segments : list of (name, start, end)
        Time windows (s) shaded and labelled (``'follow'`` green, others orange).
    joints : sequence of str
        Output names.
    path : str or pathlib.Path
        PNG file.
    """
    fig, axes = plt.subplots(len(joints), 1, figsize=(8, 2.2 * len(joints)), squeeze=False)
    t0 = min((start for _, start, _ in segments), default=0.0)
    repeat = next(((start, end) for name, start, end in segments if name == 'repeat'), None)
    for c, joint in enumerate(joints):
        ax = axes[c][0]
        scale = commands.joint_span(joint) if joint != 'z' else 1.0
        for name, (t, cmd) in tracks.items():
            keep = np.ones(len(t), bool)
            if 'replayed' in name and repeat is not None:
                keep = (t >= repeat[0]) & (t <= repeat[1])
            ax.plot(t[keep] - t0, cmd[keep, c] * scale, label=name, lw=1)
        for name, start, end in segments:
            ax.axvspan(start - t0, end - t0, alpha=0.08,
                       color='tab:green' if name == 'follow' else 'tab:orange')
            ax.text(start - t0, ax.get_ylim()[1], name, fontsize=7, va='top')
        unit = commands.joint_unit(joint) if joint != 'z' else 'normalised'
        ax.set_ylabel(f'{joint} ({unit})', fontsize=8)
        ax.set_xlim(min((s for _, s, _ in segments), default=t0) - t0 - 1,
                    max((e for _, _, e in segments), default=t0) - t0 + 1)
        if c == 0:
            ax.legend(fontsize=7, loc='lower right')
    axes[-1][0].set_xlabel('time (s)')
    save(fig, path)
