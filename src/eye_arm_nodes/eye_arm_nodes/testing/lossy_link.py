"""A lossy, delayed link between two network namespaces, for tests of a graph split in two.

:class:`LossyLink` makes two network namespaces and joins them by a point-to-point link with
addresses of its own (``10.214.N.1`` in the first, ``10.214.N.2`` in the second), each
direction of which drops packets at random (Bernoulli, probability ``loss``) and delays the
others (``delay``, plus optional uniform ``jitter``). Two ways to build it:

``netem``
    a veth pair with ``tc qdisc ... netem loss P% delay D`` on each end, when the kernel has
    the netem qdisc (``CONFIG_NET_SCH_NETEM``);
``tun``
    otherwise: a TUN device in each namespace and a forwarding process (this module run as
    a script) that copies the IP packets between the two TUN file descriptors, applying the
    impairment of each direction with a seeded RNG (:class:`DelayLine`) and counting what it
    forwards and drops. It models per-packet loss, a fixed delay and jitter; it does not
    reorder packets (jitter is clipped to keep them in order), limit the bandwidth or
    corrupt or duplicate packets. A packet is an IP packet as the kernel hands it to the
    device: an IP fragment of a large UDP datagram counts as one packet, as under netem.

Which one was used is :attr:`LossyLink.backend`. Both need root (``ip netns``; the TUN
devices are made by ``/dev/net/tun``). The context manager removes the namespaces, the
devices and the forwarding process on exit, also when setting up failed half way.

Run as a script, ``python -m eye_arm_nodes.testing.lossy_link up --loss 0.05 --delay 0.02``
makes a link and holds it until interrupted, printing the namespaces and the counters;
``forward FD_A FD_B`` is the forwarding process :class:`LossyLink` starts.
"""
from __future__ import annotations

import argparse
from collections import deque
import contextlib
from dataclasses import asdict, dataclass, field
import fcntl
import json
import os
from pathlib import Path
import random
import select
import shutil
import signal
import struct
import subprocess
import sys
import time

__all__ = ['DelayLine', 'DirectionStats', 'Impairment', 'LossyLink', 'LossyLinkError',
           'netem_refusal', 'open_tun']

#: ioctl of /dev/net/tun that attaches the file descriptor to a (new) device
TUNSETIFF = 0x400454CA
IFF_TUN = 0x0001
IFF_NO_PI = 0x1000
#: the directions of a link, from the first namespace to the second and back
DIRECTIONS = ('a_to_b', 'b_to_a')


class LossyLinkError(RuntimeError):
    """The link could not be made (a command refused, no root, no TUN device)."""


@dataclass(frozen=True)
class Impairment:
    """What one direction of the link does to the packets that cross it.

    Parameters
    ----------
    loss : float
        Probability that a packet is dropped, each packet independently (0 to 1).
    delay : float
        Seconds every delivered packet is held back.
    jitter : float
        Seconds: each packet's delay is ``delay`` plus a uniform draw from ``[-jitter,
        jitter]``, at least 0, and never earlier than the packet before it (no reordering).
    limit : int
        Packets held at most (as netem's ``limit``); a packet that arrives when the queue
        is full is dropped and counted as an overflow.
    """

    loss: float = 0.0
    delay: float = 0.0
    jitter: float = 0.0
    limit: int = 1000

    def __post_init__(self) -> None:
        if not 0.0 <= self.loss <= 1.0:
            raise ValueError(f'loss must be a probability in [0, 1], got {self.loss}')
        for name in ('delay', 'jitter'):
            value = getattr(self, name)
            if not 0.0 <= value < 60.0:
                raise ValueError(f'{name} must be in [0, 60) s, got {value}')
        if self.limit < 1:
            raise ValueError(f'limit must be at least 1 packet, got {self.limit}')

    def describe(self) -> str:
        """A short human-readable form, e.g. ``5.0 % loss, 20 ms delay``.

        Returns
        -------
        str
            The description.

        Examples
        --------
        >>> Impairment(0.05, 0.02).describe()
        '5.0 % loss, 20 ms delay'
        >>> Impairment().describe()
        'clean'
        """
        parts = []
        if self.loss:
            parts.append(f'{100 * self.loss:.1f} % loss')
        if self.delay:
            parts.append(f'{1000 * self.delay:g} ms delay')
        if self.jitter:
            parts.append(f'+-{1000 * self.jitter:g} ms jitter')
        return ', '.join(parts) or 'clean'


@dataclass
class DirectionStats:
    """Counters of one direction of the link.

    Attributes
    ----------
    received : int
        Packets offered to the direction.
    forwarded : int
        Packets delivered (written to the other side).
    dropped : int
        Packets dropped by the loss draw.
    overflow : int
        Packets dropped because the queue held ``limit`` packets.
    bytes_received, bytes_forwarded, bytes_dropped : int
        Their sizes in bytes (IP packets, headers included).
    write_errors : int
        Delivered packets the other side's device refused (the forwarder only).
    """

    received: int = 0
    forwarded: int = 0
    dropped: int = 0
    overflow: int = 0
    bytes_received: int = 0
    bytes_forwarded: int = 0
    bytes_dropped: int = 0
    write_errors: int = 0


@dataclass
class DelayLine:
    """One direction of the emulated link: the loss draw and the delay queue, without I/O.

    The caller gives the time: :meth:`offer` a packet when it arrives, :meth:`pop_due` the
    packets whose time has come, :meth:`next_due` when to look again. The same seed, the
    same packets and the same times give the same result.

    Parameters
    ----------
    impairment : Impairment
        What to do to the packets; :meth:`set_impairment` changes it.
    seed : int
        Seed of the RNG of the loss and jitter draws.

    Examples
    --------
    >>> line = DelayLine(Impairment(loss=0.0, delay=0.02), seed=1)
    >>> line.offer(b'one', now=0.0), line.offer(b'two', now=0.01)
    (True, True)
    >>> line.pop_due(0.019), line.pop_due(0.02), line.next_due()
    ([], [b'one'], 0.03)
    >>> line.pop_due(1.0), line.stats.forwarded
    ([b'two'], 2)
    """

    impairment: Impairment = field(default_factory=Impairment)
    seed: int = 0
    stats: DirectionStats = field(default_factory=DirectionStats)

    def __post_init__(self) -> None:
        self.rng = random.Random(self.seed)
        self.queue: deque[tuple[float, bytes]] = deque()

    def set_impairment(self, impairment: Impairment) -> None:
        """Apply ``impairment`` to the packets offered from now on.

        Parameters
        ----------
        impairment : Impairment
            The new impairment; packets already queued keep their times.
        """
        self.impairment = impairment

    def offer(self, packet: bytes, now: float) -> bool:
        """A packet arrives at time ``now``: drop it, or queue it for its delivery time.

        Parameters
        ----------
        packet : bytes
            The packet.
        now : float
            Its arrival time (s, the caller's clock, not decreasing).

        Returns
        -------
        bool
            Whether it was queued (False: dropped, by the loss draw or a full queue).
        """
        imp, stats = self.impairment, self.stats
        stats.received += 1
        stats.bytes_received += len(packet)
        # one draw per packet even without loss, so that a seed gives one sequence of draws
        if self.rng.random() < imp.loss:
            stats.dropped += 1
            stats.bytes_dropped += len(packet)
            return False
        if len(self.queue) >= imp.limit:
            stats.overflow += 1
            stats.bytes_dropped += len(packet)
            return False
        due = now + imp.delay
        if imp.jitter:
            due = max(now, due + self.rng.uniform(-imp.jitter, imp.jitter))
        if self.queue and due < self.queue[-1][0]:
            due = self.queue[-1][0]       # no reordering: not before the packet ahead of it
        self.queue.append((due, packet))
        return True

    def next_due(self) -> float | None:
        """When the first queued packet is due, or None when none is queued."""
        return self.queue[0][0] if self.queue else None

    def pop_due(self, now: float) -> list[bytes]:
        """Take the packets due at or before ``now``, in the order they arrived.

        Parameters
        ----------
        now : float
            The time (s, the clock of :meth:`offer`).

        Returns
        -------
        list of bytes
            The packets to deliver now; they count as forwarded.
        """
        out = []
        while self.queue and self.queue[0][0] <= now:
            out.append(self.queue.popleft()[1])
        self.stats.forwarded += len(out)
        self.stats.bytes_forwarded += sum(len(p) for p in out)
        return out


# ---------------------------------------------------------------------------- forwarder
def open_tun(name: str) -> int:
    """Make a TUN device (IP packets, no packet-information header) and return its fd.

    The device lives as long as the file descriptor is open.

    Parameters
    ----------
    name : str
        Device name, at most 15 characters.

    Returns
    -------
    int
        The file descriptor (blocking).

    Raises
    ------
    LossyLinkError
        When /dev/net/tun is missing or the device cannot be made (not root).
    """
    if len(name.encode()) > 15:
        raise ValueError(f'a device name has at most 15 characters, got {name!r}')
    try:
        fd = os.open('/dev/net/tun', os.O_RDWR)
    except OSError as exc:
        raise LossyLinkError(f'cannot open /dev/net/tun: {exc}') from exc
    try:
        fcntl.ioctl(fd, TUNSETIFF, struct.pack('16sH', name.encode(), IFF_TUN | IFF_NO_PI))
    except OSError as exc:
        os.close(fd)
        raise LossyLinkError(f'cannot make the TUN device {name}: {exc}') from exc
    return fd


def _reply(out, message: dict) -> None:
    out.write(json.dumps(message) + '\n')
    out.flush()


def _impairment(data: dict) -> Impairment:
    return Impairment(**{k: data[k] for k in ('loss', 'delay', 'jitter', 'limit') if k in data})


def _control(request: dict, lines: dict, out, uptime: float) -> bool:
    """Carry out one control request; False when it says stop."""
    op = request.get('op')
    if op == 'stop':
        _reply(out, {'stopped': True})
        return False
    if op == 'set':
        for name in DIRECTIONS:
            if name in request:
                lines[name].set_impairment(_impairment(request[name]))
    _reply(out, {'uptime': uptime,
                 **{name: {'stats': asdict(line.stats), 'impairment': asdict(line.impairment)}
                    for name, line in lines.items()}})
    return True


def forward(fd_a: int, fd_b: int, seed: int, control_in=None, control_out=None,
            burst: int = 64) -> None:
    """Copy IP packets between two TUN fds through a :class:`DelayLine` per direction.

    Runs until told to stop (or until the control stream ends). The control stream takes
    one JSON object a line and answers each with one: ``{"op": "set", "a_to_b": {...},
    "b_to_a": {...}}`` (fields of :class:`Impairment`; a direction left out is kept),
    ``{"op": "stats"}`` (the counters of both directions), ``{"op": "stop"}``.

    Parameters
    ----------
    fd_a, fd_b : int
        The TUN devices of the first and the second namespace.
    seed : int
        Seed of the first direction's RNG; the second's is ``seed + 1``.
    control_in, control_out : file, optional
        Text streams of the control lines (default stdin and stdout).
    burst : int
        Packets read from a device at most before the queues are served again.
    """
    control_in = control_in or sys.stdin
    control_out = control_out or sys.stdout
    lines = {'a_to_b': DelayLine(seed=seed), 'b_to_a': DelayLine(seed=seed + 1)}
    route = {fd_a: (lines['a_to_b'], fd_b), fd_b: (lines['b_to_a'], fd_a)}
    for fd in (fd_a, fd_b):
        os.set_blocking(fd, False)
    ctl = control_in.fileno()
    pending = b''
    started = time.monotonic()
    _reply(control_out, {'ready': True, 'pid': os.getpid()})
    while True:
        now = time.monotonic()
        dues = [d for d in (line.next_due() for line in lines.values()) if d is not None]
        timeout = max(0.0, min(dues) - now) if dues else None
        readable, _, _ = select.select([fd_a, fd_b, ctl], [], [], timeout)
        now = time.monotonic()
        for fd in readable:
            if fd == ctl:
                data = os.read(ctl, 65536)
                if not data:
                    return
                pending += data
                while b'\n' in pending:
                    text, pending = pending.split(b'\n', 1)
                    if not _control(json.loads(text), lines, control_out, now - started):
                        return
                continue
            line = route[fd][0]
            for _ in range(burst):
                try:
                    packet = os.read(fd, 65536)
                except BlockingIOError:
                    break
                line.offer(packet, now)
        now = time.monotonic()
        for line, out in route.values():
            for packet in line.pop_due(now):
                try:
                    os.write(out, packet)
                except OSError:
                    line.stats.write_errors += 1


# ---------------------------------------------------------------------------- the link
def _run(*args: str, timeout: float = 30.0) -> subprocess.CompletedProcess:
    return subprocess.run(list(args), capture_output=True, text=True, timeout=timeout)


def _must(*args: str) -> str:
    result = _run(*args)
    if result.returncode != 0:
        said = (result.stderr or result.stdout).strip()
        raise LossyLinkError(f'{" ".join(args)} failed: {said}')
    return result.stdout


def netem_refusal(namespace: str, device: str) -> str:
    """Try a netem qdisc on a device; the kernel's refusal, or '' when netem works.

    Parameters
    ----------
    namespace : str
        The network namespace of the device.
    device : str
        A device there (the netem qdisc is left on it when it works).

    Returns
    -------
    str
        Empty when netem is there; else what ``tc`` said (e.g. "Specified qdisc kind is
        unknown.", the answer of a kernel without ``CONFIG_NET_SCH_NETEM``).
    """
    if shutil.which('tc') is None:
        return 'the tc command (iproute2) is not installed'
    result = _run('tc', '-n', namespace, 'qdisc', 'add', 'dev', device, 'root', 'netem',
                  'delay', '0ms')
    return '' if result.returncode == 0 else (result.stderr or result.stdout).strip() or \
        f'tc exited with {result.returncode}'


def _netem_args(imp: Impairment) -> list[str]:
    args = ['limit', str(imp.limit), 'delay', f'{imp.delay * 1e6:.0f}us']
    if imp.jitter:
        args.append(f'{imp.jitter * 1e6:.0f}us')
    if imp.loss:
        args += ['loss', f'{100 * imp.loss:.6g}%']
    return args


class LossyLink:
    """Two network namespaces joined by a lossy, delayed point-to-point link.

    Parameters
    ----------
    a_to_b : Impairment
        What the link does from the first namespace to the second.
    b_to_a : Impairment, optional
        ... and back (default: the same as ``a_to_b``).
    tag : str, optional
        Part of the names of the namespaces and devices (default: from the process id).
    subnet : str, optional
        First three octets of the addresses (default ``10.214.<pid % 250>``).
    backend : {'auto', 'netem', 'tun'}
        ``auto``: netem when the kernel has it, else the TUN emulator.
    seed : int
        Seed of the emulator's loss and jitter draws (netem has its own RNG).
    mtu : int
        MTU of both ends (1500, Ethernet's, as a veth's default).

    Attributes
    ----------
    namespaces : tuple of str
        The two namespaces (``ip netns exec <ns> ...`` runs a command in one).
    addresses : tuple of str
        Their addresses on the link.
    backend : str
        ``netem`` or ``tun``, once entered.
    netem_refusal : str
        Why netem was not used (the kernel's answer), or ''.

    Examples
    --------
    With root (not run here)::

        with LossyLink(Impairment(loss=0.05, delay=0.02)) as link:
            subprocess.run([*link.exec_prefix(0), 'ping', '-c', '3', link.addresses[1]])
            print(link.backend, link.stats())
    """

    def __init__(self, a_to_b: Impairment | None = None, b_to_a: Impairment | None = None,
                 tag: str | None = None, subnet: str | None = None, backend: str = 'auto',
                 seed: int = 0, mtu: int = 1500) -> None:
        if backend not in ('auto', 'netem', 'tun'):
            raise ValueError(f'backend must be auto, netem or tun, got {backend!r}')
        self.impairments = {'a_to_b': a_to_b or Impairment(),
                            'b_to_a': b_to_a or a_to_b or Impairment()}
        tag = tag or f'{os.getpid() % 100000}'
        self.namespaces = (f'lossy{tag}a', f'lossy{tag}b')
        self.devices = (f'lsy{tag}a', f'lsy{tag}b')
        if len(self.devices[0]) > 15:
            raise ValueError(f'tag {tag!r} is too long: device names have at most 15 '
                             'characters (a tag of at most 11)')
        subnet = subnet or f'10.214.{os.getpid() % 250}'
        self.addresses = (f'{subnet}.1', f'{subnet}.2')
        self.requested = backend
        self.backend = ''
        self.netem_refusal = ''
        self.seed = seed
        self.mtu = mtu
        self._made: list[str] = []
        self._proc: subprocess.Popen | None = None

    # -------------------------------------------------------------- set-up and clean-up
    def __enter__(self) -> LossyLink:
        try:
            self._setup()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def exec_prefix(self, side: int) -> list[str]:
        """The command prefix that runs a command in namespace ``side`` (0 or 1)."""
        return ['ip', 'netns', 'exec', self.namespaces[side]]

    def _setup(self) -> None:
        if shutil.which('ip') is None:
            raise LossyLinkError('the ip command (iproute2) is not installed')
        for ns in self.namespaces:
            _must('ip', 'netns', 'add', ns)
            self._made.append(ns)
            _must('ip', '-n', ns, 'link', 'set', 'lo', 'up')
        if self.requested in ('auto', 'netem'):
            self._veth()
            self.netem_refusal = netem_refusal(self.namespaces[0], self.devices[0])
            if not self.netem_refusal:
                _must('tc', '-n', self.namespaces[1], 'qdisc', 'add', 'dev', self.devices[1],
                      'root', 'netem', 'delay', '0ms')
                self.backend = 'netem'
            elif self.requested == 'netem':
                raise LossyLinkError(f'netem is not available: {self.netem_refusal}')
            else:
                _must('ip', '-n', self.namespaces[0], 'link', 'del', self.devices[0])
        if not self.backend:
            self._tun()
            self.backend = 'tun'
        for side, (ns, dev) in enumerate(zip(self.namespaces, self.devices, strict=True)):
            own, peer = self.addresses[side], self.addresses[1 - side]
            _must('ip', '-n', ns, 'addr', 'add', own, 'peer', f'{peer}/32', 'dev', dev)
            _must('ip', '-n', ns, 'link', 'set', dev, 'mtu', str(self.mtu), 'txqueuelen',
                  '1000', 'multicast', 'on', 'up')
            _must('ip', '-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev)
        self.set(self.impairments['a_to_b'], self.impairments['b_to_a'])

    def _veth(self) -> None:
        _must('ip', 'link', 'add', self.devices[0], 'netns', self.namespaces[0], 'type', 'veth',
              'peer', 'name', self.devices[1], 'netns', self.namespaces[1])

    def _tun(self) -> None:
        fds = []
        try:
            for ns, dev in zip(self.namespaces, self.devices, strict=True):
                fds.append(open_tun(dev))
                _must('ip', 'link', 'set', dev, 'netns', ns)
            self._proc = subprocess.Popen(
                [sys.executable, str(Path(__file__).resolve()), 'forward', str(fds[0]),
                 str(fds[1]), '--seed', str(self.seed)],
                pass_fds=fds, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                start_new_session=True)
        finally:
            for fd in fds:       # the forwarder holds them now (or nobody: the devices go)
                os.close(fd)
        ready = self._proc.stdout.readline()
        if not ready.startswith('{'):
            raise LossyLinkError(f'the forwarder did not start (exit {self._proc.poll()})')

    def _ask(self, request: dict) -> dict:
        if self._proc is None or self._proc.poll() is not None:
            raise LossyLinkError('the forwarding process is not running')
        self._proc.stdin.write(json.dumps(request) + '\n')
        self._proc.stdin.flush()
        answer = self._proc.stdout.readline()
        if not answer:
            raise LossyLinkError(f'the forwarder ended (exit {self._proc.poll()})')
        return json.loads(answer)

    def close(self) -> None:
        """Stop the forwarder and remove the namespaces (with their devices); idempotent."""
        if self._proc is not None:
            with contextlib.suppress(Exception):
                if self._proc.poll() is None:
                    self._ask({'op': 'stop'})
            with contextlib.suppress(Exception):
                self._proc.wait(timeout=5)
            if self._proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self._proc.pid, signal.SIGKILL)
                self._proc.wait(timeout=10)
            for stream in (self._proc.stdin, self._proc.stdout):
                with contextlib.suppress(Exception):
                    stream.close()
            self._proc = None
        while self._made:
            _run('ip', 'netns', 'del', self._made.pop())

    # -------------------------------------------------------------- impairment and counters
    def set(self, a_to_b: Impairment, b_to_a: Impairment | None = None) -> None:
        """Change the impairment of each direction (``b_to_a`` default: as ``a_to_b``).

        Parameters
        ----------
        a_to_b : Impairment
            From the first namespace to the second.
        b_to_a : Impairment, optional
            From the second to the first.
        """
        b_to_a = b_to_a or a_to_b
        self.impairments = {'a_to_b': a_to_b, 'b_to_a': b_to_a}
        if self.backend == 'tun':
            self._ask({'op': 'set', 'a_to_b': asdict(a_to_b), 'b_to_a': asdict(b_to_a)})
        elif self.backend == 'netem':
            # the qdisc on each end acts on the packets that end sends
            for ns, dev, imp in ((self.namespaces[0], self.devices[0], a_to_b),
                                 (self.namespaces[1], self.devices[1], b_to_a)):
                _must('tc', '-n', ns, 'qdisc', 'change', 'dev', dev, 'root', 'netem',
                      *_netem_args(imp))

    def stats(self) -> dict:
        """The counters of each direction (cumulative since the link was made).

        Returns
        -------
        dict
            ``{'backend': ..., 'a_to_b': {...}, 'b_to_a': {...}}``; each direction has the
            fields of :class:`DirectionStats` (TUN emulator) or netem's ``packets``
            (sent), ``bytes`` and ``drops``, and ``device_tx_dropped``: packets the sending
            device dropped itself (a full queue) before the emulator saw them.
        """
        out: dict = {'backend': self.backend}
        if self.backend == 'tun':
            answer = self._ask({'op': 'stats'})
            for name in DIRECTIONS:
                out[name] = dict(answer[name]['stats'])
        elif self.backend == 'netem':
            for name, ns, dev in zip(DIRECTIONS, self.namespaces, self.devices, strict=True):
                qdiscs = json.loads(_must('tc', '-n', ns, '-s', '-j', 'qdisc', 'show', 'dev',
                                          dev) or '[]')
                netem = next((q for q in qdiscs if q.get('kind') == 'netem'), {})
                out[name] = {k: netem.get(k, 0) for k in ('packets', 'bytes', 'drops')}
        for name, ns, dev in zip(DIRECTIONS, self.namespaces, self.devices, strict=True):
            if name in out:
                out[name]['device_tx_dropped'] = _device_tx_dropped(ns, dev)
        return out


    def reassembly(self, side: int) -> dict:
        """The IP reassembly counters of namespace ``side`` (``/proc/net/snmp``, cumulative).

        A UDP datagram larger than the MTU crosses the link as IP fragments and is lost when
        any fragment is; the receiver holds the fragments of incomplete datagrams for
        ``net.ipv4.ipfrag_time`` seconds, up to ``net.ipv4.ipfrag_high_thresh`` bytes, and
        refuses fragments beyond (``ReasmFails``).

        Parameters
        ----------
        side : int
            0 or 1.

        Returns
        -------
        dict
            ``ReasmReqds`` (fragments received), ``ReasmOKs`` (datagrams reassembled),
            ``ReasmFails``, ``ReasmTimeout``; empty when they cannot be read.
        """
        result = _run(*self.exec_prefix(side), 'cat', '/proc/net/snmp')
        rows = [line.split() for line in result.stdout.splitlines() if line.startswith('Ip:')]
        if len(rows) < 2:
            return {}
        table = dict(zip(rows[0][1:], rows[1][1:], strict=False))
        return {k: int(table[k]) for k in ('ReasmReqds', 'ReasmOKs', 'ReasmFails',
                                           'ReasmTimeout') if k in table}


def _device_tx_dropped(namespace: str, device: str) -> int:
    result = _run('ip', '-n', namespace, '-s', '-j', 'link', 'show', 'dev', device)
    try:
        return int(json.loads(result.stdout)[0]['stats64']['tx']['dropped'])
    except (ValueError, KeyError, IndexError, TypeError):
        return -1


# ---------------------------------------------------------------------------- script
def main(argv: list[str] | None = None) -> int:
    """Run the forwarder (``forward``) or hold a link until interrupted (``up``).

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    fwd = sub.add_parser('forward', help='copy packets between two TUN fds (used by LossyLink)')
    fwd.add_argument('fd_a', type=int)
    fwd.add_argument('fd_b', type=int)
    fwd.add_argument('--seed', type=int, default=0)
    up = sub.add_parser('up', help='make a link and hold it until Ctrl-C')
    up.add_argument('--loss', type=float, default=0.0, help='probability per packet')
    up.add_argument('--delay', type=float, default=0.0, help='seconds each way')
    up.add_argument('--jitter', type=float, default=0.0, help='seconds each way')
    up.add_argument('--backend', default='auto', choices=('auto', 'netem', 'tun'))
    up.add_argument('--seed', type=int, default=0)
    args = parser.parse_args(argv)
    if args.command == 'forward':
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
        forward(args.fd_a, args.fd_b, args.seed)
        return 0
    imp = Impairment(args.loss, args.delay, args.jitter)
    with LossyLink(imp, backend=args.backend, seed=args.seed) as link:
        print(f'{link.backend}: {link.namespaces[0]} {link.addresses[0]} <-> '
              f'{link.namespaces[1]} {link.addresses[1]}, {imp.describe()} each way'
              + (f' (netem: {link.netem_refusal})' if link.netem_refusal else ''), flush=True)
        try:
            while True:
                time.sleep(5.0)
                print(json.dumps(link.stats()), flush=True)
        except KeyboardInterrupt:
            pass
    return 0


if __name__ == '__main__':
    sys.exit(main())
