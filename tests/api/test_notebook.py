"""docs/heap.ipynb runs from top to bottom (nbclient; skipped without the notebook extra)."""

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_heap_notebook_executes(monkeypatch):
    for module in ("nbclient", "nbformat", "ipykernel", "matplotlib", "pandas"):
        pytest.importorskip(module, reason="the notebook extra: pip install 'pyliggghts[notebook]'")
    import nbformat
    from jupyter_client.kernelspec import find_kernel_specs
    from nbclient import NotebookClient

    if "python3" not in find_kernel_specs():
        pytest.skip("no python3 Jupyter kernel installed")
    # the kernel imports this tree's pyliggghts
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    before = sorted(os.listdir(ROOT / "docs"))
    nb = nbformat.read(ROOT / "docs" / "heap.ipynb", as_version=4)
    NotebookClient(nb, timeout=240, kernel_name="python3", cwd=str(ROOT / "docs")).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    m = re.search(r"(\d+) spheres, heap ([\d.]+) mm high", text)
    assert m and int(m.group(1)) > 250 and 8.0 < float(m.group(2)) < 30.0
    assert re.search(r"(\d+) contacts, mean normal force", text)
    html = [o["data"]["text/html"] for o in outputs if "data" in o and "text/html" in o["data"]]
    assert any("pyliggghts Simulation" in h and "rolling_friction cdt" in h for h in html)
    assert any("mean_speed" in h for h in html)  # the dump's frames as a pandas table
    assert sum("image/png" in o.get("data", {}) for o in outputs) >= 3  # sim.plot(), profile, contacts
    assert sorted(os.listdir(ROOT / "docs")) == before  # its files go to a temporary folder
