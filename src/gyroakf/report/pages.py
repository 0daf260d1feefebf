"""The report's front page and its tables as pages a browser shows: what the run found in
three sentences, the paper's filtered ratios beside ours (the dot plot's points), and
self-contained HTML pages of the tables (Snakemake's report displays an HTML file in the
page; a CSV it can only offer for download).

Every sentence is formatted from the comparison rows of :mod:`gyroakf.report.reproduction`
and the interval rows of the trade-off stage; nothing is written by hand.
"""

from __future__ import annotations

import base64
import html
import math

# The paper's filtered experiments: the comparison's section (its first word) and the
# interval rows' experiment.
EXPERIMENTS = (("Table 2", "constant"), ("Changing rate", "changing"), ("Long term", "long"))
RATIOS = (("KF / raw", "kf_over_raw"), ("A-KF / raw", "akf_over_raw"), ("A-KF / KF", "akf_over_kf"))
SOURCES = ("fitted", "paper", "gmwm")


def _ok(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def _pct(x) -> str:
    return f"{100 * x:.3g} %"


def _and(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def ratio_points(rows: list[dict], intervals: list[dict] | None = None) -> list[dict]:
    """The paper's filtered ratios (KF/raw, A-KF/raw, A-KF/KF of Table 2, the changing-rate
    and the long-term run) with ours: one dict per ratio the comparison has,
    ``{"label", "paper", "ours": {model source: (estimate, lo, hi)}}``. ``rows``: the
    comparison rows; ``intervals``: the trade-off stage's bootstrap rows (the first log of
    each experiment), else the comparison's fitted and paper-model values without interval.

    Examples
    --------
    >>> rows = [{"section": "Table 2 (40 deg/s)", "quantity": "KF / raw", "paper_value": 0.315,
    ...          "ours": 0.34, "ours_paper_model": 0.05}]
    >>> (point,) = ratio_points(rows)
    >>> point["label"], point["paper"], point["ours"]["fitted"]
    ('Table 2: KF / raw', 0.315, (0.34, nan, nan))
    """
    out = []
    for section, experiment in EXPERIMENTS:
        for quantity, key in RATIOS:
            row = next((r for r in rows if r["section"].startswith(section) and r["quantity"] == quantity
                        and _ok(r["paper_value"])), None)
            if row is None:
                continue
            ivs = [r for r in intervals or [] if r["experiment"] == experiment and r["ratio"] == key]
            first = ivs[0]["log"] if ivs else None
            ours = {r["model_source"]: (r["estimate"], r["lo"], r["hi"]) for r in ivs if r["log"] == first}
            if not ours:
                ours = {s: (v, math.nan, math.nan) for s, v in
                        (("fitted", row["ours"]), ("paper", row["ours_paper_model"])) if _ok(v)}
            if ours:
                out.append({"label": f"{section}: {quantity}", "paper": row["paper_value"], "ours": ours})
    return out


def findings(rows: list[dict], tolerance: float) -> list[str]:
    """What the run found, in three sentences: how close the raw statistics are (Table 1),
    what the filters leave of the raw variance in the paper's first filtered experiment
    against what it prints, and how many of the filtered ratios it prints any model source
    reproduces within ``tolerance`` (a fraction).

    Examples
    --------
    >>> rows = [{"section": "Table 1", "quantity": "variance at 5 deg/s", "ratio": 1.02},
    ...         {"section": "Table 1", "quantity": "variance at 10 deg/s", "ratio": 0.97},
    ...         {"section": "Table 2 (40 deg/s)", "quantity": "KF / raw", "paper_value": 0.315,
    ...          "ours": 0.34, "ours_paper_model": 0.05}]
    >>> import textwrap
    >>> for s in findings(rows, 0.1):
    ...     print(textwrap.fill(s, 90))
    The raw statistics agree with the paper's: its 2 Table 1 variances are matched within 3 %
    (largest difference).
    Table 2 (40 deg/s): the paper's KF leaves 31.5 % of the raw variance; ours leaves 34 %
    (fitted model) and 5 % (paper's model).
    1 of the 1 filtered ratios the paper prints (the figure's rows) is reproduced within 10 %
    by any model source (Table 2: KF / raw); the reproduction table gives the reason for each
    other difference.
    """
    t1 = [r["ratio"] for r in rows if r["section"] == "Table 1" and _ok(r.get("ratio"))]
    if t1:
        worst = max(abs(x - 1) for x in t1)
        first = (f"The raw statistics {'agree with' if worst <= tolerance else 'differ from'} the "
                 f"paper's: its {len(t1)} Table 1 variances are matched within {_pct(worst)} "
                 "(largest difference).")
    else:
        first = "This dataset has no constant-rate logs, so the paper's Table 1 is not measured."
    points = ratio_points(rows)
    if points:
        section = points[0]["label"].split(": ")[0]
        full = next(r["section"] for r in rows if r["section"].startswith(section))
        group = [p for p in points if p["label"].startswith(section) and "/ raw" in p["label"]]
        names = [p["label"].split(": ")[1].split(" /")[0] for p in group]
        paper = _and([_pct(p["paper"]) for p in group]) if group else ""
        verb = "leaves" if len(group) == 1 else "leave"
        # each model source that has every ratio of the group; else each ratio by its own
        ours = [f"{_and([_pct(p['ours'][s][0]) for p in group])} ({what})"
                for s, what in (("fitted", "fitted model"), ("paper", "paper's model"))
                if group and all(s in p["ours"] for p in group)] or [
            f"{_pct(v[0])} ({p['label'].split(': ')[1]}, {s} model)"
            for p in group for s, v in p["ours"].items()]
        second = (f"{full}: the paper's {_and(names)} {verb} {paper} of the raw variance; ours "
                  f"{verb} {_and(ours)}." if group and ours else
                  f"{full}: the paper prints no filtered-to-raw ratio this run measures.")
        hits = [p["label"] for p in points
                if any(abs(v[0] / p["paper"] - 1) <= tolerance for v in p["ours"].values())]
        third = (f"{len(hits)} of the {len(points)} filtered ratios the paper prints (the figure's rows) "
                 f"{'is' if len(hits) == 1 else 'are'} reproduced within {_pct(tolerance)} by any "
                 f"model source{' (' + _and(hits) + ')' if hits else ''}; the reproduction table "
                 "gives the reason for each other difference.")
    else:
        second = "No filter experiment ran on this dataset (no constant-rate, changing-rate or long log)."
        third = "The reproduction table lists the paper's numbers this dataset does measure."
    return [first, second, third]


# ------------------------------------------------------------------ HTML pages
STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 1.2em; color: #1f2328; }
h1 { font-size: 1.3em; } h2 { font-size: 1.1em; margin-top: 1.6em; }
p.caption { max-width: 60em; color: #444; }
table { border-collapse: collapse; margin: 0.6em 0; }
th, td { border: 1px solid #d0d7de; padding: 3px 8px; vertical-align: top; }
th { background: #f6f8fa; text-align: left; position: sticky; top: 0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.text { max-width: 40em; }
pre { background: #f6f8fa; padding: 0.8em; white-space: pre-wrap; }
"""


def _fmt(x) -> tuple[str, str]:
    """A cell's text and class: numbers to four significant digits, right-aligned."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "", "num"
    if isinstance(x, bool):
        return str(x), "text"
    if isinstance(x, (int, float)):
        return (f"{x:d}" if isinstance(x, int) else f"{x:.4g}"), "num"
    return str(x), "text"


def html_table(records: list[dict], columns: list[str] | None = None) -> str:
    """An HTML table of ``records`` (dicts of one row each), with ``columns`` (default: the
    first record's keys) as its header.

    Examples
    --------
    >>> print(html_table([{"rate_dps": 40, "var_dps2": 0.02688}]))
    <table><thead><tr><th>rate_dps</th><th>var_dps2</th></tr></thead>
    <tbody><tr><td class="num">40</td><td class="num">0.02688</td></tr></tbody></table>
    """
    columns = columns or (list(records[0]) if records else [])
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = []
    for r in records:
        cells = (_fmt(r.get(c)) for c in columns)
        body.append("<tr>" + "".join(f'<td class="{k}">{html.escape(t)}</td>' for t, k in cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead>\n<tbody>{''.join(body)}</tbody></table>"


def findings_html(sentences: list[str], png: bytes, alt: str) -> str:
    """The front page's fragment: the sentences as paragraphs and the figure (PNG bytes)
    embedded as a data URI, so that the report needs no file beside it.

    Examples
    --------
    >>> findings_html(["One.", "Two."], b"", "a figure").splitlines()[:2]
    ['<p>One.</p>', '<p>Two.</p>']
    """
    uri = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
    return "\n".join([f"<p>{html.escape(s)}</p>" for s in sentences]
                     + [f'<img src="{uri}" alt="{html.escape(alt)}" style="width: 100%">']) + "\n"


def html_page(title: str, caption: str, blocks: list[str]) -> str:
    """A self-contained HTML page: a title, the caption and the blocks (HTML) under it."""
    return (f'<!doctype html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}'
            f"</title><style>{STYLE}</style></head><body>\n<h1>{html.escape(title)}</h1>\n"
            f'<p class="caption">{html.escape(caption)}</p>\n' + "\n".join(blocks) + "\n</body></html>\n")


def section_tables(rows: list[dict], key: str) -> list[str]:
    """One ``<h2>`` and table per value of ``rows[key]``, in the rows' order (the key's
    column left out of each table)."""
    out, seen = [], []
    for r in rows:
        if r[key] not in seen:
            seen.append(r[key])
    for value in seen:
        group = [{k: v for k, v in r.items() if k != key} for r in rows if r[key] == value]
        out += [f"<h2>{html.escape(str(value))}</h2>", html_table(group)]
    return out


def reproduction_blocks(rows: list[dict]) -> list[str]:
    """The comparison as HTML sections: each of the paper's sections a table (paper, ours
    with the fitted and the paper's model, ratios, the reason they differ)."""

    def cell(x, percent):
        return f"{100 * x:.1f}%" if percent and _ok(x) else x

    table = [{"section": r["section"], "quantity": r["quantity"], "paper": r["paper"],
              "ours (fitted)": cell(r["ours"], r["percent"]), "ratio": r["ratio"],
              "ours (paper model)": cell(r["ours_paper_model"], r["percent"]),
              "ratio (paper model)": r["ratio_paper_model"], "why they differ": r["explanation"]}
             for r in rows]
    return section_tables(table, "section")

