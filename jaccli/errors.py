"""The one error class for bad input: printed as ``Error: …`` on stderr, exit status 2."""

import re

import click

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def one_line(message: str) -> str:
    """``message`` on one line: a newline (from a library's message, or echoed from a
    file name or a value) becomes a space, other control characters their ``\\xNN``
    escape, so an error is always one line and cannot send terminal escapes."""
    return _CONTROL.sub(lambda m: " " if m.group() in "\n\r\t" else f"\\x{ord(m.group()):02x}", message)


class InputError(click.ClickException):
    """Bad input or usage: a missing or malformed file, a bad value, a wrong count."""

    exit_code = 2

    def __init__(self, message: str):
        super().__init__(one_line(str(message)))
