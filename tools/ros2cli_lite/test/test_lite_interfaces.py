"""Parsing and expansion of interface definitions for ``ros2 interface show``."""

import pytest

from ros2cli_lite import ament, interfaces
from ros2cli_lite.errors import CliError


@pytest.mark.parametrize(('line', 'code', 'nested'), [
    ('# a comment', '', None),
    ('', '', None),
    ('---', '---', None),
    ('float64 x  # metres', 'float64 x', None),
    ('float64[9] k', 'float64[9] k', None),
    ('string<=5 name', 'string<=5 name', None),
    ('Point position', 'Point position', 'pkg/msg/Point'),
    ('Point[] points', 'Point[] points', 'pkg/msg/Point'),
    ('geometry_msgs/Pose[<=3] poses # few', 'geometry_msgs/Pose[<=3] poses',
     'geometry_msgs/msg/Pose'),
    ('builtin_interfaces/Time stamp', 'builtin_interfaces/Time stamp',
     'builtin_interfaces/msg/Time'),
    ('int32 FOO=3 # constant', 'int32 FOO=3', None),
    ('string GREETING="a # b" # c', 'string GREETING="a # b"', None),
    ('float64 x 0', 'float64 x 0', None),
])
def test_parse_line(line, code, nested):
    parsed = interfaces.parse_line(line, 'pkg')
    assert (parsed.code, parsed.nested_type) == (code, nested)


@pytest.fixture
def demo_prefix(tmp_path, monkeypatch):
    index = tmp_path / ament.RESOURCE_INDEX / 'packages'
    index.mkdir(parents=True)
    (index / 'demo_msgs').write_text('')
    msg = tmp_path / 'share' / 'demo_msgs' / 'msg'
    msg.mkdir(parents=True)
    (msg / 'Inner.msg').write_text('# inner comment\nint32 a  # trailing\n\nint32 b\n')
    (msg / 'Outer.msg').write_text('# outer comment\nInner first # the first\nInner[] more\n')
    (msg / 'Loop.msg').write_text('Loop again\n')
    srv = tmp_path / 'share' / 'demo_msgs' / 'srv'
    srv.mkdir(parents=True)
    (srv / 'Ask.srv').write_text('Inner question\n---\nbool ok\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    return tmp_path


def test_show_expands_nested_types_with_tabs(demo_prefix):
    assert interfaces.show_lines('demo_msgs/msg/Outer') == [
        '# outer comment', 'Inner first # the first', '\tint32 a', '\tint32 b',
        'Inner[] more', '\tint32 a', '\tint32 b']


def test_show_comment_modes(demo_prefix):
    assert interfaces.show_lines('demo_msgs/msg/Outer', show_comments=False) == [
        'Inner first', '\tint32 a', '\tint32 b', 'Inner[] more', '\tint32 a', '\tint32 b']
    everything = interfaces.show_lines('demo_msgs/msg/Outer', show_nested_comments=True)
    assert everything[:6] == ['# outer comment', 'Inner first # the first',
                              '\t# inner comment', '\tint32 a  # trailing', '', '\tint32 b']


def test_show_service_two_part_name(demo_prefix):
    assert interfaces.show_lines('demo_msgs/Ask') == [
        'Inner question', '\tint32 a', '\tint32 b', '---', 'bool ok']


def test_show_errors(demo_prefix):
    with pytest.raises(CliError, match='Recursive interface definition'):
        interfaces.show_lines('demo_msgs/msg/Loop')
    with pytest.raises(CliError, match="Could not find the interface 'demo_msgs/Nope'"):
        interfaces.show_lines('demo_msgs/Nope')
    with pytest.raises(CliError, match="Invalid name 'Nope'"):
        interfaces.show_lines('Nope')
    with pytest.raises(CliError, match="Package 'other_msgs' not found"):
        interfaces.show_lines('other_msgs/msg/X')


def test_real_wheel_interface():
    lines = interfaces.show_lines('geometry_msgs/msg/Point32', show_comments=False)
    assert lines == ['float32 x', 'float32 y', 'float32 z']
