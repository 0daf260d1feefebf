"""Which package files a rule script runs: its imports, followed through the package.

The workflow lists these files as each rule's code inputs, so that editing a module reruns
exactly the jobs whose scripts (transitively) import it. Imports are read from the syntax
tree, function-local ones included; a package data file counts as a dependency of every
module that names it in a string. Paths are relative to the workflow's directory, so moving
the project folder changes no input.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
import os
from pathlib import Path

PACKAGE = "gyroakf"
PKG_DIR = Path(__file__).resolve().parent


def _imports(tree: ast.AST, in_package: bool) -> set[str]:
    """Package modules (names without the package prefix) imported anywhere in ``tree``."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith(PACKAGE + "."):
                    found.add(a.name.split(".")[1])
        elif isinstance(node, ast.ImportFrom):
            if node.level == 1 and in_package:
                base = node.module
            elif node.level == 0 and node.module and node.module.split(".")[0] == PACKAGE:
                base = node.module.partition(".")[2] or None
            else:
                continue
            if base:
                found.add(base.split(".")[0])
            else:  # "from . import a, b" / "from gyroakf import a": submodules or names
                found.update(a.name for a in node.names if (PKG_DIR / f"{a.name}.py").is_file())
    return found


@functools.cache
def graph() -> dict[str, frozenset[str]]:
    """Each package module's direct package imports and the data files it names.

    Every Snakemake start-up needs it; parsing the modules takes half a second, so the graph
    is kept in ``__pycache__`` under a hash of the modules' text and the data files' names,
    and parsed again only when those change."""
    data = {f.name: f for f in PKG_DIR.rglob("*")
            if f.is_file() and f.suffix not in (".py", ".pyc") and "__pycache__" not in f.parts}
    texts = {f: f.read_bytes() for f in sorted(PKG_DIR.glob("*.py"))}  # hashed and parsed alike
    h = hashlib.sha256("\0".join(sorted(str(f.relative_to(PKG_DIR)) for f in data.values())).encode())
    for f, text in texts.items():
        h.update(f.name.encode() + b"\0" + text)
    cache = PKG_DIR / "__pycache__" / f"codedeps-{h.hexdigest()[:16]}.json"
    try:
        kept = json.loads(cache.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        kept = None
    if (isinstance(kept, dict) and set(kept) == {f.stem for f in texts}
            and all(isinstance(v, list) for v in kept.values())):
        return {k: frozenset(v) for k, v in kept.items()}
    out = _parse(texts, data)
    try:  # a read-only install parses every time
        cache.parent.mkdir(exist_ok=True)
        tmp = cache.with_name(f"{cache.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({k: sorted(v) for k, v in out.items()}), encoding="utf-8")
        os.replace(tmp, cache)
    except OSError:
        pass
    return out


def _parse(texts, data) -> dict[str, frozenset[str]]:
    out = {}
    for f, text in texts.items():
        tree = ast.parse(text.decode("utf-8"), str(f))
        deps = set(_imports(tree, in_package=True)) | {"__init__"}
        names = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
                 and isinstance(n.value, str) and n.value in data}
        deps |= {str(data[n].relative_to(PKG_DIR)) for n in names}
        out[f.stem] = frozenset(deps - {f.stem})
    return out


def closure(modules) -> set[str]:
    """``modules`` and everything they import inside the package, transitively."""
    g = graph()
    seen, todo = set(), list(modules)
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            todo.extend(g.get(m, ()))
    return seen


def script_source(path: Path) -> str:
    """The Python text of a rule script or of a notebook's code cells."""
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".ipynb":
        cells = json.loads(text)["cells"]
        # IPython magics (%, !) are not Python: drop them.
        return "\n".join(line for c in cells if c["cell_type"] == "code"
                         for line in "".join(c["source"]).splitlines()
                         if not line.lstrip().startswith(("%", "!")))
    return text


def script_modules(path) -> set[str]:
    """Package modules a script or notebook imports directly (the package's __init__ with them)."""
    mods = _imports(ast.parse(script_source(Path(path)), str(path)), in_package=False)
    return mods | {"__init__"} if mods else mods


def code_inputs(path, start=None) -> list[str]:
    """The package files that running ``path`` imports, relative to ``start`` (default: the
    current directory, i.e. the workflow's)."""
    modules = graph()
    files = {PKG_DIR / (f"{m}.py" if m in modules else m) for m in closure(script_modules(path))}
    return sorted(os.path.relpath(f, start or os.getcwd()) for f in files)
