"""The apprentice's node graph for a scenario, as process specifications."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.supervision.process_graph import NodeSpec

#: Topics a run records by default (everything but the images).
RECORDED_TOPICS = ('/apprentice/joint_states', '/master/joint_states', '/apprentice/command',
                   '/eye_arm/master_command', '/eye_arm/own_command', '/tinman/state')


def split_ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """Split a command line into the program's own options and the ROS arguments.

    ``ros2 run`` and launch files append ``--ros-args ... [--]`` sections; the program parses
    the rest strictly, so that a mistyped option is refused rather than ignored.

    Examples
    --------
    >>> split_ros_args(['--scenario', '3d', '--ros-args', '-r', '__ns:=/x', '--', '--respawn'])
    (['--scenario', '3d', '--respawn'], ['--ros-args', '-r', '__ns:=/x', '--'])
    """
    own: list[str] = []
    ros: list[str] = []
    inside = False
    for arg in argv:
        if arg == '--ros-args':
            inside = True
            ros.append(arg)
        elif inside:
            ros.append(arg)
            inside = arg != '--'
        else:
            own.append(arg)
    return own, ros


def config_file(scenario: str) -> Path:
    """The installed YAML parameter file of a scenario (``share/eye_arm_nodes/config``)."""
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('eye_arm_nodes')) / 'config' / \
        f'scenario_{scenario}.yaml'


@dataclass
class GraphOptions:
    """What a user may choose when bringing up the graph.

    Attributes
    ----------
    scenario : str
        ``2d`` or ``3d``.
    memory_dir : str
        Where TINMAN keeps its memories ('' = none: sleep and wake are refused).
    record : str
        MCAP file to record to ('' = no recording).
    overrides : dict
        Per node (graph key) extra parameters, e.g. ``{'tinman': {'n_poses': 20}}``.
    respawn : bool
        Start a node again, from a warm spare, when its process dies (all but the recorder,
        whose file would be started anew); see
        :class:`~eye_arm_nodes.supervision.process_graph.NodeSpec`.
    visualize : bool
        Also start ``arm_state_publisher`` (the arms' descriptions and markers, optional).
    use_sim_time : bool
        Run the graph on the simulated clock: ``sim_clock`` publishes ``/clock`` as fast as
        the graph keeps up, and every node takes its time from it (``use_sim_time``).
    real_time_factor : float
        With ``use_sim_time``: the most simulated seconds per wall second (0: no limit but
        the graph's).
    """

    scenario: str = '2d'
    memory_dir: str = ''
    record: str = ''
    overrides: dict = field(default_factory=dict)
    respawn: bool = False
    visualize: bool = False
    use_sim_time: bool = False
    real_time_factor: float = 0.0


def merged_parameters(options: GraphOptions, fqns: dict[str, str]) -> dict:
    """The scenario's YAML parameters with the wildcard section and the overrides merged in.

    rcl lets a ``--params-file`` win over ``-p`` whatever their order, so overrides are
    merged here into one file per run, with one explicit section per node.

    Parameters
    ----------
    options : GraphOptions
    fqns : dict
        Graph key -> fully qualified node name (``/namespace/name``).
    """
    import yaml
    base = yaml.safe_load(config_file(options.scenario).read_text()) or {}
    common = dict(base.get('/**', {}).get('ros__parameters', {}))
    unknown = set(options.overrides) - set(fqns)
    if unknown:
        raise ValueError(f'overrides for unknown nodes {sorted(unknown)}; nodes: '
                         + ', '.join(fqns))
    merged = {}
    for key, fqn in fqns.items():
        node = dict(common)
        node.update(base.get(fqn, {}).get('ros__parameters', {}))
        node.update(options.overrides.get(key, {}))
        merged[fqn] = {'ros__parameters': node}
    return merged


#: Parameters the launch files set from their arguments: (node, parameter) -> argument.
#: An override of one of these goes to the launch argument (a file's ``param`` tag after
#: ``from`` would set it over the parameter file).
LAUNCH_ARGUMENTS = {('tinman', 'follow_mode'): 'follow_mode',
                    ('tinman', 'memory_dir'): 'memory_dir',
                    ('master_arm', 'appearance'): 'appearance',
                    ('recorder', 'topics'): 'record_topics',
                    ('recorder', 'output'): 'record_file'}


def launch_file(scenario: str) -> Path:
    """The installed launch file of a scenario, the graph's one definition."""
    from eye_arm_nodes.supervision.launch_files import find_launch_file
    get_scenario(scenario)    # an unknown scenario is refused with the accepted ones
    return find_launch_file('eye_arm_nodes', f'apprentice_{scenario}.launch.xml')


def _yaml_value(value) -> str:
    """A parameter value as launch argument text (lists in YAML flow style)."""
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(str(v) for v in value) + ']'
    return str(value).lower() if isinstance(value, bool) else str(value)


def apprentice_graph(options: GraphOptions, run_dir: Path) -> list[NodeSpec]:
    """Return the node specifications of the apprentice graph for a scenario.

    The graph is the package's launch file ``apprentice_<scenario>.launch.xml`` (the file
    ``ros2 launch eye_arm_nodes ...`` runs), read by the workspace's launch runner
    (:mod:`~eye_arm_nodes.supervision.launch_files`) with the options as its arguments; the
    overrides are merged into one parameter file for every node (``params.yaml``, passed as
    the file's ``params`` argument), or given as the launch argument that sets them
    (:data:`LAUNCH_ARGUMENTS`).

    Parameters
    ----------
    options : GraphOptions
    run_dir : pathlib.Path
        Directory of this run; ``params.yaml`` and the runner's per-node files
        (``launch/params/``) are written there.

    Raises
    ------
    ValueError
        For overrides of a node the graph does not have, or of a parameter the launch file
        fixes (the message names it).
    """
    import yaml

    from eye_arm_nodes.supervision.launch_files import load_launch
    path = launch_file(options.scenario)
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    overrides = {node: dict(values) for node, values in options.overrides.items()}
    arguments = {'memory_dir': options.memory_dir,
                 'respawn': 'true' if options.respawn else 'false',
                 'record': 'true' if options.record else 'false',
                 'visualize': 'true' if options.visualize else 'false',
                 'use_sim_time': 'true' if options.use_sim_time else 'false',
                 'real_time_factor': repr(float(options.real_time_factor))}
    if options.record:
        arguments['record_file'] = options.record
    for (node, name), argument in LAUNCH_ARGUMENTS.items():
        if name in overrides.get(node, {}):
            arguments[argument] = _yaml_value(overrides[node].pop(name))
    if 'appearance' in overrides.get('human_overhead', {}):   # the same argument sets both
        if overrides['human_overhead'].pop('appearance') != \
                options.overrides.get('master_arm', {}).get('appearance'):
            raise ValueError('the person\'s appearance is one launch argument: override it '
                             'for master_arm and human_overhead alike')
    # the nodes the file starts, for the sections of the parameter file
    probe = load_launch(path, arguments, run_dir / 'launch')
    fqns = {s.name: s.namespace.rstrip('/') + '/' + s.name for s in probe}
    merged = merged_parameters(GraphOptions(options.scenario, overrides=overrides), fqns)
    params_file = run_dir / 'params.yaml'
    params_file.write_text(yaml.safe_dump(merged, sort_keys=True))
    specs = load_launch(path, {**arguments, 'params': str(params_file)}, run_dir / 'launch')
    for spec in specs:      # an override the file's own param tags would have undone
        got = yaml.safe_load(Path(spec.params_file).read_text()) if spec.params_file else {}
        got = got.get(fqns[spec.name], {}).get('ros__parameters', {})
        for name, value in options.overrides.get(spec.name, {}).items():
            if got.get(name) != value:
                raise ValueError(f'override {spec.name}.{name}={value!r} did not reach the '
                                 f'node (the launch file sets {got.get(name)!r})')
    return specs
