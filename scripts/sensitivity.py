"""KF variance ratio at the constant rate against R/q, and the R/q each of the paper's
Table 2 ratios would need."""
import numpy as np
import pandas as pd

from gyroakf import jit, kalman, paper, plotting
from gyroakf.io import read_json, read_npz, save_figure, write_csv
from gyroakf.rulekit import run
from gyroakf.units import samples


def main(smk):
    exp, sw = smk.params.exp, smk.params.exp["sensitivity"]
    b = samples(exp["burn_in_s"], exp["fs_hz"])
    z = read_npz(smk.input.log)["rate_dps"]
    arima = read_json(smk.input.arima)
    jit.ensure_compiled([len(arima["arima"]), len(arima["paper"]["arima"])], kalman.kf_and_akf)
    ratios = np.logspace(np.log10(sw["r_over_q_min"]), np.log10(sw["r_over_q_max"]), sw["points"])
    t2 = paper.numbers()["constant_rate_40dps"]
    targets = {"kf": t2["kf_variance"] / t2["raw_variance"],
               "akf": t2["akf_variance"] / t2["raw_variance"]}
    rows, needed, curves = [], [], {}
    raw_var = np.var(z[b:], ddof=1)
    for source in smk.params.sources:
        m = arima["paper"] if source == "paper" else arima
        coeffs, q = np.asarray(m["arima"]), float(m["q"])
        vr = np.array([np.var(kalman.run_filter(z, coeffs, q, rq * q, r=rq * q, store_r=False)[0][b:], ddof=1)
                       for rq in ratios]) / raw_var
        curves[source] = vr
        rows += [{"model_source": source, "r_over_q": rq, "r_dps2": rq * q, "q_dps2": q,
                  "var_ratio": v} for rq, v in zip(ratios, vr)]
        for name, target in targets.items():
            needed.append({"model_source": source, "paper_filter": name, "paper_ratio": target,
                           "r_over_q_needed": crossing(ratios, vr, target), "q_dps2": q})
    write_csv(smk.output.table, pd.DataFrame(rows))
    nd = pd.DataFrame(needed)
    nd["r_needed_dps2"] = nd.r_over_q_needed * nd.q_dps2
    write_csv(smk.output.needed, nd)
    save_figure(plotting.sensitivity(ratios, curves, targets, nd), smk.output.fig)


def crossing(x, y, target):
    """x where the (monotone decreasing) curve y first reaches target; NaN if never."""
    below = np.flatnonzero(y <= target)
    if below.size == 0 or below[0] == 0:
        return float("nan")
    i = below[0]
    # Interpolate in log x between the bracketing grid points.
    lx = np.interp(target, [y[i], y[i - 1]], [np.log(x[i]), np.log(x[i - 1])])
    return float(np.exp(lx))


run(main, snakemake)  # noqa: F821
