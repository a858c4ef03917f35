"""One linter configuration for the whole workspace (ruff, numpy docstring convention)."""
from __future__ import annotations

from pathlib import Path
import shutil
import subprocess

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which('ruff') is None, reason='ruff is not installed')
def test_ruff_is_clean():
    targets = [p for p in ('src', 'tests', 'bench', 'tools', 'scripts') if (ROOT / p).exists()]
    result = subprocess.run(['ruff', 'check', '--no-cache', *targets], cwd=ROOT,
                            capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
