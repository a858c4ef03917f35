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


def _imported_roots(path: Path) -> set[str]:
    """Top-level package names a Python file imports (absolute imports only)."""
    import ast
    roots = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            roots.update(alias.name.split('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split('.')[0])
    return roots


#: What each layer may not import (ARCHITECTURE.md): the libraries know no ROS and nothing
#: above them; the nodes' cores know no rclpy.
LAYERS = {
    'src/fuzzy_core/fuzzy_core': {'rclpy', 'eye_arm_nodes', 'rtx_sim', 'apprentice_msgs'},
    'src/rtx_sim/rtx_sim': {'rclpy', 'eye_arm_nodes', 'fuzzy_core', 'apprentice_msgs'},
    'src/eye_arm_nodes/eye_arm_nodes/cores': {'rclpy'},
}


@pytest.mark.parametrize('folder', sorted(LAYERS))
def test_layers_import_nothing_above_them(folder):
    found = {}
    for path in sorted((ROOT / folder).rglob('*.py')):
        bad = _imported_roots(path) & LAYERS[folder]
        if bad:
            found[str(path.relative_to(ROOT))] = sorted(bad)
    assert not found, f'imports across layers: {found}'


def test_the_layer_check_sees_an_import(tmp_path):
    """The check itself: a file importing rclpy inside a function is caught."""
    sample = tmp_path / 'sample.py'
    sample.write_text('def f():\n    from rclpy.node import Node\n    import numpy\n')
    assert _imported_roots(sample) == {'rclpy', 'numpy'}
