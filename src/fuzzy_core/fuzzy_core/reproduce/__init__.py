"""Reproductions of the thesis' worked examples.

Every module named ``r_*.py`` in this package is a reproduction: it defines
``run(outdir: pathlib.Path) -> dict`` returning a JSON-able dict with at least ``title``,
``claim``, ``figures`` and ``agrees`` (optional ``notes`` and ``images``, PNG file names
written into ``outdir``). :mod:`fuzzy_core.reproduce.cli` discovers and runs them all.
"""
