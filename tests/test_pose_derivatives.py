"""Issue 22: the jaw contacts' derivatives with respect to the grasp pose, and Q's through them.

Central differences re-close the jaws (``close_jaws``) at the moved pose and keep only the grasps
whose jaws stay on the same triangles (the derivative is that of the triangle hit). Step
:data:`STEP` = 1e-7 m on an object 8 cm across: the contacts are affine in the centre on a
triangle (no truncation error) and rational in the axis, so the differences err by rounding,
about 1e-16 m / 1e-7 m = 1e-9.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt import InvalidGraspError
from tolerances import Tolerance

trimesh = pytest.importorskip("trimesh")

from graspopt.mesh import (  # noqa: E402
    JawDerivatives,
    RayCaster,
    close_jaws,
    jaw_derivatives,
    load_object,
)
from graspopt.mesh._pose_derivatives import smooth_normals  # noqa: E402

STEP = 1e-7
OPENING = 0.2
JACOBIANS = Tolerance("pose Jacobians against central differences", rtol=0, atol=1e-7)
POSE_GRADIENT = Tolerance("Q's pose gradient against central differences", rtol=1e-6, atol=1e-9)


@pytest.fixture(scope="module")
def ellipsoid() -> Any:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    mesh.apply_transform(np.diag([1.0, 0.7, 1.3, 1.0]))
    obj = load_object(mesh)
    return obj, RayCaster(obj.vertices, obj.faces)


def poses(obj: Any, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(n, 3))
    return obj.center + 0.01 * rng.normal(size=(n, 3)), axes / np.linalg.norm(axes, axis=1)[:, None]


@pytest.mark.parametrize("smooth", [False, True], ids=["face normals", "vertex normals"])
def test_jacobians_against_central_differences(ellipsoid: Any, smooth: bool) -> None:
    obj, caster = ellipsoid
    centers, axes = poses(obj, 8, seed=0)
    jaws = close_jaws(obj, caster, centers, axes, OPENING)
    d = jaw_derivatives(obj, jaws, centers, axes, smooth=smooth)
    assert not d.one_sided.any()

    def contacts(c: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        j = close_jaws(obj, caster, c, a, OPENING)
        normals = smooth_normals(obj, j.faces, j.offsets) if smooth else j.normals
        return j.offsets, normals, np.all(j.faces == jaws.faces, axis=1)

    compared = 0
    for k in range(3):
        e = np.zeros(3)
        e[k] = STEP
        for moved, points, normals in (
            ("centers", d.points_center, d.normals_center),
            ("axes", d.points_axis, d.normals_axis),
        ):
            up = contacts(centers + e, axes) if moved == "centers" else contacts(centers, axes + e)
            down = (
                contacts(centers - e, axes) if moved == "centers" else contacts(centers, axes - e)
            )
            same = up[2] & down[2]
            fd_points = (up[0] - down[0]) / (2 * STEP)
            fd_normals = (up[1] - down[1]) / (2 * STEP)
            assert np.abs(fd_points - points[..., k])[same].max() <= JACOBIANS.atol
            assert np.abs(fd_normals - normals[..., k])[same].max() <= JACOBIANS.atol
            compared += int(same.sum())
    assert compared >= 40
    if not smooth:
        assert not d.normals_center.any() and not d.normals_axis.any()
    assert not d.points_angle.any()


def test_a_move_along_the_axis_moves_no_contact(ellipsoid: Any) -> None:
    obj, caster = ellipsoid
    centers, axes = poses(obj, 5, seed=1)
    d = jaw_derivatives(obj, close_jaws(obj, caster, centers, axes, OPENING), centers, axes)
    along = np.einsum("nkij,nj->nki", d.points_center, axes)
    np.testing.assert_allclose(along, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("nkij,nj->nki", d.points_axis, axes), 0.0, atol=1e-12)


def test_quality_pose_gradient_through_the_contacts(ellipsoid: Any) -> None:
    """Q1 of the two soft contacts the jaws find, differentiated along the pose's centre."""
    obj, caster = ellipsoid
    centers, axes = poses(obj, 6, seed=1)

    def grasp_of(c: np.ndarray, a: np.ndarray) -> graspopt.Grasp:
        j = close_jaws(obj, caster, c[None], a[None], OPENING)
        return graspopt.Grasp(
            j.offsets[0], j.normals[0], 0.5, contact="soft", torsion=0.01, lam=obj.lam
        )

    jaws = close_jaws(obj, caster, centers, axes, OPENING)
    d = jaw_derivatives(obj, jaws, centers, axes)
    checked = 0
    for i, (c, a) in enumerate(zip(centers, axes, strict=True)):
        g = graspopt.quality(grasp_of(c, a), "l1", gradient=True).gradient
        assert g is not None
        if g.status != "differentiable":
            continue
        one = JawDerivatives(
            *(getattr(d, f)[i : i + 1] for f in JawDerivatives.__dataclass_fields__)
        )
        d_center, _, d_angle = one.pose_gradient(g.points[None], g.normals[None])
        for k in range(3):
            e = np.zeros(3)
            e[k] = STEP
            up, down = (
                graspopt.quality(grasp_of(x, a), "l1", tol=0.0, signed=True).value
                for x in (c + e, c - e)
            )
            fd = (up - down) / (2 * STEP)
            POSE_GRADIENT.assert_close(float(d_center[0, k]), fd, f"dQ/dc[{k}] of grasp {i}")
        assert d_angle[0] == 0.0
        checked += 1
    assert checked >= 4


def test_a_contact_on_a_triangle_edge_is_one_sided(ellipsoid: Any) -> None:
    """Aimed at the midpoint of an edge, the jaw's contact changes triangle as the centre moves
    across it (the face normal jumps): the derivative of one side only, and it says so."""
    obj, caster = ellipsoid
    tri = obj.local_triangles[0]
    target = 0.5 * (tri[0] + tri[1]) + obj.center
    axis = (obj.center - target) / np.linalg.norm(obj.center - target)  # (jaw 1 ends on target)
    center = obj.center
    jaws = close_jaws(obj, caster, center[None], axis[None], OPENING)
    d = jaw_derivatives(obj, jaws, center[None], axis[None])
    assert d.one_sided[0].any()
    across = np.cross(tri[1] - tri[0], axis)
    across /= np.linalg.norm(across)
    h = 1e-6
    sides = [
        close_jaws(obj, caster, (center + s * h * across)[None], axis[None], OPENING).faces[0]
        for s in (-1, 1)
    ]
    assert not np.array_equal(sides[0], sides[1])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"centers": [[0.0, 0.0, 0.0]] * 2}, "centers has 2 rows"),
        ({"smooth": "yes"}, "smooth must be True or False"),
        ({"axes": [[0.0, 0.0, 0.0]]}, "axes"),
    ],
)
def test_bad_arguments_are_refused(ellipsoid: Any, change: dict[str, Any], message: str) -> None:
    obj, caster = ellipsoid
    centers, axes = poses(obj, 1, seed=2)
    jaws = close_jaws(obj, caster, centers, axes, OPENING)
    arguments: dict[str, Any] = {"centers": centers, "axes": axes, **change}
    smooth = arguments.pop("smooth", False)
    with pytest.raises(InvalidGraspError, match=message):
        jaw_derivatives(obj, jaws, arguments["centers"], arguments["axes"], smooth=smooth)


def test_a_grasp_that_did_not_close_is_refused(ellipsoid: Any) -> None:
    obj, caster = ellipsoid
    far = obj.center + np.array([[1.0, 1.0, 1.0]])
    jaws = close_jaws(obj, caster, far, [[1.0, 0.0, 0.0]], OPENING)
    with pytest.raises(InvalidGraspError, match="did not close"):
        jaw_derivatives(obj, jaws, far, [[1.0, 0.0, 0.0]])
    d = jaw_derivatives(obj, *_closed(obj, caster))
    with pytest.raises(InvalidGraspError, match="d_points"):
        d.pose_gradient(np.zeros((2, 2, 3)), np.zeros((1, 2, 3)))


def _closed(obj: Any, caster: Any) -> tuple[Any, np.ndarray, np.ndarray]:
    centers, axes = poses(obj, 1, seed=3)
    return close_jaws(obj, caster, centers, axes, OPENING), centers, axes
