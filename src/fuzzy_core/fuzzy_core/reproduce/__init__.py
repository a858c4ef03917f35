"""Reproductions of the thesis' worked examples.

Every module named ``r_*.py`` in this package is a reproduction: it defines
``run(outdir: pathlib.Path) -> dict`` returning a JSON-able dict with at least ``title``,
``claim``, ``figures`` and ``agrees`` (optional ``notes`` and ``images``, PNG file names
written into ``outdir``). :mod:`fuzzy_core.reproduce.cli` discovers and runs them all.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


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
