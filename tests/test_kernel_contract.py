"""The polytope-step kernel's contract in code: the compiled module and its NumPy twin agree on
constants, refuse the same bad arrays, and do the same thing on degenerate inputs."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import graspopt
from graspopt.core._tolerances import METRIC_SIZES
from graspopt.examples import random_grasp
from graspopt.methods.exact import _step as polytope_step
from graspopt.methods.exact._polytope import InnerPolytope
from graspopt.methods.exact._step import KERNELS, checked_step, step_numpy
from tolerances import KERNEL_RTOL

compiled = pytest.importorskip("graspopt.methods.exact._kernel")


def test_the_compiled_module_exports_the_twins_constants() -> None:
    for name in ("OK", "NOT_SEEN", "TORN", "FULL", "TOO_MANY_VERTICES", "MAX_DIMENSION"):
        assert getattr(compiled, name) == getattr(polytope_step, name), name
    assert (compiled.METRIC_LOW, compiled.METRIC_HIGH) == METRIC_SIZES
    for name in ("FLAT_RTOL", "ROUNDING", "PLANE_RTOL", "SOLVE_RTOL"):
        assert getattr(compiled, name) == getattr(polytope_step, name), name


def test_the_compiled_contact_codes_are_named() -> None:
    from graspopt.core._contacts import CONTACT_MODELS
    from graspopt.methods.exact._compiled import CONTACT_CODES

    assert sorted(CONTACT_CODES) == sorted(CONTACT_MODELS)
    for code, name in enumerate(CONTACT_CODES):
        assert getattr(compiled, f"CONTACT_{name.upper()}") == code


def test_the_compiled_loop_statuses_are_named() -> None:
    from graspopt.methods.exact._compiled import STATUS_NAMES

    codes = {name: getattr(compiled, f"SOLVE_{name.upper()}") for name in STATUS_NAMES}
    assert [codes[name] for name in STATUS_NAMES] == list(range(len(STATUS_NAMES)))


@pytest.mark.parametrize("p", range(2, polytope_step.MAX_DIMENSION + 1))
def test_the_twins_have_one_vertex_limit(p: int) -> None:
    assert compiled.vertex_limit(p) == polytope_step.vertex_limit(p)


def _simplex_polytope(p: int = 3) -> InnerPolytope:
    return InnerPolytope(np.vstack([np.zeros(p), np.eye(p)]), kernel="numpy")


def _arrays(poly: InnerPolytope) -> list[np.ndarray]:
    return list(poly.step_arrays)


def _call(kernel: str, arrays: list[np.ndarray], n_slots: int, index: int, seed: int) -> object:
    return KERNELS[kernel](*arrays, n_slots, index, seed, 1e-12, 1.0)


@pytest.mark.parametrize(
    "position, wrong",
    [
        (1, lambda a: a.astype(np.float64)),  # facets as floats would be written into
        (0, lambda a: a.astype(np.float32)),
        (3, lambda a: np.asfortranarray(a)),
        (4, lambda a: a[:-1]),  # offsets shorter than the facet rows
        (2, lambda a: a[:, :2].copy()),  # neighbours with the wrong number of columns
    ],
)
def test_both_guards_refuse_bad_arrays(position: int, wrong: object) -> None:
    poly = _simplex_polytope()
    arrays = _arrays(poly)
    arrays[position] = wrong(arrays[position])  # type: ignore[operator]
    args = (poly.n_slots, poly.n_vertices - 1, -1, 1e-12, 1.0)
    with pytest.raises(ValueError):
        compiled.step(*arrays, *args)
    with pytest.raises(ValueError):
        checked_step(step_numpy, *arrays, *args)


def test_a_read_only_array_is_refused() -> None:
    poly = _simplex_polytope()
    arrays = _arrays(poly)
    arrays[3] = arrays[3].copy()
    arrays[3].setflags(write=False)
    with pytest.raises((ValueError, BufferError)):
        compiled.step(*arrays, poly.n_slots, 0, -1, 0.0, 1.0)
    with pytest.raises(ValueError, match="read-only"):
        checked_step(step_numpy, *arrays, poly.n_slots, 0, -1, 0.0, 1.0)


@pytest.mark.parametrize("kernel", sorted(KERNELS))
@pytest.mark.parametrize("bad", [-5, 10**6])
def test_out_of_range_neighbours_raise_instead_of_reading_out_of_bounds(
    kernel: str, bad: int
) -> None:
    poly = _simplex_polytope()
    poly._neighbors[0, 1] = bad
    poly._vertices[poly.n_vertices] = [1.0, 1.0, 1.0]
    with pytest.raises(ValueError, match="neighbors"):
        _call(kernel, _arrays(poly), poly.n_slots, poly.n_vertices, -1)


@pytest.mark.parametrize(
    "n_slots, index, seed",
    [(5, 0, 0), (4, -1, 0), (4, 10**6, 0), (4, 4, 4), (4, 4, -2)],
)
def test_both_refuse_inconsistent_arguments(n_slots: int, index: int, seed: int) -> None:
    poly = _simplex_polytope()
    arrays = _arrays(poly)
    capacity = arrays[4].shape[0]
    n = capacity + 1 if n_slots == 5 else n_slots
    with pytest.raises(ValueError):
        compiled.step(*arrays, n, index, seed, 0.0, 1.0)
    with pytest.raises(ValueError):
        checked_step(step_numpy, *arrays, n, index, seed, 0.0, 1.0)


DEGENERATE_POINTS = {
    "inside": np.array([0.1, 0.1, 0.1]),
    "on a facet": np.array([0.5, 0.5, 0.0]),
    "on an edge": np.array([0.5, 0.0, 0.0]),
    "a vertex again": np.array([1.0, 0.0, 0.0]),
    "just beyond a facet": np.array([1 / 3, 1 / 3, 1 / 3]) * (1 + 1e-14),
    "coplanar with a facet": np.array([2.0, -1.0, 0.0]),
    "far away": np.array([1e12, 1e12, 1e12]),
    "beyond several facets": np.array([-1.0, -1.0, 2.0]),
}


@pytest.mark.parametrize("name", sorted(DEGENERATE_POINTS))
@pytest.mark.parametrize("seeded", [False, True])
def test_the_twins_agree_on_degenerate_points(name: str, seeded: bool) -> None:
    """Same status, counts and nearest facet, the same facets and neighbours afterwards, and the
    same planes to rounding (the twins sum in different orders)."""
    x = DEGENERATE_POINTS[name]
    outcomes = []
    for kernel in ("numpy", "compiled"):
        poly = _simplex_polytope()
        poly._vertices[poly.n_vertices] = x
        beyond = poly.normals @ x - poly.offsets
        seed = int(np.argmax(beyond)) if seeded else -1
        result = _call(kernel, _arrays(poly), poly.n_slots, poly.n_vertices, seed)
        outcomes.append((result, [a.copy() for a in _arrays(poly)]))
    (r_numpy, a_numpy), (r_compiled, a_compiled) = outcomes
    assert r_numpy == r_compiled
    for left, right in zip(a_numpy, a_compiled, strict=True):
        if left.dtype == np.int64:
            np.testing.assert_array_equal(left, right)
        else:
            np.testing.assert_allclose(left, right, rtol=KERNEL_RTOL, atol=KERNEL_RTOL)


@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_a_result_says_which_kernel_and_loop_ran(kernel: str) -> None:
    result = graspopt.quality(graspopt.examples.sphere_tetrahedron(), "l1", kernel=kernel)
    assert result.details["kernel"] == kernel
    assert result.details["loop"] == ("compiled" if kernel == "compiled" else "python")
    cones = graspopt.examples.sphere_tetrahedron().replace(cone="exact")  # (compiled too)
    curved = graspopt.quality(cones, "l1", kernel=kernel)
    assert curved.details["kernel"] == kernel and curved.details["loop"] == result.details["loop"]


def _stack_of(contact: str, dim: int, explicit_tangents: bool) -> graspopt.core._wrench.GraspStack:
    from graspopt.core._wrench import GraspStack
    from graspopt.examples import random_grasp

    rng = np.random.default_rng(dim * 10 + len(contact))
    grasps = []
    for _ in range(12):
        torsion = rng.uniform(0.01, 0.2, 4) if contact == "soft" else None
        g = random_grasp(
            rng, 4, dim, contact=contact, edges=5, torsion=torsion, center=rng.normal(size=dim)
        )
        if explicit_tangents:
            tangent = np.cross(g.normals, rng.normal(size=(4, 3)))
            g = g.replace(tangent=tangent, lam=float(rng.uniform(0.1, 3.0)))
        grasps.append(g)
    return GraspStack.of(grasps)


@pytest.mark.parametrize(
    ("contact", "dim", "explicit_tangents"),
    [
        ("hard", 3, False),
        ("hard", 3, True),
        ("soft", 3, False),
        ("frictionless", 3, False),
        ("hard", 2, False),
        ("frictionless", 2, False),
    ],
)
def test_the_compiled_wrenches_are_the_stacks_wrenches(
    contact: str, dim: int, explicit_tangents: bool
) -> None:
    from graspopt.methods.exact._compiled import batch_metric, stack_wrenches

    stack = _stack_of(contact, dim, explicit_tangents)
    wrenches, metric = stack_wrenches(stack)
    reference = stack.wrenches()
    scale = np.abs(reference).max()
    np.testing.assert_allclose(wrenches / scale, reference / scale, rtol=0, atol=KERNEL_RTOL)
    np.testing.assert_allclose(metric, batch_metric(reference), rtol=KERNEL_RTOL)


def test_the_compiled_wrenches_refuse_inconsistent_arrays() -> None:
    from graspopt.core._contacts import edge_directions

    arms = np.zeros((8, 3))
    normals = np.tile([0.0, 0.0, 1.0], (8, 1))
    mu, lam = np.full(8, 0.5), np.ones(2)
    out, metric = np.empty((8 * 4, 6)), np.empty((2, 6))
    args = [arms, normals, None, mu, None, lam, edge_directions(4), 4, 1, 4, out, metric]
    compiled.wrenches(*args)  # (consistent: 2 grasps of 4 contacts)
    for position, wrong in (
        (7, 3),
        (8, 2),
        (8, 7),
        (9, 0),
        (10, np.empty((5, 6))),
        (5, np.ones(3)),
    ):
        bad = list(args)
        bad[position] = wrong
        with pytest.raises(ValueError, match="wrenches"):
            compiled.wrenches(*bad)


def _mixed_grasps() -> list[graspopt.Grasp]:
    """Planar and spatial grasps in turn, small and large: consecutive calls of the compiled loop
    change the dimension and grow the polytope."""
    rng = np.random.default_rng(31)
    return [
        random_grasp(rng, n, dim, 0.5, edges)
        for n, dim, edges in [(4, 3, 8), (3, 2, 1), (12, 3, 16), (5, 2, 1), (4, 3, 8), (6, 3, 4)]
        * 3
    ]


def test_one_call_after_another_reuses_the_workspace_across_dimensions() -> None:
    """A thread's workspace is kept from one call to the next (a one-grasp call then skips
    allocating and growing it): calls that change the dimension (3, 6) and the size in turn give
    what one batch per shape gives, bit for bit."""
    grasps = _mixed_grasps()
    one_by_one = [graspopt.quality(g, "linf", kernel="compiled") for g in grasps]
    batch = graspopt.quality_many(grasps, "linf")
    assert all(r.details["loop"] == "compiled" for r in one_by_one)
    assert [(r.lower, r.upper, r.status) for r in one_by_one] == [
        (r.lower, r.upper, r.status) for r in batch
    ]


def test_threads_calling_the_compiled_loop_at_once_get_the_serial_answers() -> None:
    """Each thread keeps a workspace of its own (and one held by another call is never shared):
    threads running the loop at once each get the serial answers."""
    grasps = _mixed_grasps() * 4
    serial = [graspopt.quality(g, "linf").value for g in grasps]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda g: graspopt.quality(g, "linf").value, grasps))
    assert threaded == serial


def test_a_workspace_in_use_is_not_shared() -> None:
    """solve() given a workspace another call holds works in one of its own: the same answers."""
    from graspopt.methods.exact import _compiled

    grasps = _mixed_grasps()
    settings = graspopt.methods.exact.LoopSettings.of(None, 1000, 10.0)
    job = _compiled.stack_job(grasps[:1], graspopt.LInf(), settings)
    reference = _compiled.run_stack_job(job)
    workspace = compiled.workspace()
    with ThreadPoolExecutor(max_workers=4) as pool:
        outs = list(pool.map(lambda _: _solved(job, workspace), range(8)))
    for out in outs:
        np.testing.assert_array_equal(out.upper, reference.upper)
        np.testing.assert_array_equal(out.status, reference.status)


def _solved(job: object, workspace: object) -> object:
    from graspopt.methods.exact import _compiled

    wrenches, metric = _compiled.stack_wrenches(job.stack)  # type: ignore[attr-defined]
    G, n, m, p = wrenches.shape
    out = _compiled.Outcomes.empty(G, p)
    compiled.solve(
        np.ascontiguousarray(wrenches.reshape(-1, p)),
        n,
        m,
        job.kind,  # type: ignore[attr-defined]
        None,
        metric,
        np.full(G, 1e-10),
        _compiled.KernelSettings.of(job.settings),  # type: ignore[attr-defined]
        out,
        workspace,
    )
    return out


def test_solve_reads_its_settings_and_outputs_by_name() -> None:
    """A missing setting or output is named; a wrong workspace object is refused."""
    from dataclasses import replace

    from graspopt.methods.exact import _compiled

    g = random_grasp(np.random.default_rng(2), 4, 3, 0.5, 8)
    settings = graspopt.methods.exact.LoopSettings.of(None, 1000, 10.0)
    job = _compiled.stack_job([g], graspopt.L1(), settings)
    wrenches, metric = _compiled.stack_wrenches(job.stack)
    args = (np.ascontiguousarray(wrenches.reshape(-1, 6)), 4, 8, job.kind, None, metric)
    good = _compiled.KernelSettings.of(settings)
    out = _compiled.Outcomes.empty(1, 6)
    compiled.solve(*args, np.full(1, 1e-10), good, out)
    assert _compiled.STATUS_NAMES[int(out.status[0])] == graspopt.quality(g).status

    class Partial:
        tol, time_limit = 1e-10, 1.0

    with pytest.raises(AttributeError, match="no attribute 'rank_rtol'"):
        compiled.solve(*args, np.full(1, 1e-10), Partial(), out)
    with pytest.raises(ValueError, match="settings out of range"):
        compiled.solve(*args, np.full(1, 1e-10), replace(good, max_iterations=0), out)
    with pytest.raises(ValueError, match="scaled_upper has 2 rows for 1 grasps"):
        compiled.solve(*args, np.full(1, 1e-10), good, replace(out, scaled_upper=np.zeros(2)))
    with pytest.raises(ValueError, match="PyCapsule"):
        compiled.solve(*args, np.full(1, 1e-10), good, out, object())


def test_the_compiled_statuses_are_the_python_loops() -> None:
    from graspopt.methods.exact import STATUSES
    from graspopt.methods.exact._compiled import STATUS_NAMES

    assert set(STATUS_NAMES) - set(STATUSES) == {"fallback", "no_memory", "closure_check"}
