"""Every notebook runs top to bottom (nbclient, a fresh kernel each)."""
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))


def test_the_notebooks_exist():
    assert [p.name for p in NOTEBOOKS] == ["01_getting_started.ipynb", "02_geometry_study.ipynb",
                                           "03_hydraulic_design.ipynb", "04_calibration.ipynb",
                                           "05_design_sweep.ipynb", "06_stability.ipynb", "07_driving.ipynb",
                                           "08_estimation.ipynb", "09_explore.ipynb"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path):
    book = nbformat.read(path, as_version=4)
    NotebookClient(book, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    outputs = [o for cell in book.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert images, "a notebook of this project shows at least one figure"
