"""Write the notebooks in notebooks/ (run once after editing; they are committed without outputs)."""
from pathlib import Path

import nbformat as nbf
from nbformat.v4 import new_notebook, new_markdown_cell, new_code_cell

def nb(cells):
    n = new_notebook()
    n.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    n.metadata["language_info"] = {"name": "python"}
    n.cells = [new_markdown_cell(c[3:]) if c.startswith("md:") else new_code_cell(c) for c in cells]
    return n

common = '''import json
import pandas as pd
from IPython.display import Image, Markdown, display

inp = snakemake.input  # noqa: F821  (injected by Snakemake's notebook directive)
ds = snakemake.wildcards.ds  # noqa: F821
pd.set_option("display.precision", 5)'''

nbs = {
"01_variance_model.ipynb": [
"md:# Dynamic variance model (paper Sec. 2, Table 1, Eq. 1, Fig. 1)\n\nRead-only view of the pipeline's outputs for one dataset: per-rate variance, the fitted polynomial V(w) (w in rad/s) and the check of its order. Nothing is recomputed here; rerun `snakemake` to change anything.",
common,
"display(Markdown(f'Dataset **{ds}**'))\ntable1 = pd.read_csv(inp.table1)\ntable1",
"model = json.load(open(inp.model))\npd.DataFrame({'fitted (w in rad/s)': pd.Series(model['coef_rps']),\n              'paper Eq. 1': pd.Series(model['paper_coef_rps'])}).rename_axis('c_i')",
"md:Order check: leave-one-out RMSE and AICc of each polynomial order. The paper uses order 4.",
"orders = pd.read_csv(inp.orders)\ndisplay(orders)\nprint('best order by LOO:', model['best_order_loo'], ' by AICc:', model['best_order_aicc'], ' used:', model['order'])",
"Image(filename=inp.fig1)",
],
"02_time_series_model.ipynb": [
"md:# Time-series model (paper Sec. 3.1, 4.3.1; Eq. 2-4, 9-10; Fig. 4)\n\nStationarity tests of each constant-rate log and its differences, AR order selection on the differenced data, the fitted ARIMA(n,d,0) and its residual variance against rate.",
common,
"st = pd.read_csv(inp.stationarity)\nst.pivot_table(index='rate_dps', columns='d', values=['adf_p', 'kpss_p'])",
"orders = pd.read_csv(inp.orders)\npooled = orders[orders.scope == 'pooled']\npooled[['n', 'sigma2', 'aic', 'bic', 'best_aic', 'best_bic']]",
"arima = json.load(open(inp.arima))\n{k: arima[k] for k in ('d', 'n', 'criterion', 'ar', 'arima', 'q', 'implied')}",
"md:The paper's model for comparison (Eq. 9-10 and q = 0.0019):",
"arima['paper']",
"Image(filename=inp.fig4)",
],
"03_filtering_experiments.ipynb": [
"md:# KF and A-KF experiments (paper Sec. 4.3.3; Table 2, Figs. 5-8)\n\nBoth model sources are shown: `fitted` (this dataset's ARIMA, q and V(w)) and `paper` (Eq. 10, q = 0.0019, Eq. 1). Metrics exclude the burn-in and use the same definition for raw and filtered series.",
common,
"for name in ('table2', 'changing', 'long', 'needed'):\n    if hasattr(inp, name):\n        display(Markdown(f'### {name}'))\n        display(pd.read_csv(getattr(inp, name)))",
"for name in ('fig5', 'sensitivity', 'fig6', 'fig7', 'fig8'):\n    if hasattr(inp, name):\n        display(Image(filename=getattr(inp, name)))",
],
"04_allan_deviation.ipynb": [
"md:# Allan deviation and IEEE 952 noise terms (paper Fig. 9)\n\nOverlapping ADEV of the raw, KF and A-KF output on the long log with EDF confidence intervals, the IEEE 952 graphical reading and a joint fit of the noise model (bootstrap intervals).",
common,
"terms = pd.read_csv(inp.terms)\nterms.pivot_table(index=['series', 'method'], columns='term', values='value')",
"pd.read_csv(inp.ratios)",
"Image(filename=inp.fig9)",
],
}
for name, cells in nbs.items():
    nbf.write(nb(cells), str(Path(__file__).resolve().parents[1] / "notebooks" / name))
