"""Start-up: what each entry point imports, checked in fresh interpreters.

``import graspopt`` loads no subpackage; a worker of the compiled loop, a default ``quality`` call
and the command line's ``--help`` and ``--version`` load no solver, no program and none of the
heavy libraries (each is imported by the function that first needs it). The times themselves are
measured by ``benchmarks/bench_startup.py``; these tests check the imports, which do not depend on
how busy the machine is.
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

import graspopt

HEAVY = (
    "scipy",
    "pandas",
    "matplotlib",
    "shapely",
    "cvxpy",
    "clarabel",
    "osqp",
    "qpsolvers",
    "highspy",
    "trimesh",
    "fcl",
    "pyarrow",
    "dask",
    "tqdm",
)
"""Libraries that take longer to import than graspopt's own modules."""

REPORT = """
import json, sys
{code}
print(json.dumps(sorted(sys.modules)))
"""


def loaded_after(code: str) -> set[str]:
    """The modules a fresh interpreter holds after running ``code``."""
    out = subprocess.run(
        [sys.executable, "-c", REPORT.format(code=code)],
        check=True,
        capture_output=True,
        text=True,
    )
    return set(json.loads(out.stdout.splitlines()[-1]))


def heavy(modules: set[str]) -> set[str]:
    return {m for m in modules if m.split(".")[0] in HEAVY}


def test_import_graspopt_loads_no_subpackage_and_no_heavy_library() -> None:
    modules = loaded_after("import graspopt")
    assert heavy(modules) == set()
    assert {m for m in modules if m.startswith("graspopt.")} == set()
    assert "numpy" not in modules


def test_a_worker_of_the_compiled_loop_loads_no_program_and_no_scipy() -> None:
    modules = loaded_after("import graspopt.methods.exact._compiled")
    assert heavy(modules) == set()
    assert not {m for m in modules if m.startswith(("graspopt.programs", "graspopt.solvers"))}


def test_a_default_quality_call_loads_no_solver() -> None:
    modules = loaded_after(
        "import graspopt\n"
        "r = graspopt.quality(graspopt.examples.sphere_tetrahedron())\n"
        "b = graspopt.quality_many([graspopt.examples.sphere_tetrahedron()] * 3, 'linf')\n"
        "assert r.details['kernel'] == 'compiled' and r.force_closure"
    )
    assert heavy(modules) == set()
    assert not {m for m in modules if m.startswith(("graspopt.programs", "graspopt.solvers"))}


@pytest.mark.parametrize("argument", ["--help", "--version", "quality --help", "label --help"])
def test_the_command_line_help_and_version_load_no_solver(argument: str) -> None:
    modules = loaded_after(
        "from graspopt.cli import main\n"
        f"try:\n    main({argument.split()!r})\nexcept SystemExit:\n    pass"
    )
    assert heavy(modules) == set()
    assert not {m for m in modules if m.startswith(("graspopt.programs", "graspopt.solvers"))}


def test_a_quality_call_that_needs_a_solver_still_finds_it() -> None:
    """Deferred imports are real imports: the sampled method builds its programs on first use."""
    modules = loaded_after(
        "import graspopt\n"
        "r = graspopt.quality(graspopt.examples.sphere_tetrahedron(), method='sampled')\n"
        "assert r.value > 0"
    )
    assert {"graspopt.programs._direction", "graspopt.solvers._clarabel"} <= modules


def lazy_packages() -> list[str]:
    root = Path(graspopt.__file__).parent
    return sorted(
        ".".join(("graspopt", *stub.parent.relative_to(root).parts))
        for stub in root.rglob("__init__.pyi")
    )


@pytest.mark.parametrize("package", lazy_packages())
def test_every_name_of_a_lazy_package_resolves_to_its_module(package: str) -> None:
    """Each name the stub lists is imported from its module on first use."""
    module = importlib.import_module(package)
    assert module.__all__, package
    for name in module.__all__:
        assert getattr(module, name) is not None, f"{package}.{name}"
    assert set(module.__all__) <= set(dir(module))


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'qualty'"):
        _ = graspopt.qualty  # type: ignore[attr-defined]
    with pytest.raises(AttributeError):
        _ = graspopt.methods.no_such_method  # type: ignore[attr-defined]
