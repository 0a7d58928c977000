"""Every notebook runs top to bottom on small settings (MJX_SPACE_SMALL=1), and its committed outputs are not stale."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))


def _images(cell) -> int:
    return sum(
        1
        for o in cell.get("outputs", [])
        if o.output_type in ("display_data", "execute_result") and "image/png" in o.get("data", {})
    )


def _drawing(cell) -> bool:
    return cell.cell_type == "code" and ("_figure(" in cell.source or "plt." in cell.source)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_committed_outputs(path):
    """Committed with outputs (tests/execute_notebooks.py): run in order, no error, a picture from each plot."""
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    counts = [c.get("execution_count") for c in code]
    assert None not in counts and counts == sorted(counts), "run tests/execute_notebooks.py and commit its outputs"
    assert not [o for c in code for o in c.get("outputs", []) if o.output_type == "error"]
    assert all(_images(c) for c in code if _drawing(c))


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path, monkeypatch):
    """Executed afresh, every cell runs and shows as many pictures as its committed output does (else it is stale)."""
    monkeypatch.setenv("MJX_SPACE_SMALL", "1")
    committed = nbformat.read(path, as_version=4)
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
    assert [c.source for c in nb.cells] == [c.source for c in committed.cells]
    fresh = [_images(c) for c in nb.cells if c.cell_type == "code"]
    stale = [_images(c) for c in committed.cells if c.cell_type == "code"]
    assert fresh == stale, "the committed outputs are stale: run tests/execute_notebooks.py"


def test_there_are_notebooks():
    assert {p.name for p in NOTEBOOKS} >= {"01_agent_and_world.ipynb", "02_figure2.ipynb"}
