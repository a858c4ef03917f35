"""Command line: run every thesis reproduction and write ``report.md`` and ``figures.json``.

Usage::

    reproduce --out DIR [--only NAME [--only NAME ...]] [--list]

Modules are discovered, not listed: every ``r_*.py`` of :mod:`fuzzy_core.reproduce`.
``--only`` accepts a module name with or without the ``r_`` prefix.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import importlib
import json
import logging
import math
import os
from pathlib import Path
import pkgutil
import time
import traceback
from typing import Any

from fuzzy_core.reproduce.verdicts import (
    NO,
    NO_FIGURE,
    REPRODUCTION_VERDICTS,
    YES,
    agreement,
    check_verdict,
    markdown_cell,
    tally,
    write_report_files,
)

_LOG = logging.getLogger(__name__)

REQUIRED_KEYS = ('title', 'claim', 'figures', 'agrees')
#: A reproduction's overall word when it raised.
ERROR = 'ERROR'


def discover() -> list[str]:
    """List the reproduction module names (``r_*``) of this package, sorted.

    Returns
    -------
    list of str
        Module names without the package prefix.

    Examples
    --------
    >>> 'r_posture' in discover()
    True
    """
    from fuzzy_core import reproduce

    return sorted(m.name for m in pkgutil.iter_modules(reproduce.__path__)
                  if m.name.startswith('r_') and not m.ispkg)


def _jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and paths to JSON types; NaN/inf to strings."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else repr(v)
    if isinstance(value, Path):
        return str(value)
    if value is None or isinstance(value, str):
        return value
    return repr(value)


def _select(names: list[str], only: Sequence[str] | None) -> list[str]:
    """Filter module names by ``--only`` values (with or without the ``r_`` prefix)."""
    if not only:
        return names
    wanted = []
    for o in only:
        for part in o.split(','):
            part = part.strip()
            if not part:
                continue
            key = part if part.startswith('r_') else 'r_' + part
            if key not in names:
                raise ValueError(f'unknown reproduction {part!r}; available: '
                                 f'{", ".join(n[2:] for n in names)}')
            if key not in wanted:
                wanted.append(key)
    return wanted


def _check_verdicts(name: str, res: dict[str, Any]) -> None:
    """Check a result's verdict rows and that ``agrees`` follows from them."""
    rows = res.get('verdicts')
    if rows is None:
        return
    if not isinstance(rows, list) or not rows:
        raise TypeError(f'{name}.run verdicts must be a non-empty list of rows')
    for i, row in enumerate(rows):
        if not isinstance(row, dict) or set(row) != {'claim', 'thesis', 'ours', 'verdict'}:
            raise KeyError(f'{name}.run verdict row {i} must have the keys claim, thesis, '
                           f'ours and verdict')
        try:
            check_verdict(row['verdict'], REPRODUCTION_VERDICTS)
        except ValueError:
            raise ValueError(f'{name}.run verdict row {i} says {row["verdict"]!r}; accepted: '
                             f'{list(REPRODUCTION_VERDICTS)}') from None
    expected = agreement(rows)
    if res['agrees'] is not expected:
        raise ValueError(f'{name}.run says agrees={res["agrees"]!r} but its verdict rows give '
                         f'{expected!r}')


def _agree_word(r: dict[str, Any]) -> str:
    """'ERROR', 'yes', 'no' or 'no figure to compare' for a result."""
    if 'error' in r:
        return ERROR
    if r.get('agrees') is None:
        return NO_FIGURE
    return YES if r.get('agrees') is True else NO


def run_all(outdir: Path, only: Sequence[str] | None = None) -> dict[str, dict]:
    """Run the selected reproductions and write ``report.md`` and ``figures.json``.

    Parameters
    ----------
    outdir : pathlib.Path
        Output folder (created if needed); PNG files are written there by the modules.
    only : sequence of str, optional
        Names to run (default: all discovered).

    Returns
    -------
    dict
        ``{module name: result dict}``; a module that raised gets
        ``{'error': traceback text, 'agrees': False}``.

    Raises
    ------
    ValueError
        If a name in ``only`` is unknown.

    Examples
    --------
    >>>     >>> res = run_all(Path(tempfile.mkdtemp()), only=['posture'])
    >>> res['r_posture']['agrees']
    True
    """
    os.environ.setdefault('MPLBACKEND', 'Agg')
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    names = _select(discover(), only)
    results: dict[str, dict] = {}
    for name in names:
        t0 = time.perf_counter()
        try:
            mod = importlib.import_module(f'fuzzy_core.reproduce.{name}')
            res = mod.run(outdir)
            if not isinstance(res, dict):
                raise TypeError(f'{name}.run must return a dict, got {type(res).__name__}')
            missing = [k for k in REQUIRED_KEYS if k not in res]
            if missing:
                raise KeyError(f'{name}.run result lacks keys {missing}')
            _check_verdicts(name, res)
            res = _jsonable(res)
        except Exception:  # noqa: BLE001 - one failing reproduction must not stop the rest
            _LOG.exception('reproduction %s failed', name)
            res = {'title': name, 'claim': '', 'figures': {}, 'agrees': False,
                   'error': traceback.format_exc()}
        res['seconds'] = round(time.perf_counter() - t0, 3)
        results[name] = res
        _LOG.info('%s: agrees=%s (%.2f s)', name, res.get('agrees'), res['seconds'])
    write_report_files(outdir, results, render_report(results))
    return results


def _fmt_figures(figures: Any, depth: int = 0) -> list[str]:
    """Render a figures dict as nested markdown bullets (compact JSON for leaves)."""
    lines = []
    pad = '  ' * depth
    if isinstance(figures, dict):
        for k, v in figures.items():
            if isinstance(v, dict) and v:
                lines.append(f'{pad}- **{k}**:')
                lines.extend(_fmt_figures(v, depth + 1))
            else:
                lines.append(f'{pad}- **{k}**: `{json.dumps(v)}`')
    else:
        lines.append(f'{pad}- `{json.dumps(figures)}`')
    return lines


def render_report(results: dict[str, dict]) -> str:
    """Markdown report: one section per reproduction (claim, figures, agreement, images).

    Parameters
    ----------
    results : dict
        Output of :func:`run_all`.

    Returns
    -------
    str
        The report text.

    Examples
    --------
    >>> txt = render_report({'r_x': {'title': 'X', 'claim': 'c', 'figures': {'a': 1},
    ...                              'agrees': True}})
    >>> '## X' in txt and 'Agreement: yes' in txt
    True
    """
    words = [_agree_word(r) for r in results.values()]
    count = tally(words, (YES, NO, NO_FIGURE, ERROR))
    tail = []
    if count[NO]:
        tail.append(f'{count[NO]} differ')
    if count[NO_FIGURE]:
        tail.append(f'{count[NO_FIGURE]} have no thesis figure to compare')
    if count[ERROR]:
        tail.append(f'{count[ERROR]} raised')
    out = ['# Thesis reproductions', '',
           f'{count[YES]} of {len(results)} reproductions agree with the thesis'
           + (f" ({', '.join(tail)})" if tail else '') + '.', '',
           'A reproduction agrees when every verdict row that has a thesis figure says yes; '
           "a row's threshold is the thesis' own figure, named in its claim.", '',
           '| reproduction | agrees | seconds |', '|---|---|---|']
    for (name, r), word in zip(results.items(), words, strict=True):
        out.append(f"| {name} | {word} | {r.get('seconds', '')} |")
    out.append('')
    for name, r in results.items():
        out += [f"## {r.get('title', name)}", '', f'Module: `{name}`', '',
                f"**Thesis claim.** {r.get('claim', '')}", '']
        if 'error' in r:
            out += ['**Agreement: ERROR** (the reproduction raised)', '', '```',
                    r['error'].rstrip(), '```', '']
            continue
        if r.get('verdicts'):
            out += ['**Verdicts.**', '', '| claim | thesis | ours | verdict |',
                    '|---|---|---|---|']
            out += [f"| {markdown_cell(v['claim'])} | {markdown_cell(v['thesis'])} | "
                    f"{markdown_cell(v['ours'])} | "
                    f"{v['verdict']} |" for v in r['verdicts']]
            out.append('')
        out += ['**Our figures.**', '']
        out += _fmt_figures(r.get('figures', {}))
        out += ['', f'**Agreement: {_agree_word(r)}**', '']
        if r.get('notes'):
            out += [f"Notes: {r['notes']}", '']
        for img in r.get('images', []) or []:
            out += [f'![{img}]({img})', '']
    return '\n'.join(out) + '\n'


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``reproduce`` console script.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 if every selected reproduction ran (agreeing or not), 1 if one raised,
        2 for a usage error.

    Examples
    --------
    >>> import contextlib, io
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     rc = main(['--list'])
    >>> rc
    0
    """
    parser = argparse.ArgumentParser(prog='reproduce',
                                     description='Run the thesis reproductions.')
    parser.add_argument('--out', type=Path, default=Path('reproduce_out'),
                        help='output folder for report.md, figures.json and PNGs')
    parser.add_argument('--only', action='append', metavar='NAME',
                        help='run only this reproduction (repeatable, or comma-separated)')
    parser.add_argument('--list', action='store_true', help='list reproductions and exit')
    parser.add_argument('-v', '--verbose', action='store_true', help='log progress')
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format='%(levelname)s %(name)s: %(message)s')
    names = discover()
    if args.list:
        for n in names:
            print(n[2:])
        return 0
    try:
        results = run_all(args.out, args.only)
    except ValueError as exc:
        parser.print_usage()
        print(f'reproduce: error: {exc}')
        return 2
    for name, r in results.items():
        status = {ERROR: 'ERROR', YES: 'agrees', NO: 'DIFFERS',
                  NO_FIGURE: 'no figure'}[_agree_word(r)]
        print(f'{name[2:]:<28} {status:<9} {r.get("seconds", 0):7.2f} s')
        for v in r.get('verdicts') or []:
            print(f'    {v["verdict"]:<20} {v["claim"]}')
    print(f'report: {args.out / "report.md"}')
    return 1 if any('error' in r for r in results.values()) else 0


if __name__ == '__main__':  # pragma: no cover
    raise SystemExit(main())
