"""jaccli's exceptions: plain Python exceptions, so the library stands without the command line.

The readers and the numeric modules raise them; only :mod:`jaccli.cli` turns one into the
``Error: …`` line on stderr and the exit status :attr:`JaccliError.exit_code`. From Python::

    try:
        chain = jaccli.load(path)
    except jaccli.InputError as exc:
        print(exc.message)
"""

import re

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def one_line(message: str) -> str:
    """``message`` on one line: a newline (from a library's message, or echoed from a
    file name or a value) becomes a space, other control characters their ``\\xNN``
    escape, so an error is always one line and cannot send terminal escapes."""
    return _CONTROL.sub(lambda m: " " if m.group() in "\n\r\t" else f"\\x{ord(m.group()):02x}", message)


class JaccliError(Exception):
    """What jaccli refuses to do. ``message`` (also ``str(exc)``) is one line
    (:func:`one_line`); ``exit_code`` is the command's exit status for it."""

    exit_code = 1

    def __init__(self, message: str):
        self.message = one_line(str(message))
        super().__init__(self.message)


class InputError(JaccliError):
    """Bad input or usage: a missing or malformed file, a bad value, a wrong count. Exit status 2."""

    exit_code = 2


class WriteError(JaccliError):
    """Output could not be written: a full disk, an I/O error, a closed standard output
    (a closed pipe is not an error: jaccli stops quietly). ``where`` names the output
    (``stdout``, ``-o arm.png``). Exit status 74 (``EX_IOERR`` of sysexits.h)."""

    exit_code = 74

    def __init__(self, where: str, reason: str):
        self.where = where
        super().__init__(f"cannot write {where}: {reason}")
