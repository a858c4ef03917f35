"""``ros2 doctor [--report | --report-failed] [--include-warnings] [--exclude-packages]``.

The checks and reports of ros2doctor (Jazzy), as far as they make sense for ROS 2 from
PyPI wheels on a machine that may be offline: platform (the distribution, from
``ROS_DISTRO`` or the installed ``ros-<distro>-*`` wheels, against a table of distributions
and their support status instead of the rosdistro index), network interfaces (loopback,
non-loopback, multicast flags), topics with publishers and no subscribers or the reverse,
QoS incompatibilities of every publisher / subscription pair (rclpy's
``qos_check_compatible``), and package versions (the ``package.xml`` version of every
package of the ament index, and its wheel's version where it came from a wheel; the latest
released versions are not knowable offline, so this check fails only without any
package). As ros2doctor, warnings and errors go to stderr as ``<file>: <line>:
UserWarning: <message>``, a check fails on an error (or on a warning with
``--include-warnings``), and the summary is ``All <n> checks passed`` or ``<n>/<m>
check(s) failed`` with the failed modules.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import fcntl
import importlib.metadata
import os
from pathlib import Path
import platform
import re
import socket
import struct
from typing import Any
import warnings

# name: (type, status), as in the rosdistro index (Dec 2026)
DISTRIBUTIONS = {
    'rolling': ('ros2', 'rolling'), 'lyrical': ('ros2', 'prerelease'),
    'kilted': ('ros2', 'active'), 'jazzy': ('ros2', 'active'), 'humble': ('ros2', 'active'),
    'iron': ('ros2', 'end-of-life'), 'galactic': ('ros2', 'end-of-life'),
    'foxy': ('ros2', 'end-of-life'), 'eloquent': ('ros2', 'end-of-life'),
    'dashing': ('ros2', 'end-of-life'), 'crystal': ('ros2', 'end-of-life'),
    'bouncy': ('ros2', 'end-of-life'), 'ardent': ('ros2', 'end-of-life'),
}
SKIP_TOPICS = ('/parameter_events', '/rosout')
POSIX_NET_FLAGS = (
    ('UP', 0), ('BROADCAST', 1), ('DEBUG', 2), ('LOOPBACK', 3), ('PTP', 4),
    ('NOTRAILERS', 5), ('RUNNING', 6), ('NOARP', 7), ('PROMISC', 8), ('ALLMULTI', 9),
    ('MASTER', 10), ('SLAVE', 11), ('MULTICAST', 12), ('PORTSEL', 13), ('AUTOMEDIA', 14),
    ('DYNAMIC', 15))
SIOCGIFFLAGS, SIOCGIFADDR, SIOCGIFBRDADDR, SIOCGIFNETMASK = 0x8913, 0x8915, 0x8919, 0x891b


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``doctor`` command (and its alias ``wtf``) to the ``ros2`` parser."""
    for name, text in (('doctor', 'Check ROS setup and other potential issues'),
                       ('wtf', 'Use `wtf` as alias to `doctor`')):
        parser = commands.add_parser(name, help=text)
        group = parser.add_mutually_exclusive_group(required=False)
        group.add_argument('--report', '-r', action='store_true', help='Print all reports.')
        group.add_argument('--report-failed', '-rf', action='store_true',
                           help='Print reports of failed checks only.')
        parser.add_argument('--exclude-packages', '-ep', action='store_true',
                            help='Exclude package checks or report.')
        parser.add_argument('--include-warnings', '-iw', action='store_true',
                            help='Include warnings as failed checks. Warnings are ignored by '
                                 'default.')
        parser.set_defaults(func=doctor_main, _help_parser=parser, no_daemon=False)


# ------------------------------------------------------------------------------ reporting

def _warning_format(message: Any, category: type, filename: str, lineno: int,
                    file: Any = None, line: Any = None) -> str:
    return f'{filename}: {lineno}: {category.__name__}: {message}\n'


def doctor_warn(msg: str) -> None:
    """Print a warning as ros2doctor does (``<file>: <line>: UserWarning: <msg>``)."""
    previous = warnings.formatwarning
    warnings.formatwarning = _warning_format
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('always')
            warnings.warn(msg, stacklevel=2)
    finally:
        warnings.formatwarning = previous


def doctor_error(msg: str) -> None:
    """Print an error as ros2doctor does (a warning starting with ``ERROR: ``)."""
    doctor_warn(f'ERROR: {msg}')


@dataclass
class Report:
    """A report's title and its ``(item, value)`` lines."""

    name: str
    items: list[tuple[str, Any]] = field(default_factory=list)

    def add(self, item: str, value: Any) -> None:
        """Append one line."""
        self.items.append((item, value))


@dataclass
class Result:
    """Errors and warnings one check found."""

    error: int = 0
    warning: int = 0


def format_report(report: Report) -> str:
    r"""Return a report as ros2doctor prints it (names padded to the longest plus four).

    Examples
    --------
    >>> print(format_report(Report('RMW MIDDLEWARE', [('middleware name', 'rmw_x')])), end='')
    <BLANKLINE>
       RMW MIDDLEWARE
    middleware name    : rmw_x
    """
    lines = ['', f'   {report.name}']
    if report.items:
        longest = max(len(name) for name, _ in report.items)
        padding = longest + 4 if longest >= 8 else 8
        lines += [f'{name:{padding}}: {value}' for name, value in report.items]
    return '\n'.join(lines) + '\n'


# ------------------------------------------------------------------------------ platform

def distribution_name() -> str | None:
    """The ROS distribution: ``ROS_DISTRO``, else the one of the installed ``ros-<d>-*`` wheels.

    Returns
    -------
    str or None
        Lower case, or None when neither tells.
    """
    name = os.environ.get('ROS_DISTRO', '').strip().lower()
    if name:
        return name
    found = set()
    for dist in importlib.metadata.distributions():
        parts = (dist.metadata['Name'] or '').lower().split('-')
        if len(parts) > 2 and parts[0] == 'ros' and parts[1] in DISTRIBUTIONS:
            found.add(parts[1])
    return found.pop() if len(found) == 1 else None


class PlatformCheck:
    """The distribution is known and supported."""

    category = 'platform'

    def check(self, graph: Any) -> Result:
        """Error for an unknown distribution, warning for a prerelease or end-of-life one."""
        result = Result()
        name = distribution_name()
        if name is None:
            doctor_error('ROS_DISTRO is not set and no ros-<distro>-* wheel is installed.')
            doctor_error('Missing rosdistro info. Unable to check platform.')
            result.error += 1
            return result
        info = DISTRIBUTIONS.get(name)
        if info is None:
            doctor_warn(f'Distribution name {name} is not found')
            doctor_error('Missing rosdistro info. Unable to check platform.')
            result.error += 1
        elif info[1] in ('prerelease', 'rolling'):
            doctor_warn(f'Distribution {name} is not fully supported or tested. To get more '
                        'consistent features, download a stable version at https://docs.ros.org')
            result.warning += 1
        elif info[1] == 'end-of-life':
            doctor_warn(f'Distribution {name} is no longer supported or deprecated. To get the '
                        'latest features, download the new versions at https://docs.ros.org')
            result.warning += 1
        return result


def platform_reports(graph: Any) -> list[Report]:
    """PLATFORM INFORMATION and ROS 2 INFORMATION."""
    report = Report('PLATFORM INFORMATION')
    report.add('system', platform.system())
    report.add('platform info', platform.platform())
    report.add('release', platform.release())
    report.add('processor', platform.processor())
    ros = Report('ROS 2 INFORMATION')
    name = distribution_name()
    if name is not None and name in DISTRIBUTIONS:
        ros.add('distribution name', name)
        ros.add('distribution type', DISTRIBUTIONS[name][0])
        ros.add('distribution status', DISTRIBUTIONS[name][1])
    return [report, ros]


# ------------------------------------------------------------------------------ network

def _ioctl(name: str, request: int) -> bytes | None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            return fcntl.ioctl(sock.fileno(), request, struct.pack('256s', name.encode()[:15]))
        except OSError:
            return None


def interface_flags(name: str) -> tuple[int, set[str]]:
    """The ``SIOCGIFFLAGS`` flags of an interface and their names (-1 when unknown)."""
    raw = _ioctl(name, SIOCGIFFLAGS)
    if raw is None:
        return -1, set()
    flags = struct.unpack('H', raw[16:18])[0]
    return flags, {n for n, bit in POSIX_NET_FLAGS if flags & (1 << bit)}


def _ipv4(name: str, request: int) -> str | None:
    raw = _ioctl(name, request)
    return None if raw is None else socket.inet_ntoa(raw[20:24])


def interfaces() -> list[str]:
    """The names of the network interfaces."""
    return [name for _index, name in socket.if_nameindex()]


class NetworkCheck:
    """A loopback interface, a non-loopback one, and multicast."""

    category = 'network'

    def check(self, graph: Any) -> Result:
        """Error without loopback; warnings for loopback only and for no multicast."""
        result = Result()
        names = [interface_flags(n)[1] for n in interfaces()]
        if not any('LOOPBACK' in f for f in names):
            doctor_error('No loopback IP address is found.')
            result.error += 1
        if not any(f and 'LOOPBACK' not in f for f in names):
            doctor_warn('Only loopback IP address is found.')
            result.warning += 1
        if not any('MULTICAST' in f for f in names):
            doctor_warn('No multicast IP address is found.')
            result.warning += 1
        return result


def _ipv6_addresses() -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    try:
        lines = Path('/proc/net/if_inet6').read_text().splitlines()
    except OSError:
        return out
    for line in lines:
        parts = line.split()
        if len(parts) == 6:
            packed = bytes.fromhex(parts[0])
            out.setdefault(parts[5], []).append(socket.inet_ntop(socket.AF_INET6, packed))
    return out


def network_reports(graph: Any) -> list[Report]:
    """NETWORK CONFIGURATION: each interface's addresses, flags and MTU."""
    report = Report('NETWORK CONFIGURATION')
    inet6 = _ipv6_addresses()
    for name in interfaces():
        sys_dir = Path('/sys/class/net') / name
        inet = _ipv4(name, SIOCGIFADDR)
        ether = _read(sys_dir / 'address')
        flags, flag_names = interface_flags(name)
        mtu = _read(sys_dir / 'mtu')
        info = {
            'inet': inet, 'inet4': [inet] if inet else [],
            'ether': ether if ether and ether != '00:00:00:00:00:00' else None,
            'inet6': inet6.get(name, []),
            'netmask': _ipv4(name, SIOCGIFNETMASK) if inet else None, 'device': name,
            'flags': f"{flags}<{','.join(sorted(flag_names))}>" if flags != -1 else None,
            'mtu': int(mtu) if mtu and mtu.isdigit() else None,
            'broadcast': _ipv4(name, SIOCGIFBRDADDR) if 'BROADCAST' in flag_names else None,
        }
        for key, value in info.items():
            if value:
                report.add(key, value)
    return [report]


def _read(path: Path) -> str | None:
    try:
        return path.read_text().strip()
    except OSError:
        return None


# ------------------------------------------------------------------------------ middleware

def rmw_reports(graph: Any) -> list[Report]:
    """RMW MIDDLEWARE: the RMW implementation rclpy loads."""
    import rclpy
    report = Report('RMW MIDDLEWARE')
    report.add('middleware name', rclpy.get_rmw_implementation_identifier())
    return [report]


def _qos(endpoint: Any) -> Any:
    """The QoS profile of an endpoint (an rclpy one, or one the daemon sent)."""
    if hasattr(endpoint, 'qos_profile'):
        return endpoint.qos_profile
    from rclpy.duration import Duration
    from rclpy.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        LivelinessPolicy,
        QoSProfile,
        ReliabilityPolicy,
    )
    return QoSProfile(
        history=HistoryPolicy[endpoint.history], depth=endpoint.depth,
        reliability=ReliabilityPolicy[endpoint.reliability],
        durability=DurabilityPolicy[endpoint.durability],
        liveliness=LivelinessPolicy[endpoint.liveliness],
        deadline=Duration(nanoseconds=int(endpoint.deadline_ns)),
        lifespan=Duration(nanoseconds=int(endpoint.lifespan_ns)),
        liveliness_lease_duration=Duration(nanoseconds=int(endpoint.lease_ns)))


def qos_pairs(graph: Any) -> list[tuple[str, Any, Any, Any, str]]:
    """Every publisher / subscription pair of every topic and its compatibility.

    Returns
    -------
    list of tuple
        ``(topic, publisher, subscription, QoSCompatibility, reason)``.
    """
    from rclpy.qos import qos_check_compatible
    out = []
    for topic in graph.topics(include_hidden=True):
        for pub in graph.node.get_publishers_info_by_topic(topic):
            for sub in graph.node.get_subscriptions_info_by_topic(topic):
                compatibility, reason = qos_check_compatible(_qos(pub), _qos(sub))
                out.append((topic, pub, sub, compatibility, reason))
    return out


def _strip_level(reason: str) -> str:
    match = re.search(r'^(?i:warning|error): (.*)', reason)
    return match.group(1) if match else reason


class QoSCompatibilityCheck:
    """No publisher / subscription pair of incompatible QoS."""

    category = 'middleware'

    def check(self, graph: Any) -> Result:
        """An error per incompatible pair, a warning per possibly incompatible one."""
        from rclpy.qos import QoSCompatibility
        result = Result()
        for topic, _pub, _sub, compatibility, reason in qos_pairs(graph):
            if compatibility == QoSCompatibility.WARNING:
                doctor_warn(f"QoS compatibility warning found on topic '{topic}': "
                            f'{_strip_level(reason)}')
                result.warning += 1
            elif compatibility == QoSCompatibility.ERROR:
                doctor_error(f"QoS compatibility error found on topic '{topic}': "
                             f'{_strip_level(reason)}')
                result.error += 1
        return result


def qos_reports(graph: Any) -> list[Report]:
    """QOS COMPATIBILITY LIST: each pair's nodes and status."""
    from rclpy.qos import QoSCompatibility
    report = Report('QOS COMPATIBILITY LIST')
    for topic, pub, sub, compatibility, reason in qos_pairs(graph):
        report.add('topic [type]', f'{topic} [{pub.topic_type}]')
        report.add('publisher node', pub.node_name)
        report.add('subscriber node', sub.node_name)
        report.add('compatibility status',
                   'OK' if compatibility == QoSCompatibility.OK else reason)
    if not report.items:
        report.add('compatibility status', 'No publisher/subscriber pairs found')
    return [report]


# ------------------------------------------------------------------------------ topics

def _checked_topics(graph: Any) -> list[str]:
    return [t for t in graph.topics(include_hidden=True) if t not in SKIP_TOPICS]


class TopicCheck:
    """No topic with publishers and no subscribers, or the reverse."""

    category = 'topic'

    def check(self, graph: Any) -> Result:
        """A warning per such topic."""
        result = Result()
        for topic in _checked_topics(graph):
            pubs = graph.node.count_publishers(topic)
            subs = graph.node.count_subscribers(topic)
            if pubs > 0 and subs == 0:
                doctor_warn(f'Publisher without subscriber detected on {topic}.')
                result.warning += 1
            elif subs > 0 and pubs == 0:
                doctor_warn(f'Subscriber without publisher detected on {topic}.')
                result.warning += 1
        return result


def topic_reports(graph: Any) -> list[Report]:
    """TOPIC LIST: each topic's publisher and subscriber counts."""
    report = Report('TOPIC LIST')
    topics = _checked_topics(graph)
    if not topics:
        report.add('topic', 'none')
        report.add('publisher count', 0)
        report.add('subscriber count', 0)
    for topic in topics:
        report.add('topic', topic)
        report.add('publisher count', graph.node.count_publishers(topic))
        report.add('subscriber count', graph.node.count_subscribers(topic))
    return [report]


# ------------------------------------------------------------------------------ packages

def package_xml_version(share: Path) -> str:
    """The ``<version>`` of a package's ``package.xml`` (``''`` when there is none)."""
    try:
        text = (share / 'package.xml').read_text(errors='replace')
    except OSError:
        return ''
    match = re.search(r'<version[^>]*>\s*([^<\s]+)\s*</version>', text)
    return match.group(1) if match else ''


def wheel_versions() -> dict[str, str]:
    """Package name to version of the installed ROS wheels (``ros-[<distro>-]<name>``)."""
    out = {}
    for dist in importlib.metadata.distributions():
        parts = (dist.metadata['Name'] or '').lower().split('-')
        if len(parts) < 2 or parts[0] != 'ros':
            continue
        rest = parts[2:] if parts[1] in DISTRIBUTIONS and len(parts) > 2 else parts[1:]
        out.setdefault('_'.join(rest), dist.version)
    return out


def local_package_versions() -> dict[str, tuple[str, str | None]]:
    """Package name to (``package.xml`` version, version of its wheel or None)."""
    from ros2cli_lite import ament
    wheels = wheel_versions()
    out = {}
    for name, prefix in sorted(ament.get_packages().items()):
        out[name] = (package_xml_version(Path(prefix) / 'share' / name), wheels.get(name))
    return out


class PackageCheck:
    """The ament index has packages, each with a version.

    The latest released versions (ros2doctor reads them from the rosdistro index) are not
    knowable offline, so no package is found out of date; a wheel's own version may be
    above its ``package.xml``'s (a rebuilt wheel), which is reported, not warned about.
    """

    category = 'package'

    def check(self, graph: Any) -> Result:
        """Error without any package; packages without a version are named (a note)."""
        result = Result()
        packages = local_package_versions()
        if not packages:
            doctor_error('local package info is not found.')
            result.error += 1
            return result
        missing = [n for n, (v, _w) in packages.items() if not v]
        if missing:
            import textwrap
            doctor_warn('Cannot find local versions of packages: '
                        + textwrap.shorten(' '.join(missing), width=100)
                        + '. Use `ros2 doctor --report` to see full list.')
        return result


def _base(text: str) -> str:
    match = re.match(r'\d+(\.\d+)*', text)
    return match.group(0) if match else text


def package_reports(graph: Any) -> list[Report]:
    """PACKAGE VERSIONS: each package's local version (the latest is not known offline)."""
    report = Report('PACKAGE VERSIONS')
    for name, (xml, wheel) in local_package_versions().items():
        wheel_text = f', wheel={wheel}' if wheel else ''
        report.add(name, f'latest=N/A, local={_base(xml) if xml else ""}{wheel_text}')
    return [report]


# ------------------------------------------------------------------------------ the command

CHECKS = (PlatformCheck, NetworkCheck, TopicCheck, QoSCompatibilityCheck, PackageCheck)
REPORTS = (('platform', platform_reports), ('network', network_reports),
           ('middleware', rmw_reports), ('topic', topic_reports),
           ('middleware', qos_reports), ('package', package_reports))


def run_checks(graph: Any, include_warnings: bool = False,
               exclude_packages: bool = False) -> tuple[set[str], int, int]:
    """Run the checks; return the failed categories, the number failed and the total."""
    failed: set[str] = set()
    fail = total = 0
    for check_class in CHECKS:
        if exclude_packages and check_class is PackageCheck:
            continue
        result = check_class().check(graph)
        if result.error or (include_warnings and result.warning):
            fail += 1
            failed.add(check_class.category)
        total += 1
    return failed, fail, total


def generate_reports(graph: Any, categories: set[str] | None = None,
                     exclude_packages: bool = False) -> list[Report]:
    """The reports (of the given categories only, when given)."""
    reports = []
    for category, make in REPORTS:
        if exclude_packages and category == 'package':
            continue
        if categories is None or category in categories:
            reports.extend(make(graph))
    return reports


def doctor_main(args: argparse.Namespace) -> int:
    """Run ros2doctor's checks (or print its reports with ``--report``)."""
    from ros2cli_lite.daemon import graph_session
    with graph_session(args) as graph:
        graph.settle()
        if args.report:
            for report in generate_reports(graph, exclude_packages=args.exclude_packages):
                print(format_report(report), end='')
            return 0
        failed, fail, total = run_checks(graph, args.include_warnings, args.exclude_packages)
        if fail:
            print(f'\n{fail}/{total} check(s) failed\n')
            print('Failed modules:', *sorted(failed))
        else:
            print(f'\nAll {total} checks passed\n')
        if args.report_failed and fail:
            for report in generate_reports(graph, categories=failed):
                print(format_report(report), end='')
    return 0
