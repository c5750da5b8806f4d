"""The layout: every module imports, no function is named like a module, and the import-linter
contract that `make test` runs catches an upward import."""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib

import graspopt

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "graspopt"


def all_modules() -> list[str]:
    names = ["graspopt"]
    for info in pkgutil.walk_packages(graspopt.__path__, "graspopt."):
        if not info.name.endswith("__main__"):
            names.append(info.name)
    return names


@pytest.mark.parametrize("name", all_modules())
def test_every_module_imports_by_its_path(name: str) -> None:
    assert importlib.import_module(name).__name__ == name


def test_no_function_shares_a_name_with_a_module() -> None:
    modules = all_modules()
    leaves = {name.rsplit(".", 1)[-1] for name in modules}
    clashes = []
    for name in modules:
        module = importlib.import_module(name)
        for attr, value in vars(module).items():
            if inspect.isfunction(value) and value.__module__ == name and attr in leaves:
                clashes.append(f"{name}.{attr}")
    assert not clashes, f"functions named like a module: {clashes}"


def test_no_definition_shares_a_name_with_a_module_in_the_source() -> None:
    """The same rule read from the source, before any import: a function defined in a package's
    ``__init__`` with its submodule's name is what ``from package import name`` gets until the
    submodule has been imported (the import then replaces it)."""
    leaves = {name.rsplit(".", 1)[-1] for name in all_modules()}
    clashes = [
        f"{path.relative_to(PACKAGE)}:{node.name}"
        for path in PACKAGE.rglob("*.py")
        for node in ast.parse(path.read_text()).body
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and node.name in leaves
    ]
    assert not clashes, f"definitions named like a module: {clashes}"


def test_subpackages_are_attributes_of_the_package() -> None:
    for name in graspopt.SUBPACKAGES:
        assert getattr(graspopt, name).__name__ == f"graspopt.{name}"
    assert callable(graspopt.quality) and graspopt.methods.DEFAULT_METHOD == "exact"


def test_the_top_level_api_is_small_and_documented() -> None:
    assert len(graspopt.__all__) <= 29  # (nine of them the errors and the units warning)
    for name in graspopt.__all__:
        assert getattr(graspopt, name) is not None


def _lint_imports(tmp: Path) -> subprocess.CompletedProcess[str]:
    lint = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    if lint is None:
        pytest.skip("import-linter is not installed (pip install -e '.[dev]')")
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    (tmp / ".importlinter").write_text(_ini(config))
    return subprocess.run(
        [lint, "--config", str(tmp / ".importlinter"), "--no-cache"],
        cwd=tmp,
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(tmp / "src"), "PATH": "/usr/bin:/bin"},
    )


def _ini(config: dict[str, object]) -> str:
    """The pyproject contract as an .importlinter INI file."""
    lines = ["[importlinter]", f"root_package = {config['root_package']}"]
    for k, contract in enumerate(config["contracts"]):  # type: ignore[attr-defined]
        lines += [f"[importlinter:contract:{k}]", f"name = {contract['name']}"]
        lines += [f"type = {contract['type']}"]
        for key in ("containers", "layers"):
            if key in contract:
                lines += [f"{key} =", *(f"    {v}" for v in contract[key])]
    return "\n".join(lines) + "\n"


def _copy_package(tmp: Path) -> Path:
    target = tmp / "src" / "graspopt"
    shutil.copytree(PACKAGE, target, ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    return target


def test_the_contract_holds_on_the_package(tmp_path: Path) -> None:
    _copy_package(tmp_path)
    result = _lint_imports(tmp_path)
    assert result.returncode == 0, result.stdout[-2000:]


@pytest.mark.parametrize(
    "module, planted",
    [
        ("core/_arrays.py", "from ..methods import quality"),
        ("methods/exact/_loop.py", "from ...planning import plan"),
        ("programs/_closure.py", "from ..methods.exact import exact_quality"),
        ("planning/_planner.py", "from ..plot import plot_plan"),
        ("methods/_result.py", "from ._pipeline import quality"),
        ("methods/_hull.py", "from .exact import exact_quality"),
        ("methods/exact/_step.py", "from ._polytope import InnerPolytope"),
        ("methods/exact/_settings.py", "from ._bracket import Bracket"),
    ],
)
def test_the_contract_fails_on_a_planted_upward_import(
    tmp_path: Path, module: str, planted: str
) -> None:
    target = _copy_package(tmp_path)
    path = target / module
    path.write_text(path.read_text() + f"\n\ndef _planted() -> None:\n    {planted}  # noqa\n")
    result = _lint_imports(tmp_path)
    assert result.returncode != 0
    assert "BROKEN" in result.stdout


def test_only_the_step_module_loads_the_compiled_extension() -> None:
    """The C extension has one loader (``methods/exact/_step.py``); every other module reaches it
    through that one (``compiled_module``), so a missing build is handled in one place."""
    loaders = []
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = (
                [a.name for a in node.names] + [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else []
            )
            if any(name.split(".")[-1] == "_kernel" for name in names):
                loaders.append(str(path.relative_to(PACKAGE)))
    assert loaders == ["methods/exact/_step.py"]


PUBLIC_MODULES = {"errors", "examples", "parallel", "research/study", "research/hull_reference"}
"""The modules users import by name; every other module is private (its subpackage's
``__init__.pyi`` lists its public names)."""


def test_implementation_modules_are_private() -> None:
    public = [
        str(path.relative_to(PACKAGE).with_suffix(""))
        for path in PACKAGE.rglob("*.py")
        if path.name not in ("__init__.py", "__main__.py") and not path.stem.startswith("_")
    ]
    assert sorted(public) == sorted(PUBLIC_MODULES)
