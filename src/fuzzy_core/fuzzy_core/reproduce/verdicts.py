"""One claim/verdict/report framework for the thesis reproductions and the experiments.

Both reports judge our figures against the thesis in rows of the same kind: a claim whose
text names its threshold, what the thesis says (a printed figure, or nothing to compare
with), what we measured, and a verdict word from one vocabulary:

* ``'yes'`` / ``'no'``: the comparison with the thesis' figure holds or fails;
* ``'partly'``: of a claim with several parts, some hold and some fail (experiments);
* ``'no figure to compare'``: the thesis states the claim without a figure to judge by;
* ``'not in the seed copy'``: the thesis has a figure that the seed copy withholds.

The reproductions (:mod:`fuzzy_core.reproduce`) make rows with :func:`verdict` (keys
``claim``, ``thesis``, ``ours``, ``verdict``); the chapter-6 experiments
(``eye_arm_nodes.experiments``) with :func:`claim_row` (keys ``claim``, ``measured``,
``agree``, ``why``).  Both reports count the words with :func:`tally`, escape table cells
with :func:`markdown_cell` and write ``figures.json`` and ``report.md`` with
:func:`write_report_files`.  This module imports nothing beyond the standard library and
:mod:`fuzzy_core.atomic`, so the experiments can use it without loading the reproductions.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
import json
from pathlib import Path
from typing import Any

from fuzzy_core.atomic import atomic_write_text

__all__ = [
    'ABSENT',
    'ALL_VERDICTS',
    'EXPERIMENT_VERDICTS',
    'NO',
    'NOT_IN_SEED',
    'NO_FIGURE',
    'PARTLY',
    'REPRODUCTION_VERDICTS',
    'YES',
    'agreement',
    'check_verdict',
    'claim_row',
    'markdown_cell',
    'tally',
    'verdict',
    'verdict_word',
    'write_report_files',
]

YES = 'yes'
PARTLY = 'partly'
NO = 'no'
#: The verdict (and the ``thesis`` entry) of a row whose thesis statement gives no figure.
NO_FIGURE = 'no figure to compare'
#: The verdict (and the ``thesis`` entry) of a row whose figure the seed copy withholds.
NOT_IN_SEED = 'not in the seed copy'

#: Every verdict word, in report order.
ALL_VERDICTS: tuple[str, ...] = (YES, PARTLY, NO, NO_FIGURE, NOT_IN_SEED)
#: The words that say there is nothing to compare with (no comparison was made).
ABSENT: tuple[str, ...] = (NO_FIGURE, NOT_IN_SEED)
#: Verdicts of a reproduction's row: a single comparison against a printed figure.
REPRODUCTION_VERDICTS: tuple[str, ...] = (YES, NO, NO_FIGURE, NOT_IN_SEED)
#: Verdicts of an experiment's claim row, in the experiments report's column order.
EXPERIMENT_VERDICTS: tuple[str, ...] = (YES, PARTLY, NO, NO_FIGURE)


def check_verdict(word: object, accepted: Sequence[str] = ALL_VERDICTS,
                  what: str = 'verdict') -> str:
    """Return ``word`` if it is one of ``accepted``, else raise a ``ValueError`` saying so.

    Parameters
    ----------
    word : object
        The verdict to check.
    accepted : sequence of str
        The words allowed here (default :data:`ALL_VERDICTS`); each must be a word of
        :data:`ALL_VERDICTS`.
    what : str
        Name of the checked value in the error message.

    Returns
    -------
    str
        ``word``.

    Raises
    ------
    ValueError
        If ``word`` is not accepted, or ``accepted`` holds a word outside the vocabulary.

    Examples
    --------
    >>> check_verdict('partly', EXPERIMENT_VERDICTS)
    'partly'
    >>> check_verdict('partly', REPRODUCTION_VERDICTS)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: verdict must be one of ('yes', 'no', ...), got 'partly'
    """
    unknown = [w for w in accepted if w not in ALL_VERDICTS]
    if unknown:
        raise ValueError(f'accepted verdicts {unknown} are not in {ALL_VERDICTS}')
    if not isinstance(word, str) or word not in accepted:
        raise ValueError(f'{what} must be one of {tuple(accepted)}, got {word!r}')
    return word


def verdict_word(thesis: Any, ok: bool | None) -> str:
    """The verdict of one comparison against the thesis' figure.

    Parameters
    ----------
    thesis : object
        The thesis' printed figure, or :data:`NO_FIGURE` / :data:`NOT_IN_SEED`.
    ok : bool or None
        Outcome of the comparison; must be None exactly when ``thesis`` is one of
        :data:`ABSENT`.

    Returns
    -------
    str
        ``'yes'``, ``'no'``, or the absent word itself.

    Raises
    ------
    ValueError
        If ``ok`` is given for a row without a thesis figure, or missing for one with it.

    Examples
    --------
    >>> verdict_word(0.5, True), verdict_word(0.5, False), verdict_word(NO_FIGURE, None)
    ('yes', 'no', 'no figure to compare')
    """
    absent = isinstance(thesis, str) and thesis in ABSENT
    if absent and ok is not None:
        raise ValueError(f'a row whose thesis figure is {thesis!r} cannot have a verdict, '
                         f'got ok={ok!r}')
    if not absent and ok is None:
        raise ValueError('a row with a thesis figure needs ok=True or ok=False')
    return thesis if absent else (YES if ok else NO)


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
        Outcome of the comparison (:func:`verdict_word`).

    Returns
    -------
    dict
        ``claim``, ``thesis``, ``ours``, ``verdict``.

    Raises
    ------
    ValueError
        As :func:`verdict_word`.

    Examples
    --------
    >>> verdict('s lands within 1% of 10', 10.0, 10.02, False)['verdict']
    'no'
    >>> verdict('SSE of example 2', NOT_IN_SEED, 0.5, None)['verdict']
    'not in the seed copy'
    """
    return {'claim': claim, 'thesis': thesis, 'ours': ours,
            'verdict': verdict_word(thesis, ok)}


def claim_row(claim: str, measured: str, agree: str, why: str = '') -> dict[str, str]:
    """One claim row of an experiment: the thesis' claim, our measurement, the verdict.

    Parameters
    ----------
    claim : str
        The thesis' claim, with the threshold it is judged by.
    measured : str
        Our measurement (text formatted from the experiment's figures).
    agree : str
        One of :data:`EXPERIMENT_VERDICTS`.
    why : str
        Why that verdict.

    Returns
    -------
    dict
        ``claim``, ``measured``, ``agree``, ``why``.

    Raises
    ------
    ValueError
        If ``agree`` is not one of :data:`EXPERIMENT_VERDICTS`.

    Examples
    --------
    >>> claim_row('error below 3 deg', 'shoulder 2.1 deg', 'yes')['agree']
    'yes'
    """
    check_verdict(agree, EXPERIMENT_VERDICTS, 'agree')
    return {'claim': claim, 'measured': measured, 'agree': agree, 'why': why}


def agreement(rows: Iterable[dict[str, Any]], key: str = 'verdict') -> bool | None:
    """Overall agreement from verdict rows.

    Parameters
    ----------
    rows : iterable of dict
        Rows made by :func:`verdict` (or :func:`claim_row` with ``key='agree'``).
    key : str
        The key that holds each row's verdict.

    Returns
    -------
    bool or None
        False if a row says 'no'; True if a row says 'yes' and none 'no'; None if no row
        says either ('partly' and the absent words count for neither).

    Examples
    --------
    >>> agreement([verdict('a', 1, 1, True), verdict('b', NO_FIGURE, 2, None)])
    True
    >>> agreement([verdict('b', NO_FIGURE, 2, None)]) is None
    True
    """
    words = [r[key] for r in rows]
    if NO in words:
        return False
    if YES in words:
        return True
    return None


def tally(words: Iterable[str], order: Sequence[str] = ALL_VERDICTS) -> dict[str, int]:
    """How many times each verdict word occurs, in ``order`` (zeros included).

    Parameters
    ----------
    words : iterable of str
        Verdict words (or other labels, such as a report's 'ERROR').
    order : sequence of str
        The labels to count, in the order of the result.

    Returns
    -------
    dict
        ``{label: count}`` for every label of ``order``.

    Raises
    ------
    ValueError
        If a word is not one of ``order``: it would go uncounted.

    Examples
    --------
    >>> tally(['yes', 'no', 'yes'], EXPERIMENT_VERDICTS)
    {'yes': 2, 'partly': 0, 'no': 1, 'no figure to compare': 0}
    """
    words = list(words)
    stray = sorted({w for w in words if w not in order})
    if stray:
        raise ValueError(f'verdicts {stray} are not among the counted {tuple(order)}')
    return {label: words.count(label) for label in order}


def markdown_cell(value: Any) -> str:
    r"""A Markdown table cell: strings as they are, other values as compact JSON.

    Examples
    --------
    >>> markdown_cell('a | b'), markdown_cell([1, 2.5])
    ('a \\| b', '[1, 2.5]')
    """
    text = value if isinstance(value, str) else json.dumps(value)
    return text.replace('|', '\\|').replace('\n', ' ')


def write_report_files(outdir: str | Path, figures: Any, markdown: str) -> tuple[Path, Path]:
    r"""Write ``figures.json`` (indented, sorted keys) and ``report.md`` atomically.

    Parameters
    ----------
    outdir : path-like
        An existing folder.
    figures : object
        Plain JSON data: every number of the report.
    markdown : str
        The report's text, written as it is.

    Returns
    -------
    tuple of pathlib.Path
        The report and the JSON file.

    Raises
    ------
    TypeError
        If ``figures`` is not plain JSON data (nothing is written then).

    Examples
    --------
    >>> import tempfile
    >>> report, data = write_report_files(tempfile.mkdtemp(), {'b': 1, 'a': [2]}, '# R')
    >>> data.read_text()
    '{\n  "a": [\n    2\n  ],\n  "b": 1\n}\n'
    """
    outdir = Path(outdir)
    text = json.dumps(figures, indent=2, sort_keys=True) + '\n'
    report, data = outdir / 'report.md', outdir / 'figures.json'
    atomic_write_text(data, text)
    atomic_write_text(report, markdown)
    return report, data
