"""The built wheel: it carries the compiled kernel, its stub and py.typed, and works on its own."""

from __future__ import annotations

import importlib.metadata
import os
import re
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import graspopt

ROOT = Path(__file__).resolve().parents[1]

CHECK = """
import graspopt
from graspopt.methods.exact._step import DEFAULT_KERNEL
r = graspopt.quality(graspopt.examples.sphere_tetrahedron(), "l1")
print(graspopt.__file__)
print(DEFAULT_KERNEL, r.details["kernel"], r.status, repr(r.value))
"""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    pytest.importorskip("build")
    out = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "build",
            "--wheel",
            "--no-isolation",
            "--outdir",
            str(out),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    (built,) = out.glob("graspopt-*.whl")
    return built


def test_the_wheel_carries_the_compiled_kernel(wheel: Path) -> None:
    names = zipfile.ZipFile(wheel).namelist()
    assert any(n.startswith("graspopt/methods/exact/_kernel") and n.endswith(".so") for n in names)
    assert "graspopt/methods/exact/_kernel.pyi" in names
    assert "graspopt/py.typed" in names


def test_the_wheel_installed_in_a_clean_venv_runs_a_quality_call(
    wheel: Path, tmp_path: Path
) -> None:
    """graspopt comes from the wheel alone; its dependencies from this environment's packages."""
    venv = tmp_path / "clean"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--no-deps",
            "--no-index",
            "--quiet",
            str(wheel),
        ],
        check=True,
    )
    clean_site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    (Path(clean_site) / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    out = subprocess.run(
        [str(python), "-c", CHECK], check=True, capture_output=True, text=True, cwd=tmp_path
    ).stdout.split("\n")
    assert out[0].startswith(str(venv)), out[0]
    here = graspopt.quality(graspopt.examples.sphere_tetrahedron(), "l1")
    assert out[1] == f"compiled compiled optimal {here.value!r}"


def canonical(name: str) -> str:
    """A distribution name as pip compares them (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pins(lock: Path) -> dict[str, str]:
    """``{name: version}`` of a lock file of pip constraints (``name==version`` lines)."""
    out = {}
    for line in lock.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, _, version = line.partition("==")
            out[canonical(name)] = version.split(";")[0].strip()
    return out


@pytest.mark.skipif(
    not os.environ.get("GRASPOPT_LOCK"),
    reason="run by make test only: it names the lock the environment was installed from",
)
def test_the_checks_run_in_the_locked_environment() -> None:
    """Every package of this environment is in the lock, at the lock's version: a dependency
    added to pyproject.toml without `make upgrade`, or a package upgraded by hand, fails here."""
    locked = pins(ROOT / os.environ["GRASPOPT_LOCK"])
    installed = {
        canonical(d.metadata["Name"]): d.version
        for d in importlib.metadata.distributions()
        if canonical(d.metadata["Name"]) != "graspopt"
    }
    assert {"mypy", "ruff", "pytest", "numpy", "pip", "setuptools"} <= set(locked)
    unpinned = sorted(set(installed) - set(locked))
    moved = {n: (v, locked[n]) for n, v in installed.items() if n in locked and v != locked[n]}
    assert not unpinned, f"installed but not in the lock (run make upgrade): {unpinned}"
    assert not moved, f"installed version differs from the lock's: {moved}"
