"""The package's one error type for bad input, the values its messages quote, and a full disk.

Every error on user input is a :class:`DataError` whose message is one line that names the
file and what is wrong; a value quoted in it is cut to a readable length (never a whole
2 MB cell)."""

from __future__ import annotations

import errno
import reprlib


class DataError(ValueError):
    """Bad user input; the message is one line naming the file and the problem."""


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxdict, _REPR.maxlist, _REPR.maxstring, _REPR.maxother = 2, 4, 4, 40, 40


def shorten(text, limit: int = 60) -> str:
    """``text`` (a str) as is when short, else its two ends around the number of characters."""
    text = str(text)
    if len(text) <= limit:
        return text
    half = limit // 2
    return f"{text[:half]}...{text[-half // 2:]} ({len(text)} characters)"


def short_repr(value, limit: int = 60) -> str:
    """A bounded repr: reprlib stops at a few items and levels, so a YAML alias bomb of
    gigabytes is never expanded just to be quoted."""
    return shorten(_REPR.repr(value), limit)


# Write failures that are the machine's, not the code's: one line saying what to do.
FULL_ERRNOS = {errno.ENOSPC: "no space left on the device: free some space, then rerun",
               errno.EDQUOT: "disk quota exceeded: free some space, then rerun",
               errno.EROFS: "read-only file system: write the results elsewhere"}


def storage_error(e: OSError) -> str | None:
    """One line for a write that failed for want of space or a read-only disk (the file
    named), else None; such an error reaches the user through several chained ones."""
    while e is not None:
        if isinstance(e, OSError) and e.errno in FULL_ERRNOS:
            return f"{e.filename or 'writing the results'}: {FULL_ERRNOS[e.errno]}"
        e = e.__cause__ or e.__context__
    return None
