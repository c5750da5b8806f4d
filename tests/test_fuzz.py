"""A fuzz suite for the exact method and the hull reference: grasps generated as arrays (so a
failure shrinks to a small grasp), hostile where it matters — near-duplicate contacts, grasps on
the force-closure boundary, extreme scales.

``make test`` runs a few examples of each property; ``make fuzz`` runs them for minutes
(``HYPOTHESIS_PROFILE=fuzz``, see ``conftest.py``) and prints how many cases ran.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, note
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import graspopt
from graspopt import GraspOptError, ProblemTooLargeError, quality
from graspopt.methods import STATUSES, exact
from tolerances import EXACT_VS_HULL, INVARIANCE, JOGGLED_HULL

pytestmark = pytest.mark.fuzz

HULL_POINTS = 400
"""Compare with the hull reference only where its point set is this small (it is the slow side)."""

coordinates = st.floats(-10, 10, allow_nan=False, allow_subnormal=False)


@st.composite
def grasps(draw: st.DrawFn, cones: bool = False, dims: tuple[int, ...] = (2, 3)) -> graspopt.Grasp:
    """A random grasp: planar or spatial (``dims``), 1 to 7 contacts, friction 0 to 2 (often
    small), 3 to 8 pyramid edges, with now and then a near-duplicate contact or contacts on one
    plane."""
    dim = draw(st.sampled_from(dims))
    n = draw(st.integers(1, 7))
    points = draw(hnp.arrays(float, (n, dim), elements=coordinates))
    noise = draw(hnp.arrays(float, (n, dim), elements=coordinates))
    spread = draw(st.sampled_from([0.0, 0.1, 0.5, 2.0]))  # (0: normals through the centroid)
    normals = -(points - points.mean(axis=0)) + spread * noise
    assume(np.all(np.linalg.norm(normals, axis=1) > 1e-3))
    mu = draw(st.one_of(st.just(0.0), st.floats(1e-8, 1e-2), st.floats(0.05, 2.0)))
    twist = draw(st.sampled_from(["none", "duplicate", "flat"]))
    if twist == "duplicate" and n >= 2:
        shift = draw(st.floats(1e-14, 1e-6))
        points[-1] = points[0] + shift
        normals[-1] = normals[0]
    if twist == "flat" and dim == 3:
        points[:, 2] = 0.0
    options: dict[str, object] = {
        "edges": draw(st.integers(3, 8)),
        "lam": draw(st.floats(1e-2, 1e2)),
        "center": draw(hnp.arrays(float, (dim,), elements=st.floats(-1, 1))),
    }
    if cones and dim == 3:
        options["cone"] = "exact"
    return graspopt.Grasp(points, normals, mu, **options)  # type: ignore[arg-type]


@st.composite
def boundary_pairs(draw: st.DrawFn) -> graspopt.Grasp:
    """A planar antipodal pair whose normals sit within 1e-6 (in tan) of the friction cones'
    edges, inside or outside."""
    mu = draw(st.floats(0.1, 1.5))
    gap = draw(st.floats(-1e-6, 1e-6))
    theta = np.arctan(mu - gap)
    normals = [[-np.cos(theta), np.sin(theta)], [np.cos(theta), np.sin(theta)]]
    scale = draw(st.floats(1e-3, 1e3))
    return graspopt.Grasp(np.array([[1, 0], [-1, 0]]) * scale, normals, mu, lam=1 / scale**2)


def hull_points(g: graspopt.Grasp, norm: str) -> int:
    m = g.n_generators
    return g.n_contacts * m + 1 if norm == "l1" else (m + 1) ** g.n_contacts


def assert_sound(r: graspopt.QualityResult) -> None:
    assert r.lower <= r.value <= r.upper, r
    assert r.status in STATUSES, r.status
    if r.force_closure is True:
        assert r.lower > 0 and r.scaled_lower > r.details["tau"], r
    if r.force_closure is False:
        assert r.value == 0.0 and r.lower == 0.0, r


@given(grasps(), st.sampled_from(["l1", "linf"]))
def test_the_bracket_is_sound_and_agrees_with_the_hull(g: graspopt.Grasp, norm: str) -> None:
    r = quality(g, norm)
    note(repr(r))
    assert_sound(r)
    if hull_points(g, norm) <= HULL_POINTS:
        try:
            h = quality(g, norm, "hull")
        except (ProblemTooLargeError, graspopt.SolverError):
            return  # (the reference could not answer: nothing to compare with)
        scale = float(np.max(np.linalg.norm(graspopt.core.primitive_wrenches(g), axis=2)))
        reference = JOGGLED_HULL if "qhull" in h.details else EXACT_VS_HULL
        reference.assert_close(r.value / scale, h.value / scale, "exact / hull")
        assert r.force_closure in (h.force_closure, None)


@given(grasps(), st.sampled_from(["l1", "linf"]))
def test_the_compiled_and_python_loops_agree(g: graspopt.Grasp, norm: str) -> None:
    """Same status and verdict; the same value to rounding, or, where a run ended "optimal" at the
    method's resolution (a tiny Q against the set's scale), within the wider of the two gaps: the
    two certified brackets must overlap."""
    compiled, python = quality(g, norm), quality(g, norm, kernel="numpy")
    assert compiled.status == python.status and compiled.force_closure == python.force_closure
    slack = max(compiled.gap, python.gap, 1e-9 * abs(python.value), 1e-12)
    assert abs(compiled.value - python.value) <= slack
    assert compiled.lower <= python.upper + 1e-12 and python.lower <= compiled.upper + 1e-12


@given(
    grasps(cones=True, dims=(3,)),
    st.sampled_from(["l1", "linf"]),
    st.one_of(st.none(), st.floats(0.0, 0.5)),
)
def test_the_compiled_and_python_loops_agree_on_curved_sets(
    g: graspopt.Grasp, norm: str, torsion: float | None
) -> None:
    """Exact cones (hard, or soft fingers with ``torsion``) in the compiled loop and in the
    Python loop: the same status and verdict, brackets that overlap (to rounding), each
    certified.

    Two exceptions, where rounding sends the loops along different paths (a cone's support
    point along a direction whose tangential part nearly vanishes is ill-conditioned: any force
    on the cone's rim is nearly as good): a set within the rank tolerance of a hyperplane may be
    called degenerate by one loop and certified a miss by the other, both Q = 0 and not force
    closure (found on five coincident contacts with mu = 1e-8); and on near-duplicate contacts
    one loop's qhull rebuild may fail ("stalled", its bracket certified) where the other's
    succeeds (found on four coincident soft fingers). And the NumPy loop, 20-30x slower, may
    meet ``time_limit`` where the compiled one finishes (a 5-contact soft grasp of 570 steps
    took it 8 s, more on a loaded machine)."""
    if torsion is not None:
        g = g.replace(contact="soft", torsion=torsion)
    note(repr(g.to_dict()))
    compiled, python = quality(g, norm), quality(g, norm, kernel="numpy")
    for r in (compiled, python):
        assert_sound(r)
    statuses = {compiled.status, python.status}
    if not statuses & {"stalled", "time_limit"}:  # (early stops: their brackets are certified)
        assert len(statuses) == 1 or statuses == {"degenerate", "not_force_closure"}
        assert compiled.force_closure == python.force_closure
    assert compiled.lower <= python.upper + 1e-12 and python.lower <= compiled.upper + 1e-12


@given(grasps(), st.sampled_from(["l1", "linf"]), st.integers(0, 2**31))
def test_q_is_invariant_under_rigid_motion(g: graspopt.Grasp, norm: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    q, r = np.linalg.qr(rng.normal(size=(g.dim, g.dim)))
    rotation = q * np.sign(np.diag(r))
    moved = g.transformed(rotation, rng.normal(size=g.dim) * 5)
    note(repr(g.to_dict()))
    a, b = quality(g, norm), quality(moved, norm)
    assert a.force_closure == b.force_closure or None in (a.force_closure, b.force_closure)
    if a.status == b.status == "optimal":
        INVARIANCE.assert_close(a.value, b.value, "after a rigid motion")


@given(
    grasps(),
    st.sampled_from(["l1", "linf"]),
    st.sampled_from([2.0**-30, 2.0**-13, 2.0**13, 2.0**30]),
)
def test_q_is_invariant_under_scaling(g: graspopt.Grasp, norm: str, s: float) -> None:
    """Powers of two, near 1e-9, 1e-4, 1e4 and 1e9, scale the stored numbers exactly. (A decimal
    scale moves each by half an ulp: on a grasp whose verdict rests on torques as small as that
    rounding, such as an antipodal pair with mu = 1e-8, where the normal forces' torque about the
    contact line is 1e-16 of the wrench and the friction's 1e-8, the scaled metric sees it at 1e-8
    and two such grasps are two different grasps, found by make fuzz.)"""
    scaled = g.replace(points=g.points * s, center=g.center * s, lam=g.lam / s**2)
    a, b = quality(g, norm), quality(scaled, norm)
    assert a.force_closure == b.force_closure or None in (a.force_closure, b.force_closure)
    if a.status == b.status == "optimal":
        INVARIANCE.assert_close(a.value, b.value, f"scaled by {s:g}")


@given(grasps(cones=True), st.sampled_from(["l1", "linf"]))
def test_a_tighter_tolerance_only_narrows_the_bracket(g: graspopt.Grasp, norm: str) -> None:
    loose = quality(g, norm, tol=1e-3)
    tight = quality(g, norm, tol=1e-7)
    for r in (loose, tight):
        assert_sound(r)
    if loose.status == tight.status == "optimal":
        assert tight.lower >= loose.lower * (1 - 1e-12) - 1e-15
        assert tight.upper <= loose.upper * (1 + 1e-12) + 1e-15


@given(boundary_pairs())
def test_one_verdict_on_the_force_closure_boundary(g: graspopt.Grasp) -> None:
    l1, linf = quality(g, "l1"), quality(g, "linf")
    for r in (l1, linf):
        assert_sound(r)
    assert l1.force_closure == linf.force_closure == graspopt.force_closure(g)


@given(grasps(), st.sampled_from(["l1", "linf"]), st.floats(1e-6, 1e-2))
def test_a_run_cut_short_keeps_a_certified_bracket(g: graspopt.Grasp, norm: str, t: float) -> None:
    full = quality(g, norm)
    cut = quality(g, norm, time_limit=t, max_iterations=3)
    assert_sound(cut)
    if full.status == "optimal":
        assert cut.lower <= full.upper * (1 + 1e-9) + 1e-15
        assert cut.upper >= full.lower * (1 - 1e-9) - 1e-15


@given(
    st.one_of(st.none(), st.text(max_size=5), st.floats(), st.lists(st.floats(), max_size=4)),
    st.sampled_from(["tol", "max_iterations", "time_limit", "kernel"]),
)
def test_bad_options_raise_only_graspopt_errors(value: object, name: str) -> None:
    try:
        r = quality(exact_example(), "l1", **{name: value})
    except GraspOptError:
        return
    assert_sound(r)


def exact_example() -> graspopt.Grasp:
    return graspopt.examples.sphere_tetrahedron()


def test_the_time_bound_is_documented() -> None:
    assert exact.TIME_LIMIT > 0 and "time_limit" in exact.STATUSES
