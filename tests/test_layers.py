"""The folder tree is the architecture: one subpackage per job (``gyroakf.SUBPACKAGES``, lowest
first), imports that go one way between them, no two modules that import each other, and
each subpackage's docstring naming its modules and their public functions. Every import
counts, the lazy ones inside functions too."""
import ast
import re
from pathlib import Path

import pytest

import gyroakf

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "gyroakf"
ORDER = {sub: i for i, sub in enumerate(gyroakf.SUBPACKAGES)}
MAX_LINES = 600


def module_names(pkg: Path = PKG) -> dict[str, Path]:
    """Every module of the package by its dotted name (``gyroakf.filters.kalman``; a
    subpackage by its folder's name)."""
    out = {}
    for f in pkg.rglob("*.py"):
        if "__pycache__" in f.parts:
            continue
        parts = (pkg.name, *f.relative_to(pkg).with_suffix("").parts)
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def package_imports(path: Path, name: str, modules) -> set[str]:
    """The package modules one file imports, by dotted name: absolute and relative imports,
    at any depth of the file, and ``from pkg import module`` as that module."""
    is_package = path.name == "__init__.py"
    here = name.split(".") if is_package else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "gyroakf"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(here[:len(here) - node.level + 1] + ([node.module] if node.module else []))
            elif (node.module or "").split(".")[0] == "gyroakf":
                base = node.module
            else:
                continue
            subs = {f"{base}.{a.name}" for a in node.names} & set(modules)
            found |= subs | ({base} if len(subs) < len(node.names) else set())
    return found


def subpackage(name: str) -> str | None:
    """The subpackage of a dotted module name; None for the package's own two files."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ORDER else None


def test_the_top_holds_only_init_main_and_the_subpackages():
    assert {f.name for f in PKG.glob("*.py")} == {"__init__.py", "__main__.py"}
    folders = {d.name for d in PKG.iterdir() if d.is_dir() and any(d.glob("*.py"))}
    assert folders == set(ORDER), f"folders {sorted(folders)} != SUBPACKAGES {sorted(ORDER)}"
    assert all((PKG / sub / "__init__.py").is_file() for sub in ORDER)
    assert not [f for f in PKG.glob("*/*/*.py") if "__pycache__" not in f.parts], "one level of folders"


def test_every_import_names_a_module_of_the_package():
    """An old path (``gyroakf.kalman``) in a lazy import would pass the layer and cycle tests
    and fail only when its function runs."""
    modules = module_names()
    missing = [f"{name} imports {dep}" for name, path in modules.items()
               for dep in sorted(package_imports(path, name, modules)) if dep not in modules]
    assert not missing, "\n".join(missing)


def test_the_package_init_imports_nothing_of_the_package():
    assert not package_imports(PKG / "__init__.py", "gyroakf", module_names())


def test_imports_go_one_way():
    modules = module_names()
    wrong = []
    for name, path in modules.items():
        sub = subpackage(name)
        for dep in sorted(package_imports(path, name, modules)):
            dep_sub = subpackage(dep)
            if sub and dep_sub and ORDER[dep_sub] > ORDER[sub]:
                wrong.append(f"{name} ({sub}) imports {dep} ({dep_sub})")
            if sub and dep == "gyroakf.__main__":
                wrong.append(f"{name} imports {dep}")
    assert not wrong, "upward imports:\n" + "\n".join(wrong)


def import_graph(modules) -> dict[str, set[str]]:
    """Module -> the package modules it imports (the package's own __init__, which Python
    runs before any submodule, is not an import of theirs)."""
    return {name: package_imports(path, name, modules) - {"gyroakf"} for name, path in modules.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_module_imports_one_that_imports_it_back():
    found = cycles(import_graph(module_names()))
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_the_cycle_finder_finds_a_lazy_cycle(tmp_path):
    pkg = tmp_path / "gyroakf"
    (pkg / "a").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a" / "__init__.py").write_text("")
    (pkg / "a" / "x.py").write_text("from .y import f\n")
    (pkg / "a" / "y.py").write_text("def f():\n    from gyroakf.a import x\n")
    (pkg / "a" / "z.py").write_text("from . import x\n")
    assert cycles(import_graph(module_names(pkg))) == [["gyroakf.a.x", "gyroakf.a.y"]]


def test_the_checker_sees_every_kind_of_import(tmp_path):
    pkg = tmp_path / "gyroakf"
    (pkg / "s").mkdir(parents=True)
    for f in ("__init__.py", "s/__init__.py", "s/a.py", "s/b.py", "s/c.py", "s/f.py", "d.py"):
        (pkg / f).write_text("")
    f = pkg / "s" / "m.py"
    f.write_text("from . import a, b\nfrom .c import x\nimport gyroakf.d\nfrom gyroakf.e import y\n"
                 "from gyroakf import g\ndef h():\n    from .f import z\n    from ..t.u import w\n"
                 "import numpy\n")
    modules = module_names(pkg) | {"gyroakf.e": None, "gyroakf.t.u": None}
    assert package_imports(f, "gyroakf.s.m", modules) == {
        "gyroakf.s.a", "gyroakf.s.b", "gyroakf.s.c", "gyroakf.d", "gyroakf.e", "gyroakf", "gyroakf.s.f",
        "gyroakf.t.u"}


def public_names(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    return [n.name for n in tree.body
            if isinstance(n, ast.FunctionDef | ast.ClassDef) and not n.name.startswith("_")]


def listed(doc: str) -> dict[str, list[str]]:
    """{module: public names} from a subpackage docstring's list: a module's name alone on a
    line, then its indented sentence and a ``Public:`` line (which may wrap)."""
    out, current, public = {}, None, False
    for line in doc.splitlines():
        if re.fullmatch(r"[a-z_0-9]+", line):
            current, public = line, False
            out[current] = []
        elif current and line.startswith("    Public: "):
            public = True
            out[current] += [n.strip() for n in line[len("    Public: "):].split(",") if n.strip()]
        elif current and public and line.startswith("    "):
            out[current] += [n.strip() for n in line.split(",") if n.strip()]
    return out


@pytest.mark.parametrize("sub", gyroakf.SUBPACKAGES)
def test_each_subpackage_names_its_modules_and_their_public_functions(sub):
    init = PKG / sub / "__init__.py"
    doc = ast.get_docstring(ast.parse(init.read_text()), clean=False)
    summary = doc.split("\n\n")[0] if doc else ""
    assert "\n" not in summary and ": " in summary, f"{sub}: a one-line 'Title: what it is for' summary"
    files = {f.stem: f for f in (PKG / sub).glob("*.py") if f.name != "__init__.py"}
    names = listed(doc)
    assert set(names) == set(files), f"{sub}/__init__.py lists {sorted(names)}, the folder: {sorted(files)}"
    for mod, f in files.items():
        assert names[mod] == public_names(f), f"{sub}/__init__.py: {mod}'s public functions"


@pytest.mark.parametrize("path", sorted(module_names().values()), ids=lambda p: str(p.relative_to(PKG)))
def test_every_module_says_what_it_does_and_is_of_a_readable_size(path):
    text = path.read_text()
    assert ast.get_docstring(ast.parse(text)), f"{path.name}: no module docstring"
    assert len(text.splitlines()) <= MAX_LINES, f"{path.name}: {len(text.splitlines())} lines"


def test_the_architecture_page_shows_the_subpackages_in_their_order():
    text = (ROOT / "docs" / "architecture.md").read_text()
    picture = text.split("```text", 1)[1].split("```", 1)[0]
    shown = [line.split()[0] for line in picture.splitlines() if line[:1] == " " and line[1:2] != " "]
    flow = [s for s in gyroakf.SUBPACKAGES if s not in ("common", "pipeline", "cli")]
    assert shown == flow, f"docs/architecture.md's picture shows {shown}, SUBPACKAGES {flow}"
    for sub in ("common", "pipeline", "cli"):
        assert f"`gyroakf.{sub}`" in text
