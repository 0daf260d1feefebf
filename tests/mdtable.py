"""Reading the reports' Markdown tables in tests: cells without their padding."""


def rows(text: str) -> list[list[str]]:
    """The cells of every table row in ``text`` (separator rows left out)."""
    out = []
    for line in text.splitlines():
        if line.startswith("|") and line.endswith("|"):
            cells = [c.strip() for c in line[1:-1].split("|")]
            if not all(set(c) <= set(":-") and c for c in cells):
                out.append(cells)
    return out


def has_cells(text: str, *cells: str) -> bool:
    """Whether a table row of ``text`` holds ``cells`` side by side."""
    n = len(cells)
    return any(list(cells) == r[i:i + n] for r in rows(text) for i in range(len(r) - n + 1))
