"""Tab completion of the ``ros2`` command with ``argcomplete``.

Commands, verbs and options complete from the parser. Positional arguments complete by
their name (``dest``): packages, executables and interface types from the ament index
(cheap: files only), topic, service, action and node names from the daemon when one of
this domain runs (at once), else from a short DDS discovery of their own (about a second;
a completion does not spawn the daemon), bag directories from the file system. Register
once per shell with ``eval "$(register-python-argcomplete ros2)"``.

``argcomplete`` is optional: without it :func:`autocomplete` does nothing.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator
import contextlib
import os
from typing import Any

# discovery for a completion: short, since the user is waiting at the prompt
COMPLETION_SPIN_TIME = 0.5
COMPLETION_MAX_TIME = 1.5


def _walk(parser: argparse.ArgumentParser) -> Iterator[argparse.Action]:
    for action in parser._actions:
        yield action
        if isinstance(action, argparse._SubParsersAction):
            for sub in dict.fromkeys(action.choices.values()):
                yield from _walk(sub)


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence stdout and stderr (DDS and rclpy messages must not reach the shell)."""
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def _graph(query: Callable[[Any], list[str]]) -> list[str]:
    from ros2cli_lite import daemon
    from ros2cli_lite.session import DiscoveryConfig, RosSession
    config = DiscoveryConfig(spin_time=COMPLETION_SPIN_TIME, quiet_time=0.3,
                             max_time=COMPLETION_MAX_TIME)
    try:
        warm = daemon.compatible(daemon.status())
        session_class = daemon.DaemonSession if warm else RosSession
        with _quiet(), session_class(config) as session:
            session.settle()
            return query(session)
    except Exception:  # noqa: BLE001 - a completion never fails the shell
        return []


def topics(**_: Any) -> list[str]:
    """Topic names in the graph (hidden ones left out)."""
    return _graph(lambda s: list(s.topics()))


def services(**_: Any) -> list[str]:
    """Service names in the graph (hidden ones left out)."""
    return _graph(lambda s: list(s.services()))


def actions(**_: Any) -> list[str]:
    """Action names in the graph."""
    return _graph(lambda s: [n for n, _t in s.action_names_and_types()])


def nodes(**_: Any) -> list[str]:
    """Fully qualified node names in the graph (hidden ones left out)."""
    return _graph(lambda s: [n[0] for n in s.nodes()])


def packages(**_: Any) -> list[str]:
    """Package names of the ament index."""
    from ros2cli_lite import ament
    return sorted(ament.get_packages())


def executables(parsed_args: argparse.Namespace | None = None, **_: Any) -> list[str]:
    """Executables of the package given before (``ros2 run <package> <TAB>``)."""
    from ros2cli_lite import ament
    package = getattr(parsed_args, 'package_name', None)
    if not package:
        return []
    try:
        return [p.name for p in ament.get_executables(package)]
    except Exception:  # noqa: BLE001
        return []


def _interface_types(kind: str) -> list[str]:
    from ros2cli_lite import ament
    out = []
    for package in sorted(ament.get_packages()):
        for name in ament.get_interfaces(package)[kind]:
            out.append(f'{package}/{kind}/{name}')
    return out


def message_types(**_: Any) -> list[str]:
    """``pkg/msg/Name`` of every installed message."""
    return _interface_types('msg')


def service_types(**_: Any) -> list[str]:
    """``pkg/srv/Name`` of every installed service."""
    return _interface_types('srv')


def action_types(**_: Any) -> list[str]:
    """``pkg/action/Name`` of every installed action."""
    return _interface_types('action')


def interface_types(**_: Any) -> list[str]:
    """Every installed message, service and action type."""
    return _interface_types('msg') + _interface_types('srv') + _interface_types('action')


def directories(prefix: str = '', **_: Any) -> list[str]:
    """Directories starting with ``prefix`` (bag directories)."""
    head, _, _tail = prefix.rpartition('/')
    base = head or ('/' if prefix.startswith('/') else '.')
    try:
        entries = sorted(os.scandir(base), key=lambda e: e.name)
    except OSError:
        return []
    out = []
    for entry in entries:
        if entry.is_dir() and not entry.name.startswith('.'):
            out.append((f'{head}/' if head or prefix.startswith('/') else '') + entry.name + '/')
    return out


COMPLETERS: dict[str, Callable[..., list[str]]] = {
    'topic_name': topics,
    'topics': topics,
    'topics_positional': topics,
    'service_name': services,
    'node_name': nodes,
    'package_name': packages,
    'executable_name': executables,
    'message_type': message_types,
    'service_type': service_types,
    'action_name': actions,
    'action_type': action_types,
    'type': interface_types,
    'bag_path': directories,
}


def attach(parser: argparse.ArgumentParser) -> None:
    """Set ``completer`` on the parser's arguments by their ``dest`` (see :data:`COMPLETERS`).

    Examples
    --------
    >>> p = argparse.ArgumentParser()
    >>> action = p.add_argument('topic_name')
    >>> attach(p)
    >>> action.completer is topics
    True
    """
    for action in _walk(parser):
        completer = COMPLETERS.get(action.dest)
        if completer is not None and not hasattr(action, 'completer'):
            action.completer = completer  # type: ignore[attr-defined]


def autocomplete(parser: argparse.ArgumentParser) -> None:
    """Answer a shell's completion request (``_ARGCOMPLETE`` set) and exit; else return."""
    if '_ARGCOMPLETE' not in os.environ:
        return
    try:
        import argcomplete
    except ImportError:
        return
    attach(parser)
    argcomplete.autocomplete(parser, exclude=['-h', '--help'])   # as ros2cli
