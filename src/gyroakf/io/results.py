"""Result files, written atomically (a killed writer leaves no half-written file), and
read back.

File I/O lives here and in :mod:`gyroakf.io.readers` (gyro logs); the math modules take and
return numpy arrays."""

from __future__ import annotations

import csv
import glob
import json
import os
import re
import socket
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # half a second to import, and the simulate, filter and Monte Carlo jobs need none
    import pandas as pd


# ---------------------------------------------------------------- atomic writes
# A temporary is named .<name>.tmp~<host>~<pid>~<random><suffix>: a killed writer (kill -9,
# power loss) leaves it behind, and the next write of <name>, or the pipeline's start-up
# sweep, removes it once no process of that id runs on this host.
_TMP = ".tmp~"
_UMASK = os.umask(0)
os.umask(_UMASK)


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ""):
    """Yield a temporary path beside ``path``; rename it into place only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{glob.escape(path.name)}{_TMP}*"):
        _remove_if_orphaned(stale)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=suffix,
                               prefix=f".{path.name}{_TMP}{socket.gethostname()}~{os.getpid()}~")
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; results are for everyone to read
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def remove_orphaned_temporaries(root) -> list[Path]:
    """Delete the temporaries under ``root`` whose writer no longer runs; return them."""
    return [p for p in Path(root).rglob(f".*{_TMP}*") if _remove_if_orphaned(p)]


def _remove_if_orphaned(tmp: Path) -> bool:
    try:
        host, pid = tmp.name.rsplit(_TMP, 1)[1].split("~")[:2]
        pid = int(pid)
    except ValueError:
        return False
    if host != socket.gethostname() or _running(pid):
        return False  # another host's writer, or one still at work
    tmp.unlink(missing_ok=True)
    return True


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_text(path, text: str) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(text)


INCOMPLETE = "INCOMPLETE.md"


def mark_incomplete(dataset_dirs, log_path, when: str) -> list[Path]:
    """After a failed run: an INCOMPLETE.md in each dataset's results folder that exists,
    naming the run and its log, since the jobs that finished before the failure keep their
    outputs (so that the next run resumes) beside older ones. Returns the markers written."""
    out = []
    for d in map(Path, dataset_dirs):
        if d.is_dir():
            write_text(d / INCOMPLETE, f"# Incomplete\n\nThe run of {when} stopped with an error "
                       "before every result of this dataset was made: the files here may mix that "
                       f"run's outputs with older ones. The error is in {log_path}; fix what it "
                       "names and run `make` again (this file is removed when a run succeeds).\n")
            out.append(d / INCOMPLETE)
    return out


def clear_incomplete(dataset_dirs) -> None:
    for d in map(Path, dataset_dirs):
        (d / INCOMPLETE).unlink(missing_ok=True)


def write_json(path, obj) -> None:
    write_text(path, json.dumps(obj, indent=2, sort_keys=False, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def read_json(path) -> dict:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def write_csv(path, table: pd.DataFrame | list[dict], float_format: str = "%.6g",
              columns: list[str] | None = None) -> None:
    """A table as CSV: a DataFrame by ``to_csv(index=False, float_format=...)``, or rows
    (dicts; the columns in order of first appearance, or ``columns``) as that DataFrame
    would write them, without importing pandas (about two fifths of a small job's CPU): see
    :func:`_cells`."""
    with atomic_path(path, ".csv") as tmp:
        if not isinstance(table, list):
            table.to_csv(tmp, index=False, float_format=float_format, lineterminator="\n")
            return
        cols = columns if columns is not None else list(dict.fromkeys(k for r in table for k in r))
        cells = [_cells([r.get(c) for r in table], float_format) for c in cols]
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(cols)
            w.writerows(zip(*cells))


def _missing(v) -> bool:
    return v is None or (isinstance(v, (float, np.floating)) and np.isnan(v))


def _cells(values: list, float_format: str) -> list[str]:
    """One column's cells by pandas' rules for a column of these values: all bool (no gap)
    -> True/False; all integers (no gap) -> the integer; numbers, with gaps (None or NaN)
    or not -> ``float_format``; anything else -> str(value); a gap -> empty."""
    given = [v for v in values if not _missing(v)]
    flags = [isinstance(v, (bool, np.bool_)) for v in given]
    full = len(given) == len(values) and bool(given)
    if full and all(flags):
        return [str(bool(v)) for v in values]
    if not any(flags) and all(isinstance(v, (int, float, np.integer, np.floating)) for v in given):
        if full and all(isinstance(v, (int, np.integer)) for v in given):
            return [str(int(v)) for v in values]
        return ["" if _missing(v) else float_format % float(v) for v in values]
    return ["" if _missing(v) else str(v) for v in values]


_INT = re.compile(r"[+-]?[0-9]+")


def read_csv(path) -> dict[str, np.ndarray]:
    """A CSV table (as :func:`write_csv` writes it) by columns, typed as
    ``pandas.read_csv(keep_default_na=False, na_values=[""])`` types them (only an empty cell
    is a gap, not "NA" or "null"): all integers -> int64, numbers (gaps NaN) -> float, all
    True/False -> bool, anything else -> str (gaps ''). For the jobs that need no pandas."""
    with open(path, encoding="utf-8", newline="") as f:
        header, *rows = list(csv.reader(f))
    out = {}
    for name, cells in zip(header, zip(*rows, strict=True) if rows else [()] * len(header)):
        given = [c for c in cells if c != ""]
        if given and len(given) == len(cells) and all(_INT.fullmatch(c) for c in given):
            out[name] = np.array([int(c) for c in cells], dtype=np.int64)
        elif given and len(given) == len(cells) and all(c in ("True", "False") for c in given):
            out[name] = np.array([c == "True" for c in cells])
        else:
            try:
                out[name] = np.array([float(c) if c else np.nan for c in cells])
            except ValueError:
                out[name] = np.array(cells, dtype=str)
    return out


def write_columns_csv(path, columns: dict, float_format: str = "%.6g") -> None:
    """Equal-length float columns without NaN (a simulated log) as CSV: the text that
    ``DataFrame.to_csv(index=False, float_format=...)`` writes for them (tested), in a quarter
    of its time: one format string per row."""
    row = ",".join([float_format] * len(columns))
    cols = [np.asarray(c, dtype=float) for c in columns.values()]
    if not cols or len({c.size for c in cols}) != 1 or any(np.isnan(c).any() for c in cols):
        raise ValueError(f"{path}: columns must be non-empty, equally long and without NaN")
    with atomic_path(path, ".csv") as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as f:
        f.write(",".join(columns) + "\n")
        for i in range(0, cols[0].size, 100_000):  # bounded memory on long logs
            f.write("".join(map((row + "\n").__mod__, zip(*(c[i:i + 100_000].tolist() for c in cols)))))


def write_npz(path, **arrays) -> None:
    with atomic_path(path, ".npz") as tmp:
        np.savez(tmp, **arrays)


def read_npz(path) -> dict:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def save_figure(fig, path) -> None:
    """PNG without timestamps or version strings, so reruns give the same bytes. The figure
    is closed: pyplot would keep it, and the arrays it plots, until the process ends."""
    import matplotlib.pyplot as plt  # loaded already by whatever drew the figure

    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, format="png", metadata={"Software": None})
    plt.close(fig)
