"""The noise-versus-lag trade-off of every filter family on one dataset
(:func:`gyroakf.experiments.tradeoff.stage`): the sweep, the lag budgets, the paper's points against the
frontier, the bootstrap intervals of every filtered run's ratios, and the figure."""
import logging

import pandas as pd

from gyroakf.common import jit, paper
from gyroakf.experiments import plotting, tradeoff
from gyroakf.filters import gmwm_kf, iae, kalman, lowpass, rts, sage_husa, vb
from gyroakf.io.results import read_npz, save_figure, write_csv
from gyroakf.pipeline.rulekit import filter_models, run


def main(smk):
    inp, cfg = smk.input, smk.params.cfg
    models = filter_models(smk)
    jit.ensure_compiled(kalman.companion_sizes(models.values()), kalman.kf_and_akf, rts.rts_smoother,
                        sage_husa.sage_husa, iae.innovation_adaptive, vb.vb_adaptive,
                        lowpass.first_order_lowpass,
                        *([gmwm_kf.gmwm_filter_core] if "gmwm" in models else []))
    runs = {"constant": read_npz(inp.constant)["rate_dps"], "changing": None, "long": None}
    if hasattr(inp, "changing"):
        c = read_npz(inp.changing)
        runs["changing"] = (c["rate_dps"], c["ref_dps"])
    if hasattr(inp, "long"):
        runs["long"] = read_npz(inp.long)["rate_dps"]
    filtered = [{**r, **read_npz(getattr(inp, r["key"]))} for r in smk.params.runs]
    out = tradeoff.stage(runs, models, filtered, smk.params.fs_hz, cfg)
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
