"""Errors raised by the verbs and reported by :func:`ros2cli_lite.cli.main`."""

from __future__ import annotations


class CliError(Exception):
    """A user-facing error: printed on stderr as one line, then the process exits non-zero.

    Parameters
    ----------
    message : str
        The text printed on stderr.
    returncode : int, optional
        The exit code of the process (default 1).
    """

    def __init__(self, message: str, returncode: int = 1) -> None:
        super().__init__(message)
        self.message = message
        self.returncode = returncode
