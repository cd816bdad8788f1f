"""Reading the text files pp_pin is given (TOML), bounded and with a one-line error."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from .exceptions import PPPinError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

MAX_TEXT_BYTES = 16 * 2**20
"""The largest text file read [bytes] (scenarios and campaigns are a few kB)."""


def read_text(path: Path, error: type[PPPinError]) -> str:
    """The UTF-8 text of ``path`` (a leading byte-order mark dropped).

    Raises:
        error: The file cannot be read, is larger than `MAX_TEXT_BYTES` or is not UTF-8.
    """
    try:
        size = path.stat().st_size
        if size > MAX_TEXT_BYTES:
            raise error(f"{path}: {size} bytes; at most {MAX_TEXT_BYTES} are read")
        data = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror})") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise error(
            f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} on line {line}); save the "
            "file as UTF-8"
        ) from None


def too_long(exc: ValueError) -> str:
    """What an over-long integer's ValueError (Python's 4300-digit limit) means, in words."""
    digits = re.search(r"value has (\d+) digits", str(exc))
    count = f"{digits[1]} digits" if digits else "too many digits"
    return f"an integer of {count}; at most {sys.get_int_max_str_digits()} are read"


def read_toml(path: Path, error: type[PPPinError]) -> dict:
    """The parsed TOML of ``path``.

    Raises:
        error: As `read_text`, or the text is not valid TOML (nested too deeply, or an
            integer too long to read).
    """
    text = read_text(path, error)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML ({exc})") from None
    except ValueError as exc:  # an over-long integer
        raise error(f"{path}: not valid TOML ({too_long(exc)})") from None
    except RecursionError:
        raise error(f"{path}: not valid TOML (nested too deeply)") from None


def plain_label(text: str) -> str:
    """``text`` as matplotlib draws it literally, whatever a file name holds.

    ``$`` is escaped (no mathtext), and what UTF-8 cannot encode (a name's bytes that are
    not UTF-8) becomes escapes.
    """
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return text.replace("$", r"\$")
