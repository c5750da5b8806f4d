"""graspopt.sim: simulated grasp trials in MuJoCo against cases whose outcome is known.

* a box pinched across two vertical faces with grip force F holds its weight when 2 μ F ≥ m g:
  the outcome flips within 5 % of that μ;
* a sphere held through its centre holds by the same rule (no torque about the contacts);
* a wedge whose faces lean by α from the closing axis is squeezed out when μ < tan α (the
  contacts are outside their friction cones) and held when μ > tan α;
* trials are deterministic for a seed, and do not depend on the batch a grasp is run in;
* halving the timestep changes no more than the stated fraction of outcomes.
"""

from __future__ import annotations

import numpy as np
import pytest

MISSING = "graspopt.sim needs mujoco (pip install 'graspopt[sim]')"
mujoco = pytest.importorskip("mujoco", reason=MISSING)
trimesh = pytest.importorskip("trimesh", reason="graspopt.sim needs trimesh (graspopt[mesh])")

from graspopt.errors import InvalidGraspError  # noqa: E402
from graspopt.mesh import GraspPoses, ParallelJawGripper, load_object, poses_frame  # noqa: E402
from graspopt.sim import (  # noqa: E402
    Physics,
    Protocol,
    convex_parts,
    simulate_grasps,
    simulate_table,
    timestep_check,
)
from graspopt.sim._trial import GRAVITY  # noqa: E402

FLIP = 0.05
"""The box and the sphere flip from slipping to held within this fraction of the analytic μ."""

GRIP = 5.0
"""Newtons: the grip force of the sanity cases."""

STATIC = Protocol(grip_force=GRIP, tugs=0, lift_height=0.02, lift_time=1.0, hold_time=1.0)
"""A quasi-static trial: a lift of peak acceleration 5.8 h / T² = 0.012 g (so the weight is the
load, within 1.2 %), a long hold, no shaking."""

TOP_DOWN = np.pi / 2
"""The approach angle at which a closing axis along x gives the approach -z (from above)."""


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("sim-cache")


def box():
    return load_object(trimesh.creation.box([0.04, 0.05, 0.06]), name="box")


def from_above(center):
    """A grasp closing along x, the palm above (the fingers cover the top 4 cm)."""
    pose = GraspPoses(center, [1.0, 0.0, 0.0], [TOP_DOWN])
    assert np.allclose(pose.frames()[0][:, 0], [0, 0, -1])
    return pose


def weight_mu(obj, protocol):
    """μ at which two pads pressed with the grip force carry the object's weight: 2 μ F = m g."""
    mass = obj.mesh.volume * protocol.density
    return mass * GRAVITY / (2 * protocol.grip_force)


def held(obj, pose, mu, cache, protocol=STATIC, **options):
    table = simulate_grasps(
        obj, pose, ParallelJawGripper(), mu=mu, protocol=protocol, cache_dir=cache, **options
    )
    return bool(table.held.iloc[0]), table


@pytest.mark.parametrize("factor", [1 - FLIP, 1 + FLIP])
def test_a_pinched_box_holds_exactly_when_friction_carries_its_weight(factor, cache):
    obj = box()
    mu_weight = weight_mu(obj, STATIC)
    # (the fingers cover the top of the box: the palm clears its top face by 2 mm)
    outcome, table = held(obj, from_above([0.0, 0.0, 0.012]), factor * mu_weight, cache)
    assert table.attrs["mass"] == pytest.approx(obj.mesh.volume * STATIC.density)
    assert table.attrs["mass_source"] == "mesh"
    assert bool(table.gripped.iloc[0]) and not bool(table.initial_contact.iloc[0])
    assert outcome == (factor > 1)
    if outcome:
        assert table.slip.iloc[0] < 0.005  # (metres: it hangs on, it does not creep out)


@pytest.mark.parametrize("factor", [1 - FLIP, 1 + FLIP])
def test_a_sphere_held_through_its_centre_holds_by_the_same_rule(factor, cache):
    sphere = load_object(trimesh.creation.icosphere(subdivisions=3, radius=0.025), name="ball")
    pose = from_above([0.0, 0.0, 0.008])  # (the closing axis passes through the centre)
    outcome, table = held(sphere, pose, factor * weight_mu(sphere, STATIC), cache)
    assert bool(table.gripped.iloc[0])
    assert outcome == (factor > 1)


def test_a_light_rod_in_a_firm_grip_holds_through_the_shake(cache):
    # 5 g in a 20 N grip (2 mu F is 400 times its weight): MuJoCo's default contact time
    # constant (0.02 s) let the pads sink through it, and it dropped
    rod = trimesh.creation.cylinder(radius=0.004, height=0.1, sections=24)
    rod.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    obj = load_object(rod, name="rod")  # (along y)
    assert obj.mesh.volume * Protocol().density < 0.006
    outcome, table = held(obj, from_above([0.0, 0.0, -0.01]), 0.5, cache, protocol=Protocol())
    assert outcome and table.slip.iloc[0] < 0.002
    assert table.width_sim.iloc[0] > 0.006  # (the pads stop on its 8 mm, not through it)


def wedge(alpha, half_length=0.03, half_width=0.02, height=0.06):
    """A prism whose two faces lean by alpha from the y-z plane: x = ±(w0 + y tan alpha)."""
    points = [
        (side * (half_width + y * np.tan(alpha)), y, z)
        for y in (-half_length, half_length)
        for side in (-1, 1)
        for z in (-height / 2, height / 2)
    ]
    return load_object(trimesh.convex.convex_hull(np.array(points)), name="wedge")


@pytest.mark.parametrize("factor", [0.7, 1.3])
def test_contacts_outside_the_friction_cone_slip(factor, cache):
    alpha = np.radians(30.0)
    obj = wedge(alpha)
    # the pads' edges touch the leaning faces: the contact normals lean by alpha from the
    # closing axis, inside the friction cones when mu > tan(alpha)
    outcome, table = held(obj, from_above([0.0, 0.0, 0.012]), factor * np.tan(alpha), cache)
    assert outcome == (factor > 1)
    assert bool(table.gripped.iloc[0]) == (factor > 1)  # (squeezed out while the jaws close)


def test_trials_are_deterministic_and_seeded_by_grasp_index(cache):
    obj = box()
    rng = np.random.default_rng(3)
    centres = np.column_stack([rng.uniform(-0.005, 0.005, (4, 2)), np.full(4, 0.012)])
    poses = GraspPoses(centres, np.tile([1.0, 0.0, 0.0], (4, 1)), rng.uniform(1.3, 1.8, 4))
    gripper = ParallelJawGripper(mu=0.3)
    first = simulate_grasps(obj, poses, gripper, seed=7, cache_dir=cache)
    again = simulate_grasps(obj, poses, gripper, seed=7, cache_dir=cache)
    cols = ["held", "slip", "slip_angle", "width_sim"]
    assert first[cols].equals(again[cols])
    alone = simulate_grasps(obj, poses.take([2]), gripper, seed=7, index=[2], cache_dir=cache)
    assert alone[cols].iloc[0].equals(first[cols].iloc[2])


def test_halving_the_timestep_changes_few_outcomes(cache):
    obj = box()
    rng = np.random.default_rng(0)
    n = 8
    centres = np.column_stack([rng.uniform(-0.01, 0.01, (n, 2)), rng.uniform(0.011, 0.02, n)])
    poses = GraspPoses(centres, np.tile([1.0, 0.0, 0.0], (n, 1)), rng.uniform(1.2, 1.9, n))
    mu = 1.2 * weight_mu(obj, Protocol())  # (a margin of 20 %: held or not depends on the shake)
    check = timestep_check(obj, poses, ParallelJawGripper(), mu=mu, cache_dir=cache)
    assert check.timestep == Physics().timestep
    assert check.passed, check


def ell_prism(size=0.06, arm=0.02, height=0.02):
    """An L-shaped prism (concave, watertight): the polygon split into four triangles."""
    outline = np.array(
        [(0, 0), (size, 0), (size, arm), (arm, arm), (arm, size), (0, size)], dtype=float
    )
    k = len(outline)
    vertices = np.vstack(
        [np.column_stack([outline, np.zeros(k)]), np.column_stack([outline, np.full(k, height)])]
    )
    cap = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5)]
    faces = [(a, c, b) for a, b, c in cap] + [(a + k, b + k, c + k) for a, b, c in cap]
    for i in range(k):
        j = (i + 1) % k
        faces += [(i, j, j + k), (i, j + k, i + k)]
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    assert mesh.is_watertight and mesh.volume > 0
    return mesh


def test_a_concave_object_is_decomposed_once_and_cached(cache):
    pytest.importorskip("coacd", reason="the decomposition of a concave mesh needs coacd")
    obj = load_object(ell_prism(), name="ell")
    parts = convex_parts(obj, cache_dir=cache)
    assert parts.method == "coacd" and len(parts) >= 2
    files = list(cache.glob(f"{parts.key}.npz"))
    assert files, "the decomposition is kept in the cache folder"
    from graspopt.sim import _decomposition

    _decomposition._MEMORY.clear()
    again = convex_parts(obj, cache_dir=cache)  # (read back from the file: no CoACD)
    assert len(again) == len(parts)
    for v, w in zip(again.vertices, parts.vertices, strict=True):
        assert np.array_equal(v, w)


def test_a_convex_mesh_is_one_part_without_coacd(tmp_path):
    from graspopt.sim import _decomposition

    _decomposition._MEMORY.clear()
    parts = convex_parts(box(), cache_dir=tmp_path)
    assert parts.method == "convex" and len(parts) == 1
    assert not list(tmp_path.iterdir())  # (a hull is not worth a file in the cache)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda o, p, g: simulate_grasps("box", p, g), "obj must be a MeshObject"),
        (lambda o, p, g: simulate_grasps(o, p.centers, g), "poses must be a GraspPoses"),
        (lambda o, p, g: simulate_grasps(o, p, None), "gripper must be a ParallelJawGripper"),
        (lambda o, p, g: simulate_grasps(o, p, g, mu=-1), "mu must be"),
        (lambda o, p, g: simulate_grasps(o, p, g, seed=-1), "seed"),
        (lambda o, p, g: simulate_grasps(o, p, g, physics="fast"), "physics must be a Physics"),
        (lambda o, p, g: simulate_grasps(o, p, g, index=[1.5]), "index must hold"),
        (lambda o, p, g: Physics(timestep=0), "physics timestep"),
        (lambda o, p, g: Physics(cone="round"), "physics cone"),
        (lambda o, p, g: Physics(timestep=0.005), "below twice the timestep"),
        (lambda o, p, g: Protocol(grip_force=float("nan")), "protocol grip_force"),
        (lambda o, p, g: Protocol(tugs=1.5), "protocol tugs"),
        (lambda o, p, g: convex_parts(o, threshold=2), "threshold"),
        (lambda o, p, g: simulate_table("m.stl", poses_frame(p), g, physics=0), "physics must"),
        (lambda o, p, g: simulate_table("m.stl", poses_frame(p), g, chunk=0), "chunk"),
        (lambda o, p, g: simulate_table("m.stl", poses_frame(p), g, mu=-1), "mu must"),
        (lambda o, p, g: simulate_table("m.stl", poses_frame(p), g, max_parts=99), "max_parts"),
        (lambda o, p, g: simulate_table("m.stl", {"cx": [0]}, g), "table must be a DataFrame"),
        (lambda o, p, g: convex_parts(o, cache_dir=3), "cache_dir"),
    ],
)
def test_bad_arguments_are_typed_errors_before_any_work(call, match):
    with pytest.raises(InvalidGraspError, match=match):
        call(box(), from_above([0.0, 0.0, 0.012]), ParallelJawGripper())
