"""Time the trade-off stage's parts on one dataset's results (run the pipeline first).

    python benchmarks/tradeoff_bench.py                     # adis16488-sim
    python benchmarks/tradeoff_bench.py turntable-xinli --config config/real.yaml

Printed: the seconds of the imports, of loading the compiled filters, of reading the logs, of
the sweep (:func:`gyroakf.experiments.tradeoff.sweep`), of the intervals of every filtered run and of the
figure, each once in one process (the filters already compiled by the pipeline). Figures
only; nothing is asserted.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

T0 = time.perf_counter()
import pandas as pd  # noqa: E402

from gyroakf.common import jit, paper  # noqa: E402
from gyroakf.experiments import plotting, tradeoff  # noqa: E402
from gyroakf.filters import iae, kalman, lowpass, rts, sage_husa, vb  # noqa: E402
from gyroakf.io.results import read_json, read_npz  # noqa: E402
from gyroakf.pipeline import notebook  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset", nargs="?", default="adis16488-sim")
    ap.add_argument("--config", default="config.yaml")
    args = ap.parse_args()
    os.environ["GYROAKF_CONFIG"] = args.config
    os.chdir(ROOT)
    times = {"imports": time.perf_counter() - T0}
    t = time.perf_counter()
    ds = notebook.locate(None, args.dataset)
    cfg = ds.config
    arima = read_json(ds.path("models/arima_model.json"))
    variance = read_json(ds.path("models/variance_model.json"))
    jit.ensure_compiled(kalman.state_sizes(arima), kalman.kf_and_akf, rts.rts_smoother, sage_husa.sage_husa,
                        iae.innovation_adaptive, vb.vb_adaptive, lowpass.first_order_lowpass)
    times["compiled filters"] = time.perf_counter() - t
    t = time.perf_counter()
    sources = cfg["filter"]["model_sources"]
    models = {s: kalman.filter_model(arima, variance, s, cfg["filter"]["r_static"]) for s in sources}
    want = ds.manifest.get("experiments", {}).get("constant_rate_dps",
                                                  cfg["experiments"]["constant_rate_dps"])
    const = next(g for g in ds.logs_of("constant") if abs(g["rate_dps"] - want) < 1e-9)
    runs = {"constant": ds.ingested(const["id"])["rate_dps"], "changing": None, "long": None}
    if ds.logs_of("changing"):
        c = ds.ingested(ds.logs_of("changing")[0]["id"])
        runs["changing"] = (c["rate_dps"], c["ref_dps"])
    if ds.logs_of("long"):
        runs["long"] = ds.ingested(ds.logs_of("long")[0]["id"])["rate_dps"]
    filtered = [{"experiment": e, "log": p.stem, "model_source": s, **read_npz(p)}
                for s in sources for p in sorted(ds.path(f"filtered/{s}").glob("*.npz"))
                for e in [p.stem.split("_")[0]]]
    times["reading"] = time.perf_counter() - t
    tcfg = cfg["tradeoff"] | {"burn_in_s": cfg["experiments"]["burn_in_s"],
                              "max_lag_s": cfg["experiments"]["max_lag_s"],
                              "vb_iterations": cfg["baselines"]["vb_iterations"]}
    t = time.perf_counter()
    rows = tradeoff.sweep(runs, models, ds.fs_hz, tcfg)
    times[f"sweep ({len(rows)} settings)"] = time.perf_counter() - t
    t = time.perf_counter()
    for i, f in enumerate(filtered):
        tradeoff.experiment_intervals(f, f["experiment"], ds.fs_hz, tcfg["burn_in_s"],
                                      tcfg["bootstrap_replicas"], tcfg["level"], i)
    times[f"intervals ({len(filtered)} filtered runs)"] = time.perf_counter() - t
    t = time.perf_counter()
    fig = plotting.tradeoff(pd.DataFrame(rows), paper.numbers()["constant_rate_40dps"])
    fig.savefig(os.devnull, format="png")
    times["figure"] = time.perf_counter() - t
    print(f"{args.dataset}: " + ", ".join(f"{k} {v:.2f} s" for k, v in times.items()))


if __name__ == "__main__":
    main()
