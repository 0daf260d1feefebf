"""One figure style for every figure, and the paper's figures as functions.

Each function takes arrays and returns a matplotlib Figure; scripts save it with
:func:`gyroakf.io.results.save_figure` (no timestamps, so reruns give identical bytes).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gyroakf.common.names import FILTER_NAMES, paper_point_name  # noqa: E402
from gyroakf.common.units import DPH_PER_DPS  # noqa: E402

STYLE = {
    "figure.figsize": (7.0, 4.2), "figure.dpi": 110, "savefig.dpi": 110,
    "axes.grid": True, "grid.alpha": 0.3, "axes.spines.top": False,
    "axes.spines.right": False, "font.size": 9, "legend.fontsize": 8,
    "legend.frameon": False, "lines.linewidth": 1.0,
}
COLORS = {"raw": "0.6", "kf": "tab:blue", "akf": "tab:red", "ref": "k", "paper": "tab:green"}
LABELS = {"raw": "raw", "kf": "KF", "akf": "A-KF", "ref": "reference"}
# KF wide and pale under a thin A-KF: the two are often nearly identical and must both show.
LINE = {"raw": {"lw": 0.6}, "kf": {"lw": 2.4, "alpha": 0.55}, "akf": {"lw": 0.8}}


def figure(nrows: int = 1, ncols: int = 1, **kw):
    plt.rcParams.update(STYLE)
    return plt.subplots(nrows, ncols, **kw)


def fig1_variance_model(rate_dps, var_dps2, curve_rate_dps, fitted_dps2, paper_dps2,
                        order: int):
    fig, ax = figure()
    ax.plot(rate_dps, var_dps2, "o", color="k", ms=4, label="measured (Table 1)")
    ax.plot(curve_rate_dps, fitted_dps2, color=COLORS["akf"], label=f"fitted, order {order}")
    ax.plot(curve_rate_dps, paper_dps2, "--", color=COLORS["paper"], label="paper Eq. 1 (w in rad/s)")
    ax.set_xlabel("turntable rate w (deg/s)")
    ax.set_ylabel("output variance ((deg/s)$^2$)")
    ax.set_title("Fig. 1  Dynamic variance model V(w)")
    ax.legend()
    fig.tight_layout()
    return fig


def fig4_residual_variance(rate_dps, raw_var_dps2, resid_rate_dps, fitted_dps2, paper_dps2,
                           n: int, d: int, q_dps2: float, paper_range_dps2):
    fig, ax = figure()
    order = np.argsort(resid_rate_dps)
    r = np.asarray(resid_rate_dps)[order]
    ax.semilogy(rate_dps, raw_var_dps2, "o", color="k", ms=4, label="raw variance (Table 1)")
    ax.semilogy(r, np.asarray(fitted_dps2)[order], "s-", color=COLORS["akf"], ms=3,
                label=f"residual, fitted ARIMA({n},{d},0)")
    ax.semilogy(r, np.asarray(paper_dps2)[order], "^--", color=COLORS["paper"], ms=3,
                label="residual, paper ARIMA(3,1,0) (Eq. 10)")
    ax.axhline(q_dps2, color=COLORS["akf"], lw=0.8, ls=":", label=f"q = mean = {q_dps2:.4g}")
    ax.axhspan(*paper_range_dps2, color=COLORS["paper"], alpha=0.12, label="paper Fig. 4 range")
    ax.set_xlabel("turntable rate w (deg/s)")
    ax.set_ylabel("variance ((deg/s)$^2$)")
    ax.set_title("Fig. 4  Residual (innovation) variance of the ARIMA model")
    ax.legend(ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.15), fontsize=7)
    fig.tight_layout()
    return fig


def envelope(t: np.ndarray, y: np.ndarray, buckets: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """The points of (t, y) a line plot about ``buckets`` pixel columns wide shows: runs of
    k = ceil(n / buckets) samples (the last one shorter when k does not divide n) each
    reduced to its minimum and maximum, in time order. A line through them covers, run by
    run, what the line through every sample covers, where every k-th sample misses the
    peaks. For finite y (a NaN hides its run's extremes). Series of at most 2 ``buckets``
    samples are returned whole."""
    n = y.size
    if n <= 2 * buckets:
        return t, y
    k = -(-n // buckets)
    runs = -(-n // k)
    body = np.pad(y, (0, runs * k - n), mode="edge").reshape(runs, k)  # padded with a value of the last run
    start = np.arange(0, n, k)
    idx = np.sort(np.stack([start + body.argmin(axis=1), start + body.argmax(axis=1)]), axis=0).T.ravel()
    return t[idx], y[idx]


def filtered_series(runs: dict, title: str):
    """Raw, KF and A-KF against time, one panel per model source (Figs. 5 and 8)."""
    fig, axes = figure(len(runs), 1, sharex=True, squeeze=False,
                       figsize=(7.0, 2.4 * len(runs) + 0.6))
    for ax, (source, f) in zip(axes[:, 0], runs.items()):
        for s in ("raw", "kf", "akf"):
            ax.plot(*envelope(f["t_s"], f[s]), color=COLORS[s], label=LABELS[s], **LINE[s])
        ax.set_ylabel("rate (deg/s)")
        ax.set_title(f"{source} model", loc="left", fontsize=8)
        ax.legend(ncol=3, loc="lower right", bbox_to_anchor=(1.0, 1.0))  # above the band
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def changing_rate(runs: dict, zoom_s):
    """Fig. 6: (a) the whole changing-rate run, (b) a zoomed part; first model source."""
    source, f = next(iter(runs.items()))
    fig, (a, b) = figure(1, 2, figsize=(9.0, 3.8))
    for ax in (a, b):
        ax.plot(f["t_s"], f["raw"], color=COLORS["raw"], lw=0.5, label="raw")
        for s in ("kf", "akf"):
            ax.plot(f["t_s"], f[s], color=COLORS[s], label=LABELS[s], **LINE[s])
        ax.plot(f["t_s"], f["ref"], color=COLORS["ref"], lw=0.8, ls="--", label="turntable")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("rate (deg/s)")
    sel = (f["t_s"] >= zoom_s[0]) & (f["t_s"] <= zoom_s[1])
    if sel.any():
        lo, hi = f["raw"][sel].min(), f["raw"][sel].max()
        b.set_xlim(*zoom_s)
        b.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    a.set_title("(a) whole run", loc="left", fontsize=8)
    b.set_title(f"(b) {zoom_s[0]:g}-{zoom_s[1]:g} s", loc="left", fontsize=8)
    a.legend()
    fig.suptitle(f"Fig. 6  Changing rate ({source} model)")
    fig.tight_layout()
    return fig


def changing_rate_error(runs: dict):
    """Fig. 7: rate error against the turntable reference, one panel per model source."""
    fig, axes = figure(len(runs), 1, sharex=True, squeeze=False,
                       figsize=(7.0, 2.4 * len(runs) + 0.6))
    for ax, (source, f) in zip(axes[:, 0], runs.items()):
        for s in ("raw", "kf", "akf"):
            ax.plot(f["t_s"], f[s] - f["ref"], color=COLORS[s], label=LABELS[s], **LINE[s])
        ax.set_ylabel("error (deg/s)")
        ax.set_title(f"{source} model", loc="left", fontsize=8)
        ax.legend(ncol=3, loc="upper right")
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle("Fig. 7  Rate error on the changing-rate run")
    fig.tight_layout()
    return fig


def per_log(runs: dict, title: str, error: bool):
    """Small multiples: raw, KF and A-KF of every log of an experiment ({log id: run}), as
    rate or as error against the reference, one panel per log."""
    n = len(runs)
    fig, axes = figure(n, 1, squeeze=False, figsize=(7.0, 1.8 * n + 0.8))
    for ax, (log, f) in zip(axes[:, 0], runs.items()):
        ref = f["ref"] if error else 0.0
        for s in ("raw", "kf", "akf"):
            ax.plot(*envelope(f["t_s"], f[s] - ref), color=COLORS[s], label=LABELS[s], **LINE[s])
        ax.set_ylabel("error (deg/s)" if error else "rate (deg/s)")
        ax.set_title(log, loc="left", fontsize=8)
    axes[0, 0].legend(ncol=3, loc="lower right", bbox_to_anchor=(1.0, 1.0))  # above the band
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def sensitivity(r_over_q, curves: dict, paper: dict, needed):
    """KF variance ratio against R/q, with the paper's Table 2 ratios marked; ``needed``: rows
    (model_source, paper_ratio, r_over_q_needed) of the R/q where each curve reaches them."""
    fig, ax = figure()
    for (source, vr), color in zip(curves.items(), (COLORS["akf"], COLORS["paper"])):
        ax.loglog(r_over_q, vr, color=color, label=f"{source} model")
        for row in needed:
            if row["model_source"] == source and np.isfinite(row["r_over_q_needed"]):
                ax.plot(row["r_over_q_needed"], row["paper_ratio"], "o", color=color, ms=4)
    for name, ratio in paper.items():
        ax.axhline(ratio, color="k", lw=0.7, ls=":")
        ax.text(r_over_q[0], ratio, f" paper {LABELS[name]} {ratio:.1%}", va="bottom", fontsize=7)
    ax.set_xlabel("R / q")
    ax.set_ylabel("var(filtered) / var(raw)")
    ax.set_title("KF variance ratio at the constant rate against R/q")
    ax.legend()
    fig.tight_layout()
    return fig


def fig9_allan(runs: dict, zoom_s):
    """Fig. 9: overlapping ADEV with confidence bands, (a) whole curve, (b) zoom."""
    fig, axes = figure(1, 2, figsize=(9.5, 4.0))
    palette = {"raw": COLORS["raw"], "fitted_kf": COLORS["kf"], "fitted_akf": COLORS["akf"],
               "paper_kf": "tab:cyan", "paper_akf": "tab:orange"}
    for ax in axes:
        for s, a in runs.items():
            t = np.asarray(a["tau_s"])
            c = palette.get(s, "k")
            label = "raw" if s == "raw" else f"{LABELS[s.split('_')[1]]} ({s.split('_')[0]} model)"
            ax.loglog(t, np.asarray(a["adev_dps"]) * DPH_PER_DPS, color=c, label=label,
                      **LINE.get(s.split("_")[-1], LINE["raw"]))
            ax.fill_between(t, np.asarray(a["lo_dps"]) * DPH_PER_DPS, np.asarray(a["hi_dps"]) * DPH_PER_DPS,
                            color=c, alpha=0.2, lw=0)
        ax.set_xlabel("averaging time tau (s)")
        ax.set_ylabel("Allan deviation (deg/h)")
    axes[1].set_xlim(*zoom_s)
    axes[0].set_title("(a) whole curve", loc="left", fontsize=8)
    axes[1].set_title(f"(b) tau {zoom_s[0]:g}-{zoom_s[1]:g} s", loc="left", fontsize=8)
    axes[0].legend()
    fig.suptitle("Fig. 9  Allan deviation, long-term run")
    fig.tight_layout()
    return fig


def baselines(df, max_lag_ms: float | None = None):
    """Variance ratio at the constant rate (or the long run, or the changing run's error
    variance ratio) against lag on the changing run;
    colour per filter, marker per model source. Lags at ``max_lag_ms`` are where the search
    ended: the filter stopped tracking. Bars when the dataset has no changing-rate run."""
    fig, ax = figure()
    ycol = next(c for c in ("constant_var_ratio", "long_var_ratio", "changing_err_var_ratio") if c in df)
    markers = {"fitted": "o", "paper": "s"}
    palette = dict(zip(FILTER_NAMES, plt.get_cmap("tab10").colors))
    if "changing_lag_ms" in df:
        for (source, f), g in df.groupby(["model_source", "filter"], sort=False):
            ax.plot(g.changing_lag_ms, g[ycol], markers.get(source, "^"), ms=6, color=palette.get(f, "k"),
                    mfc="none" if source == "paper" else palette.get(f, "k"),
                    label=f"{FILTER_NAMES.get(f, f)} ({source})")
        if max_lag_ms is not None and (df.changing_lag_ms >= max_lag_ms - 1e-6).any():
            ax.axvline(max_lag_ms, color="0.5", ls=":", lw=0.8)
            ax.text(max_lag_ms, ax.get_ylim()[1], " lag search limit:\n filter lost the ramp",
                    va="top", ha="right", fontsize=6)
        ax.set_xlabel("lag on the changing-rate run (ms)")
        ax.set_yscale("log")
        ax.legend(ncol=2, fontsize=6, loc="lower center")
    else:
        labels = [f"{FILTER_NAMES.get(f, f)}\n({s})" for s, f in zip(df.model_source, df["filter"])]
        ax.bar(np.arange(len(df)), df[ycol], color=[palette.get(f, "k") for f in df["filter"]])
        ax.set_xticks(np.arange(len(df)), labels, rotation=60, fontsize=6)
    ax.set_ylabel(f"{'error ' if ycol.startswith('changing') else ''}var(filtered) / var(raw), "
                  f"{ycol.split('_')[0]} run")
    ax.set_title("Filters compared: variance reduction against tracking lag (filled: fitted, open: paper)")
    fig.tight_layout()
    return fig


TRADEOFF_NAMES = {"lowpass1": "1st-order low-pass", "lowpass2": "2nd-order low-pass",
                  "movmean": "moving average", "kf": "KF (R/q)", "akf": "A-KF (scale of V)",
                  "sage_husa": "Sage-Husa (b)", "iae": "IAE (window)",
                  "vb": "VB (rho)", "rts": "RTS smoother (offline)"}


def tradeoff(df, printed: dict):
    """Constant-rate variance ratio against the lag added on the changing-rate run (the rows of
    :func:`gyroakf.experiments.tradeoff.sweep`): a curve per family and model source (hollow: status not
    ok), the Pareto frontier, the paper's two configurations (stars) and the paper's printed
    Table 2 ratios (``printed``: reported_numbers' constant_rate_40dps; no lag printed, so
    lines). Without a lag: the ratio against each family's setting number."""
    fig, ax = figure(figsize=(8.0, 5.0))
    has_lag = bool(df.added_lag_ms.notna().any())
    grid = df[~df.paper_point.astype(bool)]
    colors = dict(zip(TRADEOFF_NAMES, plt.get_cmap("tab10").colors))
    first_source = next((s for s in grid.model_source if s != "none"), "")
    for (f, source), g in grid.groupby(["filter", "model_source"], sort=False):
        g = g.sort_values("value")
        x = g.added_lag_ms.to_numpy() if has_lag else np.arange(len(g))
        ok = (g.status == "ok").to_numpy()
        style = "--" if f == "rts" else "-" if source in ("none", first_source) else ":"
        label = TRADEOFF_NAMES.get(f, f) + (f" [{source}]" if source != "none" else "")
        line, = ax.plot(x, g.var_ratio, style, color=colors.get(f, "k"), lw=0.9, label=label)
        ax.plot(x[ok], g.var_ratio[ok], "o", ms=3, color=line.get_color())
        ax.plot(x[~ok], g.var_ratio[~ok], "o", ms=4, mfc="none", color=line.get_color())
    if has_lag:
        front = df[df.on_frontier.astype(bool)].sort_values("added_lag_ms")
        ax.step(front.added_lag_ms, front.var_ratio, where="post", color="k", lw=2.2, alpha=0.35,
                label="Pareto frontier (causal)")
        for r in df[df.paper_point.astype(bool)].itertuples():
            ax.plot(r.added_lag_ms, r.var_ratio, "*", ms=13, color=COLORS.get(r.filter, "k"), mec="k",
                    mew=0.5,
                    label=paper_point_name(LABELS.get(r.filter, r.filter), r.model_source))
        ax.set_xscale("symlog", linthresh=1.0)
        # The offline smoother can lead by seconds at a large R/q: the axis keeps to the causal lags.
        causal = df.added_lag_ms[df.causal.astype(bool)]
        ax.set_xlim(min(-1.0, 2.0 * causal.min()), 1.5 * df.added_lag_ms.max())
        ax.set_xlabel("lag added on the changing-rate run (ms, over the raw record's)")
    else:
        ax.set_xlabel("setting number (each family's knob, ascending); "
                      "no changing-rate run: lag not available")
    raw = float(printed["raw_variance"])
    for k, name in (("kf_variance", "KF"), ("akf_variance", "A-KF")):
        v = float(printed[k]) / raw
        ax.axhline(v, color=COLORS["paper"], ls=":" if name == "KF" else "-.", lw=1.0,
                   label=f"paper's printed {name}/raw, Table 2 ({v:.3g}; no lag printed)")
    ax.set_yscale("log")
    ax.set_ylabel("var(filtered) / var(raw), constant-rate run")
    ax.set_title("Noise against lag: every filter family over its knob")
    ax.legend(fontsize=6, ncol=2, loc="lower left")
    fig.tight_layout()
    return fig


def monte_carlo(rows: list[dict], paper: dict):
    """Spread of the KF/raw and A-KF/raw ratios over replicates (a row each, as
    :func:`gyroakf.experiments.montecarlo.replicate` returns them), paper values marked."""
    fig, ax = figure(figsize=(8.0, 4.2))
    printed = {"constant": paper["constant_rate_40dps"], "changing": paper["continuous_changing_rate"],
               "long": paper["long_term_40dps_2h"]}
    cols, labels, marks = [], [], []
    keys = set().union(*rows)
    for exp, pv in printed.items():
        kind = "error_variance" if exp == "changing" else "variance"
        for source in ("fitted", "paper"):
            for f in ("kf", "akf"):
                key = f"{exp}_{source}_{f}_over_raw"
                if key in keys:
                    cols.append(np.array([r.get(key) for r in rows], dtype=float))
                    labels.append(f"{exp}\n{source}\n{LABELS[f]}")
                    marks.append(pv[f"{f}_{kind}"] / pv[f"raw_{kind}"])
    ax.boxplot(cols, widths=0.6)
    ax.plot([], [], color="tab:orange", label="replicates: median, quartiles, range")
    ax.plot(np.arange(1, len(marks) + 1), marks, "*", color=COLORS["paper"], ms=9, label="paper")
    ax.set_xticks(np.arange(1, len(labels) + 1), labels, fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel("var(filtered) / var(raw)")
    ax.set_title(f"Monte Carlo: {len(rows)} replicates of the simulated dataset")
    ax.legend()
    fig.tight_layout()
    return fig


SOURCE_NAMES = {"fitted": "ours, fitted model", "paper": "ours, paper's model",
                "gmwm": "ours, GMWM state model"}
SOURCE_COLORS = {"fitted": COLORS["akf"], "paper": COLORS["kf"], "gmwm": "tab:purple"}


def paper_against_ours(points: list[dict], level: float | None, title: str):
    """A dot plot of the paper's printed ratios against ours: a row per ratio, the paper's
    value a star, ours a dot per model source with its bootstrap interval (``level``, a
    fraction; None: no interval). ``points``: ``{"label", "paper", "ours": {source:
    (estimate, lo, hi)}}`` (:func:`gyroakf.report.pages.ratio_points`).

    Examples
    --------
    >>> fig = paper_against_ours([{"label": "Table 2: KF / raw", "paper": 0.315,
    ...                            "ours": {"fitted": (0.34, 0.33, 0.35)}}], 0.9, "Table 2")
    >>> [t.get_text() for t in fig.axes[0].get_yticklabels()]
    ['Table 2: KF / raw']
    """
    fig, ax = figure(figsize=(7.0, 1.2 + 0.36 * max(len(points), 1)))
    sources = [s for s in SOURCE_NAMES if any(s in p["ours"] for p in points)]
    y = np.arange(len(points))[::-1]
    for k, source in enumerate(sources):
        dy = 0.18 * (k - (len(sources) - 1) / 2)
        pts = [(yi - dy, p["ours"][source]) for yi, p in zip(y, points) if source in p["ours"]]
        est = np.array([v[0] for _, v in pts])
        lo, hi = (np.array([v[i] for _, v in pts]) for i in (1, 2))
        err = np.abs(np.vstack([est - lo, hi - est]))
        ax.errorbar(est, [yi for yi, _ in pts], xerr=None if level is None else np.nan_to_num(err),
                    fmt="o", ms=4, color=SOURCE_COLORS[source], capsize=2, label=SOURCE_NAMES[source])
    ax.plot([p["paper"] for p in points], y, "*", color=COLORS["paper"], ms=10, label="paper (printed)")
    ax.set_yticks(y, [p["label"] for p in points])
    ax.set_xscale("log")
    ax.set_ylim(-0.7, len(points) - 0.3)
    bars = "" if level is None else f"; bars: {100 * level:g} % bootstrap intervals"
    ax.set_xlabel("variance ratio (filtered / raw, or A-KF / KF)" + bars)
    ax.set_title(title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))
    if not points:
        ax.text(0.5, 0.5, "no filter experiment on this dataset", ha="center", transform=ax.transAxes)
    fig.tight_layout()
    return fig


def allan_slopes(results: dict, lines: dict, title: str, accel: dict | None = None,
                 accel_lines: dict | None = None):
    """ADEV of each axis (deg/h, EDF band) with the IEEE 952 fixed-slope lines drawn over
    the taus where each term was read. ``lines``: {axis: {term: (tau_s, adev_dph)}}. With
    ``accel`` (accelerometer results, arrays ``*_ms2``) and its ``accel_lines`` (m/s^2), a
    second panel beside the gyro's."""
    panels = [(results, lines, "dps", DPH_PER_DPS, "Allan deviation (deg/h)", "gyroscope")]
    if accel:
        panels.append((accel, accel_lines, "ms2", 1.0, "Allan deviation (m/s$^2$)", "accelerometer"))
    fig, axes = figure(1, len(panels), figsize=(6.4 * len(panels), 4.8), squeeze=False)
    for ax, (res, lns, suffix, scale, ylabel, name) in zip(axes[0], panels):
        _allan_panel(ax, res, lns, suffix, scale, ylabel)
        if accel:
            ax.set_title(name, fontsize=9)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def _allan_panel(ax, results: dict, lines: dict, suffix: str, scale: float, ylabel: str) -> None:
    axis_colors = {"x": "tab:blue", "y": "tab:green", "z": "tab:red"}
    term_style = {"Q": ":", "N": "--", "B": "-", "K": "-.", "R": (0, (5, 1, 1, 1))}
    labelled = set()
    for i, (axis, a) in enumerate(results.items()):
        c = axis_colors.get(axis, f"C{i}")
        t = np.asarray(a["tau_s"])
        ax.loglog(t, np.asarray(a[f"adev_{suffix}"]) * scale, color=c, label=f"axis {axis}")
        ax.fill_between(t, np.asarray(a[f"lo_{suffix}"]) * scale, np.asarray(a[f"hi_{suffix}"]) * scale,
                        color=c, alpha=0.2, lw=0)
        for term, (lt, ld) in lines[axis].items():
            if lt.size:
                ax.loglog(lt, ld, color="k", lw=1.6, ls=term_style[term],
                          label=None if term in labelled else f"IEEE 952 {term} line")
                labelled.add(term)
    ax.set_xlabel("averaging time tau (s)")
    ax.set_ylabel(ylabel)
    ax.legend(ncol=2)


def wavelet_variance(gm: dict, title: str, accel: dict | None = None):
    """Per axis: the Haar WV with its intervals, the GMWM model's WV and each process' share
    (dashed). ``gm``: {axis: series_gmwm result with fs_hz}; ``accel`` the same of the
    accelerometer's axes, a second row."""
    rows = [(gm, "gyro ", "(deg/s)^2")] + ([(accel, "accelerometer ", "(m/s$^2$)$^2$")] if accel else [])
    ncols = max(len(g) for g, _, _ in rows)
    fig, axes = figure(len(rows), ncols, figsize=(4.2 * ncols, 3.8 * len(rows)), squeeze=False)
    for row_axes, (g, name, unit) in zip(axes, rows):
        for ax in row_axes[len(g):]:
            ax.set_visible(False)
        for ax, (axis, r) in zip(row_axes, g.items()):
            w = r["wv"]
            t = np.asarray(w["tau"]) / r["fs_hz"]
            ax.fill_between(t, w["lo"], w["hi"], color="0.8", lw=0, label="95 % interval")
            ax.loglog(t, w["wv"], "ko", ms=3, label="empirical WV")
            ax.loglog(t, np.sum(list(r["components"].values()), axis=0), "tab:red", lw=1.6,
                      label=f"GMWM {r['model']}")
            for i, (process, comp) in enumerate(r["components"].items()):
                ax.loglog(t, comp, ls="--", lw=1.0, color=f"C{i}", label=process)
            ax.set_xlabel("scale tau (s)")
            ax.set_ylabel(f"wavelet variance ({unit})")
            ax.set_title(f"{name if accel else ''}axis {axis}", fontsize=9)
            ax.set_ylim(np.min(w["lo"]) / 10, np.max(w["hi"]) * 3)
            ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def dynamic_allan(dyn: dict, title: str):
    """Per axis, a heat map of the dynamic ADEV over the whole record's at each tau (time of
    the window's centre across, tau up; colour log2 of the ratio, white where the window
    matches the record), the split of the stationarity test dashed and its stationary part
    bracketed below. ``dyn``: {axis: :func:`gyroakf.experiments.dynamic_allan.series_dynamic`},
    or {(axis, record): ...} (:func:`gyroakf.experiments.dynamic_allan.by_record`: a row per
    record); an axis too short for the windows gets its reason instead."""
    import textwrap

    from matplotlib.colors import TwoSlopeNorm

    keys = [k if isinstance(k, tuple) else (k, None) for k in dyn]
    cols, rows = list(dict.fromkeys(k[0] for k in keys)), list(dict.fromkeys(k[1] for k in keys))
    width_in, height_in = 4.6 * len(cols) + 1.2, 3.9 * len(rows)
    fig, axes = figure(len(rows), len(cols), figsize=(width_in, height_in), squeeze=False)
    # fixed margins (inches: 0.8 left, 1.2 right for the colour bar, 0.5 below, 0.6 above): a
    # layout engine takes longer than the dynamic ADEV itself
    fig.subplots_adjust(left=0.8 / width_in, right=1 - 1.0 / width_in, bottom=0.5 / height_in,
                        top=1 - 0.6 / height_in, wspace=0.3, hspace=0.45)
    ratios = {key: np.log2(r["dynamic"]["adev_dps"] / r["dynamic"]["whole_adev_dps"])
              for key, r in zip(keys, dyn.values()) if "dynamic" in r}
    top = max([0.1] + [float(np.nanmax(np.abs(v))) for v in ratios.values()])
    norm = TwoSlopeNorm(0.0, -top, top)
    mesh = None
    for key, r in zip(keys, dyn.values()):
        ax = axes[rows.index(key[1]), cols.index(key[0])]
        name = f"axis {key[0]}" + (f", record {key[1]}" if key[1] is not None else "")
        if key not in ratios:
            ax.set_axis_off()
            ax.text(0.5, 0.5, textwrap.fill(f"{name}: {r['skipped']}", 50), ha="center", va="center",
                    transform=ax.transAxes, fontsize=8)
            continue
        d, s = r["dynamic"], r["stationarity"]
        centre = 0.5 * (d["window_start_s"] + d["window_end_s"])
        mesh = ax.pcolormesh(centre, d["tau_s"], ratios[key].T, shading="nearest", cmap="RdBu_r", norm=norm)
        ax.set_yscale("log")
        ax.grid(False)
        ax.set_xlim(0, r["duration_s"])
        ax.set_xlabel("time of the window's centre (s)")
        ax.set_ylabel("averaging time tau (s)")
        if s["verdict"] == "non-stationary":
            ax.axvline(s["change_s"], color="k", ls="--", lw=1.2, label=f"change at {s['change_s']:.4g} s")
        if np.isfinite(s["stationary_from_s"]):
            ax.annotate("", (s["stationary_from_s"], d["tau_s"][0]), (s["stationary_to_s"], d["tau_s"][0]),
                        arrowprops={"arrowstyle": "|-|", "color": "k"}, annotation_clip=False)
        ax.set_title(f"{name}: {s['verdict']} (p = {s['p_value']:.2g}, level {s['level']:g})",
                     fontsize=9)
        if s["verdict"] == "non-stationary":
            ax.legend(loc="upper right")
    if mesh is not None:
        fig.colorbar(mesh, ax=axes.ravel().tolist(), label="log2 ADEV(window) / ADEV(record)", fraction=0.04,
                     pad=0.02)
    fig.suptitle(title + "; |-| the stationary part", fontsize=9)
    return fig
