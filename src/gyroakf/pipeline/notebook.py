"""Where a notebook finds its dataset, run by the pipeline or opened by hand.

Run by the pipeline (scripts/notebooks.py), a first cell sets ``snakemake`` to an object
naming the dataset and the run's config, and the working directory is the workflow's.
Opened with ``jupyter lab notebooks/`` (or ``jupyter nbconvert --execute``) after a pipeline
run, the first cell names the dataset and :func:`locate` walks up from the notebook's
folder to the workflow (the folder with ``Snakefile``) and
reads the same manifest and config the pipeline read.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from gyroakf.common.errors import DataError
from gyroakf.io.manifest import imu_log, log_table
from gyroakf.io.results import read_npz


@dataclass
class Dataset:
    name: str
    root: Path
    manifest: dict
    config: dict
    logs: list[dict] = field(default_factory=list)

    @property
    def results(self) -> Path:
        return self.root / "results" / self.name

    @property
    def fs_hz(self) -> float:
        return float(self.manifest["sample_rate_hz"])

    def path(self, relative: str) -> Path:
        """A pipeline output of this dataset; a clear error when the pipeline has not made it."""
        p = self.results / relative
        if not p.exists():
            raise DataError(f"{p}: not found; run the pipeline first (make, or snakemake --cores 2)")
        return p

    def logs_of(self, kind: str) -> list[dict]:
        return [log for log in self.logs if log["kind"] == kind]

    def ingested(self, log_id: str) -> dict:
        """An ingested log (t_s, rate_dps[, ref_dps, rate_<axis>_dps]) as the stages read it;
        the data checks' warnings of its ingest job (:func:`gyroakf.io.checks.check_log`)
        are told again, word for word, so that a notebook never shows a faulty log silently."""
        log = read_npz(self.path(f"ingest/{log_id}.npz"))
        for msg in log.get("check_warnings", []):
            warnings.warn(str(msg), stacklevel=2)
        return log

    @property
    def model_sources(self) -> list[str]:
        """The configured model sources the pipeline ran on this dataset: 'gmwm' needs the
        IMU stage's log (:func:`gyroakf.io.manifest.imu_log`, as the workflow's ``model_sources``)."""
        static = imu_log(self.logs) is not None
        return [s for s in self.config["filter"]["model_sources"] if s != "gmwm" or static]

    def filter_model(self, source: str, variance: dict | None = None) -> dict:
        """:func:`gyroakf.filters.kalman.filter_model` of a model source from the pipeline's model
        files (and, for 'gmwm', its GMWM terms of the manifest's axis); ``variance``: another
        variance model's contents in place of the pipeline's."""
        from gyroakf.common import schemas
        from gyroakf.io.results import read_json

        from .rulekit import models_of

        arima = read_json(self.path("models/arima_model.json"))
        if variance is None:
            variance = read_json(self.path("models/variance_model.json"))
        gmwm = {}
        if source == "gmwm":
            gmwm = {"terms_path": self.path("tables/gmwm_terms.csv"),
                    "imu_rate_dps": imu_log(self.logs)["rate_dps"],
                    "axis": self.manifest.get("axis", schemas.top_default("axis"))}
        return models_of(arima, variance, [source], self.config["filter"], **gmwm)[source]


def find_root(start: Path) -> Path:
    for d in (start, *start.parents):
        if (d / "Snakefile").is_file():
            return d
    raise DataError(f"{start}: no Snakefile here or above; open the notebooks inside the repository")


def _config(root: Path) -> dict:
    from gyroakf.io.validation import check_schema

    path = root / os.environ.get("GYROAKF_CONFIG", "config.yaml")
    cfg = yaml.safe_load(path.read_text()) if path.is_file() else {"datasets": []}
    check_schema(cfg, root / "workflow/schemas/config.schema.yaml", str(path))
    return cfg


def _manifest(root: Path, name: str, cfg: dict) -> dict:
    """The manifest called ``name`` among the config's datasets and config/datasets/."""
    candidates = [root / p for p in cfg["datasets"]] + sorted((root / "config/datasets").glob("*.yaml"))
    for p in candidates:
        if p.is_file():
            m = yaml.safe_load(p.read_text())
            if isinstance(m, dict) and m.get("name") == name:
                return m
    raise DataError(f"{root}: no manifest named '{name}' in config datasets or config/datasets/")


def locate(smk=None, dataset: str = "adis16488-sim") -> Dataset:
    """The dataset of a pipeline job (``smk``), else ``dataset`` under the workflow above
    the current folder; ``GYROAKF_DATASET`` overrides the name when opened by hand."""
    if smk is not None:
        root, name, cfg = Path.cwd(), smk.wildcards.ds, dict(smk.config)
    else:
        root, name = find_root(Path.cwd().resolve()), os.environ.get("GYROAKF_DATASET", dataset)
        cfg = _config(root)
    m = _manifest(root, name, cfg)
    return Dataset(name, root, m, cfg, log_table(m))


def interactive() -> bool:
    """Whether a Jupyter server (JupyterLab, Jupyter Notebook) runs this kernel, so that
    widgets have a frontend to show them: the server names the session in the kernel's
    environment (``JPY_SESSION_NAME``); nbclient and nbconvert, which run the pipeline's
    notebooks and save their outputs, do not."""
    return bool(os.environ.get("JPY_SESSION_NAME"))
