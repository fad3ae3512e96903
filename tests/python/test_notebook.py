"""examples/python/paper.ipynb executes without errors (nbclient, the python3 kernel of ipykernel)."""

import pytest

from conftest import ROOT, SCENARIOS

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK = ROOT / "examples" / "python" / "paper.ipynb"


def test_paper_notebook_runs_and_draws(tmp_path, monkeypatch):
    monkeypatch.setenv("EOSTAB_SCENARIOS", str(SCENARIOS))
    monkeypatch.setenv("EOSTAB_NOTEBOOK_OUT", str(tmp_path))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(NOTEBOOK.parent)}})
    client.execute()  # raises CellExecutionError on the first failing cell
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 2  # Fig. 2 and the claims chart
    text = "".join(o.get("text", "") for o in outputs)
    assert "rows hold" in text and "settling time" in text
    assert (tmp_path / "fig2_step_tracking.png").stat().st_size > 10_000
