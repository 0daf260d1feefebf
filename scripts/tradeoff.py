"""The noise-versus-lag trade-off of every filter family on one dataset
(:func:`gyroakf.experiments.tradeoff.stage`): the sweep, the lag budgets, the paper's points against the
frontier, the bootstrap intervals of every filtered run's ratios, and the figure."""
import logging

import pandas as pd

from gyroakf.common import jit, paper
from gyroakf.experiments import plotting, tradeoff
from gyroakf.filters import gmwm_kf, iae, kalman, lowpass, rts, sage_husa, vb
from gyroakf.io.ingest import modelled_rate_hz
from gyroakf.io.results import read_npz, save_figure, write_csv
from gyroakf.pipeline.rulekit import filter_models, run


def main(smk):
    inp, cfg = smk.input, smk.params.cfg
    models = filter_models(smk)
    jit.ensure_compiled(kalman.companion_sizes(models.values()), kalman.kf_and_akf, rts.rts_smoother,
                        sage_husa.sage_husa, iae.innovation_adaptive, vb.vb_adaptive,
                        lowpass.first_order_lowpass,
                        *([gmwm_kf.gmwm_filter_core] if "gmwm" in models else []))
    logs = {e: read_npz(getattr(inp, e)) for e in ("constant", "changing", "long") if hasattr(inp, e)}
    runs = {"constant": logs["constant"]["rate_dps"], "changing": None, "long": None}
    if "changing" in logs:
        runs["changing"] = (logs["changing"]["rate_dps"], logs["changing"]["ref_dps"])
    if "long" in logs:
        runs["long"] = logs["long"]["rate_dps"]
    fs_hz = modelled_rate_hz({getattr(inp, e): log for e, log in logs.items()})
    filtered = [{**r, **read_npz(getattr(inp, r["key"]))} for r in smk.params.runs]
    out = tradeoff.stage(runs, models, filtered, fs_hz, cfg)
    for v in out["verdicts"]:
        logging.info("%s (%s): added lag %.4g ms, var ratio %.4g, %.3gx the frontier (%s), %.3gx a "
                     "first-order low-pass of equal lag", v["filter"], v["model_source"], v["added_lag_ms"],
                     v["var_ratio"], v["over_frontier"], v["frontier_filter"], v["over_lowpass1"])
    df = pd.DataFrame(out["tradeoff"])
    write_csv(smk.output.table, df)
    write_csv(smk.output.budget, out["lag_budget"])
    write_csv(smk.output.verdicts, out["verdicts"])
    write_csv(smk.output.intervals, out["intervals"])
    save_figure(plotting.tradeoff(df, paper.numbers()["constant_rate_40dps"]), smk.output.fig)


run(main, snakemake)  # noqa: F821
