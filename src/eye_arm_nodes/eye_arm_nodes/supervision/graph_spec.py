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
    """

    scenario: str = '2d'
    memory_dir: str = ''
    record: str = ''
    overrides: dict = field(default_factory=dict)
    respawn: bool = False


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


def apprentice_graph(options: GraphOptions, run_dir: Path) -> list[NodeSpec]:
    """Return the node specifications of the apprentice graph for a scenario.

    Parameters
    ----------
    options : GraphOptions
    run_dir : pathlib.Path
        Directory of this run; the merged parameter file ``params.yaml`` is written there.
    """
    import yaml
    scenario = get_scenario(options.scenario)
    nodes = [  # graph key, executable, namespace, extra parameters, required
        ('rtx_driver', 'rtx_driver', '/apprentice', {}, True),
        ('master_arm', 'master_arm', '/master', {}, True),
        (scenario.master_camera, 'camera', '/' + scenario.master_camera,
         {'camera': scenario.master_camera}, True),
        (scenario.own_camera, 'camera', '/' + scenario.own_camera,
         {'camera': scenario.own_camera}, True),
        ('eye_arm_neuron', 'eye_arm_neuron', '/eye_arm', {}, True),
        ('tinman', 'tinman', '/tinman', {'memory_dir': options.memory_dir}, True),
    ]
    if scenario.master_second_camera:
        cam = scenario.master_second_camera
        nodes.insert(3, (cam, 'camera', '/' + cam, {'camera': cam}, True))
    if scenario.own_second_camera:
        cam = scenario.own_second_camera
        nodes.insert(5, (cam, 'camera', '/' + cam, {'camera': cam}, True))
    if options.record:
        nodes.append(('recorder', 'recorder', '/', {'output': options.record,
                                                    'topics': list(RECORDED_TOPICS)}, False))
    fqns = {key: (ns.rstrip('/') + '/' + key) for key, _, ns, _, _ in nodes}
    unknown = set(options.overrides) - set(fqns)
    if unknown:
        raise ValueError(f'overrides for unknown nodes {sorted(unknown)}; nodes: '
                         + ', '.join(fqns))
    extra = {key: params for key, _, _, params, _ in nodes}
    merged = merged_parameters(
        GraphOptions(options.scenario, options.memory_dir, options.record,
                     {k: {**extra[k], **options.overrides.get(k, {})} for k in fqns}), fqns)
    respawn = {key: options.respawn and exe != 'recorder' for key, exe, _, _, _ in nodes}
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    params_file = run_dir / 'params.yaml'
    params_file.write_text(yaml.safe_dump(merged, sort_keys=True))
    return [NodeSpec(key, exe, params_file=str(params_file), remaps={'__ns': ns},
                     required=required, respawn=respawn[key], warm_spare=respawn[key])
            for key, exe, ns, _, required in nodes]
