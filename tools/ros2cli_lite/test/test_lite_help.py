"""``ros2 --help`` and ``ros2 <command> -h`` in ros2cli's layout (ros2cli/cli.py, command/)."""

from __future__ import annotations

import pytest

from ros2cli_lite import cli


def _help(capsys, monkeypatch, *argv: str) -> list[str]:
    monkeypatch.setenv('COLUMNS', '80')
    with pytest.raises(SystemExit) as info:
        cli.main([*argv, '--help'])
    assert info.value.code == 0
    return capsys.readouterr().out.split('\n')


def test_top_level_help_has_ros2clis_layout(capsys, monkeypatch):
    lines = _help(capsys, monkeypatch)
    # as ros2cli prints it at 80 columns: the usage wraps before the commands' metavar
    assert lines[0] == 'usage: ros2 [-h] [--use-python-default-buffering]'
    assert lines[1] == '            Call `ros2 <command> -h` for more detailed usage. ...'
    assert lines[2:4] == ['', 'ros2 is an extensible command-line tool for ROS 2.']
    assert '  --use-python-default-buffering' in lines
    start = lines.index('Commands:')
    end = lines.index('', start)
    commands = lines[start + 1:end]
    # one line per command, sorted, names padded to the longest ('interface') plus two
    assert [c.split()[0] for c in commands] == [
        'action', 'bag', 'daemon', 'doctor', 'interface', 'launch', 'node', 'param', 'pkg',
        'run', 'service', 'topic', 'wtf']
    assert commands[0] == '  action     Various action related sub-commands'
    assert commands[-1] == '  wtf        Use `wtf` as alias to `doctor`'
    assert lines[end + 1] == '  Call `ros2 <command> -h` for more detailed usage.'
    assert not any('--debug' in line or '--version' in line for line in lines)


def test_command_help_lists_its_verbs(capsys, monkeypatch):
    lines = _help(capsys, monkeypatch, 'bag')
    assert lines[0] == ('usage: ros2 bag [-h] Call `ros2 bag <command> -h` for more detailed '
                        'usage. ...')
    assert 'Various rosbag related sub-commands' in lines
    start = lines.index('Commands:')
    assert lines[start + 1:start + 4] == [
        '  info    Print information about a bag to the screen',
        '  play    Play back ROS data from a bag',
        '  record  Record ROS data to a bag']
    assert lines[start + 5] == '  Call `ros2 bag <command> -h` for more detailed usage.'


def test_verb_parsers_get_their_one_line_description(capsys, monkeypatch):
    lines = _help(capsys, monkeypatch, 'topic', 'echo')
    assert 'Output messages from a topic' in lines


def test_debug_and_version_still_work(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(['--version'])
    assert info.value.code == 0
    assert capsys.readouterr().out.startswith('ros2cli_lite ')
