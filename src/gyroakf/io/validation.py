"""Config and manifest files: safe YAML loading and schema errors that say where and what.

Every message is one line: the file, the key path (``reader.gyro_column``,
``constant_rate_logs[2].files[0]``), what is wrong and what is allowed. Quoted values are
shortened (:mod:`gyroakf.common.errors`).
"""

from __future__ import annotations

import copy
import errno
import math
import os
import string
import sys
from pathlib import Path

import yaml

from gyroakf.common.errors import DataError, short_repr, shorten
from gyroakf.common.schemas import load_schema

from .manifest import check_manifest, check_one_place, list_files, log_table

MAX_MANIFEST_BYTES = 1_000_000


class _ManifestLoader(yaml.SafeLoader):
    """SafeLoader without aliases or repeated keys.

    A manifest never needs ``*alias``; nested aliases expand to gigabytes ("billion laughs").
    A repeated key would silently replace the first one's logs.
    """

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            ev = self.peek_event()
            raise DataError(f"{self.name}: line {ev.start_mark.line + 1}: YAML alias "
                            f"*{shorten(ev.anchor, 30)}: aliases are not allowed in a manifest "
                            "(write the value out)")
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise DataError(f"{self.name}: line {key_node.start_mark.line + 1}: key "
                                f"{short_repr(key)} appears twice in one mapping")
            seen.add(key)
        return super().construct_mapping(node, deep)


def load_manifest(path) -> dict:
    """Parse a manifest file into a dict; DataError on anything that is not a small YAML mapping."""
    p = Path(path)
    if p.is_dir():
        raise DataError(f"{path}: is a directory, not a manifest file (config datasets)")
    if not p.is_file():
        raise DataError(f"{path}: manifest not found (config datasets)")
    size = p.stat().st_size
    if size > MAX_MANIFEST_BYTES:
        raise DataError(f"{path}: manifest is {size} bytes, more than {MAX_MANIFEST_BYTES}: "
                        "list the logs, not their data")
    try:
        text = p.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise DataError(f"{path}: not UTF-8 text (byte {e.start})") from None
    loader = _ManifestLoader(text)
    loader.name = str(path)
    try:
        m = loader.get_single_data()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}: " if mark else ""
        raise DataError(f"{path}: {where}not valid YAML ({shorten(e.problem or e.context, 100)})") from None
    except yaml.YAMLError as e:
        raise DataError(f"{path}: not valid YAML ({shorten(str(e).splitlines()[0], 100)})") from None
    finally:
        loader.dispose()
    if not isinstance(m, dict):
        raise DataError(f"{path}: manifest is not a YAML mapping (got {type(m).__name__})")
    return m


def check_no_shared_values(obj, source: str, path: str = "") -> None:
    """Refuse a config whose lists or mappings appear twice (YAML anchors and aliases).

    Snakemake loads the config itself, so the alias guard of :func:`load_manifest` cannot
    apply; a shared container is how an alias bomb shows after loading. Linear in the
    number of distinct containers.
    """
    seen: set[int] = set()
    stack = [(obj, path)]
    while stack:
        node, where = stack.pop()
        if not isinstance(node, dict | list):
            continue
        if id(node) in seen:
            raise DataError(f"{source}: {shorten(where, 80) or 'top level'}: a YAML alias repeats an "
                            "earlier value; aliases are not allowed (write the value out)")
        seen.add(id(node))
        items = node.items() if isinstance(node, dict) else enumerate(node)
        stack.extend((v, key_path(where, k)) for k, v in items)


def without_slow_format_checkers() -> None:
    """Refuse the import of the string-format libraries whose import is slow, before
    jsonschema is first imported.

    jsonschema imports, when they are installed (they are, as extras of jupyter's
    dependencies), a library per string format it can check: rfc3987_syntax for "iri" builds
    38 parsers on import (about 3 s of every Snakemake start-up and of every nbformat
    import); rfc3986_validator ("uri") and isoduration ("duration", which imports arrow)
    take 0.08 s more. Neither our schemas nor nbformat's use these formats (nor does
    jsonschema check a format unless asked), so jsonschema then only leaves them unchecked."""
    for name in ("rfc3987_syntax", "rfc3986_validator", "isoduration"):
        sys.modules.setdefault(name, None)


def check_schema(obj, schema_path, source: str, set_default: bool = True) -> None:
    """Raise DataError naming the key path and the allowed values for the most relevant
    schema violation of ``obj``; then fill in the schema's defaults."""
    without_slow_format_checkers()
    from jsonschema import validators
    from jsonschema.exceptions import relevance

    check_finite(obj, source)
    schema = load_schema(schema_path)
    cls = validators.validator_for(schema)
    errors = list(cls(schema).iter_errors(obj))
    if errors:
        # max by relevance, without descending into oneOf branches (best_match would, and
        # then name only one of the allowed forms)
        raise DataError(f"{source}: {describe_error(max(errors, key=relevance))}")
    if set_default:
        list(validators.extend(cls, {"properties": _set_defaults(cls)})(schema).iter_errors(obj))


def check_finite(obj, source: str) -> None:
    """Refuse NaN and infinity anywhere in a config or manifest: YAML reads ``.nan`` and
    ``.inf`` as numbers, and JSON schema bounds never reject NaN (every comparison with it is
    false), so ``despike_sigma: .nan`` would switch despiking off without a word."""
    stack = [(obj, "")]
    while stack:
        node, where = stack.pop()
        if isinstance(node, float) and not math.isfinite(node):
            raise DataError(f"{source}: {where or 'top level'}: {node!r} is not a finite number")
        if isinstance(node, dict | list):
            items = node.items() if isinstance(node, dict) else enumerate(node)
            stack.extend((v, key_path(where, k)) for k, v in items)


def _set_defaults(cls):
    """The 'properties' keyword, also filling in each absent property's default
    (the jsonschema FAQ recipe, as Snakemake's validate does)."""
    properties = cls.VALIDATORS["properties"]

    def set_defaults(validator, props, instance, schema):
        if isinstance(instance, dict):
            for name, sub in props.items():
                if "default" in sub:
                    instance.setdefault(name, copy.deepcopy(sub["default"]))
        yield from properties(validator, props, instance, schema)

    return set_defaults


def load_dataset_manifest(path, data_roots: dict, schema_path) -> dict:
    """A dataset manifest, parsed, checked and completed as the pipeline uses it: schema
    (with defaults), semantic checks, data_dir expanded, every listed file present."""
    m = load_manifest(path)
    check_schema(m, schema_path, path)
    check_manifest(m, path)
    if "simulate" not in m:
        if "data_dir" not in m:
            raise DataError(f"{path}: 'data_dir' is required for a measured dataset")
        m["data_dir"] = resolve_data_dir(m["data_dir"], data_roots, path)
        _check_folder(Path(m["data_dir"]), path)
        for log in log_table(m):
            f = Path(m["data_dir"]) / log["file"]
            if f.is_dir() and m["reader"].get("format") != "rosbag":
                raise DataError(f"{f}: is a directory, not a log file (listed in {path})")
            if not f.exists():
                raise DataError(f"{f}: {why_missing(f)} (listed in {path})")
        for kind in ("constant_rate_logs", "changing_rate_logs", "long_logs"):  # links included
            check_one_place(list_files(m, kind), path, lambda f: _inode(Path(m["data_dir"]) / f))
    m["manifest_path"] = path
    return m


def key_path(parent: str, key) -> str:
    if isinstance(key, int):
        return f"{parent}[{key}]"
    key = shorten(key, 40)
    return f"{parent}.{key}" if parent else key


def describe_error(err) -> str:
    """One line for a jsonschema ValidationError: key path, what is wrong, what is allowed."""
    where = ""
    for k in err.absolute_path:
        where = key_path(where, k)
    prefix = f"{where}: " if where else ""
    v, inst, sch = err.validator, err.instance, err.schema
    got = short_repr(inst)
    if v == "required":
        missing = [k for k in err.validator_value if k not in inst]
        return f"{prefix}{short_repr(missing[0])} is a required property"
    if v == "additionalProperties":
        extra = [k for k in inst if k not in sch.get("properties", {})]
        return (f"{prefix}Additional properties are not allowed ({', '.join(map(short_repr, extra[:3]))} "
                f"was unexpected; allowed keys: {', '.join(sch.get('properties', {}))})")
    if v == "enum":
        return f"{prefix}{got} is not one of {', '.join(map(repr, err.validator_value))}"
    if v in ("oneOf", "anyOf"):
        # jsonschema gives a no-match error the subschemas' errors as context; oneOf's
        # "valid under several" error has none
        how = "is none of" if err.context else "matches more than one of"
        return f"{prefix}{got} {how}: {' | '.join(allowed(s) for s in err.validator_value)}"
    val = err.validator_value
    if v == "type":
        what = f"is not {allowed({'type': val})}"
    elif v in ("minItems", "maxItems"):
        what = f"has {_len(inst)} items, {'fewer' if v == 'minItems' else 'more'} than {val}"
    elif v == "uniqueItems":
        what = "has repeated items"
    elif v == "pattern":
        what = f"does not match the pattern {val}"
    elif v == "maxLength":
        what = f"has {_len(inst)} characters, more than {val}"
    elif v == "const":
        what = f"is not {val!r}"
    elif v in _BOUNDS:
        what = "is out of range"
    else:
        what = shorten(err.message, 80)
    return f"{prefix}{got} {what} (allowed: {allowed(sch)})"


_BOUNDS = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}
_TYPES = {"integer": "an integer", "number": "a number", "string": "a string",
          "boolean": "true or false", "array": "a list", "object": "a mapping"}


def allowed(schema: dict) -> str:
    """What a (sub)schema accepts, in words: 'an integer >= 1 and <= 30', "'aic' or 'bic'"."""
    if "const" in schema:
        return repr(schema["const"])
    if "enum" in schema:
        return " or ".join(map(repr, schema["enum"]))
    for key in ("oneOf", "anyOf"):
        if key in schema:
            return " or ".join(allowed(s) for s in schema[key])
    if "required" in schema and "type" not in schema:
        return "with " + ", ".join(schema["required"])
    types = schema.get("type", "any value")
    words = " or ".join(_TYPES.get(t, t) for t in ([types] if isinstance(types, str) else types))
    bounds = [f"{op} {schema[k]:g}" for k, op in _BOUNDS.items() if k in schema]
    if bounds:
        words += " " + " and ".join(bounds)
    if "items" in schema and "enum" in schema["items"]:
        words += " of " + allowed(schema["items"])
    if "minItems" in schema:
        words += f" of at least {schema['minItems']} item{'s' if schema['minItems'] > 1 else ''}"
    if "pattern" in schema:
        words += f" matching {schema['pattern']}"
    if "maxLength" in schema:
        words += f" of at most {schema['maxLength']} characters"
    return words


def _len(x) -> int:
    return len(x) if hasattr(x, "__len__") else 0


def why_missing(f: Path) -> str:
    """Why a path that does not exist cannot be opened: a link loop, a link to nothing, or
    nothing there (the message after the path)."""
    if not os.path.islink(f):
        return "file not found"
    try:
        os.stat(f)
    except OSError as e:
        if e.errno == errno.ELOOP:
            return "a symbolic link loop (the link leads back to itself): point it at the log"
    return f"a symbolic link to {os.readlink(f)}, which does not exist: point it at the log"


def _check_folder(d: Path, manifest_path) -> None:
    """data_dir must be a folder: not a file, nor a link loop."""
    if d.is_dir():
        return
    if d.exists():
        raise DataError(f"{manifest_path}: data_dir {d} is a file, not a folder: give the folder "
                        "that holds the logs")
    if d.is_symlink():
        raise DataError(f"{manifest_path}: data_dir {d}: {why_missing(d)}")


def _inode(path: Path) -> tuple[int, int]:
    st = path.stat()
    return st.st_dev, st.st_ino


def resolve_data_dir(template: str, roots: dict, manifest_path) -> str:
    """The folder of a measured dataset's logs: ``{root}`` entries expanded from the config's
    data_roots (themselves relative to the working directory, where Snakemake runs), ``~``
    expanded to the home folder, and a literal relative path taken from the manifest's own
    folder, so a manifest and its logs can move together."""
    if template.startswith("~"):
        expanded = os.path.expanduser(template)
        if expanded.startswith("~"):
            raise DataError(f"{manifest_path}: data_dir {short_repr(template)}: cannot expand '~' "
                            "(no such user or no HOME); write the absolute path")
        return expanded
    out = expand_roots(template, roots, manifest_path)
    from_root = template.startswith("{") and not template.startswith("{{")
    if from_root or os.path.isabs(out):
        return out
    return str(Path(manifest_path).parent / out)


def expand_roots(template: str, roots: dict, source: str, key: str = "data_dir") -> str:
    """Replace each {name} in ``template`` by the config's data_roots[name]; {{ }} are
    literal braces. An unknown name is an error that lists the defined roots."""
    hint = "write {{ and }} for a literal brace"
    try:
        parts = list(string.Formatter().parse(template))
    except ValueError as e:
        raise DataError(f"{source}: {key} {short_repr(template)}: {e} ({hint})") from None
    out = []
    for literal, name, spec, conversion in parts:
        out.append(literal)
        if name is None:
            continue
        if name not in roots or spec or conversion:
            defined = ", ".join(f"{{{r}}}" for r in roots) or "none"
            raise DataError(f"{source}: {key} {short_repr(template)}: unknown root "
                            f"{{{shorten(name, 30)}}} (defined in the config's data_roots: "
                            f"{defined}; {hint})")
        out.append(str(roots[name]))
    return "".join(out)
