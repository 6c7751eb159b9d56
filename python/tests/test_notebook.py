"""docs/notebooks/first-fiber.ipynb executed as a user would (nbclient, a fresh kernel): it cannot rot."""
import pathlib

import nbclient
import nbformat

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_the_first_fiber_notebook_runs_and_fits_its_target(tmp_path):
    nb = nbformat.read(ROOT / "docs" / "notebooks" / "first-fiber.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    # The sweep's progress line reached the notebook, and the fit its target.
    assert "12/12 jobs" in text, text
    assert "gives T γ̇ = 72.000" in text, text
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 3
    assert (tmp_path / "first-fiber.h5").exists()
