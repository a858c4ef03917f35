"""The ament index reader on throw-away prefixes."""

import os
from pathlib import Path
import sys

import pytest

from ros2cli_lite import ament
from ros2cli_lite.errors import CliError


def make_prefix(root: Path, packages: dict[str, list[str]]) -> Path:
    index = root / ament.RESOURCE_INDEX / 'packages'
    index.mkdir(parents=True)
    for package, executables in packages.items():
        (index / package).write_text('')
        lib = root / 'lib' / package
        lib.mkdir(parents=True)
        for name in executables:
            path = lib / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text('#!/bin/sh\n')
            path.chmod(0o755)
    return root


def test_get_prefixes_order_and_fallback(tmp_path):
    env = {'AMENT_PREFIX_PATH': os.pathsep.join(['/a', '', '/b', '/a'])}
    prefixes = ament.get_prefixes(env)
    assert prefixes[:2] == [Path('/a'), Path('/b')]
    has_index = (Path(sys.prefix) / ament.RESOURCE_INDEX).is_dir()
    assert (Path(sys.prefix) in prefixes) == has_index
    env = {'AMENT_PREFIX_PATH': sys.prefix}
    assert ament.get_prefixes(env).count(Path(sys.prefix)) == 1


def test_first_prefix_wins(tmp_path):
    first = make_prefix(tmp_path / 'one', {'pkg': ['a']})
    second = make_prefix(tmp_path / 'two', {'pkg': ['b'], 'other': []})
    packages = ament.get_packages([first, second])
    assert packages == {'pkg': first, 'other': second}
    assert ament.get_package_prefix('other', [first, second]) == second


def test_executables_are_executable_files_sorted_and_skip_hidden(tmp_path):
    prefix = make_prefix(tmp_path, {'pkg': ['zeta', 'alpha', 'sub/beta', '.hidden/gamma']})
    (prefix / 'lib' / 'pkg' / 'data.txt').write_text('not executable')
    paths = ament.get_executables('pkg', [prefix])
    assert [p.relative_to(prefix / 'lib' / 'pkg').as_posix() for p in paths] == [
        'alpha', 'zeta', 'sub/beta']


def test_find_executable(tmp_path):
    prefix = make_prefix(tmp_path, {'pkg': ['talker', 'listener'], 'empty': []})
    assert ament.find_executable('pkg', 'talker', [prefix]).name == 'talker'
    with pytest.raises(CliError) as info:
        ament.find_executable('pkg', 'nope', [prefix])
    assert info.value.message == (
        "No executable found: package 'pkg' has no executable 'nope' (it has: listener, "
        'talker)')
    with pytest.raises(ament.PackageNotFoundError) as info:
        ament.find_executable('missing', 'x', [prefix])
    assert info.value.message == "Package 'missing' not found"
    with pytest.raises(CliError, match='it has: none'):
        ament.find_executable('empty', 'x', [prefix])


def test_multiple_executables(tmp_path):
    prefix = make_prefix(tmp_path, {'pkg': ['a/tool', 'b/tool']})
    with pytest.raises(CliError, match='Multiple executables found:\n- .*a/tool\n- .*b/tool'):
        ament.find_executable('pkg', 'tool', [prefix])


def test_interfaces_and_files(tmp_path):
    prefix = make_prefix(tmp_path, {'demo_msgs': []})
    index = prefix / ament.RESOURCE_INDEX / 'rosidl_interfaces'
    index.mkdir(parents=True)
    (index / 'demo_msgs').write_text(
        'msg/Thing.idl\nmsg/Thing.msg\nsrv/Ask.idl\nsrv/Ask.srv\naction/Go.idl\nbogus\n')
    (prefix / 'share' / 'demo_msgs' / 'msg').mkdir(parents=True)
    (prefix / 'share' / 'demo_msgs' / 'msg' / 'Thing.msg').write_text('int32 a\n')
    assert ament.get_interfaces('demo_msgs', [prefix]) == {
        'msg': ['Thing'], 'srv': ['Ask'], 'action': ['Go']}
    assert ament.get_interface_file('demo_msgs', 'msg', 'Thing', [prefix]).read_text() == \
        'int32 a\n'
    with pytest.raises(CliError, match="Could not find the interface 'demo_msgs/srv/Ask'"):
        ament.get_interface_file('demo_msgs', 'srv', 'Ask', [prefix])
    with pytest.raises(ValueError, match="kind must be one of msg, srv, action, got 'idl'"):
        ament.get_interface_file('demo_msgs', 'idl', 'Thing', [prefix])
