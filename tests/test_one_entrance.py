"""One entrance: ``quality(g)`` is ``quality_many([g])[0]``, and force closure has one verdict.

Every entry point goes through :class:`graspopt.methods._pipeline.Evaluation`; these tests hold it
to that field by field, on the accuracy suite and on grasps a hair inside or outside the friction
cones (where an L∞ bracket alone cannot decide and the L1 verdict must be taken, whatever the
route: the compiled loop in-process, on a pool, the Python loop, the hull or the mesh labels).
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt import Grasp, QualityResult, force_closure, quality, quality_many
from graspopt.parallel import SERIAL_BELOW
from suites import accuracy_suite

COMPARED = [f.name for f in fields(QualityResult) if f.name not in ("seconds", "details")]
"""Every field but the wall time (and the details, whose timings differ too)."""


def assert_same_result(a: QualityResult, b: QualityResult) -> None:
    for name in COMPARED:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=name)
        elif isinstance(x, float) and math.isnan(x):
            assert isinstance(y, float) and math.isnan(y), name
        else:
            assert x == y, (name, x, y)
    assert a.details.get("reason") == b.details.get("reason")


def near_boundary_pair(gap: float, mu: float = 0.5) -> Grasp:
    """A planar antipodal pair whose normals sit ``gap`` (in tan) inside the friction cones
    (outside for a negative ``gap``)."""
    theta = np.arctan(mu - gap)
    normals = [[-np.cos(theta), np.sin(theta)], [np.cos(theta), np.sin(theta)]]
    return Grasp([[1, 0], [-1, 0]], normals, mu=mu)


def near_boundary_spatial(gap: float, mu: float = 0.5, n: int = 3) -> Grasp:
    """n contacts around a circle, each normal tilted up to ``gap`` (in tan) inside its cone's
    edge, so that together they are barely force closure (a 6-D wrench set, pyramids)."""
    angles = 2 * np.pi * np.arange(n) / n
    points = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(n)])
    theta = np.arctan(mu - gap)
    normals = -points * np.cos(theta) + np.array([0.0, 0.0, 1.0]) * np.sin(theta)
    return Grasp(points, normals, mu=mu, edges=8)


GAPS = [1e-12, 1e-10, 5e-10, 1e-8, 1e-6, -1e-10]


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_a_grasp_is_a_batch_of_one_on_the_accuracy_suite(norm: str) -> None:
    for _, g, n in accuracy_suite(41, 160):
        if n == norm:
            assert_same_result(quality(g, norm), quality_many([g], norm)[0])


@pytest.mark.parametrize("gap", GAPS)
@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize("family", [near_boundary_pair, near_boundary_spatial])
def test_a_grasp_is_a_batch_of_one_near_the_boundary(gap: float, norm: str, family: Any) -> None:
    g = family(gap)
    for method in ("exact", "hull"):
        assert_same_result(quality(g, norm, method), quality_many([g], norm, method)[0])
    assert_same_result(quality(g, norm, signed=True), quality_many([g], norm, signed=True)[0])
    alone, among = quality(g, norm), quality_many([g, *[near_boundary_pair(0.1)] * 3], norm)[0]
    assert_same_result(alone, among)  # (in a batch of other grasps too)


@pytest.mark.parametrize("gap", GAPS)
@pytest.mark.parametrize("family", [near_boundary_pair, near_boundary_spatial])
def test_every_entry_point_gives_one_verdict_near_the_boundary(gap: float, family: Any) -> None:
    g = family(gap)
    many = [g] * SERIAL_BELOW  # (enough for the pool to be used)
    verdicts = {
        "quality l1": quality(g, "l1").force_closure,
        "quality linf": quality(g, "linf").force_closure,
        "quality_many l1": quality_many([g], "l1")[0].force_closure,
        "quality_many linf": quality_many([g], "linf")[0].force_closure,
        "quality_many linf, 2 processes": {
            r.force_closure for r in quality_many(many, "linf", processes=2)
        },
        "force_closure": force_closure(g),
        "hull l1": quality(g, "l1", "hull").force_closure,
        "hull linf": quality(g, "linf", "hull").force_closure,
        "python loop linf": quality(g, "linf", kernel="numpy").force_closure,
        "signed linf": quality(g, "linf", signed=True).force_closure,
    }
    expected = verdicts["quality l1"]
    if abs(gap) >= 1e-8:  # (far enough from the tolerance for the verdict to be known)
        assert expected is (gap > 0)
    assert {k: v for k, v in verdicts.items() if v not in (expected, {expected})} == {}, verdicts


def test_an_undecided_linf_bracket_takes_the_l1_verdict() -> None:
    """The grasp of the report: Q∞'s own bracket said force closure where Q1's does not."""
    g = near_boundary_pair(1e-10)
    l1 = quality(g, "l1")
    for r in (quality(g, "linf"), quality_many([g], "linf")[0]):
        assert r.force_closure == l1.force_closure
        if l1.force_closure is False:
            assert r.status == "not_force_closure" and r.value == 0.0
            assert "L1 verdict decides" in r.details["reason"]


def soft_pair_wedge(gap: float, mu: float = 0.5) -> Any:
    """A trapezoidal prism whose slanted sides meet parallel jaws closing along x with normals
    ``gap`` (in tan) inside friction cones of ``mu``."""
    trimesh = pytest.importorskip("trimesh")
    pytest.importorskip("fcl")
    from graspopt.mesh import load_object

    theta = np.arctan(mu - gap)  # (the side's normal from the closing axis)
    half, height, depth = 0.02, 0.02, 0.02
    top = half - height * np.tan(theta)
    section = [(-half, -height / 2), (half, -height / 2), (top, height / 2), (-top, height / 2)]
    vertices = [(x, y, z) for y in (-depth / 2, depth / 2) for x, z in section]
    faces = [
        (0, 1, 2), (0, 2, 3), (4, 6, 5), (4, 7, 6),  # (the end caps)
        (0, 4, 5), (0, 5, 1), (1, 5, 6), (1, 6, 2), (2, 6, 7), (2, 7, 3), (3, 7, 4), (3, 4, 0),
    ]  # fmt: skip
    mesh = trimesh.Trimesh(np.array(vertices), np.array(faces), process=True)
    mesh.fix_normals()
    return load_object(mesh, name="wedge")


@pytest.mark.parametrize("gap", [1e-3, 1e-10, -1e-10, -1e-3])
def test_the_mesh_labels_give_the_verdict_of_quality(gap: float) -> None:
    from graspopt.mesh import GraspPoses, ParallelJawGripper, label_grasps
    from graspopt.mesh._labels import CONTACT_COLUMNS

    obj = soft_pair_wedge(gap)
    gripper = ParallelJawGripper(mu=0.5)
    poses = GraspPoses(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]), np.zeros(1))
    row = label_grasps(obj, poses, gripper, cone="pyramid").iloc[0]
    assert row.status == "ok" and (row.contact1, row.contact2) == ("point", "point")
    contacts = row[CONTACT_COLUMNS].to_numpy(dtype=float).reshape(2, 2, 3)
    grasp = Grasp(
        contacts[:, 0],
        contacts[:, 1],
        mu=0.5,
        contact="soft",
        torsion=gripper.torsion,
        cone="pyramid",
        lam=obj.lam,
        center=obj.center,
    )
    verdict = force_closure(grasp)
    assert bool(row.force_closure) is bool(verdict)
    assert row.q1_status == ("optimal" if verdict else quality(grasp, "l1").status)
    assert row.qinf_status == ("optimal" if verdict else quality(grasp, "linf").status)
    if abs(gap) >= 1e-3:
        assert verdict is (gap > 0)


def test_the_default_quality_call_is_the_compiled_route() -> None:
    r = quality(graspopt.examples.sphere_tetrahedron(), "linf")
    assert r.details["loop"] == "compiled" and r.status == "optimal"
