"""The workflow's schemas (``workflow/schemas/``, shipped in the package as ``data/schemas``,
a link to that folder in this project's tree) and the defaults they write: a default is
written once, in its schema, and code that runs without the pipeline (the command line,
notebooks opened by hand) reads it from there."""

from __future__ import annotations

import functools
from pathlib import Path

import yaml

SCHEMA_DIR = Path(__file__).resolve().parents[1] / "data" / "schemas"


def load_schema(path) -> dict:
    """A schema file, parsed by libyaml when PyYAML has it (an eighth of the pure-Python
    parser's time, read at every Snakemake start); the same safe subset either way."""
    with open(path, encoding="utf-8") as f:
        return yaml.load(f, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))  # noqa: S506


@functools.cache
def _load(name: str) -> dict:
    return load_schema(SCHEMA_DIR / name)


def defaults(section: str, schema: str = "config.schema.yaml") -> dict:
    """{key: default} of the properties of one top-level ``section`` of a schema.

    Examples
    --------
    >>> defaults("filter")["model_sources"]
    ['fitted', 'paper', 'gmwm']
    """
    props = _load(schema)["properties"][section]["properties"]
    return {k: v["default"] for k, v in props.items() if "default" in v}


def top_default(key: str, schema: str = "manifest.schema.yaml"):
    """The default of one top-level property of a schema (e.g. a manifest's ``axis``)."""
    return _load(schema)["properties"][key]["default"]
