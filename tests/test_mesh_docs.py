"""graspopt.mesh documents its public names: every parameter and field, by name, in numpydoc.

Each function and method that takes parameters has a ``Parameters`` section naming exactly its
parameters (``a, b : type`` names both; ``**batch`` a variable keyword), and a ``Returns`` section
when it returns something. Each class documents its constructor's parameters and, for a
dataclass, every field, in ``Parameters`` or ``Attributes``; ``Attributes`` names only real
attributes (fields, properties, or attributes ``__init__`` sets). The sections are parsed by
numpydoc's docscrape, as the documentation build does.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import textwrap
import warnings
from typing import Any

import pytest

pytest.importorskip("trimesh")

from numpydoc.docscrape import ClassDoc, FunctionDoc, NumpyDocString

import graspopt.mesh as mesh

SUMMARY_WIDTH = 100
"""The longest line that may hold a docstring's summary, indentation and quotes included."""


def public_functions() -> list[tuple[str, Any]]:
    return [
        (n, getattr(mesh, n)) for n in sorted(mesh.__all__) if inspect.isfunction(getattr(mesh, n))
    ]


def public_classes() -> list[tuple[str, type]]:
    return [
        (n, getattr(mesh, n)) for n in sorted(mesh.__all__) if inspect.isclass(getattr(mesh, n))
    ]


def public_methods() -> list[tuple[str, Any]]:
    """The public methods each public class defines itself (not those it inherits)."""
    out = []
    for cname, cls in public_classes():
        for name, value in vars(cls).items():
            if not name.startswith("_") and inspect.isfunction(value):
                out.append((f"{cname}.{name}", value))
    return out


CALLABLES = public_functions() + public_methods()


def parse(obj: Any) -> NumpyDocString:
    """The numpydoc sections of a docstring; a warning of numpydoc's (an unknown section) fails."""
    assert inspect.getdoc(obj), f"{obj.__qualname__} has no docstring"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        if inspect.isclass(obj):
            return ClassDoc(obj, config={"show_class_members": False})
        return FunctionDoc(obj)


def documented(doc: NumpyDocString, section: str) -> list[str]:
    """The names a section documents, in order (``points, normals : ...`` names two)."""
    return [n.strip() for entry in doc[section] for n in entry.name.split(",") if n.strip()]


def spelled(parameter: inspect.Parameter) -> str:
    """A parameter's name as numpydoc writes it: ``*args`` and ``**batch`` keep their stars."""
    stars = {parameter.VAR_POSITIONAL: "*", parameter.VAR_KEYWORD: "**"}
    return stars.get(parameter.kind, "") + parameter.name


def parameters(func: Any, *, method: bool) -> list[str]:
    names = [spelled(p) for p in inspect.signature(func).parameters.values()]
    return names[1:] if method else names  # (a method's self)


def init_attributes(cls: type) -> set[str]:
    """The public attributes a hand-written ``__init__`` assigns (``self.name = ...``)."""
    init = vars(cls).get("__init__")
    if init is None or dataclasses.is_dataclass(cls):
        return set()
    tree = ast.parse(textwrap.dedent(inspect.getsource(init)))
    return {
        node.attr
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and isinstance(node.ctx, ast.Store)
        and isinstance(node.value, ast.Name)
        and node.value.id == "self"
        and not node.attr.startswith("_")
    }


def derived_attributes(cls: type) -> set[str]:
    """The public properties of a class (cached or not), its own or inherited."""
    return {
        name
        for name in dir(cls)
        if not name.startswith("_")
        and isinstance(inspect.getattr_static(cls, name), property | functools.cached_property)
    }


def check_names(what: str, section: list[str], expected: list[str]) -> None:
    duplicated = sorted({n for n in section if section.count(n) > 1})
    missing = [n for n in expected if n not in section]
    unknown = [n for n in section if n not in expected]
    assert not duplicated, f"{what} documents {duplicated} twice"
    assert not missing, f"{what} does not document {missing}"
    assert not unknown, f"{what} documents {unknown}, which it does not take"


def test_the_public_names_are_found() -> None:
    names = {n for n, _ in public_functions() + public_classes()}
    assert {"sample_grasps", "label_grasps", "robust_quality", "MeshObject", "RayCaster"} <= names
    assert len(CALLABLES) > len(public_functions())  # (the methods are checked too)


@pytest.mark.parametrize(("name", "func"), CALLABLES, ids=[n for n, _ in CALLABLES])
def test_a_function_documents_exactly_its_parameters(name: str, func: Any) -> None:
    expected = parameters(func, method="." in name)
    doc = parse(func)
    if expected:
        assert doc["Parameters"], f"{name} takes {expected} but has no Parameters section"
    check_names(name, documented(doc, "Parameters"), expected)


@pytest.mark.parametrize(("name", "func"), CALLABLES, ids=[n for n, _ in CALLABLES])
def test_a_function_that_returns_something_has_a_returns_section(name: str, func: Any) -> None:
    returns = inspect.signature(func).return_annotation
    if returns in (None, "None"):
        return
    assert parse(func)["Returns"], f"{name} returns {returns} but has no Returns section"


@pytest.mark.parametrize(("name", "cls"), public_classes(), ids=[n for n, _ in public_classes()])
def test_a_class_documents_its_arguments_and_fields(name: str, cls: type) -> None:
    arguments = [spelled(p) for p in inspect.signature(cls).parameters.values()]
    fields = [f.name for f in dataclasses.fields(cls)] if dataclasses.is_dataclass(cls) else []
    doc = parse(cls)
    given, attributes = documented(doc, "Parameters"), documented(doc, "Attributes")
    if arguments or fields:
        assert given or attributes, f"{name} has neither a Parameters nor an Attributes section"
    missing = [n for n in dict.fromkeys(arguments + fields) if n not in given + attributes]
    assert not missing, f"{name} does not document {missing}"
    unknown = [n for n in given if n not in arguments]
    assert not unknown, f"{name} documents parameters {unknown}, which it does not take"
    real = set(fields) | set(arguments) | init_attributes(cls) | derived_attributes(cls)
    unknown = [n for n in attributes if n not in real]
    assert not unknown, f"{name} documents attributes {unknown}, which it does not have"
    for section in (given, attributes):
        twice = sorted({n for n in section if section.count(n) > 1})
        assert not twice, f"{name} documents {twice} twice"


def summary_line(obj: Any) -> str:
    """The source line that opens an object's docstring."""
    lines, _ = inspect.getsourcelines(obj)
    for line in lines:
        if line.lstrip().startswith(('"""', 'r"""')):
            return line.rstrip("\n")
    raise AssertionError(f"{obj.__qualname__} has no docstring in its source")


OBJECTS = CALLABLES + public_classes()


@pytest.mark.parametrize(("name", "obj"), OBJECTS, ids=[n for n, _ in OBJECTS])
def test_a_summary_fits_on_one_line(name: str, obj: Any) -> None:
    line = summary_line(obj)
    assert len(line) <= SUMMARY_WIDTH, f"{name}'s summary line has {len(line)} characters"
    doc = parse(obj)
    assert len(doc["Summary"]) == 1, f"{name}'s summary is not one line: {doc['Summary']}"
