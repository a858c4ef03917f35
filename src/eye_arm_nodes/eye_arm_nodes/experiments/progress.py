"""Progress of a long experiments run: what is being done now, shown every few seconds.

The experiments' shared functions (renders, fits, cross-validations) record what they are
doing with :func:`status`; the ``experiments`` command runs a :class:`Heartbeat` that shows
the latest status: on a terminal one line rewritten every second, otherwise (a log file) a
new line every 10 s, so that a log shows life without filling up.  Libraries never print;
only the heartbeat, which the command owns, writes to its stream.
"""
from __future__ import annotations

from collections.abc import Callable
import threading
import time
from typing import TextIO

__all__ = ['Heartbeat', 'current_status', 'status']

_LOCK = threading.Lock()
_CURRENT = {'text': ''}


def status(text: str) -> None:
    """Record what the running experiment does now (shown by the command's heartbeat).

    Parameters
    ----------
    text : str
        A short description, e.g. ``'5-fold CV of classic on 88 pairs'``.

    Examples
    --------
    >>> status('rendering 97 poses')
    >>> current_status()
    'rendering 97 poses'
    """
    with _LOCK:
        _CURRENT['text'] = str(text)


def current_status() -> str:
    """The text of the latest :func:`status` call (empty before any)."""
    with _LOCK:
        return _CURRENT['text']


class Heartbeat:
    r"""Show the current experiment and its latest status at a fixed interval.

    Parameters
    ----------
    stream : file-like
        Where the lines go (the command's stdout).
    interval : float, optional
        Seconds between two lines; default 1 s on a terminal, 10 s otherwise.
    clock : callable, optional
        Monotonic clock in seconds (a fake one in tests).
    tty : bool, optional
        Whether ``stream`` is a terminal (default: ``stream.isatty()``).  On a terminal the
        status line is rewritten in place (``\r``); otherwise each status is a new line.

    Notes
    -----
    :meth:`tick` writes when the interval has passed since the last line;
    :meth:`run_in_thread` calls it from a daemon thread until :meth:`stop`.  :meth:`say`
    writes a permanent line, clearing the terminal's status line first, so the two never
    mix.

    Examples
    --------
    >>> import io
    >>> t = [0.0]
    >>> out = io.StringIO()
    >>> beat = Heartbeat(out, interval=10.0, clock=lambda: t[0], tty=False)
    >>> beat.begin('coat')
    >>> status('fitting maxmin_alpha on 88 pairs')
    >>> t[0] = 12.0
    >>> beat.tick()
    True
    >>> out.getvalue()
    '[experiments] coat, 12 s: fitting maxmin_alpha on 88 pairs\n'
    """

    def __init__(self, stream: TextIO, interval: float | None = None,
                 clock: Callable[[], float] = time.monotonic, tty: bool | None = None) -> None:
        self.stream = stream
        if tty is None:
            isatty = getattr(stream, 'isatty', None)
            tty = bool(isatty()) if callable(isatty) else False
        self.tty = bool(tty)
        interval = (1.0 if self.tty else 10.0) if interval is None else float(interval)
        if not interval > 0:
            raise ValueError(f'interval must be > 0 s, got {interval}')
        self.interval = interval
        self.clock = clock
        self._label = ''
        self._started = clock()
        self._last = clock()
        self._lock = threading.Lock()
        self._shown = False
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def begin(self, label: str) -> None:
        """Start timing a new experiment called ``label`` (its status is cleared)."""
        with self._lock:
            self._label = str(label)
            self._started = self._last = self.clock()
        status('')

    def line(self) -> str:
        """The status line as it would be shown now."""
        elapsed = self.clock() - self._started
        text = current_status()
        return f'[experiments] {self._label}, {elapsed:.0f} s' + (f': {text}' if text else '')

    def tick(self) -> bool:
        """Write the status line if the interval has passed; return whether it wrote."""
        with self._lock:
            now = self.clock()
            if now - self._last < self.interval:
                return False
            self._last = now
            text = self.line()
            if self.tty:
                self.stream.write('\r' + text[:150] + '\x1b[K')
                self._shown = True
            else:
                self.stream.write(text + '\n')
            self.stream.flush()
            return True

    def say(self, text: str) -> None:
        """Write a permanent line (clearing a terminal's status line first)."""
        with self._lock:
            if self._shown:
                self.stream.write('\r\x1b[K')
                self._shown = False
            self.stream.write(text + '\n')
            self.stream.flush()
            self._last = self.clock()

    def run_in_thread(self, poll: float = 0.25) -> None:
        """Call :meth:`tick` every ``poll`` seconds from a daemon thread."""
        if self._thread is not None:
            raise RuntimeError('the heartbeat thread is already running')

        def loop() -> None:
            while not self._stop.wait(poll):
                self.tick()

        self._thread = threading.Thread(target=loop, name='experiments-heartbeat', daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop the thread (if any) and clear a terminal's status line."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        with self._lock:
            if self._shown:
                self.stream.write('\r\x1b[K')
                self.stream.flush()
                self._shown = False
