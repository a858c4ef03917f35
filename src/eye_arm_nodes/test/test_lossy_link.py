"""The lossy link's pure parts: the loss draw, the delay queue, the forwarder's protocol.

No timing assertions: the delay line runs on a fake clock; the forwarder is checked on
datagram socket pairs for what it forwards, drops and reports, not for when.
"""
from __future__ import annotations

import json
import math
import os
import socket
import threading

import pytest

from eye_arm_nodes.testing.lossy_link import (
    DelayLine,
    Impairment,
    LossyLink,
    _netem_args,
    forward,
)


def test_impairment_is_checked():
    for bad in ({'loss': -0.1}, {'loss': 1.5}, {'delay': -0.01}, {'jitter': -1.0},
                {'limit': 0}):
        with pytest.raises(ValueError):
            Impairment(**bad)
    assert Impairment(loss=0.05, delay=0.02, jitter=0.005).describe() == \
        '5.0 % loss, 20 ms delay, +-5 ms jitter'


def test_measured_loss_is_within_binomial_bounds():
    n, p = 20000, 0.05
    line = DelayLine(Impairment(loss=p, limit=n), seed=7)
    kept = sum(line.offer(bytes(100), now=i * 1e-4) for i in range(n))
    dropped = n - kept
    sd = math.sqrt(n * p * (1 - p))
    assert abs(dropped - n * p) <= 4.5 * sd, dropped
    assert line.stats.dropped == dropped and line.stats.received == n
    assert line.stats.bytes_dropped == 100 * dropped
    assert len(line.pop_due(10.0)) == kept == line.stats.forwarded
    assert line.stats.bytes_forwarded == 100 * kept


def test_no_loss_and_certain_loss():
    clean = DelayLine(Impairment(loss=0.0), seed=1)
    assert all(clean.offer(b'x', now=0.0) for _ in range(1000))
    lost = DelayLine(Impairment(loss=1.0), seed=1)
    assert not any(lost.offer(b'x', now=0.0) for _ in range(1000))
    assert lost.next_due() is None and lost.pop_due(1.0) == []


def test_a_seed_gives_one_sequence_of_drops():
    def drops(seed):
        line = DelayLine(Impairment(loss=0.3), seed=seed)
        return [line.offer(b'x', now=0.0) for _ in range(500)]
    assert drops(3) == drops(3)
    assert drops(3) != drops(4)


def test_delivered_packets_keep_their_order_and_are_held_for_the_delay():
    delay = 0.02
    line = DelayLine(Impairment(loss=0.1, delay=delay), seed=5)
    arrivals = {}
    step = 0.001
    delivered = []                      # (packet number, time it was taken)
    for k in range(2000):
        now = k * step
        if k % 3 == 0:                  # a packet every 3 ms, numbered by its arrival
            number = len(arrivals)
            if line.offer(number.to_bytes(4, 'big'), now):
                arrivals[number] = now
        delivered += [(int.from_bytes(p, 'big'), now) for p in line.pop_due(now)]
    numbers = [n for n, _ in delivered]
    assert numbers == sorted(numbers)                        # no reordering
    assert set(numbers) == {n for n, t in arrivals.items() if t + delay <= 1999 * step}
    for number, taken in delivered:
        due = arrivals[number] + delay
        assert due - 1e-9 <= taken < due + step + 1e-9       # not early; at the first look


def test_jitter_never_reorders_nor_delivers_before_the_least_delay():
    imp = Impairment(delay=0.02, jitter=0.015, limit=10000)
    line = DelayLine(imp, seed=11)
    times = [i * 0.0005 for i in range(3000)]
    for i, t in enumerate(times):
        line.offer(i.to_bytes(4, 'big'), t)
    dues = [due for due, _ in line.queue]
    order = [int.from_bytes(p, 'big') for _, p in line.queue]
    assert order == list(range(len(times)))
    assert dues == sorted(dues)
    latest = 0.0
    for t, due in zip(times, dues, strict=True):
        assert due >= t + imp.delay - imp.jitter - 1e-12
        latest = max(latest, t + imp.delay + imp.jitter)
        assert due <= latest + 1e-12
    # packets further apart than twice the jitter are never held back for the one ahead:
    # their delays are the delay plus the uniform draw, over most of its range
    sparse = DelayLine(imp, seed=11)
    for i in range(500):
        sparse.offer(b'x', i * 0.05)
    spread = [due - i * 0.05 for i, (due, _) in enumerate(sparse.queue)]
    assert imp.delay - imp.jitter <= min(spread) and max(spread) <= imp.delay + imp.jitter
    assert max(spread) - min(spread) > 1.8 * imp.jitter


def test_a_full_queue_drops_and_counts_overflow():
    line = DelayLine(Impairment(delay=1.0, limit=10), seed=0)
    kept = [line.offer(b'abc', now=0.0) for _ in range(15)]
    assert kept == [True] * 10 + [False] * 5
    assert line.stats.overflow == 5 and line.stats.dropped == 0
    assert line.stats.bytes_dropped == 15


def test_a_new_impairment_applies_to_new_packets_only():
    line = DelayLine(Impairment(delay=0.5), seed=0)
    line.offer(b'old', now=0.0)
    line.set_impairment(Impairment(delay=0.0))
    line.offer(b'new', now=0.1)
    # the new packet may not overtake the old one
    assert line.pop_due(0.1) == [] and line.pop_due(0.5) == [b'old', b'new']


def test_a_link_is_checked_before_anything_is_made():
    with pytest.raises(ValueError, match='15 characters'):
        LossyLink(tag='t' * 12)
    with pytest.raises(ValueError, match='backend'):
        LossyLink(backend='wifi')
    link = LossyLink(tag='abc', subnet='10.214.7')
    assert link.namespaces == ('lossyabca', 'lossyabcb')
    assert link.addresses == ('10.214.7.1', '10.214.7.2')
    assert link.exec_prefix(1) == ['ip', 'netns', 'exec', 'lossyabcb']
    link.close()                     # nothing made: nothing to remove


def test_netem_arguments():
    assert _netem_args(Impairment(loss=0.05, delay=0.02)) == [
        'limit', '1000', 'delay', '20000us', 'loss', '5%']
    assert _netem_args(Impairment(delay=0.02, jitter=0.005, limit=50)) == [
        'limit', '50', 'delay', '20000us', '5000us']


class Control:
    """The forwarder's control lines over two pipes."""

    def __init__(self) -> None:
        rd, self.wr = os.pipe()
        self.rd, wr = os.pipe()
        self.to_fwd = os.fdopen(rd, 'r')
        self.from_fwd = os.fdopen(wr, 'w')
        self.answers = os.fdopen(self.rd, 'r')

    def ask(self, request: dict) -> dict:
        os.write(self.wr, (json.dumps(request) + '\n').encode())
        return json.loads(self.answers.readline())


def test_the_forwarder_copies_drops_counts_and_stops():
    a_dev, a_net = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    b_dev, b_net = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    ctl = Control()
    thread = threading.Thread(target=forward, args=(a_dev.fileno(), b_dev.fileno(), 9),
                              kwargs={'control_in': ctl.to_fwd, 'control_out': ctl.from_fwd},
                              daemon=True)
    thread.start()
    assert json.loads(ctl.answers.readline())['ready']
    b_net.settimeout(10.0)
    a_net.settimeout(10.0)
    # clean: what one side sends, the other receives whole, both ways
    a_net.send(b'to b')
    assert b_net.recv(100) == b'to b'
    b_net.send(b'to a' * 100)
    assert a_net.recv(1000) == b'to a' * 100
    # every packet from a dropped, none from b
    answer = ctl.ask({'op': 'set', 'a_to_b': {'loss': 1.0}})
    assert answer['a_to_b']['impairment']['loss'] == 1.0
    assert answer['b_to_a']['impairment']['loss'] == 0.0
    for _ in range(5):
        a_net.send(b'lost')
    b_net.send(b'marker')
    assert a_net.recv(100) == b'marker'
    stats = ctl.ask({'op': 'stats'})
    assert stats['a_to_b']['stats']['dropped'] == 5
    assert stats['a_to_b']['stats']['forwarded'] == 1
    assert stats['b_to_a']['stats']['forwarded'] == 2
    assert stats['b_to_a']['stats']['bytes_forwarded'] == 400 + 6
    assert ctl.ask({'op': 'stop'}) == {'stopped': True}
    thread.join(10.0)
    assert not thread.is_alive()
    for s in (a_dev, a_net, b_dev, b_net):
        s.close()
