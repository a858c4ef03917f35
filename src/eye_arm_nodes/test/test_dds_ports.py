"""Tests of eye_arm_nodes.supervision.dds_ports: the RTPS port layout, ports read from /proc,
holds."""
from __future__ import annotations

import errno
import socket
import subprocess
import sys
import textwrap

import pytest

from eye_arm_nodes.supervision import dds_ports
from eye_arm_nodes.supervision.dds_ports import (
    PortHold,
    domain_of,
    process_udp_ports,
    unicast_ports,
)


def test_unicast_ports_follow_the_rtps_well_known_ports():
    # DDSI-RTPS 9.6.1.1: PB + DG * domain + d1 + PG * index, PB 7400, DG 250, d1 10, PG 2
    assert unicast_ports(0) == range(7410, 7650)
    assert unicast_ports(77)[0] == 7400 + 250 * 77 + 10
    assert unicast_ports(3)[2 * 5] == 7400 + 750 + 10 + 2 * 5
    assert unicast_ports(dds_ports.MAX_DOMAIN_ID)[-1] <= 65535
    for bad in (-1, dds_ports.MAX_DOMAIN_ID + 1, True, '1', 1.0):
        with pytest.raises(ValueError, match='domain_id must be an int'):
            unicast_ports(bad)


@pytest.mark.parametrize('env, expected', [
    ({}, 0), ({'ROS_DOMAIN_ID': ''}, 0), ({'ROS_DOMAIN_ID': ' 42 '}, 42),
    ({'ROS_DOMAIN_ID': 'x'}, None), ({'ROS_DOMAIN_ID': '-1'}, None),
    ({'ROS_DOMAIN_ID': '300'}, None)])
def test_domain_of(env, expected):
    assert domain_of(env) == expected


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(('0.0.0.0', 0))
        return s.getsockname()[1]


def _in_use(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(('0.0.0.0', port))
        except OSError as exc:
            assert exc.errno == errno.EADDRINUSE
            return True
    return False


def test_process_udp_ports_reads_what_another_process_bound():
    code = textwrap.dedent("""
        import socket, sys
        socks = []
        for family, host in ((socket.AF_INET, '0.0.0.0'), (socket.AF_INET, '127.0.0.1'),
                             (socket.AF_INET6, '::1')):
            s = socket.socket(family, socket.SOCK_DGRAM)
            s.bind((host, 0))
            socks.append(s)
        tcp = socket.socket(); tcp.bind(('127.0.0.1', 0)); socks.append(tcp)
        print(' '.join(str(s.getsockname()[1]) for s in socks), flush=True)
        sys.stdin.read()
    """)
    child = subprocess.Popen([sys.executable, '-c', code], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    try:
        *udp, tcp = map(int, child.stdout.readline().split())
        assert process_udp_ports(child.pid) == frozenset(udp)   # UDP only, v4 and v6
        low = min(udp)
        assert process_udp_ports(child.pid, range(low, low + 1)) == {low}
        assert tcp not in process_udp_ports(child.pid)
    finally:
        child.stdin.close()
        child.wait(timeout=10)
    assert process_udp_ports(child.pid) == frozenset()     # gone
    assert process_udp_ports(-5) == frozenset()


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_hold_keeps_ports_taken_until_its_time_is_up():
    clock = Clock()
    hold = PortHold(seconds=8.0, clock=clock)
    a, b = _free_udp_port(), _free_udp_port()
    try:
        assert hold.hold([b, a, a]) == sorted({a, b})
        assert _in_use(a) and _in_use(b) and hold.held() == sorted({a, b})
        clock.now += 5.0
        assert hold.hold([a]) == [a]          # renewed: now until 113
        clock.now += 3.0                       # 108: b's time is up, a's is not
        assert hold.release_expired() == [b]
        assert not _in_use(b) and _in_use(a)
        clock.now += 5.0
        assert hold.release_expired() == [a] and hold.held() == []
        assert not _in_use(a)
    finally:
        hold.close()


def test_a_port_someone_else_has_is_skipped_and_close_releases_all():
    hold = PortHold(seconds=1.0)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind(('0.0.0.0', 0))
        busy = taken.getsockname()[1]
        free = _free_udp_port()
        assert hold.hold([busy, free]) == [free]
    hold.close()
    assert hold.held() == [] and not _in_use(free) and not _in_use(busy)
    for bad in (0, -1.0, 'x'):
        with pytest.raises(ValueError, match='seconds must be > 0'):
            PortHold(seconds=bad)
