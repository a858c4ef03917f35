"""Unit tests of the wheel-mode launch runner: every tag, substitution and refusal, on small
hand-written files, and the package's 2D/3D launch files (the graph's one definition, which
bringup and the main job start through graph_spec) against a hand-written table of the graph.
"""
from __future__ import annotations

import os
from pathlib import Path
from types import SimpleNamespace

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import pytest
import yaml

from eye_arm_nodes.supervision import launch_files as lf
from eye_arm_nodes.supervision.graph_spec import GraphOptions, apprentice_graph


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def xml(folder: Path, body: str, name: str = 'test.launch.xml') -> Path:
    return write(folder, name, f'<launch>\n{body}\n</launch>\n')


def params_of(spec) -> dict:
    """The parameters the node gets: its file's section for its fully qualified name."""
    if spec.params_file is None:
        return {}
    content = yaml.safe_load(Path(spec.params_file).read_text())
    fqn = spec.remaps['__ns'].rstrip('/') + '/' + spec.name
    return content[fqn]['ros__parameters']


def load(path, tmp_path, **arguments):
    return lf.load_launch(path, arguments, tmp_path / 'run')


def refused(path, tmp_path, match, **arguments):
    with pytest.raises(lf.LaunchFileError, match=match) as info:
        load(path, tmp_path, **arguments)
    return str(info.value)


# ---------------------------------------------------------------------------- tags
def test_node_attributes(tmp_path):
    path = xml(tmp_path, '  <node pkg="eye_arm_nodes" exec="camera" name="cam" '
               'namespace="eyes" args="--fast \'a b\'" output="log" respawn="true" '
               'respawn_delay="2.5"/>\n'
               '  <node pkg="eye_arm_nodes" exec="recorder" name="rec"/>\n'
               '  <node pkg="eye_arm_nodes" exec="tinman" name="tm" on_exit="shutdown"/>')
    cam, rec, tm = load(path, tmp_path)
    assert (cam.name, cam.executable, cam.package, cam.namespace) == \
        ('cam', 'camera', 'eye_arm_nodes', '/eyes')
    assert cam.arguments() == ['--fast', 'a b', '--ros-args', '-r', '__node:=cam',
                               '-r', '__ns:=/eyes']
    assert (cam.output, cam.respawn, cam.warm_spare, cam.respawn_delay, cam.required) == \
        ('log', True, True, 2.5, False)
    assert cam.where == f'{path}:2'
    # no on_exit: the graph goes on when it exits (launch's default); no namespace: the root
    assert (rec.required, rec.respawn, rec.namespace, rec.params_file) == \
        (False, False, '/', None)
    assert (tm.required, tm.respawn) == (True, False)


def test_on_exit_shutdown_acts_on_a_respawning_node_too(tmp_path):
    # the real launch runs a node's on_exit actions on every exit (launch.actions.
    # ExecuteLocal), so with both the launch ends at the first death: nothing is respawned
    path = xml(tmp_path, '  <node pkg="eye_arm_nodes" exec="camera" name="cam" '
               'respawn="true" on_exit="shutdown"/>')
    cam, = load(path, tmp_path)
    assert (cam.required, cam.respawn, cam.warm_spare) == (True, False, False)


@pytest.mark.parametrize('scenario', ['2d', '3d'])
@pytest.mark.parametrize('respawn', ['false', 'true'])
def test_the_scenario_files_either_respawn_or_end_the_launch(tmp_path, scenario, respawn):
    share = Path(__file__).resolve().parents[1] / 'launch'
    nodes = load(share / f'apprentice_{scenario}.launch.xml', tmp_path, respawn=respawn,
                 use_sim_time='true', record='true', record_file=str(tmp_path / 'bag'),
                 visualize='true')
    optional = {'recorder', 'arm_state_publisher'}
    supervised = [n for n in nodes if n.name not in optional]
    assert len(supervised) == (7 if scenario == '2d' else 9)
    assert len({n.name for n in nodes}) == len(nodes)
    for node in supervised:
        assert (node.respawn, node.required) == ((True, False) if respawn == 'true'
                                                 else (False, True)), node.name
    for node in nodes:
        if node.name in optional:
            assert (node.respawn, node.required) == (False, False), node.name


def test_param_values_are_typed_as_launch_ros_types_them(tmp_path):
    path = xml(tmp_path, '  <node pkg="p" exec="e" name="n">\n'
               '    <param name="f" value="1.5"/><param name="i" value="3"/>\n'
               '    <param name="b" value="true"/><param name="s" value="abc"/>\n'
               '    <param name="l" value="[1, 2]"/><param name="ls" value="[a, b]"/>\n'
               '    <param name="forced" value="12" type="str"/>\n'
               '    <param name="empty" value=""/>\n'
               '    <param name="nested.deep" value="0.5"/>\n'
               '  </node>')
    params = params_of(load(path, tmp_path)[0])
    assert params == {'f': 1.5, 'i': 3, 'b': True, 's': 'abc', 'l': [1, 2], 'ls': ['a', 'b'],
                      'forced': '12', 'empty': '', 'nested': {'deep': 0.5}}
    assert isinstance(params['f'], float) and isinstance(params['i'], int)


def test_param_files_and_inline_values_apply_in_the_order_written(tmp_path):
    write(tmp_path, 'p.yaml', '/**:\n  ros__parameters: {a: 1, b: 1, c: 1}\n'
          '/ns/*:\n  ros__parameters: {b: 2}\n'
          '/ns/n:\n  ros__parameters: {c: 3}\n'
          '/other/n:\n  ros__parameters: {a: 99}\n')
    path = xml(tmp_path, '  <node pkg="p" exec="e" name="n" namespace="ns">\n'
               '    <param name="a" value="7"/><param name="c" value="7"/>\n'
               f'    <param from="{tmp_path}/p.yaml"/>\n'
               '    <param name="c" value="8"/>\n'
               '  </node>')
    # a=7 inline, then the file (wildcards /** and /ns/*, the exact section) sets a=1, b=2,
    # c=3; the last inline c=8 wins; /other/n is another node's
    assert params_of(load(path, tmp_path)[0]) == {'a': 1, 'b': 2, 'c': 8}


def test_remap_and_env(tmp_path):
    path = xml(tmp_path, '  <set_env name="A" value="1"/>\n'
               '  <unset_env name="HOME"/>\n'
               '  <node pkg="p" exec="e" name="n">\n'
               '    <remap from="image" to="/cam/image_raw"/>\n'
               '    <env name="B" value="2"/>\n'
               '  </node>')
    spec = load(path, tmp_path)[0]
    assert spec.remaps == {'__ns': '/', 'image': '/cam/image_raw'}
    assert spec.arguments()[-2:] == ['-r', 'image:=/cam/image_raw']
    assert (spec.env, spec.unset_env) == ({'A': '1', 'B': '2'}, ('HOME',))
    # the supervisor gives the process its environment without the unset variables
    env = lf.LaunchGraph([spec])._environment(SimpleNamespace(spec=spec))
    assert env['A'] == '1' and env['B'] == '2' and 'HOME' not in env
    assert env['PATH'] == os.environ['PATH']


def test_args_lets_and_their_defaults(tmp_path):
    path = xml(tmp_path, '  <arg name="who" default="world" description="whom to greet"/>\n'
               '  <arg name="must" description="no default"/>\n'
               '  <let name="greeting" value="hello $(var who)"/>\n'
               '  <node pkg="p" exec="e" name="n">\n'
               '    <param name="g" value="$(var greeting)"/>\n'
               '    <param name="m" value="$(arg must)"/>\n'
               '    <param name="d" value="$(var nothing fallback)"/>\n'
               '  </node>')
    assert params_of(load(path, tmp_path, must='x')[0]) == \
        {'g': 'hello world', 'm': 'x', 'd': 'fallback'}
    assert params_of(load(path, tmp_path, must='x', who='you')[0])['g'] == 'hello you'
    message = refused(path, tmp_path, "required launch argument 'must'")
    assert message.startswith(f'{path}:3: ') and 'must:=VALUE' in message


def test_groups_scope_configurations_namespaces_and_environment(tmp_path):
    path = xml(tmp_path, '  <let name="x" value="outer"/>\n'
               '  <push-ros-namespace namespace="top"/>\n'
               '  <group>\n'
               '    <let name="x" value="inner"/>\n'
               '    <set_env name="E" value="in"/>\n'
               '    <push-ros-namespace namespace="sub"/>\n'
               '    <node pkg="p" exec="e" name="a"><param name="x" value="$(var x)"/></node>\n'
               '    <group><push-ros-namespace namespace="/abs"/>\n'
               '      <node pkg="p" exec="e" name="b" namespace="rel"/></group>\n'
               '  </group>\n'
               '  <node pkg="p" exec="e" name="c"><param name="x" value="$(var x)"/></node>\n'
               '  <group scoped="false"><let name="x" value="leaked"/></group>\n'
               '  <node pkg="p" exec="e" name="d" namespace="/own">'
               '<param name="x" value="$(var x)"/></node>')
    a, b, c, d = load(path, tmp_path)
    assert [s.namespace for s in (a, b, c, d)] == ['/top/sub', '/abs/rel', '/top', '/own']
    assert [params_of(s)['x'] for s in (a, c, d)] == ['inner', 'outer', 'leaked']
    assert (a.env, c.env) == ({'E': 'in'}, {})


def test_include_with_args_relative_path_and_unscoped_configurations(tmp_path):
    (tmp_path / 'sub').mkdir()
    xml(tmp_path / 'sub', '  <arg name="name"/>\n  <arg name="rate" default="1.0"/>\n'
        '  <node pkg="p" exec="e" name="$(var name)">'
        '<param name="rate" value="$(var rate)"/></node>', 'part.launch.xml')
    path = xml(tmp_path, '  <push-ros-namespace namespace="robot"/>\n'
               '  <include file="sub/part.launch.xml"><arg name="name" value="one"/></include>\n'
               '  <include file="$(dirname)/sub/part.launch.xml">\n'
               '    <arg name="name" value="two"/><arg name="rate" value="2.0"/>\n'
               '  </include>\n'
               '  <node pkg="p" exec="e" name="after"><param name="n" value="$(var name)"/>'
               '</node>')
    one, two, after = load(path, tmp_path)
    assert [(s.name, s.namespace) for s in (one, two)] == [('one', '/robot'), ('two', '/robot')]
    assert params_of(one) == {'rate': 1.0} and params_of(two) == {'rate': 2.0}
    # as in launch, an include sets its arguments in the including scope
    assert params_of(after) == {'n': 'two'}
    missing = xml(tmp_path, '  <include file="sub/part.launch.xml"/>', 'missing.launch.xml')
    message = refused(missing, tmp_path, "required launch argument 'name'")
    assert message.startswith(f'{tmp_path / "sub" / "part.launch.xml"}:2: ')


def test_conditions(tmp_path):
    path = xml(tmp_path, '  <arg name="on" default="true"/>\n'
               '  <node pkg="p" exec="e" name="a" if="$(var on)"/>\n'
               '  <node pkg="p" exec="e" name="b" unless="$(var on)"/>\n'
               '  <group if="0"><node pkg="p" exec="e" name="c"/></group>\n'
               '  <let name="x" value="set" if="False"/>\n'
               '  <node pkg="p" exec="e" name="d"><param name="x" value="$(var x unset)"/></node>')
    assert [s.name for s in load(path, tmp_path)] == ['a', 'd']
    assert params_of(load(path, tmp_path)[1]) == {"x": "unset"}
    assert [s.name for s in load(path, tmp_path, on='false')] == ['b', 'd']
    refused(path, tmp_path, r"attribute 'if' of <node> must be true, false, 1 or 0, "
            r"got 'maybe'", on='maybe')


# ---------------------------------------------------------------------------- substitutions
def test_substitutions(tmp_path, monkeypatch):
    monkeypatch.setenv('LF_TEST_SET', 'from env')
    monkeypatch.delenv('LF_TEST_UNSET', raising=False)
    path = xml(tmp_path, '  <let name="which" value="a"/>\n  <let name="a" value="A!"/>\n'
               '  <node pkg="p" exec="e" name="n">\n'
               '    <param name="env" value="$(env LF_TEST_SET)"/>\n'
               '    <param name="env_default" value="$(env LF_TEST_UNSET \'x y\')"/>\n'
               '    <param name="optenv" value="x$(optenv LF_TEST_UNSET)y"/>\n'
               '    <param name="share" value="$(find-pkg-share eye_arm_nodes)"/>\n'
               '    <param name="prefix" value="$(find-pkg-prefix eye_arm_nodes)/lib"/>\n'
               '    <param name="dir" value="$(dirname)"/>\n'
               '    <param name="nested" value="$(var $(var which))"/>\n'
               '    <param name="dollar" value="5$ and $x"/>\n'
               '  </node>')
    params = params_of(load(path, tmp_path)[0])
    assert params == {'env': 'from env', 'env_default': 'x y', 'optenv': 'xy',
                      'share': get_package_share_directory('eye_arm_nodes'),
                      'prefix': get_package_prefix('eye_arm_nodes') + '/lib',
                      'dir': str(tmp_path), 'nested': 'A!', 'dollar': '5$ and $x'}


def test_set_env_is_seen_by_env_substitutions(tmp_path, monkeypatch):
    monkeypatch.setenv('LF_TEST_SET', 'outside')
    path = xml(tmp_path, '  <set_env name="LF_TEST_SET" value="inside"/>\n'
               '  <node pkg="p" exec="e" name="n"><param name="v" value="$(env LF_TEST_SET)"/>'
               '</node>\n'
               '  <unset_env name="LF_TEST_SET"/>\n'
               '  <node pkg="p" exec="e" name="m"><param name="v" '
               'value="$(env LF_TEST_SET gone)"/></node>')
    n, m = load(path, tmp_path)
    assert (params_of(n), params_of(m)) == ({'v': 'inside'}, {'v': 'gone'})


def test_parse_substitutions_structure():
    parts = lf.parse_substitutions("a$(env X 'q $(var y)')b")
    assert parts[0] == 'a' and parts[2] == 'b'
    sub = parts[1]
    assert sub.name == 'env' and sub.args[0] == ['X']
    assert sub.args[1][0] == 'q ' and sub.args[1][1].name == 'var'
    for bad, what in (('$(var x', 'not closed'), ('$( x)', 'needs a name'),
                      ("$(env 'x)", 'not closed')):
        with pytest.raises(ValueError, match=what):
            lf.parse_substitutions(bad)


# ---------------------------------------------------------------------------- refusals
@pytest.mark.parametrize('body, line, match', [
    ('  <node pkg="p" exec="e" name="n"/>\n  <executable cmd="ls"/>', 3,
     r'unsupported tag <executable>'),
    ('  <node pkg="p" exec="e" name="n" launch-prefix="gdb"/>', 2,
     r"unsupported attribute 'launch-prefix' of <node>; accepted: pkg, exec"),
    ('\n  <let name="x" value="$(eval 1+1)"/>', 3,
     r"attribute 'value' of <let>: unsupported substitution \$\(eval\) \(\$\(eval\) would "
     r'run Python code'),
    ('  <node pkg="p" exec="e" name="n">\n    <param name="a" value="$(command ls)"/>\n'
     '  </node>', 3, r'unsupported substitution \$\(command\)'),
    ('  <node pkg="p" exec="e" name="n">\n    <remap from="a"/>\n  </node>', 3,
     r"<remap> needs the attribute 'to'"),
    ('  <node pkg="p" exec="e" name="n">\n    <arg name="a"/>\n  </node>', 3,
     r'unsupported tag <arg> inside <node>; accepted there: param, remap, env'),
    ('  <node pkg="p" exec="e"/>', 2, r'<node> needs a name in wheel mode'),
    ('  <node pkg="p" exec="e" name="n"/>\n  <node pkg="p" exec="f" name="n"/>', 3,
     r"a second node named 'n' \(the first at .*:2\)"),
    ('  <node pkg="p" exec="e" name="n" respawn="yes"/>', 2,
     r"attribute 'respawn' of <node> must be true, false, 1 or 0, got 'yes'"),
    ('  <node pkg="p" exec="e" name="n" output="file"/>', 2,
     r"'output' of <node> must be one of screen, log, both"),
    ('  <node pkg="p" exec="e" name="n"><param name="a" value="{x: 1}"/></node>', 2,
     r'parameter values must be a bool, int, float, str or a non-empty list'),
    ('  <node pkg="p" exec="e" name="n"><param from="/nonexistent/p.yaml"/></node>', 2,
     r'parameter file /nonexistent/p.yaml does not exist'),
    ('  <node pkg="p" exec="e" name="n"><param name="a" value="$(env LF_NO_SUCH_VAR)"/>'
     '</node>', 2, r"environment variable 'LF_NO_SUCH_VAR' does not exist"),
    ('  <let name="a" value="$(var nope)"/>', 2, r"launch configuration 'nope' does not exist"),
    # launch's grammar takes one space before each argument (the real launch refuses these)
    ('  <arg name="x" default="1"/>\n  <let name="a" value="$(var  x)"/>', 3,
     r'\$\(var \.\.\. at column 1: one space between its name and each argument'),
    ('  <arg name="x" default="1"/>\n  <node pkg="p" exec="e" name="n" if="$(var\n    x)"/>',
     3, r'one space between its name and each argument'),
    ('  <arg name="x" default="1"/>\n  <let name="a" value="$(var x )"/>', 3,
     r'and none before the \)'),
    ('  <let name="a" value="$(find-pkg-share no_such_package_xyz)"/>', 2,
     r"package 'no_such_package_xyz' not found"),
    ('  <include file="nowhere.launch.xml"/>', 2, r'included launch file .* does not exist'),
    ('  <node pkg="p" exec="e" name="bad name"/>', 2, r'valid ROS node name'),
    ('  <node pkg="p" exec="e" name="n">\n  </nod>', 3, r'not well-formed XML'),
])
def test_refusals_name_the_problem_the_file_and_the_line(tmp_path, body, line, match):
    path = xml(tmp_path, body)
    message = refused(path, tmp_path, match)
    assert message.startswith(f'{path}:{line}: '), message


def test_refusals_before_any_node(tmp_path):
    path = xml(tmp_path, '  <arg name="a" default="1"/>\n  <node pkg="p" exec="e" name="n"/>')
    refused(path, tmp_path, r'unknown launch argument\(s\) b; the file declares: a', b='2')
    with pytest.raises(lf.LaunchFileError, match=r'does not exist'):
        load(tmp_path / 'none.launch.xml', tmp_path)
    other = write(tmp_path, 'x.launch.py', 'print(1)\n')
    with pytest.raises(lf.LaunchFileError, match=r'Python launch files need the real launch'):
        load(other, tmp_path)
    root = write(tmp_path, 'root.launch.xml', '<group/>\n')
    refused(root, tmp_path, r'root.launch.xml:1: the root tag must be <launch>')
    with pytest.raises(lf.LaunchFileError, match=r"malformed launch argument 'a=1'"):
        lf.parse_launch_arguments(['a=1'])
    assert lf.parse_launch_arguments(['a:=1', 'b:=x:=y', 'c:=']) == \
        {'a': '1', 'b': 'x:=y', 'c': ''}


def test_self_include_is_refused(tmp_path):
    path = xml(tmp_path, '  <include file="$(dirname)/test.launch.xml"/>')
    refused(path, tmp_path, r'includes nest deeper than 20 files')


# ---------------------------------------------------------------------------- YAML
YAML_LAUNCH = """\
launch:
  - arg: {name: rate, default: "2.0", description: how fast}
  - let: {name: ns, value: yaml_ns}
  - set_env: {name: E, value: "1"}
  - group:
      scoped: true
      children:
        - push-ros-namespace: {namespace: "$(var ns)"}
        - node:
            pkg: eye_arm_nodes
            exec: camera
            name: cam
            args: "--x 1"
            respawn: true
            param:
              - {name: rate, value: "$(var rate)"}
              - {name: flag, value: true}
              - {name: sizes, value: [1, 2]}
            remap:
              - {from: image, to: /img}
            env:
              - {name: F, value: "2"}
  - node: {pkg: eye_arm_nodes, exec: recorder, name: rec}
"""


def test_yaml_launch_file(tmp_path):
    path = write(tmp_path, 'test.launch.yaml', YAML_LAUNCH)
    cam, rec = load(path, tmp_path, rate='5.0')
    assert (cam.namespace, cam.respawn, cam.required, cam.args) == \
        ('/yaml_ns', True, False, ('--x', '1'))
    assert params_of(cam) == {'rate': 5.0, 'flag': True, 'sizes': [1, 2]}
    assert cam.remaps == {'__ns': '/yaml_ns', 'image': '/img'}
    assert (cam.env, rec.env) == ({'E': '1', 'F': '2'}, {'E': '1'})
    assert (rec.namespace, rec.where) == ('/', f'{path}:23')
    assert [(a.name, a.description, a.default) for a in lf.declared_arguments(path)] == \
        [('rate', 'how fast', '2.0')]


@pytest.mark.parametrize('text, line, match', [
    ('launch:\n  - node: {pkg: p, exec: e, name: n}\n  - timer: {period: 1}\n', 3,
     r'unsupported tag <timer>'),
    ('launch:\n  - node:\n      pkg: p\n      exec: e\n      name: n\n      prefix: gdb\n', 3,
     r"unsupported attribute 'prefix' of <node>"),
    ('launch:\n  - let: {name: a, value: "$(eval 2)"}\n', 2, r'unsupported substitution'),
    ('launch:\n  - node: {pkg: p, exec: e, name: n}\n  - [1, 2]\n', 3,
     r'each tag inside launch must be a mapping with one key'),
    ('launch:\n  - node: {pkg: p\n', 3, r'not valid YAML'),
])
def test_yaml_refusals_name_the_line(tmp_path, text, line, match):
    path = write(tmp_path, 'bad.launch.yaml', text)
    message = refused(path, tmp_path, match)
    assert message.startswith(f'{path}:{line}: '), message


# ---------------------------------------------------------------------------- --show-args
def test_show_args_text_is_ros2_launchs(tmp_path):
    (tmp_path / 'sub').mkdir()
    xml(tmp_path / 'sub', '  <arg name="given"/>\n  <arg name="inner" default="$(var mode)x"/>',
        'part.launch.xml')
    path = xml(tmp_path, '  <arg name="mode" default="fast" description="the mode"/>\n'
               '  <arg name="needed"/>\n'
               '  <include file="sub/part.launch.xml"><arg name="given" value="1"/></include>')
    text = lf.format_show_args(lf.declared_arguments(path))
    assert text == ("Arguments (pass arguments as '<name>:=<value>'):\n"
                    "\n    'mode':\n        the mode\n        (default: 'fast')\n"
                    "\n    'needed':\n        no description given\n"
                    "\n    'inner':\n        no description given\n"
                    "        (default: LaunchConfig('mode') + 'x')")
    empty = xml(tmp_path, '', 'empty.launch.xml')
    assert lf.format_show_args(lf.declared_arguments(empty)) == \
        "Arguments (pass arguments as '<name>:=<value>'):\n\n  No arguments."


def test_main_show_args_and_errors(tmp_path, capsys):
    path = xml(tmp_path, '  <arg name="a" default="1" description="an arg"/>')
    assert lf.main([str(path), '--show-args']) == 0
    assert "    'a':\n        an arg\n        (default: '1')" in capsys.readouterr().out
    assert lf.main(['eye_arm_nodes', 'apprentice_2d.launch.xml', '-s']) == 0
    assert "'follow_mode'" in capsys.readouterr().out
    assert lf.main(['eye_arm_nodes', 'no_such.launch.xml']) == 1
    assert lf.main([str(path), 'b:=2']) == 1
    assert lf.main([str(path), 'a=2']) == 1
    assert lf.main([str(path)]) == 0    # declares no node: nothing to run


# ---------------------------------------------------------------------------- the package's files
#: The graph of each scenario, written out by hand: (name, executable, namespace, required).
GRAPH = {
    '2d': [('rtx_driver', 'rtx_driver', '/apprentice', True),
           ('master_arm', 'master_arm', '/master', True),
           ('human_overhead', 'camera', '/human_overhead', True),
           ('apprentice_overhead', 'camera', '/apprentice_overhead', True),
           ('eye_arm_neuron', 'eye_arm_neuron', '/eye_arm', True),
           ('tinman', 'tinman', '/tinman', True)],
    '3d': [('rtx_driver', 'rtx_driver', '/apprentice', True),
           ('master_arm', 'master_arm', '/master', True),
           ('master_oblique', 'camera', '/master_oblique', True),
           ('master_side', 'camera', '/master_side', True),
           ('apprentice_oblique', 'camera', '/apprentice_oblique', True),
           ('apprentice_side', 'camera', '/apprentice_side', True),
           ('eye_arm_neuron', 'eye_arm_neuron', '/eye_arm', True),
           ('tinman', 'tinman', '/tinman', True)],
}
RECORDER = ('recorder', 'recorder', '/', False)


def final_params(spec) -> dict:
    """The parameters a node of the graph gets (its per-node file, for its name)."""
    content = yaml.safe_load(Path(spec.params_file).read_text())
    return content[spec.namespace.rstrip('/') + '/' + spec.name]['ros__parameters']


def table(specs):
    return [(s.name, s.executable, s.namespace, s.required) for s in specs]


@pytest.mark.parametrize('scenario', ['2d', '3d'])
def test_the_graph_is_the_launch_file_s(tmp_path, scenario):
    specs = apprentice_graph(GraphOptions(scenario), tmp_path)
    assert table(specs) == GRAPH[scenario]
    scenario_file = yaml.safe_load((Path(get_package_share_directory('eye_arm_nodes'))
                                    / 'config' / f'scenario_{scenario}.yaml').read_text())
    for spec in specs:
        params = final_params(spec)
        assert params['scenario'] == scenario
        fqn = spec.namespace.rstrip('/') + '/' + spec.name
        for name, value in scenario_file.get(fqn, {}).get('ros__parameters', {}).items():
            assert params[name] == value, (spec.name, name)
        if spec.executable == 'camera':
            assert params['camera'] == spec.name
        assert not spec.respawn and not spec.warm_spare
    assert final_params(specs[-1])['memory_dir'] == ''
    # the YAML launch file starts the same graph
    got = lf.load_launch(lf.find_launch_file('eye_arm_nodes', 'apprentice.launch.yaml'),
                         {'scenario': scenario}, tmp_path / 'yaml')
    assert table(got) == GRAPH[scenario]


def test_options_reach_the_graph_through_launch_arguments_and_the_parameter_file(tmp_path):
    memory = str(tmp_path / 'memory')
    specs = apprentice_graph(GraphOptions('2d', memory, 'run_bag', respawn=True, overrides={
        'master_arm': {'appearance': 'grey'}, 'human_overhead': {'appearance': 'grey'},
        'tinman': {'follow_mode': 'closed_loop', 'n_poses': 20},
        'recorder': {'topics': ['/a', '/b']}}), tmp_path)
    # respawned nodes do not end the launch when they die (they are started again)
    assert table(specs) == [row[:3] + (False,) for row in GRAPH['2d']] + [RECORDER]
    by = {s.name: s for s in specs}
    assert final_params(by['tinman'])['memory_dir'] == memory
    assert final_params(by['tinman'])['follow_mode'] == 'closed_loop'
    assert final_params(by['tinman'])['n_poses'] == 20
    assert final_params(by['master_arm'])['appearance'] == 'grey'
    assert final_params(by['human_overhead'])['appearance'] == 'grey'
    assert final_params(by['recorder'])['topics'] == ['/a', '/b']
    assert final_params(by['recorder'])['output'] == 'run_bag'
    assert all(s.respawn and s.warm_spare for s in specs if s.name != 'recorder')
    assert not by['recorder'].respawn
    with pytest.raises(ValueError, match='unknown nodes'):
        apprentice_graph(GraphOptions('2d', overrides={'nobody': {}}), tmp_path / 'x')
    with pytest.raises(ValueError, match='override master_oblique.camera'):
        apprentice_graph(GraphOptions('3d', overrides={'master_oblique': {'camera': 'x'}}),
                         tmp_path / 'y')


@pytest.mark.parametrize('scenario', ['2d', '3d'])
def test_visualize_adds_the_optional_arm_state_publisher(tmp_path, scenario):
    specs = apprentice_graph(GraphOptions(scenario, visualize=True,
                                          overrides={'arm_state_publisher': {'rate': 5.0}}),
                             tmp_path)
    assert table(specs) == GRAPH[scenario] + [('arm_state_publisher', 'arm_state_publisher',
                                               '/', False)]
    params = final_params(specs[-1])
    assert params['scene'] == scenario and params['rate'] == 5.0
    assert not specs[-1].respawn
