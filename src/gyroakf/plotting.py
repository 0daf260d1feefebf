"""One figure style for every figure, and the paper's figures as functions.

Each function takes arrays and returns a matplotlib Figure; scripts save it with
:func:`gyroakf.io.save_figure` (no timestamps, so reruns give identical bytes).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STYLE = {
    "figure.figsize": (7.0, 4.2), "figure.dpi": 110, "savefig.dpi": 110,
    "axes.grid": True, "grid.alpha": 0.3, "axes.spines.top": False,
    "axes.spines.right": False, "font.size": 9, "legend.fontsize": 8,
    "legend.frameon": False, "lines.linewidth": 1.0,
}
COLORS = {"raw": "0.6", "kf": "tab:blue", "akf": "tab:red", "ref": "k", "paper": "tab:green"}
LABELS = {"raw": "raw", "kf": "KF", "akf": "A-KF", "ref": "reference"}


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


def close(fig) -> None:
    plt.close(fig)



