"""Markdown tables of the reports, by tabulate's ``pipe`` format (what pandas'
``DataFrame.to_markdown`` calls), without importing pandas."""

from __future__ import annotations

from tabulate import tabulate

ALIGN = {"l": "left", "r": "right"}


def table(rows, header: list[str], align: str) -> list[str]:
    """The lines of a Markdown table: ``rows`` of cells the caller formatted as text (kept as
    they are: no number parsing), under ``header``; ``align`` holds a letter per column,
    ``l`` (left) or ``r`` (right).

    Examples
    --------
    >>> print("\\n".join(table([["40", "0.0269"], ["-40", "0.0270"]], ["rate (deg/s)", "variance"], "rr")))
    |   rate (deg/s) |   variance |
    |---------------:|-----------:|
    |             40 |     0.0269 |
    |            -40 |     0.0270 |
    """
    return tabulate([list(r) for r in rows], headers=header, tablefmt="pipe", disable_numparse=True,
                    colalign=[ALIGN[a] for a in align]).splitlines()
