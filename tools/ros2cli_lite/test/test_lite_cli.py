"""Parsing, dispatch and error reporting of the ``ros2`` entry point (no DDS needed)."""

import array
import os
import signal
import time

import pytest

from ros2cli_lite import cli
from ros2cli_lite.errors import CliError
from ros2cli_lite.verbs import run


def test_run_keeps_everything_after_the_executable():
    args = cli.build_parser().parse_args(
        ['run', '--prefix', 'gdb -ex run --args', 'pkg', 'exe', '--ros-args', '-p', 'a:=1',
         '-r', 'x:=y', '--params-file', 'f.yaml', '-h'])
    assert (args.package_name, args.executable_name) == ('pkg', 'exe')
    assert args.argv == ['--ros-args', '-p', 'a:=1', '-r', 'x:=y', '--params-file', 'f.yaml',
                         '-h']
    assert args.prefix == 'gdb -ex run --args'


def test_run_command_line(tmp_path, monkeypatch):
    index = tmp_path / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    (index / 'pkg').write_text('')
    exe = tmp_path / 'lib' / 'pkg' / 'exe'
    exe.parent.mkdir(parents=True)
    exe.write_text('#!/bin/sh\n')
    exe.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    args = cli.build_parser().parse_args(['run', '--prefix', 'env A=1', 'pkg', 'exe', 'x'])
    assert run.build_command(args) == ['env', 'A=1', str(exe), 'x']
    args = cli.build_parser().parse_args(['run', '--prefix', '"unclosed', 'pkg', 'exe'])
    with pytest.raises(CliError, match='Invalid --prefix'):
        run.build_command(args)


def test_errors_are_one_line_on_stderr(capsys, monkeypatch):
    monkeypatch.setenv('AMENT_PREFIX_PATH', '/nonexistent')
    assert cli.main(['pkg', 'prefix', 'no_such_pkg']) == 1
    captured = capsys.readouterr()
    assert captured.err == 'Package not found\n'  # ros2pkg's words for `prefix`
    assert cli.main(['pkg', 'executables', 'no_such_pkg']) == 1
    assert capsys.readouterr().err == "Package 'no_such_pkg' not found\n"
    assert captured.out == ''


def test_debug_shows_the_exception(monkeypatch):
    monkeypatch.setenv('AMENT_PREFIX_PATH', '/nonexistent')
    with pytest.raises(CliError):
        cli.main(['--debug', 'pkg', 'prefix', 'no_such_pkg'])


def test_unexpected_exceptions_are_reported_without_traceback(capsys, monkeypatch):
    def boom(args):
        raise RuntimeError('kaputt')
    monkeypatch.setattr('ros2cli_lite.verbs.pkg.list_main', boom)
    assert cli.main(['pkg', 'list']) == 1
    err = capsys.readouterr().err
    assert err == 'Error: RuntimeError: kaputt (run with --debug for a traceback)\n'


def test_command_without_verb_prints_help(capsys):
    assert cli.main(['topic']) == 0
    assert 'echo' in capsys.readouterr().out


def test_usage_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(['topic', 'hz', '/x', '--window', '0'])
    assert info.value.code == 2
    assert 'expected a positive integer' in capsys.readouterr().err


def test_interface_show_via_main(capsys):
    assert cli.main(['interface', 'show', 'std_msgs/msg/String', '--no-comments']) == 0
    assert capsys.readouterr().out == 'string data\n'


def test_echo_formatting():
    from geometry_msgs.msg import Point
    from std_msgs.msg import Float64MultiArray, String

    from ros2cli_lite.msgconv import YamlOptions
    from ros2cli_lite.verbs.topic import format_echo
    opts = YamlOptions()
    assert format_echo(String(data='hi'), opts) == 'data: hi\n---\n'
    assert format_echo(5, opts) == '5\n---\n'
    # a field that is not a message is printed as its Python value (ros2cli's print)
    assert format_echo([1.0, 2.0], opts) == '[1.0, 2.0]\n---\n'
    assert format_echo(array.array('d', [1.0, 2.5]), opts) == "array('d', [1.0, 2.5])\n---\n"
    assert format_echo(b'\x00\x01', opts) == "b'\\x00\\x01'\n---\n"
    assert format_echo(Point(x=1.0), opts, csv=True) == '1.0,0.0,0.0\n'
    assert format_echo(Float64MultiArray(data=[1.0, 2.0, 3.0]), YamlOptions(2), csv=True) == \
        '0,1.0,2.0,...\n'


def test_signals_exit_with_their_number(monkeypatch):
    # ros2cli returns signal.SIGINT on Ctrl-C and signal.SIGTERM on an external shutdown
    def interrupted(args):
        raise KeyboardInterrupt

    def terminated(args):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(30)  # the handler interrupts this at once
        raise AssertionError('SIGTERM did not stop the verb')
    monkeypatch.setattr('ros2cli_lite.verbs.pkg.list_main', interrupted)
    assert cli.main(['pkg', 'list']) == 2
    monkeypatch.setattr('ros2cli_lite.verbs.pkg.list_main', terminated)
    before = signal.getsignal(signal.SIGTERM)
    assert cli.main(['pkg', 'list']) == 15
    assert signal.getsignal(signal.SIGTERM) is before


def test_filter_expressions():
    from ros2cli_lite.verbs.topic import compile_filter
    keep = compile_filter("m.startswith('a') and len(m) > 1")
    assert [keep(x) for x in ('ab', 'a', 'ba')] == [True, False, False]
    assert compile_filter(None) is None and compile_filter('') is None
    with pytest.raises(CliError, match='Invalid --filter expression'):
        compile_filter('m ==')
    with pytest.raises(CliError, match="failed: AttributeError"):
        compile_filter('m.nope')(1)


def test_find_takes_any_type_text():
    from ros2cli_lite.verbs.topic import wanted_type
    assert wanted_type('std_srvs/SetBool', 'srv') == 'std_srvs/srv/SetBool'
    assert wanted_type('std_srvs/srv/SetBool', 'srv') == 'std_srvs/srv/SetBool'
    assert wanted_type('a/b/c/d', 'srv') == 'a/b/c/d'


def test_parity_options_parse():
    parser = cli.build_parser()
    args = parser.parse_args(['service', 'list', '--include-hidden-services'])
    assert args.include_hidden_services
    # the command-level flag is kept when the verb does not repeat it
    args = parser.parse_args(['service', '--include-hidden-services', 'find', 'a/srv/B'])
    assert args.include_hidden_services
    args = parser.parse_args(['topic', 'find', 'a/msg/B', '--include-hidden-topics'])
    assert args.include_hidden_topics
    args = parser.parse_args(['interface', 'package', 'std_msgs', '-m', '-s'])
    assert (args.only_msgs, args.only_srvs, args.only_actions) == (True, True, False)
    args = parser.parse_args(['topic', 'pub', '--stdin', '/x', 'std_msgs/String'])
    assert args.stdin and args.values == '{}'
    with pytest.raises(SystemExit):
        parser.parse_args(['service', 'call', '--stdin', '/x', 'std_srvs/srv/Empty', '{}'])


def test_interface_package_kinds(capsys):
    assert cli.main(['interface', 'package', 'std_srvs', '-s']) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines and all(line.startswith('std_srvs/srv/') for line in lines)
    assert 'std_srvs/srv/SetBool' in lines
    assert cli.main(['interface', 'package', 'no_such_pkg']) == 1
    assert capsys.readouterr().err == "Unknown package 'no_such_pkg'\n"
