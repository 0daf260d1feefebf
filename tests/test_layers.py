"""Imports go one way across the package's layers (docs/layers.yaml: data in <- noise models
<- filters <- experiments <- report <- pipeline glue): a module imports only from its own
layer or lower ones. Every import counts, the lazy ones inside functions too."""
import ast
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "gyroakf"


def layer_of() -> dict[str, int]:
    layers = yaml.safe_load((ROOT / "docs" / "layers.yaml").read_text())["layers"]
    return {m: i for i, layer in enumerate(layers) for m in layer["modules"]}


def package_imports(path: Path) -> set[str]:
    """The package modules one file imports (relative or ``gyroakf.`` imports)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 or (node.module or "").split(".")[0] == "gyroakf":
                parts = (node.module or "").split(".")
                parts = parts[1:] if parts[0] == "gyroakf" else parts
                found |= {parts[0]} if parts and parts[0] else {a.name for a in node.names}
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] for a in node.names if a.name.startswith("gyroakf.")}
    return found


def test_every_module_has_one_layer():
    layers = yaml.safe_load((ROOT / "docs" / "layers.yaml").read_text())["layers"]
    listed = [m for layer in layers for m in layer["modules"]]
    modules = {p.stem for p in PKG.glob("*.py")} - {"__init__"}
    assert len(listed) == len(set(listed)), "a module is listed twice in docs/layers.yaml"
    assert set(listed) == modules, (f"not in docs/layers.yaml: {sorted(modules - set(listed))}; "
                                    f"listed but absent: {sorted(set(listed) - modules)}")


def test_imports_go_one_way():
    level = layer_of()
    wrong = [f"{mod} (layer {level[mod]}) imports {dep} (layer {level[dep]})"
             for mod in level for dep in sorted(package_imports(PKG / f"{mod}.py"))
             if dep in level and level[dep] > level[mod]]
    assert not wrong, "upward imports:\n" + "\n".join(wrong)


def test_the_checker_sees_every_kind_of_import(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("from . import a, b\nfrom .c import x\nimport gyroakf.d\nfrom gyroakf.e import y\n"
                 "from gyroakf import g\ndef h():\n    from .f import z\nimport numpy\n")
    assert package_imports(f) == {"a", "b", "c", "d", "e", "f", "g"}
