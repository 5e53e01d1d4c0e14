#!/usr/bin/env python3
"""Execute a notebook end to end with nbclient, from the repository root, failing on any
error (a cell that raises stops the run and exits 1 with the cell and its traceback).

    python3 tests/python/run_notebook.py examples/notebooks/python-tutorial.ipynb [OUT.ipynb]

The executed notebook is written to OUT.ipynb when given (outputs included), else nowhere.
"""

import os
import sys

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    nb = nbformat.read(sys.argv[1], as_version=4)
    client = NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": root}})
    try:
        client.execute()
    except CellExecutionError as e:
        print(f"notebook {sys.argv[1]}: a cell failed\n{e}", file=sys.stderr)
        return 1
    finally:
        if len(sys.argv) == 3:
            nbformat.write(nb, sys.argv[2])
    n = sum(1 for c in nb.cells if c.cell_type == "code")
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]
    if errors:
        print(f"notebook {sys.argv[1]}: {len(errors)} error outputs", file=sys.stderr)
        return 1
    print(f"notebook {sys.argv[1]}: {n} code cells executed, no error")
    return 0


if __name__ == "__main__":
    sys.exit(main())
