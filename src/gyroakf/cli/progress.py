"""Progress of the command line's long work, on stderr: a bar over a command's stages
(tqdm) for logs of :data:`MIN_SAMPLES` samples or more, and a line before a large file is
read. Shown only when stderr is a terminal (a pipe, a log file, CI and the tests stay
quiet) and never with ``--quiet``; the results on stdout are the same either way.

The stages are the command's own steps (reading, the noise checks, each axis's Allan
analysis, the filters, writing): each is one call into compiled code, so the bar names the
step under way and how long the run has taken, not a fraction of a loop.
"""

from __future__ import annotations

import sys
from pathlib import Path

MIN_SAMPLES = 2_000_000  # about 3 h at 200 Hz: below it a command takes seconds
MIN_READ_BYTES = 64 * 2**20  # a CSV of about 2 million samples


def wanted(quiet: bool) -> bool:
    """Whether progress may be shown at all: not --quiet, and stderr is a terminal."""
    return not quiet and sys.stderr.isatty()


def reading(path, quiet: bool) -> None:
    """One line on stderr before a large log (a file, or a bag folder's files) is read."""
    p = Path(path)
    try:
        size = sum(f.stat().st_size for f in p.rglob("*") if f.is_file()) if p.is_dir() else p.stat().st_size
    except OSError:  # the reader names what is wrong with the path
        return
    if wanted(quiet) and size >= MIN_READ_BYTES:
        print(f"reading {p} ({size / 2**20:.0f} MiB) ...", file=sys.stderr, flush=True)


class Stages:
    """A bar over ``n_stages`` steps; :meth:`step` names the step that starts. Disabled
    (every call a no-op) for fewer than :data:`MIN_SAMPLES` samples or when not
    :func:`wanted`. A context manager: the bar is closed on the way out."""

    def __init__(self, n_stages: int, n_samples: int, quiet: bool):
        from tqdm import tqdm

        self.bar = tqdm(total=n_stages, file=sys.stderr, leave=False,
                        disable=not (wanted(quiet) and n_samples >= MIN_SAMPLES),
                        bar_format="{desc} [{n_fmt}/{total_fmt} done, {elapsed}]")
        self.started = False

    def step(self, name: str) -> None:
        if self.started:
            self.bar.update()
        self.started = True
        self.bar.set_description_str(name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.bar.close()
