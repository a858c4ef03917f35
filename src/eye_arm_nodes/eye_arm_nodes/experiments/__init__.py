"""The chapter-6 experiments of the thesis, reproduced in simulation (``experiments`` CLI).

One module per experiment, each with ``run(cfg, out) -> Result``; :mod:`.cli` runs them and
:mod:`.report` writes ``report.md`` and ``figures.json``.
"""
