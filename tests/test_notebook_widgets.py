"""The "try it" cell of notebook 03: sliders in JupyterLab / Notebook, the plain values
under nbclient and nbconvert (which the pipeline runs; tests/test_workflow.py executes it)."""
import json
from pathlib import Path

import pandas as pd

from gyroakf.pipeline import notebook

ROOT = Path(__file__).resolve().parents[1]


def try_cell() -> str:
    nb = json.loads((ROOT / "notebooks" / "03_filtering_experiments.ipynb").read_text())
    (cell,) = [c for c in nb["cells"] if "try" in c["metadata"].get("tags", [])]
    return "".join(cell["source"])


def run_cell(interactive: bool) -> dict:
    calls, shown = [], []

    def table2(source, r_scale, q_scale, order):
        calls.append((source, r_scale, q_scale, order))
        return pd.DataFrame({"kf_over_raw": [0.5], "akf_over_raw": [0.4]})

    stub = type("notebook", (), {"interactive": staticmethod(lambda: interactive)})
    ns = {"table2": table2, "live": pd.DataFrame({"model_source": ["fitted"], "kf_over_raw": [0.6],
                                                  "akf_over_raw": [0.5]}),
          "display": shown.append, "Markdown": str, "notebook": stub}
    exec(try_cell(), ns)
    return {"calls": calls, "shown": shown, "ns": ns}


def test_interactive_only_under_a_jupyter_server(monkeypatch):
    monkeypatch.delenv("JPY_SESSION_NAME", raising=False)
    assert not notebook.interactive()  # nbclient / nbconvert set no session name
    monkeypatch.setenv("JPY_SESSION_NAME", "/home/me/notebooks/03_filtering_experiments.ipynb")
    assert notebook.interactive()


def test_headless_the_plain_values():
    r = run_cell(interactive=False)
    assert r["calls"] == [("fitted", 1.0, 1.0, None)]
    assert r["shown"][0] == "**fitted** model, R x 1, q x 1, variance order as fitted"
    assert list(r["ns"]["tried"].kf_over_raw) == [0.5]  # what test_workflow reads back


def test_interactive_sliders_start_at_the_plain_values():
    import ipywidgets

    r = run_cell(interactive=True)
    assert r["calls"] == [("fitted", 1.0, 1.0, None)]  # interact runs it once with the start values
    box = next(w for w in r["shown"] if isinstance(w, ipywidgets.Widget))
    sliders = {c.description: c for c in box.children if hasattr(c, "description")}
    assert isinstance(sliders["R x"], ipywidgets.FloatLogSlider) and sliders["R x"].value == 1.0
    sliders["R x"].value = 10.0  # a move reruns the filters and keeps the value for the cells below
    assert r["calls"][-1] == ("fitted", 10.0, 1.0, None) and r["ns"]["R_SCALE"] == 10.0
