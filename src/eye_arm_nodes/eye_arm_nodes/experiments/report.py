"""The experiments' report: ``report.md`` and ``figures.json`` (every number of the report).

The Markdown is generated from the :class:`~eye_arm_nodes.experiments.common.Result`
objects only; each measurement sentence is formatted from the same numbers that go to the
JSON, so the JSON holds every figure of the report.
"""
from __future__ import annotations

import json
from pathlib import Path
import platform

from eye_arm_nodes.cores.memory import atomic_write_bytes, atomic_write_json
from eye_arm_nodes.experiments.common import NO_FIGURE, ExperimentConfig, Result

__all__ = ['write_report']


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
              '|---|---|---|---|---|---|---|']
    for r in results:
        verdicts = [c['agree'] for c in r.claims]
        lines.append(f'| {r.title} | {len(verdicts)} | {verdicts.count("yes")} | '
                     f'{verdicts.count("partly")} | {verdicts.count("no")} | '
                     f'{verdicts.count(NO_FIGURE)} | {r.seconds:.1f} |')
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
    report = out / 'report.md'
    figures = out / 'figures.json'
    atomic_write_json(figures, data)
    atomic_write_bytes(report, '\n'.join(lines).encode())
    return report, figures


def _cpus() -> int:
    import os
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1
