"""Every notebook runs top to bottom on small settings (MJX_SPACE_SMALL=1)."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path, monkeypatch):
    monkeypatch.setenv("MJX_SPACE_SMALL", "1")
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "commit notebooks without outputs"
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
    drawing = [c for c in nb.cells if c.cell_type == "code" and ("_figure(" in c.source or "plt." in c.source)]
    assert drawing
    for cell in drawing:  # every cell that draws shows its picture
        images = [o for o in cell.outputs if o.output_type in ("display_data", "execute_result") and "image/png" in o.get("data", {})]
        assert images, f"no image from the cell: {cell.source[:80]!r}"


def test_there_are_notebooks():
    assert {p.name for p in NOTEBOOKS} >= {"01_agent_and_world.ipynb", "02_figure2.ipynb"}
