"""The package's one error type for bad input, and the values its messages quote.

Every error on user input is a :class:`DataError` whose message is one line that names the
file and what is wrong; a value quoted in it is cut to a readable length (never a whole
2 MB cell)."""

from __future__ import annotations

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
