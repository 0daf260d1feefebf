"""The generated parts of the documentation, written into ``docs/_generated/`` when a build
starts, so that they cannot drift from what they describe:

- the manifest and config references, from ``workflow/schemas/*.schema.yaml`` (every key
  with its type, default, whether required, and description);
- the command-line reference, from the argparse parsers of ``gyroakf.cli.main``;
- the API reference, one page per module (autodoc), grouped by subpackage in the order of
  ``gyroakf.SUBPACKAGES`` (the order ``tests/test_layers.py`` checks the imports by), and
  the architecture page's folder tree;
- the notebooks, from their executed copies in ``results/<dataset>/notebooks/`` when the
  pipeline has run, else the unexecuted ones in ``notebooks/`` (MyST-NB renders them as
  they are: it executes nothing).
"""

from __future__ import annotations

import argparse
import ast
import importlib
import json
import re
import shutil
from pathlib import Path

import yaml

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
OUT = DOCS / "_generated"


# ------------------------------------------------------------------ schema references
def _resolve(node: dict, root: dict) -> dict:
    while isinstance(node, dict) and "$ref" in node:
        ref = node["$ref"]
        target = root
        for part in ref.lstrip("#/").split("/"):
            target = target[part]
        node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def _type(node: dict, root: dict) -> str:
    """A short type: enums listed, alternatives joined by 'or', arrays as 'list of ...'."""
    node = _resolve(node, root)
    if "const" in node:
        return f"`{json.dumps(node['const'])}`"
    if "enum" in node:
        return " / ".join(f"`{json.dumps(v)}`" for v in node["enum"])
    for key in ("oneOf", "anyOf"):
        if key in node and all(isinstance(a, dict) and ("type" in a or "const" in a or "enum" in a
                                                        or "$ref" in a) for a in node[key]):
            return " or ".join(_type(a, root) for a in node[key])
    t = node.get("type")
    if t == "array":
        items = node.get("items")
        return f"list of {_type(items, root)}" if isinstance(items, dict) and items else "list"
    if t == "object" and isinstance(node.get("additionalProperties"), dict):
        return f"mapping to {_type(node['additionalProperties'], root)}"
    bounds = [f"{op} {node[k]}" for k, op in (("minimum", ">="), ("exclusiveMinimum", ">"),
                                               ("maximum", "<="), ("exclusiveMaximum", "<")) if k in node]
    return (t or "any") + (f" ({', '.join(bounds)})" if bounds else "")


def _cell(text) -> str:
    """Text for a Markdown table cell: one line, its pipes and angle brackets escaped (a
    ``<name>`` would be taken for an HTML tag and vanish)."""
    return str(text).replace("|", "\\|").replace("<", "\\<").replace("\n", " ")


def schema_rows(node: dict, root: dict, path: str = "", required: bool = False):
    """(key path, type, default, required, description) of every key, depth first; the
    items of a list of objects are written ``key[].sub``."""
    node = _resolve(node, root)
    if path:
        default = f"`{json.dumps(node['default'])}`" if "default" in node else ""
        yield path, _type(node, root), default, "yes" if required else "", node.get("description", "")
    subs = [node]
    if node.get("type") == "array" and isinstance(node.get("items"), dict):
        items = _resolve(node["items"], root)
        subs = [items] + [_resolve(a, root) for a in items.get("oneOf", []) if isinstance(a, dict)]
        path = f"{path}[]"
    for sub in subs:
        need = set(sub.get("required", []))
        for key, child in sub.get("properties", {}).items():
            yield from schema_rows(child, root, f"{path}.{key}" if path else key, key in need)


# The references' groups, as a reader looks a key up: (title, the top-level keys).
SCHEMA_GROUPS = {
    "manifest": [("The dataset", ["name", "sensor", "axis", "axes", "sample_rate_hz", "gyro_unit",
                                  "data_dir"]),
                 ("Readers", ["reader", "min_samples", "despike_sigma"]),
                 ("Logs", ["constant_rate_logs", "changing_rate_logs", "long_logs",
                           "constant_rate_tolerance_dps"]),
                 ("Calibration", ["calibration", "residual_variance"]),
                 ("Stages", ["experiments", "simulate"])],
    "config": [("Datasets", ["datasets", "data_roots"]),
               ("Stages", ["variance_model", "timeseries", "filter", "baselines", "monte_carlo",
                           "experiments", "tradeoff", "hypotheses", "allan", "gmwm"])],
}


def schema_groups(name: str, root: dict) -> list[tuple[str, list[tuple]]]:
    """The schema's rows (:func:`schema_rows`) in the reference's groups; a top-level key no
    group names falls in a last group, "Other"."""
    rows = list(schema_rows(root, root))
    top = lambda p: re.split(r"[.\[]", p)[0]  # noqa: E731
    groups = SCHEMA_GROUPS.get(name, [])
    named = {k for _, keys in groups for k in keys}
    out = [(title, [r for k in keys for r in rows if top(r[0]) == k]) for title, keys in groups]
    rest = [r for r in rows if top(r[0]) not in named]
    return [(t, g) for t, g in out + [("Other", rest)] if g]


def schema_reference(schema_file: Path) -> str:
    """A group's keys in a two-column table: the key, and its description with its type,
    default and whether it is required."""
    root = yaml.safe_load(schema_file.read_text(encoding="utf-8"))
    lines = [f"Generated from `{schema_file.relative_to(ROOT)}` ({root.get('description', '')}). "
             "A key of a list's items is written `key[].sub`; defaults are filled in by the "
             "validation, and a key that is not listed is an error.", ""]
    for title, rows in schema_groups(schema_file.name.split(".")[0], root):
        lines += [f"### {title}", "", "| key | description |", "|---|---|"]
        for p, t, d, r, desc in rows:
            facts = "; ".join(x for x in (t, f"default {d}" if d else "", "required" if r else "") if x)
            text = f"{desc} " if desc else ""
            lines.append(f"| `{p}` | {_cell(text)}*({_cell(facts)})* |")
        lines.append("")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ CLI reference
def cli_reference() -> str:
    from gyroakf.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = ["```text", parser.format_usage().strip(), "```", "",
           "`gyroakf --version` prints the version; `python -m gyroakf` is the same command.", ""]
    for name, p in sub.choices.items():
        out += [f"## `gyroakf {name}`", "", p.description or "", "", "```text",
                p.format_usage().strip(), "```", ""]
        for group in p._action_groups:
            actions = [a for a in group._group_actions if a.option_strings and a.dest != "help"]
            if not actions:
                continue
            title = "options" if group.title in ("options", "optional arguments") else group.title
            out += [f"**{title}**", "",
                    "| option | default | what |", "|---|---|---|"]
            for a in actions:
                flag = ", ".join(f"`{s}`" for s in a.option_strings)
                if a.choices:
                    flag += " {" + ", ".join(map(str, a.choices)) + "}"
                elif a.nargs != 0:
                    flag += f" `{a.metavar or a.dest.upper()}`"
                default = ("required" if a.required else "off" if isinstance(a, argparse._StoreTrueAction)
                           else "none" if a.default is None else f"`{a.default}`")
                out.append(f"| {flag} | {default} | {_cell(a.help or '')} |")
            out.append("")
    return "\n".join(out)


# ------------------------------------------------------------------ API reference
def _plain(text: str) -> str:
    """A docstring's reST roles (:func:`x`, :mod:`~a.b`) as Markdown code, for a table cell."""
    return re.sub(r":(?:func|mod|data|class|meth):`~?([^`]+)`", r"`\1`", text)


def _first_paragraph(doc: str | None) -> str:
    """A docstring's first paragraph on one line; one that opens a literal block ends in '.'."""
    first = " ".join((doc or "").strip().split("\n\n")[0].split())
    return first[:-2] + "." if first.endswith("::") else first


def _modules(sub: str) -> list[str]:
    pkg = Path(importlib.import_module("gyroakf").__file__).parent
    return sorted(f.stem for f in (pkg / sub).glob("*.py") if f.name != "__init__.py")


def _summary(sub: str) -> tuple[str, str, str]:
    """A subpackage's title, its one-line summary and its second paragraph (what it is for)."""
    doc = (importlib.import_module(f"gyroakf.{sub}").__doc__ or "").strip().split("\n\n")
    title, _, summary = doc[0].partition(": ")
    return title, summary.rstrip("."), " ".join(doc[1].split()) if len(doc) > 1 else ""


def entry_points(sub: str) -> list[tuple[str, str]]:
    """(dotted name, what it does) of the functions a subpackage's docstring lists under
    "Start here:", one ``- :func:`gyroakf.x.y.f`: what`` item each (which may wrap)."""
    doc = importlib.import_module(f"gyroakf.{sub}").__doc__ or ""
    _, found, rest = doc.partition("\nStart here:\n")
    if not found:
        return []
    items = rest.strip().split("\n\n")[0].split("\n- ")
    out = []
    for item in items:
        m = re.fullmatch(r"-?\s*:func:`~?([\w.]+)`: (.*)", " ".join(item.split()))
        if m is None:
            raise ValueError(f"gyroakf.{sub}'s 'Start here:' item is not '- :func:`name`: what': {item!r}")
        out.append((m[1], m[2]))
    return out


def page_order(module: str, first: list[str]) -> list[tuple[str, str]]:
    """(name, "function" or "class") of a module's public functions and classes as its page
    shows them: the listed entry points ``first``, then every other one before the
    functions of the module it calls (by the longest chain of calls from a function no
    other calls), ties in the order of the source."""
    source = Path(importlib.import_module(module).__file__).read_text(encoding="utf-8")
    defs = [n for n in ast.parse(source).body
            if isinstance(n, ast.FunctionDef | ast.ClassDef) and not n.name.startswith("_")]
    names = [n.name for n in defs]
    callers = {f: [] for f in names}
    for n in defs:
        for used in {x.id for x in ast.walk(n) if isinstance(x, ast.Name)} & set(names) - {n.name}:
            callers[used].append(n.name)
    depth: dict[str, int] = {}

    def level(f: str, seen: frozenset = frozenset()) -> int:
        if f not in depth:  # a call cycle (recursion through two functions) counts once
            depth[f] = 1 + max((level(c, seen | {f}) for c in callers[f] if c not in seen | {f}),
                               default=-1)
        return depth[f]

    rest = sorted((f for f in names if f not in first), key=lambda f: (level(f), names.index(f)))
    kinds = {n.name: "class" if isinstance(n, ast.ClassDef) else "function" for n in defs}
    return [(f, kinds[f]) for f in [f for f in first if f in kinds] + rest]


def module_page(mod: str, sub: str, summary: str, first: list[str]) -> str:
    """One module's API page: its docstring, then its functions in :func:`page_order`."""
    out = [f"# `{mod}`", "", f"In `gyroakf.{sub}`: {summary}.", "", "```{eval-rst}",
           f".. automodule:: {mod}", "", "```", ""]
    order = page_order(mod, first)
    if order:
        lead = "The functions to start with first, then" if first else "Each function comes"
        out += ["## Functions", "",
                f"{lead} each function before the ones of this module it calls.", "", "```{eval-rst}"]
        for name, kind in order:
            out += [f".. auto{kind}:: {mod}.{name}"] + (["   :members:"] if kind == "class" else []) + [""]
        out += ["```", ""]
    return "\n".join(out)


def api_reference() -> str:
    """The API page's body (a section per subpackage: what it is for, the functions to
    start with, and a table of its modules) and one autodoc page per module."""
    import gyroakf

    pages = OUT / "api"
    pages.mkdir(parents=True, exist_ok=True)
    out = []
    for sub in gyroakf.SUBPACKAGES:
        title, summary, what = _summary(sub)
        starts = entry_points(sub)
        out += [f"## `gyroakf.{sub}`: {title.lower()}", "", _plain(what), ""]
        if starts:
            items = [f"- {{py:func}}`{name.split('.', 2)[2]} <{name}>`: {_plain(text).replace('``', '`')}"
                     for name, text in starts]
            out += ["Start here:", ""] + items + [""]
        out += ["| module | what it does |", "|---|---|"]
        mods = [f"gyroakf.{sub}.{m}" for m in _modules(sub)]
        for mod in mods:
            first = _first_paragraph(importlib.import_module(mod).__doc__)
            out.append(f"| [`{mod}`](_generated/api/{mod}) | {_cell(_plain(first))} |")
            mine = [n.rpartition(".")[2] for n, _ in starts if n.rpartition(".")[0] == mod]
            _write(pages / f"{mod}.md", module_page(mod, sub, summary, mine))
        out += ["", "```{toctree}", ":hidden:", ""] + [f"_generated/api/{m}" for m in mods] + ["```", ""]
    return "\n".join(out)


def package_tree() -> str:
    """The package's folder tree, one line per subpackage (modules and lines counted)."""
    import gyroakf

    pkg = Path(gyroakf.__file__).parent
    rows = []
    for sub in gyroakf.SUBPACKAGES:
        files = list((pkg / sub).glob("*.py"))
        lines = sum(len(f.read_text(encoding="utf-8").splitlines()) for f in files)
        what = _summary(sub)[1].replace("``", "")
        rows.append((f"{sub}/", f"{len(files) - 1} modules, {lines:,} lines", what))
    w0, w1 = (max(len(r[i]) for r in rows) for i in (0, 1))
    out = ["```text", "src/gyroakf/", "  __init__.py  __main__.py"]
    out += [f"  {a:<{w0}}  {b:<{w1}}  {c}" for a, b, c in rows]
    return "\n".join(out + ["```", ""])


# ------------------------------------------------------------------ outputs
# Units of a column, by the suffix of its name (the project writes units into names).
SUFFIX_UNITS = [("_dps2", "(deg/s)^2"), ("_dps", "deg/s"), ("_dph", "deg/h"), ("_deg", "deg"),
                ("_ms", "ms"), ("_hz", "Hz"), ("_s", "s"), ("_samples", "samples")]


def column_unit(name: str) -> str:
    return next((u for suf, u in SUFFIX_UNITS if name.endswith(suf)), "")


def report_entries() -> list[tuple[str, str, str]]:
    """(path under results/, caption file, category) of every report item of the rules, in
    the rules' order: ``report(".../x", caption="../report/c.rst", category="...")`` and
    the filtering rule's ``_report(ds, "tables/x.csv", "c.rst", "item")``."""
    import re

    out = []
    for rule in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        text = rule.read_text(encoding="utf-8")
        for m in re.finditer(r'report\(f?"results/(?:\{[^}]*\}/)?([^"]+)", caption="\.\./report/([^"]+)", '
                             r'category="([^"]+)"', text):
            out.append((m[1], m[2], m[3]))
        for m in re.finditer(r'_report\(ds, "([^"]+)", "([^"]+)", "[^"]+"\)', text):
            out.append((m[1], m[2], "3. Filtering"))
    return out


def caption_text(caption: str) -> str:
    """A report caption as the report of the default config shows it: its template
    rendered with the config's defaults and the default datasets' names."""
    from types import SimpleNamespace

    import jinja2

    from gyroakf.common.schemas import defaults

    config = yaml.safe_load((ROOT / "config.yaml").read_text(encoding="utf-8"))
    names = [yaml.safe_load((ROOT / m).read_text(encoding="utf-8"))["name"] for m in config["datasets"]]
    params = SimpleNamespace(datasets=names, **defaults("hypotheses"))
    text = (ROOT / "workflow" / "report" / caption).read_text(encoding="utf-8")
    smk = SimpleNamespace(params=params, config=config)
    return " ".join(jinja2.Template(text).render(snakemake=smk).split())


def outputs_reference() -> str:
    columns = yaml.safe_load((DOCS / "columns.yaml").read_text(encoding="utf-8"))
    entries = sorted(report_entries(), key=lambda e: (e[2], e[0]))
    out, category = [], None
    for path, caption, cat in entries:
        if cat != category:
            category = cat
            out += [f"## {cat.split('. ', 1)[-1].capitalize()}", ""]
        where = path if path.startswith("hypotheses") else f"<dataset>/{path}"
        text = caption_text(caption)
        out += [f"### `results/{where}`", "", text, ""]
        name = Path(path).name
        if name in columns:
            cols = ", ".join(f"`{c}`" + (f" ({column_unit(c)})" if column_unit(c) else "")
                             for c in columns[name])
            out += [f"Columns: {cols}.", ""]
    return "\n".join(out)


def outputs_unreported() -> str:
    """The columns of the tables that are not report items."""
    columns = yaml.safe_load((DOCS / "columns.yaml").read_text(encoding="utf-8"))
    reported = {Path(p).name for p, _, _ in report_entries()}
    return "\n".join(f"Columns of `{name}`: " + ", ".join(f"`{c}`" for c in cols) + ".\n"
                     for name, cols in columns.items() if name not in reported)


# ------------------------------------------------------------------ notebooks
def notebooks() -> str:
    """Copies the notebooks to render; returns where they came from (a sentence)."""
    config = yaml.safe_load((ROOT / "config.yaml").read_text(encoding="utf-8"))
    dataset = yaml.safe_load((ROOT / config["datasets"][0]).read_text(encoding="utf-8"))["name"]
    executed = ROOT / "results" / dataset / "notebooks"
    sources = sorted((ROOT / "notebooks").glob("*.ipynb"))
    dest = OUT / "notebooks"
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    n_run = 0
    for src in sources:
        copy = executed / src.name
        use = copy if copy.exists() else src
        n_run += use is copy
        _write(dest / src.name, use.read_text(encoding="utf-8"))
    if n_run == len(sources):
        return (f"The notebooks below are the copies the pipeline executed for `{dataset}` "
                f"(`results/{dataset}/notebooks/`), with their outputs.")
    return (f"The pipeline has not run here (no `results/{dataset}/notebooks/`), so "
            f"{len(sources) - n_run} of these notebooks are shown without outputs: run `make`, "
            "then `make docs`, to see them executed.")


def landing_figure(path: Path) -> None:
    """The landing page's figure: the paper's Table 1 with an order-4 fit and Eq. 1,
    drawn from the paper's numbers (no pipeline run needed; the same numbers give the same
    picture, so one drawn already is kept)."""
    if path.exists():
        return
    import numpy as np

    from gyroakf.common import paper
    from gyroakf.experiments import plotting
    from gyroakf.io.results import save_figure
    from gyroakf.noise import variance

    t1 = paper.numbers()["table1_variance"]
    rate = np.array([float(r["rate_dps"]) for r in t1])
    var = np.array([float(r["variance"]) for r in t1])
    w = np.linspace(rate.min(), rate.max(), 301)
    coef = variance.fit_variance_model(rate, var, 4)
    fig = plotting.fig1_variance_model(rate, var, w, variance.evaluate(coef, w),
                                       variance.evaluate(paper.EQ1_RPS, w), 4)
    save_figure(fig, path)


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text(encoding="utf-8") != text:  # unchanged: not rebuilt
        path.write_text(text, encoding="utf-8")


def generate(app=None) -> None:
    OUT.mkdir(exist_ok=True)
    for name in ("manifest", "config"):
        schema = ROOT / "workflow" / "schemas" / f"{name}.schema.yaml"
        _write(OUT / f"{name}-reference.md", schema_reference(schema))
    _write(OUT / "cli-reference.md", cli_reference())
    _write(OUT / "api-subpackages.md", api_reference())
    _write(OUT / "package-tree.md", package_tree())
    _write(OUT / "outputs-reference.md", outputs_reference())
    _write(OUT / "outputs-unreported.md", outputs_unreported())
    _write(OUT / "notebooks-source.md", notebooks() + "\n")
    landing_figure(OUT / "landing-variance-model.png")


def setup(app):
    app.connect("builder-inited", generate)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
