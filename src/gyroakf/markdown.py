"""Markdown tables of the reports, by pandas' ``DataFrame.to_markdown`` (tabulate)."""

from __future__ import annotations

import pandas as pd

ALIGN = {"l": "left", "r": "right"}


def table(rows, header: list[str], align: str) -> list[str]:
    """The lines of a Markdown table: ``rows`` of cells the caller formatted as text (kept as
    they are: no number parsing), under ``header``; ``align`` holds a letter per column,
    ``l`` (left) or ``r`` (right)."""
    df = pd.DataFrame(list(rows), columns=header, dtype=object)
    return df.to_markdown(index=False, disable_numparse=True,
                          colalign=[ALIGN[a] for a in align]).splitlines()
