"""The verdict table of one experiments run, from its ``figures.json`` (for the docs).

    python -m eye_arm_nodes.experiments.summary REPORT_DIR/figures.json

prints Markdown: the run's command and settings, then one row per claim with the thesis
statement (its first sentence) and the verdict.  EXPERIMENTS.md quotes this output for a
named run instead of pasting figures by hand.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import re
import shlex
import sys

__all__ = ['first_sentence', 'render']


def first_sentence(text: str, limit: int = 160) -> str:
    """The first sentence of ``text`` (up to ``limit`` characters), for a table cell.

    A full stop ends a sentence only before a space and an upper-case letter or a
    parenthesis, so ``sec. 6.2`` or ``Fig. 6.30`` does not.

    Examples
    --------
    >>> first_sentence('MAX-MIN (Fig. 6.12) is fast. It cannot interpolate.')
    'MAX-MIN (Fig. 6.12) is fast.'
    >>> first_sentence('a | b')
    'a / b'
    """
    match = re.search(r'(?<!\b[Ff]ig)(?<!\b[Ss]ec)(?<!\b[Ee]q)(?<!\bFigs)(?<!\bsecs)'
                      r'(?<!\beqs)\.\s+(?=[A-Z(])', text)
    out = text[:match.start() + 1] if match else text
    if len(out) > limit:
        out = out[:limit - 3].rstrip() + '...'
    return out.replace('|', '/').replace('\n', ' ')


def _without_out(command: str) -> str:
    """The command without its ``--out DIR`` (where a report went is not a setting)."""
    words = shlex.split(command)
    kept: list[str] = []
    skip = False
    for w in words:
        if skip:
            skip = False
        elif w == '--out':
            skip = True
        elif not w.startswith('--out='):
            kept.append(w)
    return shlex.join(kept)


def _order(exp: dict) -> tuple[float, str]:
    """Report order: by the number that starts the title (figures.json sorts by name)."""
    match = re.match(r'\s*(\d+)', exp.get('title', ''))
    return (float(match.group(1)) if match else float('inf'), exp.get('title', ''))


def render(data: dict) -> str:
    """Markdown verdict table of a run.

    Parameters
    ----------
    data : dict
        The run's ``figures.json`` content.

    Returns
    -------
    str
        The command, the settings and a table ``| experiment | thesis | verdict |``
        followed by the count of each verdict.

    Examples
    --------
    >>> data = {'command': 'experiments --seed 0 --out /tmp/x', 'config': {'seed': 0},
    ...         'experiments': {'coat': {'title': '2. COAT', 'claims': [
    ...             {'claim': 'Raw targets have no solution. More.', 'agree': 'yes'}]}}}
    >>> print(render(data))
    Run: `experiments --seed 0` (settings: seed=0).
    <BLANKLINE>
    | experiment | thesis | verdict |
    |---|---|---|
    | 2. COAT | Raw targets have no solution. | yes |
    <BLANKLINE>
    Verdicts: yes 1.
    """
    for key in ('command', 'config', 'experiments'):
        if key not in data:
            raise ValueError(f'not an experiments figures.json: no {key!r}')
    settings = ', '.join(f'{k}={v}' for k, v in data['config'].items())
    lines = [f'Run: `{_without_out(data["command"])}` (settings: {settings}).', '',
             '| experiment | thesis | verdict |', '|---|---|---|']
    counts: dict[str, int] = {}
    for exp in sorted(data['experiments'].values(), key=_order):
        for c in exp['claims']:
            lines.append(f'| {exp["title"]} | {first_sentence(c["claim"])} | {c["agree"]} |')
            counts[c['agree']] = counts.get(c['agree'], 0) + 1
    lines += ['', 'Verdicts: ' + ', '.join(f'{k} {v}' for k, v in counts.items()) + '.']
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Print the verdict table of a ``figures.json``.

    Parameters
    ----------
    argv : list of str, optional
        ``[path]`` (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 on a bad path or file.
    """
    parser = argparse.ArgumentParser(prog='python -m eye_arm_nodes.experiments.summary',
                                     description='Verdict table of an experiments run.')
    parser.add_argument('figures', help="the run's figures.json")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    path = Path(args.figures)
    try:
        data = json.loads(path.read_text())
        text = render(data)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        sys.stderr.write(f'summary: cannot read {path}: {exc}\n')
        return 2
    sys.stdout.write(text + '\n')
    return 0


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
