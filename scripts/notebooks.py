"""Execute a dataset's notebooks one after another in one kernel and save each with its
outputs. Before each notebook a cell (dropped from the saved copy) clears the previous
notebook's variables, restarts the cell numbering and names the job: an object
`snakemake` with the dataset (wildcards.ds) and the run's config, which
gyroakf.pipeline.notebook.locate reads. A failing cell stops the job with the cell's error; the
notebook as far as it ran is kept beside the job's log."""
import json
import logging
import time
from pathlib import Path

from gyroakf.io.validation import without_slow_format_checkers

without_slow_format_checkers()  # before nbformat imports jsonschema
import nbformat  # noqa: E402
from jupyter_client.manager import KernelManager  # noqa: E402
from nbclient import NotebookClient  # noqa: E402
from nbclient.exceptions import CellExecutionError  # noqa: E402

from gyroakf.common.errors import DataError  # noqa: E402
from gyroakf.io.results import write_text  # noqa: E402
from gyroakf.pipeline.rulekit import run  # noqa: E402

# nbclient numbers each notebook's cells from 1 (this cell) while the kernel numbers their
# outputs: its counter, counted up before a cell runs, is set as a fresh kernel has it here.
# What outlives the reset (the modules the notebooks imported) is frozen: the next reset's
# collection and the full ones in the cells skip it (the kernel's collections took 1.7 s of
# a default dataset's four notebooks, 0.9 s so; measured with gc.callbacks).
SETUP = """%reset -f
import gc as _gc
_gc.freeze()
get_ipython().execution_count = 2
import json as _json
from types import SimpleNamespace as _NS
snakemake = _NS(wildcards=_NS(ds={ds!r}), config=_json.loads({config!r}))
del _json, _NS, _gc"""


def main(smk):
    workdir = str(Path.cwd())
    setup = SETUP.format(ds=smk.params.dataset, config=json.dumps(dict(smk.config)))
    km = KernelManager(kernel_name="python3")
    km.start_kernel(cwd=workdir, extra_arguments=["--HistoryManager.hist_file=:memory:"])
    try:
        for src, out in zip(smk.params.notebooks, smk.output, strict=True):
            nb = nbformat.read(src, as_version=4)
            nb.cells.insert(0, nbformat.v4.new_code_cell(setup))
            t0 = time.perf_counter()
            # kernel_name: nbclient's log line names a kernel it did not start as ''
            client = NotebookClient(nb, km=km, kernel_name=km.kernel_name, timeout=600,
                                    resources={"metadata": {"path": workdir}})
            try:
                client.execute()
            except CellExecutionError as e:
                kept = Path(smk.log[0]).with_name(Path(out).name)
                write_text(kept, nbformat.writes(nb))
                raise DataError(f"{src}: a cell failed ({kept} shows where): "
                                f"{str(e).strip().splitlines()[-1]}") from e
            finally:  # nbclient leaves the channels of a kernel it does not own open
                if client.kc is not None:
                    client.kc.stop_channels()
            del nb.cells[0]
            write_text(out, nbformat.writes(nb))
            logging.info("%s executed in %.1f s", src, time.perf_counter() - t0)
    finally:
        km.shutdown_kernel(now=True)


run(main, snakemake)  # noqa: F821
