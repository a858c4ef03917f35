"""Reproductions of the thesis' worked examples.

Every module named ``r_*.py`` in this package is a reproduction: it defines
``run(outdir: pathlib.Path) -> dict`` returning a JSON-able dict with at least ``title``,
``claim``, ``figures`` and ``agrees`` (optional ``notes``, ``images``, PNG file names
written into ``outdir``, and ``verdicts``). :mod:`fuzzy_core.reproduce.cli` discovers and
runs them all.

``verdicts`` is a list of rows made by :func:`verdict`: a claim (whose text names the
threshold), the thesis' printed figure, ours, and one of :data:`VERDICTS`.  A module with
verdicts sets ``agrees`` by :func:`agreement`: False if a row says 'no', True if some row
says 'yes' and none 'no', None when no row can be compared.  Rows, verdict words and the
report files come from :mod:`fuzzy_core.reproduce.verdicts`, the framework that the
chapter-6 experiments of ``eye_arm_nodes`` share.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fuzzy_core.reproduce.verdicts import (
    NO_FIGURE,
    NOT_IN_SEED,
    REPRODUCTION_VERDICTS,
    agreement,
    verdict,
)

__all__ = ['NOT_IN_SEED', 'NO_FIGURE', 'VERDICTS', 'agreement', 'figure_folder', 'verdict']

#: A verdict row's possible verdicts: the comparison against the thesis' printed figure
#: ('yes', 'no'), a claim the thesis states without a figure, or a figure the seed copy of
#: the thesis withholds (the shared vocabulary is in :mod:`fuzzy_core.reproduce.verdicts`).
VERDICTS: tuple[str, ...] = REPRODUCTION_VERDICTS


def figure_folder(outdir: object) -> tuple[Path, Any]:
    """Make the output folder of a reproduction and give pyplot on the Agg backend.

    Parameters
    ----------
    outdir : path-like
        Folder for the reproduction's PNG files; made if missing.

    Returns
    -------
    tuple of (pathlib.Path, module)
        The folder and ``matplotlib.pyplot`` (imported here, so that importing a
        reproduction does not load matplotlib).

    Examples
    --------
    >>> import tempfile
    >>> folder, plt = figure_folder(Path(tempfile.mkdtemp()) / 'figures')
    >>> folder.is_dir(), plt.get_backend().lower()
    (True, 'agg')
    """
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    folder = Path(outdir)
    folder.mkdir(parents=True, exist_ok=True)
    return folder, plt
