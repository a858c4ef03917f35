"""The experiments' report: claim rows, ``report.md`` and ``figures.json``.

Each experiment returns a :class:`Result`: its claim rows (the thesis' claim, our
measurement, a verdict of the framework the thesis reproductions share,
:mod:`fuzzy_core.reproduce.verdicts`) and every number it measured.  The Markdown is
generated from the results only; each measurement sentence is formatted from the same
numbers that go to the JSON, so the JSON holds every figure of the report.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import json
from pathlib import Path
import platform

from eye_arm_nodes.experiments.data import ExperimentConfig
from fuzzy_core.reproduce.verdicts import (
    EXPERIMENT_VERDICTS,
    NO_FIGURE,
    claim_row,
    tally,
    write_report_files,
)

__all__ = ['NO_FIGURE', 'VERDICTS', 'Result', 'write_report']

#: Verdicts of a claim row, in the report's order.
VERDICTS = EXPERIMENT_VERDICTS


@dataclass
class Result:
    """One experiment's outcome, for the report.

    Attributes
    ----------
    name : str
        Short identifier (``--only`` name).
    title : str
        Section title.
    claims : list of dict
        Each ``{'claim', 'measured', 'agree', 'why'}``: the thesis' claim, our measurement
        (text generated from ``figures``), one of :data:`VERDICTS` (``'yes'``,
        ``'partly'``, ``'no'``, or :data:`NO_FIGURE` where the thesis gives nothing to judge
        the measurement by), and why.
    figures : dict
        Every number of the section (goes to ``figures.json``).
    images : list of str
        PNG file names written in the output folder.
    seconds : float
        Wall time of the experiment.
    """

    name: str
    title: str
    claims: list[dict] = field(default_factory=list)
    figures: dict = field(default_factory=dict)
    images: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def claim(self, claim: str, measured: str, agree: str, why: str = '') -> None:
        """Add a claim / measurement / verdict row.

        The row is made by :func:`fuzzy_core.reproduce.verdicts.claim_row`.

        Raises
        ------
        ValueError
            If ``agree`` is not one of :data:`VERDICTS`.
        """
        self.claims.append(claim_row(claim, measured, agree, why))


def _jsonable(obj: object) -> object:
    """Round-trip through JSON to fail early on anything that is not plain data."""
    return json.loads(json.dumps(obj))


def write_report(results: list[Result], cfg: ExperimentConfig, out: Path, command: str,
                 total_seconds: float) -> tuple[Path, Path]:
    """Write ``report.md`` and ``figures.json`` into ``out``.

    Parameters
    ----------
    results : list of Result
        The experiments run, in order.
    cfg : ExperimentConfig
        Settings (recorded in both files).
    out : pathlib.Path
        Output folder (already holds the PNGs).
    command : str
        The command line that made the report.
    total_seconds : float
        Wall time of the whole run.

    Returns
    -------
    tuple of pathlib.Path
        The report and the JSON file.
    """
    config = {k: getattr(cfg, k) for k in cfg.__dataclass_fields__}
    data = {
        'config': config,
        'command': command,
        'total_seconds': round(total_seconds, 1),
        'machine': {'python': platform.python_version(), 'cpus': _cpus()},
        'experiments': {r.name: {'title': r.title, 'seconds': r.seconds, 'claims': r.claims,
                                 'figures': r.figures, 'images': r.images}
                        for r in results},
    }
    data = _jsonable(data)
    lines = ['# Chapter 6 of the thesis in simulation: experiments', '',
             f'Command: `{command}`', '',
             'Settings: ' + ', '.join(f'{k}={v}' for k, v in config.items()) + '.', '']
    if cfg.quick:
        lines += ['**Quick mode**: few poses and epochs; the verdicts below are not '
                  'meaningful, only the machinery is exercised.', '']
    lines += ['| experiment | claims | agree | partly | no | no figure to compare | time (s) |',
              '|---|---|---|---|---|---|---|']  # the columns of VERDICTS
    for r in results:
        count = tally((c['agree'] for c in r.claims), VERDICTS)
        lines.append(f'| {r.title} | {len(r.claims)} | '
                     + ' | '.join(str(count[v]) for v in VERDICTS) + f' | {r.seconds:.1f} |')
    lines.append('')
    for r in results:
        lines += [f'## {r.title}', '', f'Wall time {r.seconds:.1f} s. Numbers: '
                  f'`figures.json` -> `experiments.{r.name}`.', '']
        for c in r.claims:
            lines += [f'- **Thesis**: {c["claim"]}', f'  - **Measured**: {c["measured"]}',
                      f'  - **Agree**: {c["agree"]}']
            if c['why']:
                lines.append(f'  - **Why**: {c["why"]}')
        lines.append('')
        for img in r.images:
            lines += [f'![{img}]({img})', '']
    lines += [f'Total wall time: {data["total_seconds"]:.1f} s on {data["machine"]["cpus"]} '
              'CPU(s).', '']
    return write_report_files(out, data, '\n'.join(lines))


def _cpus() -> int:
    import os
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1
