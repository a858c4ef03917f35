"""Ctrl-C and SIGTERM raised where a verb can stop, never inside rclpy's executor.

Python raises ``KeyboardInterrupt`` wherever the main thread happens to be when SIGINT
arrives. Raised inside ``Executor.spin_once`` (or while a node is being destroyed) it can
leave the executor half way through taking a callback, and the clean-up that follows may
then wait for ever: a ``ros2 topic echo`` that does not end on Ctrl-C. The verbs therefore
spin inside :func:`deferred`: a signal that comes then is remembered and raised by
:func:`raise_pending` once the spin returns (within its timeout, 50 ms). Anywhere else (a
blocking read of stdin, a sleep) it is raised at once, as Python would.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import signal


class Terminated(Exception):
    """Raised in the main thread when the process receives SIGTERM."""


_deferring = 0
_pending: int | None = None


def _exception(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def _handler(signum: int, frame: object) -> None:
    global _pending
    if _deferring:
        if _pending is None:
            _pending = signum
        return
    raise _exception(signum)


def install() -> dict[int, object] | None:
    """Handle SIGINT and SIGTERM as this module says; returns the previous handlers.

    Returns None (and changes nothing) outside the main thread, where Python cannot set
    signal handlers.
    """
    global _pending
    _pending = None
    try:
        return {sig: signal.signal(sig, _handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:
        return None


def restore(previous: dict[int, object] | None) -> None:
    """Put back the handlers :func:`install` returned."""
    for sig, handler in (previous or {}).items():
        signal.signal(sig, handler)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back while the block runs (they are raised after it)."""
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1


def raise_pending() -> None:
    """Raise the signal that came while deferred, if any (outside any deferred block).

    Examples
    --------
    >>> with deferred():
    ...     _handler(signal.SIGINT, None)      # as if Ctrl-C came while spinning
    >>> try:
    ...     raise_pending()
    ... except KeyboardInterrupt:
    ...     print('interrupted after the spin')
    interrupted after the spin
    """
    global _pending
    if _pending is not None and not _deferring:
        signum, _pending = _pending, None
        raise _exception(signum)
