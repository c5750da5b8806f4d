"""Every ``graspopt ...`` command in the shell blocks of the README and of the user guide
(``docs/``) runs, from a fresh directory.

A command runs with the optional extras hidden unless its line says which one it needs
(``# needs graspopt[parquet]``), so the README cannot promise what ``make demo`` alone does not
install. ``# exit N`` gives a command's expected exit status (default 0). Their Python examples
are doctests (``pytest README.md docs``).
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXTRA_MODULES = {
    "parquet": ["pyarrow"],
    "dask": ["dask", "distributed"],
    "mesh": ["trimesh", "fcl", "embreex", "rtree"],
    "test": ["ecos", "highspy"],
    "notebooks": ["nbclient"],
    "datasets": ["h5py"],
    "sim": ["mujoco", "coacd"],
}
"""The modules each extra adds (hidden from a command that does not name the extra)."""


DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def readme_blocks() -> list[list[str]]:
    """The ``graspopt`` lines of each shell block (a block's lines run in order, in one folder)."""
    text = "\n".join(path.read_text() for path in DOCUMENTS if "_build" not in path.parts)
    blocks = re.findall(r"^```sh\n(.*?)^```", text, flags=re.S | re.M)
    lines = [[ln for ln in block.splitlines() if ln.startswith("graspopt ")] for block in blocks]
    return [block for block in lines if block]


RUN = """
import sys
for module in {hidden!r}:
    sys.modules[module] = None  # as if the extra were not installed
from graspopt.cli import main
sys.exit(main({argv!r}))
"""


@pytest.mark.parametrize("block", readme_blocks(), ids=lambda block: block[0][:60])
def test_readme_commands_run(block: list[str], tmp_path: Path) -> None:
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    for line in block:
        run_line(line, tmp_path)


def run_line(line: str, folder: Path) -> None:
    command, _, comment = line.partition("#")
    needs = set(re.findall(r"graspopt\[(\w+)\]", comment))
    expected = int(m.group(1)) if (m := re.search(r"exit (\d+)", comment)) else 0
    hidden = [m for extra, ms in EXTRA_MODULES.items() if extra not in needs for m in ms]
    code = RUN.format(hidden=hidden, argv=shlex.split(command)[1:])
    done = subprocess.run([sys.executable, "-c", code], cwd=folder, capture_output=True, text=True)
    assert done.returncode == expected, f"{line}\n{done.stderr[-2000:]}"
