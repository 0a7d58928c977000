"""Run every notebook top to bottom at full settings and write its outputs into it, for the repository page.

    python tests/execute_notebooks.py [NOTEBOOK ...]

Each runs in `notebooks/` (so that notebook 02 finds `results/paper/`). tests/test_notebooks.py
re-runs them on small settings and fails when the committed outputs no longer match the cells.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent.parent / "notebooks"


def execute(path: Path) -> None:
    """Execute the notebook at path in its folder and save it with its outputs."""
    nb = nbformat.read(path, as_version=4)
    NotebookClient(
        nb, timeout=1800, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    if errors:
        raise SystemExit(f"{path}: a cell failed: {errors[0].get('ename')}: {errors[0].get('evalue')}")
    nbformat.write(nb, path)
    print(f"{path}: executed, outputs written")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", type=Path, default=sorted(HERE.glob("*.ipynb")))
    args = parser.parse_args()
    os.environ.pop("MJX_SPACE_SMALL", None)
    for path in args.notebooks:
        execute(path.resolve())


if __name__ == "__main__":
    main()
