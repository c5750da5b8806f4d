"""Exact cones and soft fingers in the compiled loop, against the Python loop (the reference).

Both loops run on the same grasps — random exact-cone and soft grasps, spatial (planar exact cones
are polyhedral and were compiled before), L1, L∞ and weighted sets, force closure and not, on
the force-closure boundary — and must give the same status and verdict, and brackets that
overlap and are each certified. The compiled loop's closed-form support values are checked
against the support function, and its hand-backs (the force-closure check, a torn step) against
the Python loop's own answers.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspopt
from graspopt import Grasp, quality, quality_many
from graspopt.core import L1, LInf, Weighted
from graspopt.core._support_function import SupportOracle
from graspopt.examples import random_grasp
from graspopt.methods import STATUSES
from graspopt.methods._pipeline import IN_PROCESS, Evaluation
from graspopt.methods.exact import POLYHEDRAL_TOL, SMOOTH_TOL, _compiled, exact_quality

pytestmark = pytest.mark.skipif(
    _compiled.compiled_module is None, reason="the compiled loop was not built"
)

RELATIVE_SLACK = 1e-12
"""Rounding allowed where two certified brackets of the same Q meet (relative to Q)."""


def assert_certified(r: graspopt.QualityResult) -> None:
    assert r.lower <= r.value <= r.upper, r
    assert r.status in STATUSES, r.status
    if r.force_closure is True:
        assert r.lower > 0 and r.scaled_lower > r.details["tau"], r
    if r.force_closure is False:
        assert r.value == 0.0 and r.lower == 0.0, r
    if r.status == "not_force_closure":
        assert r.scaled_upper <= r.details["tau"], r


def assert_agree(compiled: graspopt.QualityResult, python: graspopt.QualityResult) -> None:
    """Same status and verdict; brackets that overlap, each certified."""
    for r in (compiled, python):
        assert_certified(r)
    assert (compiled.status, compiled.force_closure) == (python.status, python.force_closure), (
        compiled,
        python,
        compiled.details,
        python.details,
    )
    slack = RELATIVE_SLACK * max(compiled.upper, python.upper, 1e-300)
    assert compiled.lower <= python.upper + slack and python.lower <= compiled.upper + slack


def soft_pair(mu: float, gap: float, torsion: float = 0.05) -> Grasp:
    """Two soft fingers at (+-1, 0, 0) whose normals lean off the line between them by
    arctan(mu (1 - gap)): force closure for gap > 0, not for gap < 0."""
    theta = np.arctan(mu * (1 - gap))
    normals = [[-np.cos(theta), np.sin(theta), 0.0], [np.cos(theta), np.sin(theta), 0.0]]
    points = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
    return Grasp(points, normals, mu, contact="soft", torsion=torsion, cone="exact")


def random_curved(seed: int, n: int, contact: str) -> Grasp:
    """A random spatial exact-cone grasp: n contacts on the unit sphere, tilts up to 1.2."""
    rng = np.random.default_rng(seed)
    torsion = rng.uniform(0.0, 0.3, n) if contact == "soft" else None
    return random_grasp(
        rng,
        n,
        3,
        (0.1, 1.0),
        int(rng.integers(3, 17)),
        tilt=float(rng.uniform(0.1, 1.2)),
        contact=contact,
        torsion=torsion,
        cone="exact",
    )


SUITE = [
    *(
        random_curved(seed, n, contact)
        for seed in range(6)
        for n in (2, 3, 4, 7)
        for contact in ("hard", "soft")
    ),
    *(soft_pair(mu, gap) for mu in (0.3, 1.0) for gap in (-1e-2, -1e-4, 1e-4, 1e-2)),
]
"""Random exact-cone and soft grasps (force closure and not), and soft pairs on the boundary."""


@pytest.mark.parametrize("force_set", [L1(), LInf()], ids=["l1", "linf"])
def test_a_batch_of_curved_sets_agrees_with_the_python_loop(
    force_set: graspopt.core.ForceSet,
) -> None:
    batch = Evaluation.of(force_set).compiled_batch(SUITE, IN_PROCESS)
    verdicts = set()
    for g, c in zip(SUITE, batch, strict=True):
        assert_agree(c, exact_quality(g, force_set, kernel="numpy"))
        verdicts.add(c.force_closure)
        assert c.details["tol"] == SMOOTH_TOL
    assert verdicts == {True, False}  # (the suite holds both)
    assert sum(c.details["loop"] == "compiled" for c in batch) >= 0.9 * len(SUITE)


@pytest.mark.parametrize("seed", range(4))
def test_a_weighted_curved_set_agrees_with_the_python_loop(seed: int) -> None:
    """Through the whole pipeline (limits normalised, Q scaled back), one call and the batch."""
    rng = np.random.default_rng(seed)
    grasps = [random_curved(seed, n, contact) for n in (3, 5) for contact in ("hard", "soft")]
    for g in grasps:
        limits = Weighted(rng.uniform(0.2, 3.0, g.n_contacts))
        assert_agree(quality(g, limits), quality(g, limits, kernel="numpy"))


@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize("mu", [0.3, 1.0])
def test_the_boundary_of_a_soft_pair_is_decided_alike(norm: str, mu: float) -> None:
    """Within 1e-4 of mu of the boundary, on both sides, the loops give one verdict, the right one.

    (Such thin sets tear steps often: the Python loop rebuilds its polytope a few times on some,
    and the compiled loop hands those back to it.)
    """
    for gap in (-1e-4, 1e-4):
        g = soft_pair(mu, gap)
        compiled, python = quality(g, norm), quality(g, norm, kernel="numpy")
        assert_agree(compiled, python)
        assert compiled.force_closure is (gap > 0)


def test_the_compiled_support_values_are_the_closed_forms() -> None:
    """Each run's upper bound is h(u) at its worst direction: the cones' own support function."""
    for g in SUITE[:24]:
        for norm in ("l1", "linf"):
            r = quality(g, norm)
            if r.force_closure is not True or r.details["loop"] != "compiled":
                continue
            h = float(SupportOracle.of(g, norm).support(r.worst_direction)[0])
            assert r.upper == pytest.approx(h, rel=1e-12, abs=1e-15)


def test_curved_and_pyramid_grasps_of_one_shape_are_run_apart_in_order() -> None:
    """A cone set lies between its inscribed pyramid and the pyramid around it, each with the
    default tol of its kind, in one batch of mixed grasps."""
    rng = np.random.default_rng(3)
    cones = [random_grasp(rng, 4, 3, 0.6, 16, tilt=0.3, cone="exact") for _ in range(5)]
    inner = [g.replace(cone="pyramid") for g in cones]
    outer = [g.sandwich_pyramids(16)[1] for g in cones]
    mixed = [g for triple in zip(inner, cones, outer, strict=True) for g in triple]
    batch = quality_many(mixed, "linf")
    for k in range(0, len(mixed), 3):
        low, mid, high = batch[k : k + 3]
        assert [r.details["loop"] for r in (low, mid, high)] == ["compiled"] * 3
        assert (low.details["tol"], mid.details["tol"]) == (POLYHEDRAL_TOL, SMOOTH_TOL)
        assert low.lower <= mid.upper and mid.lower <= high.upper


def test_a_miss_on_the_curved_boundary_is_certified_by_the_force_closure_check(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The compiled loop stops where the Python loop makes its check, and makes the same check."""
    from test_certified import pad_against_a_point

    checked = []
    real = _compiled.closure_checked

    def spy(grasp: Grasp, *args: object) -> graspopt.QualityResult:
        checked.append(grasp)
        return real(grasp, *args)  # type: ignore[arg-type]

    monkeypatch.setattr(_compiled, "closure_checked", spy)
    for mu, verdict in ((0.125, False), (0.13, False), (0.15, True)):
        g = pad_against_a_point(mu)
        compiled, python = quality(g, "l1", time_limit=5.0), quality(g, "l1", kernel="numpy")
        assert_agree(compiled, python)
        assert compiled.force_closure is verdict
    assert len(checked) >= 2


def test_a_grasp_the_compiled_loop_hands_back_gets_the_python_loops_answer(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A torn step ("fallback") sends the grasp to the Python loop, with the curved set's tol."""
    names = ("fallback",) * len(_compiled.STATUS_NAMES)  # (whatever the loop ended with)
    monkeypatch.setattr(_compiled, "STATUS_NAMES", names)
    g = random_curved(0, 4, "soft")
    r = quality(g, "linf")
    assert r.details["loop"] == "python" and r.details["tol"] == SMOOTH_TOL
    monkeypatch.undo()
    assert_agree(quality(g, "linf"), r)


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_a_force_closure_grasp_at_the_check_asks_no_program(
    kernel: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An exact-cone grasp that is force closure but still undecided after 20 steps: its inscribed
    pyramid is force closure, so no direction can certify a miss, and the check ends there. (The
    check asked the force-closure program, then the 16-, 128- and 1024-edge outer pyramids, about
    0.5 s for an 8-contact L-infinity grasp, before the loop went on.)"""
    from graspopt.methods.exact import _loop
    from graspopt.programs import _closure as closure

    checks: list[str | None] = []
    certify = _loop._Run.certify_miss

    def spy(run: object, *args: object) -> str | None:
        checks.append(certify(run, *args))  # type: ignore[arg-type]
        return checks[-1]

    def refuse(*args: object) -> None:
        raise AssertionError("the force-closure program was asked")

    monkeypatch.setattr(_loop._Run, "certify_miss", spy)
    monkeypatch.setattr(closure, "closure_certificate", refuse)
    g = random_grasp(np.random.default_rng(33), 8, 3, 0.6, 16, tilt=0.3, cone="exact")
    r = quality(g, "linf", kernel=kernel)
    assert r.status == "optimal" and r.force_closure is True
    assert checks == [None]


def torn_grasps() -> list[Grasp]:
    """Curved grasps on which the compiled loop tears a step (thin sets, and 4-contact grasps of
    the benchmark's kind whose bracket closes on facets a few 1e-7 wide)."""
    from test_certified import pad_against_a_point

    grasps = [soft_pair(mu, gap) for mu in (0.3, 1.0) for gap in (-1e-4, 1e-4)]
    grasps += [pad_against_a_point(mu) for mu in (0.12, 0.15)]
    soft = {"contact": "soft", "torsion": 0.05}
    for seed, options in ((173, {}), (113, soft), (186, soft)):
        rng = np.random.default_rng(seed)
        grasps.append(random_grasp(rng, 4, 3, 0.6, 16, tilt=0.3, cone="exact", **options))
    return grasps


def test_a_torn_step_hands_its_polytope_to_the_python_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Where the compiled loop cannot repair a step (these thin sets tear; with no other support
    points tried), the Python loop goes on from its polytope, rebuilt with qhull, and its
    bracket: the answer is the Python loop's."""
    monkeypatch.setattr(_compiled, "TEAR_REPAIRS", 0)
    grasps = torn_grasps()
    resumed = 0
    for g in grasps:
        for norm in ("l1", "linf"):
            r = quality(g, norm)
            if "resumed_after" not in r.details:
                continue
            resumed += 1
            assert r.details["loop"] == "python" and r.iterations > r.details["resumed_after"]
            assert_agree(r, quality(g, norm, kernel="numpy"))
    assert resumed >= 1


def test_a_torn_step_of_a_curved_set_is_repaired_in_the_compiled_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A step torn after its retries is tried again with other support points beyond the same
    facet (the support point along u turned towards the facet's vertices): on grasps that tear,
    the compiled loop finishes some itself, certified, with the Python loop's status."""
    torn = []
    for g in torn_grasps():
        for norm in ("l1", "linf"):
            with monkeypatch.context() as m:
                m.setattr(_compiled, "TEAR_REPAIRS", 0)
                if "resumed_after" in quality(g, norm).details:
                    torn.append((g, norm))
    repaired = 0
    for g, norm in torn:
        r = quality(g, norm)
        repaired += r.details["loop"] == "compiled"
        assert_agree(r, quality(g, norm, kernel="numpy"))
    assert len(torn) >= 3 and repaired >= 2


def test_the_force_closure_check_runs_its_finer_pyramids_compiled(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A 4-contact L-infinity grasp whose check needs the 128- and 1,024-edge pyramids around the
    cones (the 16-edge one is force closure, the inscribed one is not, the program's dual does not
    certify a miss): the compiled loop runs them, not the Python loop (0.14 s for these two)."""
    from graspopt.methods.exact import _loop

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the Python loop was asked")

    edges: list[int] = []
    real = _compiled.pyramid_run

    def spy(pyramid: Grasp, *args: object) -> graspopt.QualityResult:
        edges.append(pyramid.edges)
        return real(pyramid, *args)  # type: ignore[arg-type]

    g = random_grasp(np.random.default_rng(136), 4, 3, 0.6, 16, tilt=0.3, cone="exact")
    python = quality(g, "linf", kernel="numpy")
    monkeypatch.setattr(_loop, "exact_quality", refuse)
    monkeypatch.setattr(_compiled, "pyramid_run", spy)
    r = quality(g, "linf")
    assert edges == [128, 1024]
    assert r.details["loop"] == "compiled"
    assert_agree(r, python)


def test_a_rebuilt_polytope_certifies_only_what_its_merged_planes_allow(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """qhull's merged planes on near-duplicate points missed their simplices' vertices by up to
    1.5e-2 of the scale, and the Python loop took their distances for a certified lower bound:
    on these four coincident soft fingers (found by the fuzz suite) its bracket lay above the
    support value h(u) of a direction the compiled loop asked. A rebuilt facet now certifies its
    distance less that miss. (The compiled loop hands the grasp back when it tries no other
    support points at its torn step; when it does, it repairs the step itself, also certified.)"""
    pair = [[9.932045800551435] * 3] * 4
    points = [*pair, [9.932045800551435, 9.932045800551435, -4.192371519262585]]
    points += [[9.932045800551435, -8.562883582298632, 9.932045800551435], [9.932045872601014] * 3]
    n = [0.0, -0.8955467810788715, -0.44496737284802296]
    normals = [n] * 4 + [[0.0, -0.3180208197923861, 0.948083729518959]]
    normals += [[-0.0, 0.9903697708701473, -0.1384475241620869], n]
    g = Grasp(
        points,
        normals,
        0.0024902777736283076,
        contact="soft",
        torsion=0.4832591705081042,
        cone="exact",
        edges=5,
        lam=0.01,
        center=[0.22702347931901667, 6.777034352784591e-51, 0.9899931044140269],
    )
    oracle = SupportOracle.of(g, "l1")
    repaired = quality(g, "l1")
    monkeypatch.setattr(_compiled, "TEAR_REPAIRS", 0)
    runs = [quality(g, "l1", kernel=kernel) for kernel in ("compiled", "numpy")]
    for r in runs:
        assert_certified(r)
        assert r.details["rebuilds"] > 0
    assert_certified(repaired)
    runs.append(repaired)
    for r in runs:  # (each lower bound is below every support value either loop found)
        for other in runs:
            h = float(oracle.support(other.worst_direction)[0])
            assert r.lower <= h * (1 + RELATIVE_SLACK), (r, other)
