"""Every name the docs, the docstrings and the messages cite exists: ``graspopt.x.y`` imports,
and a docstring's relative reference (``:mod:`.name``` ) names a module or object next to it."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

import graspopt

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "graspopt"
DOCUMENTS = [
    ROOT / "README.md",
    ROOT / "benchmarks" / "README.md",
    *sorted((ROOT / "docs").glob("**/*.md")),
]

DOTTED = re.compile(r"(?<![\w./])graspopt(?:\.[A-Za-z_]\w*)+")
RELATIVE_ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|exc):`~?(\.[\w.]+)`")


def resolves(dotted: str) -> bool:
    """Whether ``graspopt.a.b.c`` is a module, or an attribute of one, or of its class."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            fields = getattr(obj, "__dataclass_fields__", {})
            if name in fields:  # (a dataclass field without a default: no class attribute)
                return name == parts[-1]
            if not hasattr(obj, name):
                return False
            obj = getattr(obj, name)
        return True
    return False


def cited() -> list[tuple[str, str]]:
    """(where, dotted name) for every ``graspopt.`` name in the sources and documents."""
    found = []
    for path in [*PACKAGE.rglob("*.py"), *PACKAGE.rglob("*.pyi"), *DOCUMENTS]:
        if "_build" in path.parts:
            continue
        for name in DOTTED.findall(path.read_text()):
            name = name.rstrip(".")
            found.append((str(path.relative_to(ROOT)), name))
    return sorted(set(found))


@pytest.mark.parametrize(("where", "name"), cited())
def test_every_cited_name_exists(where: str, name: str) -> None:
    assert resolves(name), f"{where} cites {name}, which does not exist"


def relative_references() -> list[tuple[str, str, str]]:
    out = []
    for path in PACKAGE.rglob("*.py"):
        module = ".".join(("graspopt", *path.relative_to(PACKAGE).with_suffix("").parts))
        module = module.removesuffix(".__init__")
        package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text())):
            doc = None
            if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
                doc = ast.get_docstring(node)
            for ref in RELATIVE_ROLE.findall(doc or ""):
                out.append((module, package, ref))
    return sorted(set(out))


@pytest.mark.parametrize(("module", "package", "ref"), relative_references())
def test_every_relative_reference_exists(module: str, package: str, ref: str) -> None:
    """``.name`` is looked up in the module, then in its package (as Sphinx does)."""
    name = ref.lstrip(".")
    assert resolves(f"{module}.{name}") or resolves(f"{package}.{name}"), (
        f"{module} cites {ref}, which is neither in it nor in {package}"
    )


def test_the_top_level_is_reached_from_every_document() -> None:
    assert resolves("graspopt.quality") and not resolves("graspopt.no_such_name")
    assert graspopt.__version__
