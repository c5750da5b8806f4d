"""The grasp model, contact models and primitive wrenches."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt
from graspopt import Contact, Grasp, InvalidGraspError, edge_contact, face_contact
from graspopt.examples import random_grasp


def test_normals_are_normalised_and_arrays_read_only() -> None:
    g = Grasp([[1, 0, 0]], [[-3, 0, 0]], mu=0.2)
    assert np.allclose(g.normals, [[-1, 0, 0]])
    with pytest.raises(ValueError):
        g.points[0, 0] = 5.0


@pytest.mark.parametrize("dim", [2, 3])
def test_tangent_basis_is_orthonormal(rng: np.random.Generator, dim: int) -> None:
    normals = rng.normal(size=(50, dim))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    frame = np.concatenate([normals[:, None, :], graspopt.core.tangent_basis(normals)], axis=1)
    gram = np.einsum("nij,nkj->nik", frame, frame)
    assert np.allclose(gram, np.eye(dim))
    if dim == 3:  # right-handed: t2 = n x t1
        assert np.allclose(np.cross(frame[:, 0], frame[:, 1]), frame[:, 2])


def test_pyramid_generators_follow_the_paper_normalisation() -> None:
    g = Grasp([[0, 0, 1]], [[0, 0, -1]], mu=0.5, edges=4, lam=0.0)
    w = graspopt.core.primitive_wrenches(g)[0]
    t1, t2 = g.tangents[0]
    for j, theta in enumerate(2 * np.pi * np.arange(4) / 4):
        expected = g.normals[0] + 0.5 * (np.cos(theta) * t1 + np.sin(theta) * t2)
        assert np.allclose(w[j, :3], expected)
    assert np.allclose(w[:, 3:], 0.0)  # lam = 0 removes torques
    assert np.allclose(w[:, :3] @ g.normals[0], 1.0)  # unit normal component


def test_torque_is_scaled_by_sqrt_lambda_about_the_centre() -> None:
    g = Grasp([[2.0, 1.0]], [[-1.0, 0.0]], mu=0.0, lam=4.0, center=[1.0, 1.0])
    w = graspopt.core.primitive_wrenches(g)[0]
    # force (-1, 0) at r = (1, 0): tau_z = 1*0 - 0*(-1) = 0; tangent force gives torque
    assert np.allclose(w, [[-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    g = Grasp([[1.0, 2.0]], [[0.0, -1.0]], mu=0.0, lam=4.0, center=[0.0, 0.0])
    # f = (0, -1) at r = (1, 2): tau_z = 1*(-1) - 2*0 = -1, times sqrt(4) = 2
    assert np.allclose(graspopt.core.primitive_wrenches(g)[0, 0], [0.0, -1.0, -2.0])


def test_grasp_matrix_columns_are_primitive_wrenches(rng: np.random.Generator) -> None:
    g = random_grasp(rng, 3, edges=5)
    G = graspopt.core.grasp_matrix(g)
    assert G.shape == (6, 15)
    assert np.allclose(G[:, 1 * 5 + 2], graspopt.core.primitive_wrenches(g)[1, 2])


def test_soft_contact_adds_torsion_generators() -> None:
    g = Grasp([[0, 0, 1]], [[0, 0, -1]], mu=0.5, edges=4, contact="soft", torsion=0.1)
    w = graspopt.core.primitive_wrenches(g)[0]
    assert w.shape == (8, 6)
    twist = w[:, 3:] - np.cross(g.points[0], w[:, :3])  # lam = 1
    assert np.allclose(twist[:4], 0.1 * g.normals[0])
    assert np.allclose(twist[4:], -0.1 * g.normals[0])


def test_frictionless_contact_has_one_generator() -> None:
    g = Grasp([[1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [0, -1, 0]], contact="frictionless")
    assert graspopt.core.primitive_wrenches(g).shape == (2, 1, 6)


def test_edge_and_face_contacts_mix_in_one_grasp() -> None:
    contacts = [*edge_contact([-1, 1], [1, 1], [0, -1], mu=0.3), Contact((0.0, -1.0), (0.0, 1.0))]
    g = Grasp.from_contacts(contacts, mu=0.6)
    assert g.n_contacts == 3
    assert np.allclose(g.mu, [0.3, 0.3, 0.6])
    face = face_contact([[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], [0, 0, -1])
    assert len(face) == 4 and all(c.normal == (0.0, 0.0, -1.0) for c in face)


def test_lam_auto_and_torque_weight() -> None:
    g = Grasp([[2, 0], [-1, 0]], [[-1, 0], [1, 0]], lam="auto")
    assert g.lam == pytest.approx(0.25)
    assert graspopt.torque_weight(
        graspopt.core.characteristic_length([[0, 3], [4, 0]])
    ) == pytest.approx(1 / 16)


def test_replace_and_transformed_validate_anew(rng: np.random.Generator) -> None:
    g = random_grasp(rng, 4)
    assert np.allclose(g.replace(mu=0.1).mu, 0.1)
    with pytest.raises(InvalidGraspError, match="mu"):
        g.replace(mu=-1)
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    moved = g.transformed(rot, [1.0, 2.0, 3.0])
    assert np.allclose(moved.center, [1, 2, 3])
    assert np.allclose(moved.normals, g.normals @ rot.T)


BAD_INPUTS = [
    (dict(points=[[0, 0, 0]], normals=[[0, 0]]), "normals have shape"),
    (dict(points=[[0, 0, 0, 0]], normals=[[1, 0, 0, 0]]), "points must have shape"),
    (dict(points=[[0, 0], [np.nan, 0]], normals=[[1, 0], [1, 0]]), "points of contact 1"),
    (dict(points=[[0, 0], [1, 0]], normals=[[1, 0], [0, np.inf]]), "normals of contact 1"),
    (
        dict(points=[[0, 0], [1, 0]], normals=[[1, 0], [0, 0]]),
        "normal of contact 1 has zero length",
    ),
    (dict(points=[[0, 0], [1, 0]], normals=[[1, 0], [-1, 0]], mu=[0.3, -0.1]), "mu of contact 1"),
    (dict(points=[[0, 0], [1, 0]], normals=[[1, 0], [-1, 0]], mu=[0.3, 0.2, 0.1]), "mu must be"),
    (dict(points=[[0, 0], [1, 0]], normals=[[1, 0], [-1, 0]], lam=-1.0), "lam must be"),
    (dict(points=[[0, 0, 0]], normals=[[1, 0, 0]], edges=2), "at least 3 edges"),
    (dict(points=[[0, 0, 0]], normals=[[1, 0, 0]], edges=4.5), "edges must be a whole number"),
    (dict(points=[[0, 0]], normals=[[1, 0]], center=[0, 0, 0]), "center must be a finite 2-vector"),
    (dict(points=[[0, 0]], normals=[[1, 0]], contact="sticky"), "'frictionless', 'hard', 'soft'"),
    (dict(points=[[0, 0]], normals=[[1, 0]], cone="round"), "'pyramid', 'exact'"),
    (dict(points=[[0, 0]], normals=[[1, 0]], contact="soft", torsion=0.1), "needs a spatial grasp"),
    (dict(points=[[0, 0, 0]], normals=[[1, 0, 0]], contact="soft"), "needs torsion"),
    (dict(points=[[0, 0, 0]], normals=[[1, 0, 0]], torsion=0.1), "only used with contact='soft'"),
    (dict(points=[], normals=[]), "points must have shape"),
    (dict(points=[["a", "b"]], normals=[[1, 0]]), "points must be a number or an array of numbers"),
]


@pytest.mark.parametrize(("kwargs", "message"), BAD_INPUTS)
def test_bad_input_raises_a_useful_error(kwargs: dict, message: str) -> None:
    with pytest.raises(InvalidGraspError, match=message):
        Grasp(**kwargs)


def test_errors_share_the_base_and_are_value_errors() -> None:
    assert issubclass(InvalidGraspError, graspopt.GraspOptError)
    assert issubclass(InvalidGraspError, ValueError)
    assert issubclass(graspopt.InvalidGeometryError, graspopt.GraspOptError)
    for cls in (graspopt.SolverError, graspopt.SolverNotFoundError, graspopt.ProblemTooLargeError):
        assert issubclass(cls, graspopt.GraspOptError)


def test_bad_contact_helpers() -> None:
    with pytest.raises(InvalidGraspError, match="zero length"):
        edge_contact([0, 0], [0, 0], [0, 1])
    with pytest.raises(InvalidGraspError, match="at least 3 spatial vertices"):
        face_contact([[0, 0, 0], [1, 0, 0]], [0, 0, 1])
