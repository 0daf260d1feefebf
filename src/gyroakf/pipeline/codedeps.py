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
PKG_DIR = Path(__file__).resolve().parents[1]


def module_name(path: Path) -> str:
    """A package file's module name without the package prefix: ``filters.kalman``, the
    subpackage ``filters`` for ``filters/__init__.py``, and ``__init__`` for the package's own."""
    parts = path.relative_to(PKG_DIR).with_suffix("").parts
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def module_file(name: str) -> Path:
    """The file of a module named as :func:`module_name` names it."""
    path = PKG_DIR.joinpath(*name.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def parents(name: str) -> list[str]:
    """The packages Python imports before ``name``: ``filters.kalman`` -> ``__init__``,
    ``filters``."""
    parts = name.split(".")
    return ["__init__"] + [".".join(parts[:i]) for i in range(1, len(parts))]


def _imports(tree: ast.AST, package: str | None, modules) -> set[str]:
    """Package modules (names without the package prefix) imported anywhere in ``tree``;
    ``package``: the package a module of ours sits in ('' at the top; None for a script,
    whose relative imports are not ours)."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name.partition(".")[2] or "__init__" for a in node.names
                         if a.name.split(".")[0] == PACKAGE)
        elif isinstance(node, ast.ImportFrom):
            if node.level and package is not None:
                up = package.split(".") if package else []
                up = up[:len(up) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            elif node.level == 0 and node.module and node.module.split(".")[0] == PACKAGE:
                base = node.module.partition(".")[2]
            else:
                continue
            found.add(base or "__init__")
            # "from . import a, b" / "from gyroakf.filters import kalman": submodules or names
            found.update(sub for a in node.names
                         if (sub := f"{base}.{a.name}" if base else a.name) in modules)
    return found


@functools.cache
def graph() -> dict[str, frozenset[str]]:
    """Each package module's direct package imports and the data files it names.

    Every Snakemake start-up needs it; parsing the modules takes half a second, so the graph
    is kept in ``__pycache__`` under a hash of the modules' text and the data files' names,
    and parsed again only when those change."""
    data = {f.name: f for f in PKG_DIR.rglob("*")
            if f.is_file() and f.suffix not in (".py", ".pyc") and "__pycache__" not in f.parts}
    texts = {module_name(f): f.read_bytes() for f in sorted(PKG_DIR.rglob("*.py"))
             if "__pycache__" not in f.parts}  # hashed and parsed alike
    h = hashlib.sha256("\0".join(sorted(str(f.relative_to(PKG_DIR)) for f in data.values())).encode())
    for name, text in texts.items():
        h.update(name.encode() + b"\0" + text)
    cache = PKG_DIR / "__pycache__" / f"codedeps-{h.hexdigest()[:16]}.json"
    try:
        kept = json.loads(cache.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        kept = None
    if (isinstance(kept, dict) and set(kept) == set(texts)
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
    for name, text in texts.items():
        is_package = module_file(name).name == "__init__.py" and name != "__init__"
        package = name if is_package else name.rpartition(".")[0]
        tree = ast.parse(text.decode("utf-8"), name)
        deps = {d for m in _imports(tree, package, texts) for d in (m, *parents(m))}
        deps |= set(parents(name)) if name != "__init__" else set()
        strings = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
                   and isinstance(n.value, str) and n.value in data}
        deps |= {str(data[n].relative_to(PKG_DIR)) for n in strings}
        out[name] = frozenset(deps - {name})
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
    """Package modules a script or notebook imports directly, with the packages Python
    imports before them."""
    mods = _imports(ast.parse(script_source(Path(path)), str(path)), None, graph())
    return {d for m in mods for d in (m, *parents(m))}


def code_inputs(path, start=None) -> list[str]:
    """The package files that running ``path`` imports, relative to ``start`` (default: the
    current directory, i.e. the workflow's). An import of no module of the package (an old
    path, a typo in a lazy import) stops here, naming the script, not as a missing input.

    Examples
    --------
    A rule script that imports the Allan deviation depends on these files of the package:

    >>> import tempfile
    >>> from pathlib import Path
    >>> script = Path(tempfile.mkdtemp()) / "allan_job.py"
    >>> _ = script.write_text("from gyroakf.noise import allan\\n")
    >>> import gyroakf
    >>> print("\\n".join(code_inputs(script, start=Path(gyroakf.__file__).parents[1])))
    gyroakf/__init__.py
    gyroakf/common/__init__.py
    gyroakf/common/chisquare.py
    gyroakf/common/jit.py
    gyroakf/noise/__init__.py
    gyroakf/noise/allan.py
    """
    modules = graph()
    needed = closure(script_modules(path))
    unknown = sorted(m for m in needed if m not in modules and not (PKG_DIR / m).is_file())
    if unknown:
        raise ValueError(f"{path}: imports {', '.join(f'{PACKAGE}.{m}' for m in unknown)}, "
                         "which is no module of the package (or a module imports it)")
    files = {module_file(m) if m in modules else PKG_DIR / m for m in needed}
    return sorted(os.path.relpath(f, start or os.getcwd()) for f in files)
