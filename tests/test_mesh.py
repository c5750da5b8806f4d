"""graspopt.mesh: analytic objects, contacts, the sampler, labels, μ*, robust quality, tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")
pytest.importorskip("fcl")

from graspopt.core._grasp import Grasp  # noqa: E402
from graspopt.errors import InvalidGeometryError, InvalidGraspError  # noqa: E402
from graspopt.mesh import (  # noqa: E402
    GraspPoses,
    ParallelJawGripper,
    Perturbation,
    RayCaster,
    antipodal_mu,
    bisection_mu_star,
    close_jaws,
    embree_available,
    label_grasps,
    load_object,
    mesh_grasps,
    poses_from_frame,
    read_table,
    robust_quality,
    sample_grasps,
    soft_pair_mu_star,
    write_table,
)
from graspopt.mesh._closing import BACK_FACE, NO_CONTACT  # noqa: E402
from graspopt.methods import quality  # noqa: E402
from graspopt.programs._closure import closure_margin  # noqa: E402
from tolerances import CLOSURE_MARGIN_CLOSED as MARGIN_CLOSED  # noqa: E402
from tolerances import CLOSURE_MARGIN_OPEN as MARGIN_OPEN  # noqa: E402
from tolerances import MESH_EXACT_RTOL as EXACT_RTOL  # noqa: E402
from tolerances import MESH_QUALITY_RTOL as QUALITY_RTOL  # noqa: E402
from tolerances import MESH_SURFACE_RTOL as SURFACE_RTOL  # noqa: E402
from tolerances import MU_STAR_BRACKET as MU_BRACKET  # noqa: E402

MESHES = Path(__file__).resolve().parents[1] / "examples" / "meshes"
ENGINES = ["numpy"] + (["embree"] if embree_available() else [])


def sphere_object():
    return load_object(trimesh.creation.icosphere(subdivisions=3, radius=0.03), name="sphere")


def poses(centers, axes, angles=None):
    c = np.atleast_2d(centers).astype(float)
    a = np.atleast_2d(axes).astype(float)
    t = np.zeros(len(a)) if angles is None else np.asarray(angles, dtype=float)
    return GraspPoses(np.broadcast_to(c, a.shape).copy(), a, t)


@pytest.fixture(scope="module")
def bunny():
    return load_object(MESHES / "bunny.ply")


@pytest.fixture(scope="module")
def bunny_sample(bunny):
    return sample_grasps(bunny, ParallelJawGripper(), 150, seed=3)


# -- objects ----------------------------------------------------------------------------------


def test_watertight_object_uses_the_volume_centroid():
    box = load_object(trimesh.creation.box([0.02, 0.04, 0.06]), name="box")
    assert box.center_source == "volume"
    np.testing.assert_allclose(box.center, 0, atol=1e-15)
    assert box.rho == pytest.approx(0.5 * np.sqrt(0.02**2 + 0.04**2 + 0.06**2))
    assert box.lam == pytest.approx(1 / box.rho**2)


def test_open_scan_falls_back_to_the_surface_centroid(bunny):
    assert not bunny.watertight
    assert bunny.center_source == "surface"
    areas = bunny.mesh.area_faces
    np.testing.assert_allclose(bunny.center, bunny.mesh.triangles_center.T @ areas / areas.sum())


def test_scale_converts_units():
    mm = load_object(trimesh.creation.box([20.0, 40.0, 60.0]), scale=1e-3)
    np.testing.assert_allclose(mm.mesh.extents, [0.02, 0.04, 0.06])


def test_bad_inputs_raise_typed_errors(tmp_path):
    with pytest.raises(InvalidGeometryError, match="no mesh file"):
        load_object(tmp_path / "missing.obj")
    bad = tmp_path / "bad.stl"
    bad.write_text("not a mesh")
    with pytest.raises(InvalidGeometryError):
        load_object(bad)
    with pytest.raises(InvalidGeometryError, match="scale"):
        load_object(trimesh.creation.box(), scale=-1)
    with pytest.raises(InvalidGraspError, match="max_opening"):
        ParallelJawGripper(max_opening=0)
    with pytest.raises(InvalidGraspError, match="zero length"):
        GraspPoses(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1))


# -- ray casting and contacts -----------------------------------------------------------------


def test_engines_agree_on_the_bunny(bunny):
    if len(ENGINES) < 2:
        pytest.skip("embreex is not installed")
    rng = np.random.default_rng(0)
    d = rng.normal(size=(500, 3))
    o = (
        bunny.center
        + 0.02 * rng.normal(size=(500, 3))
        - 0.05 * d / np.linalg.norm(d, axis=1)[:, None]
    )
    out = [RayCaster(bunny.vertices, bunny.faces, e).first_hits(o, d, 0.1) for e in ENGINES]
    np.testing.assert_array_equal(out[0][0], out[1][0])
    hit = out[0][0] >= 0
    np.testing.assert_allclose(out[0][1][hit], out[1][1][hit], rtol=0, atol=1e-15)


@pytest.mark.parametrize("engine", ENGINES)
def test_sphere_contacts_are_on_the_radius_with_radial_normals(engine):
    sphere = sphere_object()
    caster = RayCaster(sphere.vertices, sphere.faces, engine)
    axes = -sphere.face_normals[::37]  # lines through the centre, square to a facet
    jaws = close_jaws(sphere, caster, np.zeros((len(axes), 3)), axes, 0.085)
    assert jaws.ok.all()
    inradius = np.abs(np.einsum("ij,ij->i", sphere.triangles[::37, 0], sphere.face_normals[::37]))
    np.testing.assert_allclose(np.linalg.norm(jaws.points[:, 0], axis=1), inradius, rtol=EXACT_RTOL)
    radial = -jaws.points / np.linalg.norm(jaws.points, axis=2)[:, :, None]
    np.testing.assert_allclose(jaws.normals, radial, atol=EXACT_RTOL)
    assert np.all(np.linalg.norm(jaws.points, axis=2) <= 0.03 * (1 + EXACT_RTOL))
    items = mesh_grasps(sphere, jaws, poses(np.zeros(3), axes).frames(), ParallelJawGripper())
    mu, solved = soft_pair_mu_star(
        np.stack([m.grasp.points for m in items]),
        np.stack([m.grasp.normals for m in items]),
        np.stack([m.grasp.torsion for m in items]),
    )
    assert solved.all()
    np.testing.assert_allclose(mu, 0.0, atol=EXACT_RTOL)


def test_rays_through_the_centre_of_a_sphere_need_little_friction():
    sphere = sphere_object()
    rng = np.random.default_rng(1)
    axes = rng.normal(size=(100, 3))
    table = label_grasps(sphere, poses(np.zeros(3), axes), ParallelJawGripper())
    # a facet subtends at most this angle: its normal is that close to radial
    facet = np.max(
        np.arccos(
            np.clip(
                np.einsum("ij,ij->i", sphere.face_normals, sphere.triangles[:, 0] / 0.03), -1, 1
            )
        )
    )
    assert np.all(table.mu_star <= np.tan(facet) * (1 + 1e-9))
    assert table.force_closure.all()


def contacts_on_surface(obj, points):
    _, distance, _ = trimesh.proximity.closest_point(obj.mesh, points)
    return distance


def test_sampled_contacts_lie_on_the_surface_with_face_normals(bunny, bunny_sample):
    caster = RayCaster(bunny.vertices, bunny.faces)
    p = bunny_sample.poses
    jaws = close_jaws(bunny, caster, p.centers, p.axes, 0.085)
    assert jaws.ok.all()
    distance = contacts_on_surface(bunny, jaws.points.reshape(-1, 3))
    assert np.max(distance) <= SURFACE_RTOL * bunny.length_scale
    np.testing.assert_array_equal(
        jaws.normals.reshape(-1, 3), -bunny.face_normals[jaws.faces.ravel()]
    )


def test_kept_grasps_are_collision_free_and_fit_the_opening(bunny, bunny_sample):
    gripper = ParallelJawGripper()
    assert len(bunny_sample.poses) == 150
    assert np.all(bunny_sample.width <= gripper.max_opening)
    manager = trimesh.collision.CollisionManager()
    manager.add_object("object", bunny.mesh)
    hand = gripper.mesh()
    for c, R in zip(bunny_sample.poses.centers, bunny_sample.poses.frames(), strict=True):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, c
        assert not manager.in_collision_single(hand, transform=T)


def test_the_sampler_reports_rejects_and_is_reproducible(bunny, bunny_sample):
    again = sample_grasps(bunny, ParallelJawGripper(), 150, seed=3)
    np.testing.assert_array_equal(again.poses.centers, bunny_sample.poses.centers)
    np.testing.assert_array_equal(again.poses.angles, bunny_sample.poses.angles)
    assert {"collision", "not_antipodal"} <= set(bunny_sample.rejects)
    other = sample_grasps(bunny, ParallelJawGripper(), 150, seed=4)
    assert not np.array_equal(other.poses.centers, bunny_sample.poses.centers)


def test_a_ray_through_a_hole_is_reported_not_a_crash():
    box = trimesh.creation.box([0.04, 0.04, 0.04])
    top = np.flatnonzero(box.face_normals[:, 2] > 0.5)
    box.update_faces(np.setdiff1d(np.arange(len(box.faces)), top))
    obj = load_object(box, name="open box")
    assert not obj.watertight
    caster = RayCaster(obj.vertices, obj.faces)
    jaws = close_jaws(
        obj,
        caster,
        np.array([[0, 0, 0.0], [0.1, 0.1, 0]]),
        np.array([[0, 0, 1.0], [1, 0, 0]]),
        0.085,
    )
    assert jaws.reason.tolist() == [BACK_FACE, NO_CONTACT]
    table = label_grasps(
        obj, poses([[0, 0, 0.0], [0, 0, 0]], [[0, 0, 1.0], [1, 0, 0]]), ParallelJawGripper()
    )
    assert table.status.tolist() == [BACK_FACE, "ok"]
    assert np.isnan(table.q1[0]) and table.q1[1] > 0


# -- face contacts ----------------------------------------------------------------------------


@pytest.mark.parametrize("offset", [0.0, 0.02])
def test_box_pads_make_the_pad_face_overlap(offset):
    box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]), name="box")
    gripper = ParallelJawGripper()
    # axis x; approach along +z at angle pi/2 (frame: x = approach) -- pad length along z
    p = poses([0, offset, 0], [[1.0, 0, 0]], [0.0])
    frame = p.frames()[0]
    jaws = close_jaws(
        box, RayCaster(box.vertices, box.faces), p.centers, p.axes, gripper.max_opening
    )
    (item,) = mesh_grasps(box, jaws, p.frames(), gripper, cone="pyramid")
    assert item.kinds == ("face", "face")
    pts = item.grasp.points
    # the patch: the pad rectangle (length along the approach, width along x × a) clipped to the face
    half = np.array([gripper.finger_length / 2, gripper.finger_width / 2])
    lo = np.maximum(
        np.array([frame[:, 0] @ [0, offset, 0], frame[:, 2] @ [0, offset, 0]]) - half,
        [-np.inf, -np.inf],
    )
    uv = np.stack([pts @ frame[:, 0], pts @ frame[:, 2]], axis=1)
    face_u = np.abs(frame[:, 0]) @ [0.02, 0.03, 0.025]
    face_v = np.abs(frame[:, 2]) @ [0.02, 0.03, 0.025]
    centre = np.array([frame[:, 0] @ [0, offset, 0], frame[:, 2] @ [0, offset, 0]])
    expect_lo = np.maximum(centre - half, [-face_u, -face_v])
    expect_hi = np.minimum(centre + half, [face_u, face_v])
    for jaw in (0, 1):
        mine = uv[np.asarray(item.fingers) == jaw]
        np.testing.assert_allclose(mine.min(axis=0), expect_lo, atol=1e-12)
        np.testing.assert_allclose(mine.max(axis=0), expect_hi, atol=1e-12)
        assert len(mine) == 4
    np.testing.assert_allclose(np.abs(pts[:, 0]), 0.02, atol=1e-15)
    del lo
    exact = quality(item.grasp, "l1")
    hull = quality(item.grasp, "l1", method="hull")
    assert exact.value == pytest.approx(hull.value, rel=QUALITY_RTOL)
    _, hi_mu = bisection_mu_star(item.grasp)
    assert hi_mu < 1e-4  # flush pads on opposite faces: any friction closes


# -- mu* ----------------------------------------------------------------------------------------


def test_cylinder_mu_star_is_the_tangent_of_the_facet_angle():
    k, R = 32, 0.02
    cyl = load_object(trimesh.creation.cylinder(radius=R, height=0.06, sections=k), name="cylinder")
    j = np.arange(1, 7)
    phi = 2 * np.pi * (j + 0.5) / k  # normals of facets j on the +x side
    d = R * np.cos(np.pi / k) * np.sin(phi)  # the chord y = d meets facet j at its middle
    centers = np.column_stack([np.zeros_like(d), d, np.zeros_like(d)])
    table = label_grasps(
        cyl, poses(centers, np.tile([1.0, 0, 0], (len(d), 1))), ParallelJawGripper()
    )
    np.testing.assert_allclose(table.mu_star, np.tan(phi), rtol=EXACT_RTOL)
    assert np.all(table.force_closure == (np.tan(phi) < 0.5))


def test_mu_star_brackets_force_closure_on_sampled_grasps(bunny, bunny_sample):
    table = label_grasps(bunny, bunny_sample.poses.take(slice(0, 40)), ParallelJawGripper())
    jaws = close_jaws(
        bunny,
        RayCaster(bunny.vertices, bunny.faces),
        table[["cx", "cy", "cz"]].to_numpy(),
        table[["ax", "ay", "az"]].to_numpy(),
        0.085,
    )
    items = mesh_grasps(bunny, jaws, poses_from_frame(table).frames(), ParallelJawGripper())
    for m, mu in zip(items, table.mu_star, strict=True):
        assert np.isfinite(mu) and mu > 0
        assert closure_margin(m.grasp.replace(mu=mu * (1 + MU_BRACKET))) > MARGIN_CLOSED
        assert closure_margin(m.grasp.replace(mu=mu * (1 - MU_BRACKET))) < MARGIN_OPEN


def test_torsion_can_beat_the_antipodal_criterion():
    """Two soft fingers whose normals are not coplanar with the line: tilting f helps."""
    b = np.radians(30)
    pts = np.array([[[0, 0, 0], [0, 0, 0.05]]])
    nrm = np.array([[[np.sin(b), 0, np.cos(b)], [0, np.sin(b), -np.cos(b)]]])
    mu, _ = soft_pair_mu_star(pts, nrm, np.array([[0.01, 0.01]]))
    assert antipodal_mu(pts, nrm)[0] == pytest.approx(np.tan(b))
    assert mu[0] < np.tan(b) * 0.99
    g = Grasp(pts[0], nrm[0], mu=1.0, contact="soft", torsion=0.01, cone="exact", lam="auto")
    _, hi = bisection_mu_star(g, rtol=1e-8)
    assert mu[0] == pytest.approx(hi, rel=1e-5)
    assert soft_pair_mu_star(pts, nrm, np.zeros((1, 2)))[0][0] == np.inf  # hard fingers never close


def soft_pair_off_the_line() -> tuple[Grasp, float]:
    """Two soft fingers whose normals tilt 30° out of the line, and their closed-form μ*."""
    b = np.radians(30)
    pts = np.array([[0, 0, 0], [0, 0, 0.05]])
    nrm = np.array([[np.sin(b), 0, np.cos(b)], [0, np.sin(b), -np.cos(b)]])
    mu, _ = soft_pair_mu_star(pts[None], nrm[None], np.array([[0.01, 0.01]]))
    grasp = Grasp(pts, nrm, mu=1.0, contact="soft", torsion=0.01, cone="exact", lam="auto")
    return grasp, float(mu[0])


def test_the_exact_cone_bisection_brackets_the_closed_form():
    g, mu = soft_pair_off_the_line()
    lo, hi = bisection_mu_star(g)
    assert lo <= mu * (1 + 1e-12) and mu <= hi * (1 + 1e-12)
    assert hi - lo <= MU_BRACKET * hi  # the sandwich pyramids pin it well inside 1e-6


def test_an_undecided_probe_ends_the_bisection_with_a_certified_bracket(monkeypatch):
    import graspopt.mesh._critical_friction as critical_friction

    monkeypatch.setattr(critical_friction, "SANDWICH_EDGES", (16,))  # a band of 2 % of μ
    g, mu = soft_pair_off_the_line()
    lo, hi = bisection_mu_star(g)
    assert lo <= mu <= hi
    assert 1e-6 * hi < hi - lo < 0.05 * hi


def test_rigid_motion_keeps_the_labels(bunny, bunny_sample):
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec([0.3, -1.1, 0.7]).as_matrix()
    t = np.array([0.3, -0.2, 0.1])
    p = bunny_sample.poses.take(slice(0, 30))
    here = label_grasps(bunny, p, ParallelJawGripper())
    there = label_grasps(bunny.transformed(R, t), p.transformed(R, t), ParallelJawGripper())
    np.testing.assert_allclose(there.width, here.width, rtol=EXACT_RTOL)
    np.testing.assert_allclose(there.mu_star, here.mu_star, rtol=EXACT_RTOL)
    for q in ("q1", "qinf"):  # certified brackets of the same value overlap
        lower = np.maximum(here[f"{q}_lower"], there[f"{q}_lower"])
        upper = np.minimum(here[f"{q}_upper"], there[f"{q}_upper"])
        assert np.all(lower <= upper * (1 + EXACT_RTOL))
        np.testing.assert_allclose(there[q], here[q], rtol=10 * QUALITY_RTOL)
    box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]))
    q = poses([[0, 0.01, 0]], [[1.0, 0, 0]], [0.3])
    a = label_grasps(box, q, ParallelJawGripper())
    b2 = label_grasps(box.transformed(R, t), q.transformed(R, t), ParallelJawGripper())
    for col in ("q1", "qinf", "n_contacts"):
        np.testing.assert_allclose(b2[col], a[col], rtol=QUALITY_RTOL)


# -- tables and robust quality ------------------------------------------------------------------


def test_parquet_round_trip_relabels_to_the_same_numbers(tmp_path, bunny, bunny_sample):
    gripper = ParallelJawGripper(max_opening=0.08, torsion=0.003)
    table = label_grasps(bunny, bunny_sample.poses.take(slice(0, 25)), gripper)
    path = str(tmp_path / "labels.parquet")
    write_table(table, path, gripper=gripper)
    back, info = read_table(path)
    assert info["gripper"] == gripper
    again = label_grasps(bunny, poses_from_frame(back), info["gripper"])
    for col in ("width", "q1", "qinf", "mu_star", "force_closure"):
        np.testing.assert_array_equal(again[col].to_numpy(), table[col].to_numpy())


def test_robust_quality_is_seeded_and_reduces_to_the_nominal_quality(bunny, bunny_sample):
    p = bunny_sample.poses.take(slice(0, 10))
    gripper = ParallelJawGripper()
    a = robust_quality(bunny, p, gripper, seed=5)
    b = robust_quality(bunny, p, gripper, seed=5)
    np.testing.assert_array_equal(a.robust_mean, b.robust_mean)
    assert np.all((0 <= a.robust_p_fc) & (a.robust_p_fc <= 1))
    none = Perturbation(0, 0, 0, 0, 0, samples=3)
    c = robust_quality(bunny, p, gripper, perturbation=none)
    nominal = label_grasps(bunny, p, gripper)
    np.testing.assert_allclose(c.robust_mean, nominal.q1, rtol=QUALITY_RTOL)
    np.testing.assert_array_equal(c.robust_p_fc, nominal.force_closure.astype(float))


# -- command line and figure --------------------------------------------------------------------


def test_sample_and_label_commands_round_trip(tmp_path, capsys):
    from graspopt.cli._app import main

    grasps, labels, figure = tmp_path / "g.parquet", tmp_path / "l.parquet", tmp_path / "f.png"
    mesh = str(MESHES / "angle_block.STL")
    assert main(["sample", mesh, "--scale", "0.05", "--n", "12", "--out", str(grasps)]) == 0
    assert "kept 12 of 12" in capsys.readouterr().out
    code = main(["label", mesh, str(grasps), "--out", str(labels), "--plot", str(figure)])
    assert code == 0
    table, info = read_table(str(labels))
    assert len(table) == 12 and info["gripper"] == ParallelJawGripper()
    assert figure.stat().st_size > 0
    block = load_object(MESHES / "angle_block.STL", scale=0.05)
    again = label_grasps(block, poses_from_frame(table), ParallelJawGripper())
    np.testing.assert_array_equal(again.q1.to_numpy(), table.q1.to_numpy())
    assert main(["label", mesh, str(tmp_path / "missing.parquet"), "--out", str(labels)]) == 2


def test_figure_draws_the_best_grasps(bunny, bunny_sample):
    from graspopt.plot import plot_mesh_grasps

    table = label_grasps(bunny, bunny_sample.poses.take(slice(0, 12)), ParallelJawGripper())
    ax = plot_mesh_grasps(bunny, table, top=5)
    assert len(ax.lines) == 5
    assert "best 5 of 12" in ax.get_title()


def test_many_objects_in_parallel_give_one_tidy_table():
    from graspopt.mesh import label_objects

    meshes = [MESHES / "angle_block.STL", MESHES / "soup.stl"]
    serial = label_objects(meshes, 6, scale=0.05)
    pooled = label_objects(meshes, 6, scale=0.05, processes=2)
    assert serial.object.tolist() == ["angle_block"] * 6 + ["soup"] * 6
    np.testing.assert_array_equal(serial.q1.to_numpy(), pooled.q1.to_numpy())
    assert serial.attrs["throughput"] > 0
    assert {"q1", "qinf", "mu_star", "force_closure", "p1_x", "n2_z", "t_q1"} <= set(serial.columns)


def test_many_objects_on_a_dask_cluster_give_the_local_table(dask_client):  # type: ignore[no-untyped-def]
    from graspopt.mesh import label_objects

    meshes = [MESHES / "angle_block.STL", MESHES / "soup.stl"]
    local = label_objects(meshes, 4, scale=0.05)
    remote = label_objects(meshes, 4, scale=0.05, client=dask_client)
    assert remote.object.tolist() == local.object.tolist()
    for column in ("q1", "qinf", "mu_star", "force_closure", "width"):
        np.testing.assert_array_equal(remote[column].to_numpy(), local[column].to_numpy())
