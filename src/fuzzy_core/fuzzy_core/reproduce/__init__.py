"""Reproductions of the thesis' worked examples.

Every module named ``r_*.py`` in this package is a reproduction: it defines
``run(outdir: pathlib.Path) -> dict`` returning a JSON-able dict with at least ``title``,
``claim``, ``figures`` and ``agrees`` (optional ``notes``, ``images``, PNG file names
written into ``outdir``, and ``verdicts``). :mod:`fuzzy_core.reproduce.cli` discovers and
runs them all.

``verdicts`` is a list of rows made by :func:`verdict`: a claim (whose text names the
threshold), the thesis' printed figure, ours, and one of :data:`VERDICTS`.  A module with
verdicts sets ``agrees`` by :func:`agreement`: False if a row says 'no', True if some row
says 'yes' and none 'no', None when no row can be compared.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

#: A verdict row's possible verdicts: the comparison against the thesis' printed figure
#: ('yes', 'no'), a claim the thesis states without a figure, or a figure the seed copy of
#: the thesis withholds.
VERDICTS: tuple[str, ...] = ('yes', 'no', 'no figure to compare', 'not in the seed copy')

#: What a verdict row's ``thesis`` holds when the thesis prints nothing to compare with.
NO_FIGURE = 'no figure to compare'
NOT_IN_SEED = 'not in the seed copy'


def verdict(claim: str, thesis: Any, ours: Any, ok: bool | None) -> dict[str, Any]:
    """One verdict row of a reproduction.

    Parameters
    ----------
    claim : str
        What is compared, with the threshold in words (e.g. "after one step every element
        is within 1e-4 of Y (the thesis' 'better than 0.0001')").
    thesis : object
        The thesis' printed figure, or :data:`NO_FIGURE` / :data:`NOT_IN_SEED`.
    ours : object
        Our figure (JSON-able).
    ok : bool or None
        Outcome of the comparison; must be None exactly when ``thesis`` is
        :data:`NO_FIGURE` or :data:`NOT_IN_SEED`.

    Returns
    -------
    dict
        ``claim``, ``thesis``, ``ours``, ``verdict``.

    Raises
    ------
    ValueError
        If ``ok`` is given for a row without a thesis figure, or missing for one with it.

    Examples
    --------
    >>> verdict('s lands within 1% of 10', 10.0, 10.02, False)['verdict']
    'no'
    >>> verdict('SSE of example 2', NOT_IN_SEED, 0.5, None)['verdict']
    'not in the seed copy'
    """
    absent = isinstance(thesis, str) and thesis in (NO_FIGURE, NOT_IN_SEED)
    if absent and ok is not None:
        raise ValueError(f'a row whose thesis figure is {thesis!r} cannot have a verdict, '
                         f'got ok={ok!r}')
    if not absent and ok is None:
        raise ValueError('a row with a thesis figure needs ok=True or ok=False')
    word = thesis if absent else ('yes' if ok else 'no')
    return {'claim': claim, 'thesis': thesis, 'ours': ours, 'verdict': word}


def agreement(rows: Sequence[dict[str, Any]]) -> bool | None:
    """A reproduction's overall agreement from its verdict rows.

    Parameters
    ----------
    rows : sequence of dict
        Rows made by :func:`verdict`.

    Returns
    -------
    bool or None
        False if a row says 'no'; True if a row says 'yes' and none 'no'; None if no row
        has a thesis figure to compare with.

    Examples
    --------
    >>> agreement([verdict('a', 1, 1, True), verdict('b', NO_FIGURE, 2, None)])
    True
    >>> agreement([verdict('b', NO_FIGURE, 2, None)]) is None
    True
    """
    words = [r['verdict'] for r in rows]
    if 'no' in words:
        return False
    if 'yes' in words:
        return True
    return None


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
