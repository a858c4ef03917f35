"""Keep the DDS ports of a node that died from the process started in its place (Linux).

Why
---
A DDS participant takes the lowest free participant index of its domain on the host; the
index fixes its unicast ports (RTPS well-known ports: ``7400 + 250 * domain + 10 + 2 * i``
for discovery, one more for user data). A process started right after one was killed with
SIGKILL therefore gets the dead one's index and ports, and with Fast DDS also its
shared-memory port, named after the user-data port. Every other process still writes to the
dead process's shared-memory segment until its shared-memory watchdog notices, one to two
seconds later (and until the dead participant's lease ends it keeps that participant's
locators): the restarted node hears nothing for 1.5-4 s. A process with a fresh index is
heard about 0.3 s after the kill.

So a supervisor reads which ports a node's process has bound while it runs
(:func:`process_udp_ports`) and, when the process dies, binds those ports itself for a few
seconds (:class:`PortHold`). The replacement then finds them taken and moves on to the next
free index, as any participant does when its ports are in use.

The ports are read from ``/proc``: on a system without it, or for a process in another
network namespace (where a bind here would hold nothing), no ports are found and nothing is
held; the restart is then only slower.
"""
from __future__ import annotations

from collections.abc import Iterable
import errno
import logging
import os
import socket
import time

_LOG = logging.getLogger(__name__)

#: RTPS well-known port parameters (DDSI-RTPS 2.x, section 9.6.1.1): port base, domain gain,
#: offset of the first unicast port in a domain's block.
PORT_BASE = 7400
DOMAIN_GAIN = 250
UNICAST_OFFSET = 10
#: Highest domain id whose port block fits under 65536.
MAX_DOMAIN_ID = (65535 - PORT_BASE) // DOMAIN_GAIN - 1
#: Seconds a dead node's ports stay held: longer than the graph's participant lease (5 s,
#: ``config/fastdds_discovery.xml``) plus the shared-memory watchdog (about 2 s), after which
#: no live process writes to the dead one's ports any more.
HOLD_SECONDS = 8.0


def unicast_ports(domain_id: int) -> range:
    """Return the ports where participants of a domain bind their unicast locators.

    Parameters
    ----------
    domain_id : int
        ROS domain id, 0 to :data:`MAX_DOMAIN_ID`.

    Returns
    -------
    range
        ``PORT_BASE + DOMAIN_GAIN * domain_id + UNICAST_OFFSET`` up to the next domain's
        block (exclusive).

    Raises
    ------
    ValueError
        If the domain id is not an int in range.

    Examples
    --------
    >>> unicast_ports(0)
    range(7410, 7650)
    """
    if isinstance(domain_id, bool) or not isinstance(domain_id, int) \
            or not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise ValueError(f'domain_id must be an int in [0, {MAX_DOMAIN_ID}], got {domain_id!r}')
    start = PORT_BASE + DOMAIN_GAIN * domain_id
    return range(start + UNICAST_OFFSET, start + DOMAIN_GAIN)


def domain_of(env: dict[str, str]) -> int | None:
    """Return the ROS domain id an environment selects (0 if unset), None if it is invalid."""
    text = env.get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        return None
    return value if 0 <= value <= MAX_DOMAIN_ID else None


def _same_network_namespace(pid: int) -> bool:
    try:
        return os.stat(f'/proc/{pid}/ns/net').st_ino == os.stat('/proc/self/ns/net').st_ino
    except OSError:
        return False


def process_udp_ports(pid: int, ports: range | None = None) -> frozenset[int]:
    """Return the local UDP ports a process has bound, read from ``/proc``.

    Parameters
    ----------
    pid : int
        The process.
    ports : range, optional
        Keep only ports in this range (e.g. :func:`unicast_ports`).

    Returns
    -------
    frozenset[int]
        The ports (IPv4 and IPv6); empty if the process is gone, cannot be read, or lives in
        another network namespace than the caller.
    """
    if not _same_network_namespace(pid):
        return frozenset()
    inodes = set()
    try:
        fds = os.listdir(f'/proc/{pid}/fd')
    except OSError:
        return frozenset()
    for fd in fds:
        try:
            link = os.readlink(f'/proc/{pid}/fd/{fd}')
        except OSError:
            continue
        if link.startswith('socket:['):
            inodes.add(link[8:-1])
    found = set()
    for table in ('udp', 'udp6'):
        try:
            with open(f'/proc/{pid}/net/{table}', encoding='ascii') as f:
                lines = f.read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            # fields: sl local_address rem_address st tx:rx tr:tm retrnsmt uid timeout inode
            if len(fields) > 9 and fields[9] in inodes:
                port = int(fields[1].rsplit(':', 1)[1], 16)
                if ports is None or port in ports:
                    found.add(port)
    return frozenset(found)


class PortHold:
    """UDP ports bound for a while so that no new process takes them.

    Parameters
    ----------
    seconds : float
        How long each :meth:`hold` keeps its ports, > 0.
    clock : callable, optional
        Monotonic clock in seconds (default :func:`time.monotonic`).

    Notes
    -----
    Not thread-safe: call from one thread, or under the caller's lock. A port that cannot be
    bound (another process has it already) is skipped.
    """

    def __init__(self, seconds: float = HOLD_SECONDS, clock=time.monotonic) -> None:
        if not (isinstance(seconds, (int, float)) and seconds > 0):
            raise ValueError(f'seconds must be > 0, got {seconds!r}')
        self._seconds = float(seconds)
        self._clock = clock
        self._held: dict[int, tuple[socket.socket, float]] = {}

    def hold(self, ports: Iterable[int]) -> list[int]:
        """Bind each port (on all IPv4 interfaces) until ``seconds`` from now.

        Returns
        -------
        list[int]
            The ports now held by this call (sorted); a port held already gets its time
            renewed and is listed too.
        """
        until = self._clock() + self._seconds
        held = []
        for port in sorted(set(ports)):
            if port in self._held:
                self._held[port] = (self._held[port][0], until)
                held.append(port)
                continue
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            try:
                sock.bind(('0.0.0.0', port))
            except OSError as exc:
                sock.close()
                if exc.errno != errno.EADDRINUSE:
                    _LOG.warning('cannot hold UDP port %d: %s', port, exc)
                continue
            self._held[port] = (sock, until)
            held.append(port)
        return held

    def release_expired(self) -> list[int]:
        """Close the ports whose time is up; return them (sorted)."""
        now = self._clock()
        done = sorted(p for p, (_, until) in self._held.items() if until <= now)
        for port in done:
            self._held.pop(port)[0].close()
        return done

    def held(self) -> list[int]:
        """Return the ports held now (sorted)."""
        return sorted(self._held)

    def close(self) -> None:
        """Release every port."""
        for sock, _ in self._held.values():
            sock.close()
        self._held.clear()
