#!/usr/bin/env python3
"""Mend the ROS 2 PyPI wheels so that colcon can build interface packages against them.

This is the one documented place for the wheel quirks found on these machines (see the
README, section "ROS 2 from PyPI wheels"):

1. The exported CMake files under ``<venv>/share`` name the wheel builder's Python
   (``/opt/python/cp311-cp311/include/python3.11`` and its numpy include directory).
   They are rewritten to this interpreter's include directory and this venv's numpy.
2. The ament index ``parent_prefix_path`` entries name the builder's prefix
   (``/opt/python/cp311-cp311``); they are rewritten to the venv prefix.

The script is idempotent: a second run finds nothing to change and says so. It prints
the number of files changed. Missing build-side wheels (ament_package, the ament_cmake_*
family, python_cmake_module, rosidl_core_generators) are installed by the set-up script from
``requirements/ros-jazzy-build.txt``; this script only checks that they are present.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path
import re
import sys
import sysconfig
import tempfile

BUILDER_PREFIX = '/opt/python/cp311-cp311'
BUILDER_PY_INCLUDE = re.compile(re.escape(BUILDER_PREFIX) + r'/include/python3\.\d+')
BUILDER_NUMPY_INCLUDE = re.compile(
    re.escape(BUILDER_PREFIX) + r'/lib/python3\.\d+/site-packages/numpy/_core/include')
REQUIRED_SHARE = (
    'ament_cmake', 'ament_cmake_core', 'ament_cmake_python', 'ament_package',
    'python_cmake_module', 'rosidl_core_generators', 'rosidl_default_generators',
    'rosidl_generator_py',
)


def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix='.' + path.name + '.')
    try:
        with os.fdopen(fd, 'w') as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, path.stat().st_mode & 0o7777)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def mend(prefix: Path, py_include: str, numpy_include: str) -> list[Path]:
    """Rewrite builder paths under ``prefix/share``; return the files changed."""
    changed: list[Path] = []
    share = prefix / 'share'
    candidates = list(share.glob('*/cmake/*.cmake'))
    candidates += list((share / 'ament_index' / 'resource_index' / 'parent_prefix_path').glob('*'))
    for path in candidates:
        if not path.is_file():
            continue
        text = path.read_text()
        if BUILDER_PREFIX not in text:
            continue
        new = BUILDER_NUMPY_INCLUDE.sub(numpy_include, text)
        new = BUILDER_PY_INCLUDE.sub(py_include, new)
        new = new.replace(BUILDER_PREFIX, str(prefix))
        if new != text:
            _atomic_write(path, new)
            changed.append(path)
    return changed


def main(argv: list[str] | None = None) -> int:
    """Check the build wheels, mend the venv, print what changed; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--prefix', default=sys.prefix, help='venv prefix (default: this one)')
    args = parser.parse_args(argv)
    prefix = Path(args.prefix).resolve()
    missing = [name for name in REQUIRED_SHARE if not (prefix / 'share' / name).is_dir()]
    if missing:
        print('mend_ros_wheels: missing build wheels in ' + str(prefix) + ': ' +
              ', '.join(missing), file=sys.stderr)
        return 1
    import numpy
    changed = mend(prefix, sysconfig.get_paths()['include'], numpy.get_include())
    print(f'mend_ros_wheels: {len(changed)} file(s) rewritten'
          + ('' if changed else ' (already mended)'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
