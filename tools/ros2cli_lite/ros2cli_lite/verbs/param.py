"""``ros2 param list | get | set | describe | dump | load | delete`` (rcl_interfaces services)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ros2cli_lite import paramvalues
from ros2cli_lite.argtypes import add_discovery_arguments, discovery_from_args, positive_float
from ros2cli_lite.errors import CliError
from ros2cli_lite.session import RosSession, absolute

DEFAULT_SERVICE_TIMEOUT = 5.0


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``param`` command to the ``ros2`` parser."""
    parser = commands.add_parser('param', help='Various param related sub-commands')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument('--include-hidden-nodes', action='store_true',
                       help='Consider hidden nodes as well')
        p.add_argument('--timeout', metavar='SECONDS', type=positive_float,
                       default=DEFAULT_SERVICE_TIMEOUT,
                       help='Longest wait for the parameter services and each response '
                            '(default: %(default)s)')
        add_discovery_arguments(p)

    p = verbs.add_parser('list', help='Output a list of available parameters')
    p.add_argument('node_name', nargs='?', help='Name of the ROS node')
    p.add_argument('--param-prefixes', nargs='+', default=[],
                   help='Only list parameters with the provided prefixes')
    p.add_argument('--param-type', action='store_true',
                   help='Print parameter types with parameter names')
    common(p)
    p.set_defaults(func=list_main, _help_parser=p)

    p = verbs.add_parser('get', help='Get parameter')
    p.add_argument('node_name', help='Name of the ROS node')
    p.add_argument('parameter_name', help='Name of the parameter')
    p.add_argument('--hide-type', action='store_true', help='Hide the type information')
    common(p)
    p.set_defaults(func=get_main, _help_parser=p)

    p = verbs.add_parser('set', help='Set parameter')
    p.add_argument('node_name', help='Name of the ROS node')
    p.add_argument('parameter_name', help='Name of the parameter')
    p.add_argument('value', help='Value of the parameter (YAML: 5, 1.5, true, foo, [1, 2])')
    common(p)
    p.set_defaults(func=set_main, _help_parser=p)

    p = verbs.add_parser('describe', help='Show descriptive information about declared '
                                           'parameters')
    p.add_argument('node_name', help='Name of the ROS node')
    p.add_argument('parameter_names', nargs='+', help='Names of the parameters')
    common(p)
    p.set_defaults(func=describe_main, _help_parser=p)

    p = verbs.add_parser('delete', help='Delete parameter')
    p.add_argument('node_name', help='Name of the ROS node')
    p.add_argument('parameter_name', help='Name of the parameter')
    common(p)
    p.set_defaults(func=delete_main, _help_parser=p)

    p = verbs.add_parser('load', help='Load parameter file for a node')
    p.add_argument('node_name', help='Name of the ROS node')
    p.add_argument('parameter_file', help='Parameter file')
    p.add_argument('--no-use-wildcard', action='store_true',
                   help="Do not load parameters in the '/**' namespace into the node")
    common(p)
    p.set_defaults(func=load_main, _help_parser=p)

    p = verbs.add_parser('dump', help='Show all of the parameters of a node in a YAML file '
                                       'format')
    p.add_argument('node_name', help='Name of the ROS node')
    common(p)
    p.set_defaults(func=dump_main, _help_parser=p)


class _ParamClient:
    """Calls the parameter services of one node."""

    def __init__(self, session: RosSession, node_name: str, timeout: float) -> None:
        self.session = session
        self.node_name = node_name
        self.timeout = timeout

    def call(self, service: str, srv_type: str, request_values: dict[str, Any]) -> Any:
        from ros2cli_lite import msgconv
        srv_class = msgconv.import_type(srv_type, 'srv')
        name = f'{self.node_name}/{service}'
        client = self.session.node.create_client(srv_class, name)
        try:
            if not self.session.wait_for(client.service_is_ready, self.timeout):
                raise CliError(
                    'Wait for service timed out waiting for parameter services for node '
                    f'{self.node_name} ({name} not available after {self.timeout:g} s)')
            request = srv_class.Request()
            for key, value in request_values.items():
                setattr(request, key, value)
            future = client.call_async(request)
            if not self.session.wait_for(future.done, self.timeout):
                client.remove_pending_request(future)
                raise CliError(f"Service '{name}' did not respond within {self.timeout:g} s")
            if future.exception() is not None:
                raise CliError(f"Exception while calling service of node '{self.node_name}': "
                               f'{future.exception()}')
            return future.result()
        finally:
            self.session.node.destroy_client(client)

    def list_names(self, prefixes: list[str] | None = None) -> list[str]:
        response = self.call('list_parameters', 'rcl_interfaces/srv/ListParameters',
                             {'prefixes': list(prefixes or [])})
        return sorted(response.result.names)

    def get_values(self, names: list[str]) -> list[Any]:
        response = self.call('get_parameters', 'rcl_interfaces/srv/GetParameters',
                             {'names': names})
        return list(response.values)


def _open(session: RosSession, args: argparse.Namespace, node_name: str) -> _ParamClient:
    """Wait for the node's parameter services; 'Node not found' if the node is not there.

    The services are waited for directly (no need to see the node name first, which
    discovery delivers later); only when they are not ready after the look-up timeout is
    the node list checked, to tell an unknown node from a node without parameter services.
    """
    from rcl_interfaces.srv import ListParameters
    fqn = absolute(node_name)
    client = session.node.create_client(ListParameters, f'{fqn}/list_parameters')
    try:
        ready = session.lookup(client.service_is_ready, absent=lambda: not any(
            n[0] == fqn for n in session.nodes(include_hidden=True)))
        if not ready and any(n[0] == fqn for n in session.nodes(include_hidden=True)):
            ready = session.wait_for(client.service_is_ready, args.timeout)
            if not ready:
                raise CliError(
                    'Wait for service timed out waiting for parameter services for node '
                    f'{fqn} (not available after {args.timeout:g} s)')
    finally:
        session.node.destroy_client(client)
    if not ready:
        raise CliError('Node not found')
    return _ParamClient(session, fqn, args.timeout)


def list_main(args: argparse.Namespace) -> int:
    """Print the parameter names of one node, or of all nodes under their names."""
    with RosSession(discovery_from_args(args)) as session:
        if args.node_name:
            targets = [absolute(args.node_name)]
            _open(session, args, args.node_name)
        else:
            session.settle()
            targets = [fqn for fqn, _n, _ns in session.nodes(args.include_hidden_nodes)
                       if f'{fqn}/list_parameters' in session.services(True)]
        for fqn in targets:
            client = _ParamClient(session, fqn, args.timeout)
            try:
                names = client.list_names(args.param_prefixes)
            except CliError as exc:
                if args.node_name:
                    raise
                print(exc.message, file=sys.stderr)
                continue
            types: dict[str, str] = {}
            if args.param_type and names:
                from rcl_interfaces.msg import ParameterType  # noqa: F401 - type constants
                response = client.call('describe_parameters',
                                       'rcl_interfaces/srv/DescribeParameters',
                                       {'names': names})
                types = {d.name: paramvalues.TYPE_NAMES.get(d.type, str(d.type))
                         for d in response.descriptors}
            if not args.node_name:
                print(f'{fqn}:')
            for name in names:
                print(f'  {name} (type: {types[name]})' if args.param_type else f'  {name}')
    return 0


def get_main(args: argparse.Namespace) -> int:
    """Print one parameter value with its type label."""
    with RosSession(discovery_from_args(args)) as session:
        client = _open(session, args, args.node_name)
        values = client.get_values([args.parameter_name])
    if not values or values[0].type == paramvalues.NOT_SET:
        raise CliError('Parameter not set')
    print(paramvalues.get_line(values[0], hide_type=args.hide_type))
    return 0


def set_main(args: argparse.Namespace) -> int:
    """Set one parameter; print ``Set parameter successful``, or the failure on stderr.

    As ros2cli, a refused value is not an error of the command: exit code 0.
    """
    from rcl_interfaces.msg import Parameter
    value = paramvalues.from_text(args.value)
    with RosSession(discovery_from_args(args)) as session:
        client = _open(session, args, args.node_name)
        response = client.call('set_parameters', 'rcl_interfaces/srv/SetParameters',
                               {'parameters': [Parameter(name=args.parameter_name,
                                                         value=value)]})
    result = response.results[0]
    reason = f': {result.reason}' if result.reason else ''
    if not result.successful:
        print(f'Setting parameter failed{reason}', file=sys.stderr)
        return 0
    print(f'Set parameter successful{reason}')
    return 0


def load_main(args: argparse.Namespace) -> int:
    """Set the parameters of a ``ros__parameters`` YAML file on a node, one by one.

    As ros2cli (rclpy's ``parameter_dict_from_yaml_file``): the ``/**`` section (unless
    ``--no-use-wildcard``) and every node section of the file are merged, nested keys
    joined with ``.``; each result is printed, ``Set parameter <name> successful`` on
    stdout or ``Set parameter <name> failed: <reason>`` on stderr (exit 0 either way).
    """
    from rclpy.parameter import parameter_dict_from_yaml_file
    try:
        parameters = list(parameter_dict_from_yaml_file(
            args.parameter_file, not args.no_use_wildcard).values())
    except OSError as exc:
        raise CliError(f'Cannot read parameter file {args.parameter_file}: '
                       f'{exc.strerror}') from exc
    except (RuntimeError, TypeError, AttributeError) as exc:
        raise CliError(f'Invalid parameter file {args.parameter_file}: {exc}') from exc
    except Exception as exc:  # noqa: BLE001 - yaml errors and the like
        raise CliError(f'Invalid parameter file {args.parameter_file}: '
                       f'{type(exc).__name__}: {exc}') from exc
    with RosSession(discovery_from_args(args)) as session:
        client = _open(session, args, args.node_name)
        response = client.call('set_parameters', 'rcl_interfaces/srv/SetParameters',
                               {'parameters': parameters})
    if len(response.results) != len(parameters):
        raise CliError(f'Not all parameters set: {len(response.results)} results for '
                       f'{len(parameters)} parameters')
    for parameter, result in zip(parameters, response.results, strict=True):
        reason = f': {result.reason}' if result.reason else ''
        if result.successful:
            print(f'Set parameter {parameter.name} successful{reason}')
        else:
            print(f'Set parameter {parameter.name} failed{reason}', file=sys.stderr)
    return 0


def describe_lines(descriptor: Any) -> list[str]:
    """The lines ``ros2 param describe`` prints for one parameter descriptor.

    Name, type, description, then the constraints the descriptor sets: read-only, dynamic
    typing, free-text constraints, and a floating-point or integer range (with its step
    when it has one).
    """
    lines = [f'Parameter name: {descriptor.name}',
             f'  Type: {paramvalues.TYPE_NAMES.get(descriptor.type, str(descriptor.type))}']
    if descriptor.description:
        lines.append(f'  Description: {descriptor.description}')
    constraints = []
    if descriptor.read_only:
        constraints.append('    Read only: true')
    if descriptor.dynamic_typing:
        constraints.append('    Dynamic typing: true')
    if descriptor.additional_constraints:
        constraints.append(f'    Additional constraints: {descriptor.additional_constraints}')
    for ranges in (descriptor.floating_point_range, descriptor.integer_range):
        for r in ranges:
            constraints += [f'    Min value: {r.from_value}', f'    Max value: {r.to_value}']
            if r.step:
                constraints.append(f'    Step: {r.step}')
    if constraints:
        lines += ['  Constraints:'] + constraints
    return lines


def describe_main(args: argparse.Namespace) -> int:
    """Print the descriptor of each named parameter (unknown names fail)."""
    with RosSession(discovery_from_args(args)) as session:
        client = _open(session, args, args.node_name)
        known = set(client.list_names())
        missing = [n for n in args.parameter_names if n not in known]
        if missing:
            raise CliError(f'Parameter not set: {", ".join(missing)}')
        response = client.call('describe_parameters', 'rcl_interfaces/srv/DescribeParameters',
                               {'names': list(args.parameter_names)})
    for descriptor in response.descriptors:
        print('\n'.join(describe_lines(descriptor)))
    return 0


def delete_main(args: argparse.Namespace) -> int:
    """Undeclare one parameter."""
    from rcl_interfaces.msg import Parameter, ParameterValue
    with RosSession(discovery_from_args(args)) as session:
        client = _open(session, args, args.node_name)
        response = client.call('set_parameters', 'rcl_interfaces/srv/SetParameters',
                               {'parameters': [Parameter(name=args.parameter_name,
                                                         value=ParameterValue())]})
    result = response.results[0]
    if not result.successful:
        reason = f': {result.reason}' if result.reason else ''
        raise CliError(f'Deleting parameter failed{reason}')
    print('Deleted parameter successfully')
    return 0


def dump_main(args: argparse.Namespace) -> int:
    """Print all parameters of a node as a ``ros__parameters`` YAML file."""
    import yaml
    with RosSession(discovery_from_args(args)) as session:
        client = _open(session, args, args.node_name)
        names = client.list_names()
        values = client.get_values(names) if names else []
    python = [paramvalues.to_python(v) for v in values]
    tree = {client.node_name: {'ros__parameters': paramvalues.nest_parameters(names, python)}}
    print(yaml.safe_dump(tree, default_flow_style=False))
    return 0
