"""Executes a notebook with nbclient (a fresh kernel) and checks that it ran without error and
drew its figures: every code cell that calls matplotlib left an image/png output.

    python crates/python/examples/run_notebook.py crates/python/examples/quickstart.ipynb

Exit status 0 when every check holds; the executed notebook is written next to the working
directory's `quickstart.executed.ipynb` for inspection (outputs are not committed).
"""

import pathlib
import sys
import time

import nbclient
import nbformat


def main(path):
    path = pathlib.Path(path)
    nb = nbformat.read(path, as_version=4)
    t0 = time.monotonic()
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3").execute()
    elapsed = time.monotonic() - t0
    problems = []
    figures = 0
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        images = sum("image/png" in o.get("data", {}) for o in cell.get("outputs", []))
        figures += images
        if "plt." in cell.source and images == 0:
            problems.append(f"cell {i} draws with matplotlib but has no image/png output")
        for o in cell.get("outputs", []):
            if o.get("output_type") == "error":
                problems.append(f"cell {i}: {o.get('ename')}: {o.get('evalue')}")
    out = pathlib.Path(path.stem + ".executed.ipynb")
    nbformat.write(nb, out)
    print(f"{path}: {len(nb.cells)} cells, {figures} figures, {elapsed:.1f} s; executed copy {out}")
    for p in problems:
        print("problem:", p)
    return 1 if problems or figures == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).with_name("quickstart.ipynb")))
