"""The up-front check of a measured dataset, run while Snakemake builds its DAG: everything a
later stage will need from each log, so that bad input stops ``snakemake -n`` and never a
job half-way through a run.

Per text log it learns, in one streaming pass and without parsing numbers: the size of its
text once decompressed (capped, so a gzip bomb is refused within seconds), the number of rows
(an upper bound on the samples: blank and comment lines count), the longest line, and a
SHA-256 of that text (of the file's bytes for other formats). The facts are kept in a cache
keyed by the file's identity (inode, size, mtime and ctime in ns), so a no-op run reads no
log again; ``cp -p`` or
``rsync -t`` of new content under an old mtime still changes the inode or the ctime, so the
log is read again, and its new checksum, passed to the ingest job as a parameter, makes
Snakemake rerun it (its ``params`` rerun trigger) whatever the mtime says.

The samples each stage needs (:func:`required_samples`) come from the config and the
manifest; a log with fewer fails here with the numbers and the setting that asks for them.
"""

from __future__ import annotations

import bz2
import gzip
import hashlib
import json
import lzma
import math
import zlib
from pathlib import Path

import numpy as np

from gyroakf.common.errors import DataError

from .manifest import log_table
from .results import write_json

CHUNK_BYTES = 8 << 20
OPENERS = {".gz": gzip.open, ".bz2": bz2.open, ".xz": lzma.open}  # what the reader decompresses
UNREAD_COMPRESSION = (".zip", ".zst", ".tar")
SAMPLES_PER_AR_ORDER = 10  # differenced samples per AR order tried (the AR stage checks it too)
MAX_LINE_BYTES = 1 << 20  # a log row is tens of bytes; a megabyte is not a row of numbers
CACHE_VERSION = 2  # 2: a text log's checksum is of its text


def scan_text(path, max_mb: float, digest: bool = False) -> dict:
    """{'bytes', 'rows', 'longest_line'[, 'sha256' of the text]} of a text log (``.gz``,
    ``.bz2``, ``.xz`` decompressed on the fly) in one pass of ``CHUNK_BYTES``, holding one
    chunk at a time. DataError beyond ``max_mb`` megabytes of text or a line longer than
    ``MAX_LINE_BYTES``."""
    path = Path(path)
    limit = int(max_mb * 1e6)
    if path.suffix in UNREAD_COMPRESSION:
        raise DataError(f"{path}: {path.suffix} compression is not read: compress the log with gzip, "
                        "bzip2 or xz (.gz, .bz2, .xz)")
    opener = OPENERS.get(path.suffix, open)
    total = rows = longest = 0
    run = 0  # bytes of the line still open at the end of the last chunk
    h = hashlib.sha256() if digest else None
    try:
        with opener(path, "rb") as f:
            while chunk := f.read(CHUNK_BYTES):
                total += len(chunk)
                if total > limit:
                    raise DataError(f"{path}: more than {max_mb:g} MB of text"
                                    f"{' once decompressed' if opener is not open else ''} "
                                    "(reader.max_mb): raise the limit, or store the log as a .npy "
                                    "array (reader format npy, memory-mapped)")
                if h is not None:
                    h.update(chunk)
                b = np.frombuffer(chunk, np.uint8)
                # \n, \r\n and a lone \r (old Mac) end a line, as pandas reads them
                ends = np.flatnonzero((b == 10) | ((b == 13) & (np.r_[b[1:], 10] != 10)))
                # line lengths: the open one plus the chunk's start, those inside, the new tail
                lengths = np.diff(ends, prepend=-1) - 1
                if ends.size:
                    lengths[0] += run
                    run = len(chunk) - int(ends[-1]) - 1
                else:
                    run += len(chunk)
                over = np.flatnonzero(lengths > MAX_LINE_BYTES)
                if over.size or run > MAX_LINE_BYTES:
                    k = int(over[0]) if over.size else ends.size
                    raise DataError(f"{path}: line {rows + k + 1}: longer than "
                                    f"{MAX_LINE_BYTES >> 20} MB: not a log of numbers (a binary "
                                    "file, or line ends the reader does not know?)")
                longest = max(longest, run, int(lengths.max(initial=0)))
                rows += int(ends.size)
    except (zlib.error, EOFError, gzip.BadGzipFile, OSError, lzma.LZMAError) as e:
        raise DataError(f"{path}: damaged or truncated compressed file ({e})") from None
    out = {"bytes": total, "rows": rows + (run > 0), "longest_line": longest}
    return out | ({"sha256": h.hexdigest()} if h is not None else {})


def sha256(path) -> str:
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def data_rows(scan_rows: int, reader: dict) -> int:
    """Rows that can hold samples: the scanned lines less those skipped and the header."""
    header = 1 if reader.get("header", True) else 0
    return max(0, scan_rows - int(reader.get("skip_rows", 0)) - header
               - int(reader.get("skip_rows_after_header", 0)))


def log_facts(path, reader: dict) -> dict:
    """What the up-front check knows of one log file: its checksum (of the text for a text
    log, so that the one pass serves both) and, where the format says so without parsing, its
    sample count ('samples'; None where unknown: ROS bags)."""
    path = Path(path)
    fmt = reader.get("format", "delimited")
    if path.is_dir():  # a ROS 2 bag folder
        return {"sha256": _folder_digest(path), "samples": None}
    if fmt in ("delimited", "euroc"):
        scan = scan_text(path, reader.get("max_mb", 1000), digest=True)
        return {"sha256": scan["sha256"], "samples": data_rows(scan["rows"], reader)}
    facts = {"sha256": sha256(path), "samples": None}
    if fmt == "npy":
        try:
            a = np.load(path, mmap_mode="r")
        except Exception:  # the reader names what is wrong; nothing to count here
            return facts
        facts |= {"samples": int(a.shape[0]) if a.ndim else 0, "dtype": a.dtype.str}
    return facts


def _folder_digest(folder: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(f.relative_to(folder).as_posix().encode() + b"\0" + sha256(f).encode())
    return h.hexdigest()


def _identity(path: Path) -> list:
    """inode, size, mtime and ctime (ns): any write, replacement or ``cp -p`` changes one of
    them (ctime cannot be set back). Not the device number, which differs between the NFS
    clients of a cluster. A folder (a ROS 2 bag) by the identities of its files."""
    if path.is_dir():
        return [[str(f.relative_to(path)), *_identity(f)] for f in sorted(path.rglob("*")) if f.is_file()]
    st = path.stat()
    return [st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns]


class FactCache:
    """:func:`log_facts` of each file, kept in a JSON file between runs, keyed by the file's
    absolute path and identity (see the module docstring)."""

    def __init__(self, path):
        self.path = Path(path)
        try:
            data = json.loads(self.path.read_text())
            self.entries = data["entries"] if data.get("version") == CACHE_VERSION else {}
        except (OSError, ValueError, KeyError, TypeError):
            self.entries = {}
        self.changed = False

    def facts(self, path, reader: dict) -> dict:
        path = Path(path)
        key = str(path.resolve())
        ident = _identity(path)
        hit = self.entries.get(key)
        if hit and hit["identity"] == ident and hit["reader"] == reader:
            return hit["facts"]
        facts = log_facts(path, reader)
        self.entries[key] = {"identity": ident, "reader": reader, "facts": facts}
        self.changed = True
        return facts

    def save(self) -> None:
        if self.changed:
            write_json(self.path, {"version": CACHE_VERSION, "entries": self.entries})
            self.changed = False


def required_samples(kind: str, m: dict, cfg: dict) -> list[tuple[int, str]]:
    """(samples, why) that each stage asks of a log of ``kind`` ('constant', 'changing',
    'long'), from the manifest ``m`` and the config ``cfg``; the largest binds.

    Every log: ``min_samples``, and as many again after the filters' burn-in (the
    experiments' measures drop it). Constant-rate logs (the AR fit): 10 differenced samples
    per AR order tried. Long logs: a decade of Allan taus below ``max_tau_fraction`` of the
    record. Changing-rate logs: the lag search's +-max_lag_s window.
    """
    fs = float(m["sample_rate_hz"])
    ts, ex, al = cfg["timeseries"], cfg["experiments"], cfg["allan"]
    burn, least = math.ceil(ex["burn_in_s"] * fs), int(m["min_samples"])
    need = [(least, "min_samples"),
            (burn + least, f"min_samples after experiments.burn_in_s = {ex['burn_in_s']:g} s")]
    if kind == "constant":
        d = 2 if ts["d"] == "auto" else int(ts["d"])
        n_ar = SAMPLES_PER_AR_ORDER * ts["max_ar_order"]
        need.append((n_ar + d, f"{SAMPLES_PER_AR_ORDER} x timeseries.max_ar_order = {n_ar} "
                     f"differenced samples after d = {d}"))
    if kind == "long":
        taus = math.ceil(10 / al["max_tau_fraction"])
        need.append((burn + taus, f"a decade of Allan taus below allan.max_tau_fraction = "
                     f"{al['max_tau_fraction']:g} of the record, after experiments.burn_in_s"))
    if kind == "changing":
        lag = math.ceil(ex["max_lag_s"] * fs)
        need.append((burn + 2 * lag + least, f"experiments.max_lag_s = {ex['max_lag_s']:g} s each "
                     "way of the lag search and min_samples, after experiments.burn_in_s"))
    return need


def _window_samples(n: int, log: dict, fs_hz: float) -> int:
    """Samples of an n-sample log inside its time window t_start_s <= k / fs < t_end_s, on the
    nominal time grid, counted with the float comparisons that ingest's
    :func:`segments.window_mask` makes (without an array of n times)."""
    def first_at_or_after(t_s):  # the first k with k / fs >= t_s
        k = max(0, math.floor(t_s * fs_hz) - 1)
        while k / fs_hz < t_s:
            k += 1
        return min(k, n)

    a, b = log["t_start_s"], log["t_end_s"]
    return max(0, (n if b is None else first_at_or_after(b)) - (0 if a is None else first_at_or_after(a)))


def check_dataset(m: dict, cfg: dict, cache: FactCache, read_log=None) -> dict[str, str]:
    """The up-front check of a measured dataset's logs; returns {log id: sha256}.

    Raises DataError naming the file (and the manifest that lists it) for a log that cannot
    serve its stages: too large as text, a line of no log, or fewer samples than
    :func:`required_samples` (within its time window, where it has one). With ``read_log``
    (:func:`gyroakf.io.readers.read_log`, passed in: the readers use this module) each log's
    content is read as its ingest job will read it, inside its window: columns, encoding,
    numbers and time stamps, so that a bad stamp in any dataset stops ``snakemake -n``; the
    cache remembers a log that passed, with the settings it passed under.
    """
    source = m["manifest_path"]
    reader = m["reader"]
    out = {}
    for log in log_table(m):
        path = Path(m["data_dir"]) / log["file"]
        facts = cache.facts(path, reader)
        out[log["id"]] = facts["sha256"]
        # A ROS bag's sample count is not known without reading it: its content check
        # (below) is the whole up-front check.
        n = facts["samples"] and _window_samples(facts["samples"], log, float(m["sample_rate_hz"]))
        need, why = max(required_samples(log["kind"], m, cfg))
        if n is not None and n < need:
            where = " in its time window" if n < facts["samples"] else ""
            raise DataError(f"{path}: {n} samples{where}, at least {need} needed ({why}; "
                            f"listed in {source})")
        if facts.get("dtype", "").endswith("f2"):
            raise DataError(f"{path}: half-precision (float16) array: store it as float32 or "
                            f"float64 (3 significant digits cannot hold a gyro's noise; listed in "
                            f"{source})")
        if read_log is not None:
            read, n_read = _check_content(path, m, log, facts, read_log)
            cache.changed |= read
            if n is None and n_read < need:  # a bag: its length is known once it is read
                raise DataError(f"{path}: {n_read} samples, at least {need} needed ({why}; "
                                f"listed in {source})")
    return out


def _check_content(path: Path, m: dict, log: dict, facts: dict, read_log) -> tuple[bool, int]:
    """Read one log as ingest will (gyro axes and time; the reference columns are the ingest
    job's), unless it passed under the same settings before. Returns (whether it was read,
    its samples in the window)."""
    axes = m.get("axes", [m["axis"]])
    settings = json.dumps([m["sample_rate_hz"], m["gyro_unit"], m["min_samples"], m["axis"], axes,
                           log["t_start_s"], log["t_end_s"]])
    passed = facts.setdefault("content_ok", {})
    if not isinstance(passed, dict):  # a cache written before the counts were kept
        passed = facts["content_ok"] = {}
    if settings in passed:
        return False, passed[settings]
    try:
        read = read_log(path, m["reader"], float(m["sample_rate_hz"]), m["gyro_unit"], int(m["min_samples"]),
                        axis=m["axis"], axes=axes, window=(log["t_start_s"], log["t_end_s"]))
    except DataError as e:
        raise DataError(f"{e} (listed in {m['manifest_path']})") from None
    passed[settings] = int(read["rate_dps"].size)
    return True, passed[settings]


def cache_path(workdir=".") -> Path:
    return Path(workdir) / ".snakemake" / "gyroakf" / "log_facts.json"

