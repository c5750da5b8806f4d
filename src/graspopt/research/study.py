r"""Solver-comparison studies: named seeded suites, tidy results, qpbenchmark-style summaries.

A **suite** is a named, seeded, reproducible set of grasps (:func:`suite`):

==========================  ===================================================================
name                        grasps
==========================  ===================================================================
``spatial-NxM``             N random contacts on the unit sphere, M pyramid edges, for each
                            :math:`\mu` in :data:`MU_VALUES` (``count`` grasps per :math:`\mu`);
                            ``spatial-NxM-mu0.5`` for one :math:`\mu`
``planar-N``                N random contacts on the unit circle, likewise
``random``                  a grid: contacts {3, 4, 6} × edges {4, 8} × :math:`\mu` {0.3, 0.8},
                            planar and spatial
``planner-two-jaw``,        every candidate grasp the planner (:func:`graspopt.plan`) generates
``planner-three-jaw``       for a few regular and irregular polygons
``default``                 a small mix (planar-3, spatial-4x8, the paper's examples) that a
                            study runs through in seconds
a ``.json``/``.csv`` path   a user's grasps, in the validation-table schema of
                            :mod:`graspopt.research.validation` (``reported_q`` optional)
==========================  ===================================================================

A **study** (:func:`run_study`) evaluates suite × norms × methods × solvers × tolerances and
returns a tidy :class:`pandas.DataFrame`, one row per evaluation, with the columns of
:data:`COLUMNS`: the grasp's id and size (``scale``, its largest primitive wrench), the method,
solver and tolerance, ``value``, ``lower``, ``upper``, ``seconds``, ``status``, the verdict, and
the errors against the exact reference (``method="exact"`` with its closed forms, or the hull if
asked). A solver's answers are checked, not trusted:

* ``certified``: graspopt's own check (:mod:`graspopt.solvers._optimality`: primal and dual
  feasibility and duality gap, measured on the returned point and multipliers) certified every
  answer the run's solver gave (always ``True`` for closed forms and the hull, which ask none);
* ``verdict``: ``"agrees"`` when the run's force-closure verdict is that of the reference and of
  every certified run of the same grasp and norm, ``"disagrees"`` when one of them contradicts
  it, ``"undecided"`` when the run left it open;
* ``error = value - reference``, ``abs_error`` its size, and ``rel_error`` that relative to the
  reference — only where the reference is not 0 (a grasp that is not force closure has no
  relative error; its runs are judged by ``abs_error`` against :data:`SUCCESS_ATOL` times
  ``scale``);
* ``solver_tolerances``: the tolerances graspopt passed to the backend
  (:attr:`graspopt.solvers.Backend.tolerances`).

The **summary** (:func:`summarize`) follows qpbenchmark: per (norm, method, solver, tol),

* ``success_rate``: the percentage of runs that returned without error, with a verdict that
  does not contradict the reference's (undecided is not a contradiction), and within ``rtol`` of the reference (``atol`` times ``scale`` where it is 0; a sampled
  upper bound counts as a success only if it is that close);
* ``certified_rate``, ``agreement_rate``: the percentages of runs whose solver answers were all
  certified, and whose verdict agrees;
* ``time_sgm``: the shifted geometric mean of the time,
  :math:`\bigl(\prod_k (t_k + s)\bigr)^{1/K} - s` with shift :math:`s` = :data:`TIME_SHIFT`,
  failed runs counted at :data:`FAIL_TIME_FACTOR` times the slowest run of the study;
* ``time_ratio``: ``time_sgm`` divided by the best ``time_sgm`` of the same norm (the best is 1);
* ``time_raw``: the shifted geometric mean of the time of the runs that returned, with no charge
  for inaccuracy (a sampled upper bound is never exact, so its ``time_sgm`` is mostly charges);
* ``error_p50``, ``error_p90``, ``error_p99``, ``error_max``: percentiles of the relative error
  :math:`|Q - Q_\text{ref}| / Q_\text{ref}` over the runs that returned, where
  :math:`Q_\text{ref} > 0`.

A **direction-LP study** (:func:`run_direction_study`) looks one level down, at the programs a
backend is given: for every grasp, norm and solver it solves the paper's LQ program
(:class:`~graspopt.programs.DirectionProgram`) along :func:`~graspopt.methods._sampled.direction_set`
directions and compares each value with HiGHS's simplex answer, one row per program (method
``"lq"``), so that :func:`summarize` gives each backend's success rate on the LPs themselves. A
program counts as solved within :data:`LP_RTOL` of the reference plus :data:`LP_ATOL` times the
grasp's largest primitive wrench (an LQ of 0, along a direction outside the cone of W, has no
relative error); ``support_error`` checks the dual's supporting hyperplane against the closed-form
support function.

Examples
--------
>>> from graspopt.research.study import suite, run_study, summarize
>>> s = suite("planar-3", count=2)
>>> len(s), s.ids[0]
(6, 'planar-3/mu0.3/0')
>>> df = run_study(s, methods=["exact", "hull"])
>>> sorted(df["method"].unique())
['exact', 'hull']
>>> float(summarize(df).loc[("l1", "hull", "qhull", "-"), "success_rate"])
100.0
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import whole_number
from ..core._grasp import MAX_EDGES, Grasp
from ..errors import GraspOptError, InvalidGraspError
from ..examples import random_grasp
from ..parallel import parallel_map

MU_VALUES = (0.3, 0.6, 1.0)
"""Friction coefficients of the random families."""

DEFAULT_COUNT = 10
"""Grasps per friction value in a random family."""

TIME_SHIFT = 1e-3
"""Shift (seconds) of the shifted geometric mean of times."""

FAIL_TIME_FACTOR = 10.0
"""A failed run counts at this many times the slowest run of the study."""

SUCCESS_RTOL = 1e-6
"""Relative error to the reference within which a run counts as a success."""

SUCCESS_ATOL = 1e-9
"""Where the reference is 0, the absolute error (times the grasp's ``scale``) within which a run
counts as a success."""

PERCENTILES = (50, 90, 99)

COLUMNS = (
    "suite",
    "grasp",
    "dim",
    "n_contacts",
    "edges",
    "mu",
    "scale",
    "norm",
    "method",
    "solver",
    "tol",
    "value",
    "lower",
    "upper",
    "seconds",
    "iterations",
    "status",
    "force_closure",
    "certified",
    "verdict",
    "reference",
    "reference_closure",
    "error",
    "abs_error",
    "rel_error",
    "solver_tolerances",
    "message",
)
"""Columns of the study table."""

NO_SOLVER = {"exact": "closed-form", "hull": "qhull", "sampled": "default"}
"""What the ``solver`` column says when a method runs without an explicit solver."""


# -- suites -------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Suite:
    """A named, reproducible set of grasps."""

    name: str
    grasps: tuple[Grasp, ...]
    ids: tuple[str, ...]
    description: str = ""

    def __post_init__(self) -> None:
        """Refuse a suite without one id per grasp, or with duplicate ids."""
        if len(self.grasps) != len(self.ids):
            raise InvalidGraspError("a suite needs one id per grasp")
        if len(set(self.ids)) != len(self.ids):
            raise InvalidGraspError(f"suite {self.name!r} has duplicate grasp ids")

    def __len__(self) -> int:
        """The number of grasps."""
        return len(self.grasps)

    def __iter__(self) -> Any:
        """The ``(id, grasp)`` pairs, in order."""
        return iter(zip(self.ids, self.grasps, strict=True))

    def __repr__(self) -> str:
        """The suite's name and number of grasps."""
        return f"Suite({self.name!r}, {len(self)} grasps)"


def _seed(name: str) -> int:
    """A stable seed from a suite name (not Python's salted ``hash``)."""
    return int.from_bytes(name.encode(), "little") % (2**32)


def random_family(
    n: int,
    dim: int,
    *,
    edges: int = 8,
    mus: Sequence[float] = MU_VALUES,
    count: int = DEFAULT_COUNT,
    seed: int | None = None,
    name: str | None = None,
) -> Suite:
    """``count`` random grasps per friction value (see :func:`random_grasp`), seeded."""
    label = name or (f"spatial-{n}x{edges}" if dim == 3 else f"planar-{n}")
    rng = np.random.default_rng(_seed(label) if seed is None else seed)
    grasps, ids = [], []
    for mu in mus:
        for k in range(count):
            grasps.append(random_grasp(rng, n, dim, mu, edges))
            ids.append(f"{label}/mu{mu:g}/{k}")
    kind = "spatial" if dim == 3 else "planar"
    return Suite(label, tuple(grasps), tuple(ids), f"{kind}, {n} contacts, μ in {list(mus)}")


def _grid(count: int, seed: int | None) -> Suite:
    grasps: list[Grasp] = []
    ids: list[str] = []
    for dim in (2, 3):
        for n in (3, 4, 6):
            for edges in (4, 8) if dim == 3 else (2,):
                fam = random_family(
                    n,
                    dim,
                    edges=max(edges, 3),
                    mus=(0.3, 0.8),
                    count=count,
                    seed=seed,
                    name=f"{'spatial' if dim == 3 else 'planar'}-{n}x{edges}",
                )
                grasps += fam.grasps
                ids += fam.ids
    return Suite("random", tuple(grasps), tuple(ids), "contacts × edges × μ grid")


PLANNER_POLYGONS: dict[str, list[tuple[float, float]]] = {
    "triangle": [(0, 0), (4, 0), (1, 3)],
    "rectangle": [(0, 0), (3, 0), (3, 1), (0, 1)],
    "pentagon": [(math.cos(2 * math.pi * k / 5), math.sin(2 * math.pi * k / 5)) for k in range(5)],
    "irregular": [(0, 0), (2.5, -0.4), (3.2, 1.1), (1.9, 2.4), (0.3, 1.8)],
}
"""Polygons whose planner candidates make the ``planner-*`` suites."""


def _planner_of(gripper: str) -> Suite:
    from ..planning import plan

    grasps, ids = [], []
    for shape, coords in PLANNER_POLYGONS.items():
        result = plan(coords, gripper, method="hull")
        for k, cand in enumerate(result.candidates):
            grasps.append(cand.grasp)
            ids.append(f"planner-{gripper}/{shape}/{k}-{cand.kind}")
    return Suite(f"planner-{gripper}", tuple(grasps), tuple(ids), "planner candidates")


def from_file(path: str | Path) -> Suite:
    """A user's grasps from a ``.json``, ``.csv`` or ``.parquet`` file.

    The file is in the validation-table schema (:mod:`graspopt.research.validation`;
    ``reported_q`` may be left out).

    Each row is built through its preset (:mod:`graspopt.research.conventions`: the row's
    ``source``, else graspopt's own fields), so a GraspIt! or Dex-Net row gives that tool's
    wrench set; a row that cannot be read is an error naming it.
    """
    from .conventions import get_convention, preset_name
    from .validation._tables import read_table

    grasps, ids = [], []
    for record in read_table(path, reported_required=False):
        if record.error is not None:
            raise InvalidGraspError(record.error)
        preset = get_convention(preset_name(record.source) or "graspopt")
        tool = preset.build(preset.resolve(record.fields))
        if tool.grasp is None or tool.is_finite_set:
            raise InvalidGraspError(
                f"{path} row {record.index} (id {record.id!r}): this wrench set is not a graspopt "
                "Grasp (no contact can push, or Dex-Net's soft-finger torsion wrenches)"
            )
        grasps.append(tool.grasp)
        ids.append(record.id)
    return Suite(Path(path).stem, tuple(grasps), tuple(ids), f"file {path}")


def _default(count: int | None) -> Suite:
    from .. import examples

    parts = [
        random_family(3, 2, count=count or 2),
        random_family(4, 3, edges=8, count=count or 2),
    ]
    grasps = [g for s in parts for g in s.grasps]
    ids = [i for s in parts for i in s.ids]
    for name in ("paper-triangle", "sphere-tetrahedron", "antipodal-pair"):
        grasps.append(examples.example(name))
        ids.append(f"example/{name}")
    return Suite("default", tuple(grasps), tuple(ids), "a small mix for quick comparisons")


SUITE_PATTERNS = (
    "default",
    "random",
    "spatial-NxM[-muX]",
    "planar-N[-muX]",
    "planner-two-jaw",
    "planner-three-jaw",
    "PATH.json|PATH.csv",
)


def as_suite(value: Suite | str | Iterable[Grasp]) -> Suite:
    """A suite from a suite, a suite's name (:func:`suite`), or a list of grasps.

    A list's grasps get their indices as ids; anything else is an
    :class:`~graspopt.InvalidGraspError`.
    """
    if isinstance(value, Suite):
        return value
    if isinstance(value, str):
        return suite(value)
    if isinstance(value, Grasp) or not isinstance(value, Iterable):
        raise InvalidGraspError(
            f"a study runs a Suite, a suite name or a list of grasps, got {type(value).__name__}"
        )
    grasps = list(value)
    if not all(isinstance(g, Grasp) for g in grasps):
        kinds = sorted({type(g).__name__ for g in grasps if not isinstance(g, Grasp)})
        raise InvalidGraspError(f"a study's list holds grasps, not {', '.join(kinds)}")
    return Suite("grasps", tuple(grasps), tuple(str(k) for k in range(len(grasps))))


MAX_SUITE_CONTACTS = 1024
"""The most contacts a grasp of a named random family may have."""
MAX_SUITE_COUNT = 100_000
"""The most grasps per friction value a named random family may have."""


def suite(name: str, *, count: int | None = None, seed: int | None = None) -> Suite:
    """A named suite (see the module docstring for the names).

    Parameters
    ----------
    name : str
    count : int, optional
        Grasps per friction value of the random families (default :data:`DEFAULT_COUNT`; the
        ``default`` suite uses 2).
    seed : int, optional
        Override the seed derived from the name.

    Examples
    --------
    >>> s = suite("spatial-4x8-mu0.5", count=3)
    >>> [g.n_contacts for g in s.grasps], s.grasps[0].edges
    ([4, 4, 4], 8)
    """
    if count is not None:
        count = whole_number(count, "count", minimum=1, maximum=MAX_SUITE_COUNT)
    if not isinstance(name, str):
        raise InvalidGraspError(f"a suite is named by text, got {type(name).__name__}")
    key = name.strip()
    if key.lower().endswith((".json", ".csv")):
        return from_file(key)
    key = key.lower()
    if key == "default":
        return _default(count)
    if key == "random":
        return _grid(count or 2, seed)
    if key in ("planner-two-jaw", "planner-three-jaw"):
        return _planner_of(key.removeprefix("planner-"))
    match = re.fullmatch(
        r"(spatial)-(\d+)x(\d+)(?:-mu([0-9.]+))?|(planar)-(\d+)(?:-mu([0-9.]+))?", key
    )
    if match is None:
        raise InvalidGraspError(f"unknown suite {name!r}; use one of {', '.join(SUITE_PATTERNS)}")
    if match.group(1):
        n, edges, mu = int(match.group(2)), int(match.group(3)), match.group(4)
        dim = 3
    else:
        n, edges, mu = int(match.group(6)), 8, match.group(7)
        dim = 2
    if not 2 <= n <= MAX_SUITE_CONTACTS or not 1 <= edges <= MAX_EDGES:
        raise InvalidGraspError(
            f"suite {name!r}: a random family has 2 to {MAX_SUITE_CONTACTS} contacts and 1 to "
            f"{MAX_EDGES:,} edges"
        )
    mus = (float(mu),) if mu else MU_VALUES
    return random_family(
        n, dim, edges=edges, mus=mus, count=count or DEFAULT_COUNT, seed=seed, name=key
    )


# -- running a study ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Run:
    """One evaluation of a study: a grasp, a norm and a method configuration."""

    suite: str
    grasp_id: str
    grasp: Grasp
    norm: str
    method: str
    solver: str | None = None
    tol: float | None = None
    options: dict[str, Any] = field(default_factory=dict)


def _grasp_columns(suite: str, grasp_id: str, g: Grasp) -> dict[str, Any]:
    """The columns that say which grasp a row is about (the same in every table of a study)."""
    from ..core._wrench import primitive_wrenches

    return {
        "suite": suite,
        "grasp": grasp_id,
        "dim": g.dim,
        "n_contacts": g.n_contacts,
        "edges": g.edges if g.dim == 3 else 2,
        "mu": float(np.mean(g.mu)),
        "scale": float(np.max(np.linalg.norm(primitive_wrenches(g), axis=-1))),
    }


def _solver_tolerances(solver: str | None) -> str:
    """The tolerances graspopt passes to ``solver``, as text (``"-"`` for no solver)."""
    if solver is None:
        return "-"
    from ..solvers import get_backend

    settings = get_backend(solver).tolerances
    return ", ".join(f"{k}={v:g}" for k, v in settings.items()) or "the solver's defaults"


def answers_certified(result: Any) -> bool:
    """Whether graspopt's check certified every answer the solver of ``result`` gave."""
    if result.solver is None:
        return True
    details = result.details
    if "solver_answers" in details:
        checked = details["solver_answers"]
        return bool(checked["certified"] == checked["solves"])
    if "inaccurate_directions" in details:  # (the sampled method)
        return details["inaccurate_directions"] == 0 and details["failed_directions"] == 0
    return False


def evaluate_run(run: Run) -> dict[str, Any]:
    """Evaluate one run; any graspopt error becomes a row with ``status="error"``."""
    from ..methods._pipeline import quality

    g = run.grasp
    row: dict[str, Any] = {
        **_grasp_columns(run.suite, run.grasp_id, g),
        "norm": run.norm,
        "method": run.method,
        "solver": run.solver or NO_SOLVER.get(run.method, "default"),
        "tol": "-" if run.tol is None else f"{run.tol:g}",
        "solver_tolerances": _solver_tolerances(run.solver),
    }
    options = dict(run.options)
    if run.solver is not None:
        options["solver"] = run.solver
    if run.tol is not None:
        options["tol"] = run.tol
    start = time.perf_counter()
    try:
        result = quality(g, run.norm, method=run.method, **options)
    except GraspOptError as exc:
        row.update(
            value=math.nan,
            lower=math.nan,
            upper=math.nan,
            seconds=time.perf_counter() - start,
            iterations=0,
            status="error",
            force_closure=None,
            certified=False,
            message=f"{type(exc).__name__}: {exc}",
        )
        return row
    row.update(
        value=result.value,
        lower=result.lower,
        upper=result.upper,
        seconds=result.seconds or (time.perf_counter() - start),
        iterations=result.iterations,
        status=result.status,
        force_closure=result.force_closure,
        certified=answers_certified(result),
        message="",
    )
    return row


def _call(run: Run) -> dict[str, Any]:
    """Top-level (picklable) entry point for :func:`~graspopt.parallel.parallel_map`."""
    return evaluate_run(run)


def _split(values: str | Iterable[Any] | None) -> list[Any]:
    if values is None:
        return [None]
    if isinstance(values, str):
        return [v.strip() for v in values.split(",") if v.strip()]
    out = list(values)
    return out or [None]


def check_solvers(solvers: Sequence[str | None]) -> None:
    """Raise :class:`~graspopt.SolverNotFoundError` for a solver that is not installed."""
    from ..errors import SolverNotFoundError
    from ..solvers import available_solvers

    installed = available_solvers()
    for s in solvers:
        if s is not None and s not in installed:
            raise SolverNotFoundError(
                f"solver {s!r} is not available; installed: {', '.join(installed)}"
            )


def plan_runs(
    the_suite: Suite,
    *,
    norms: Sequence[str] = ("l1",),
    methods: Sequence[str] = ("exact",),
    solvers: Sequence[str | None] = (None,),
    tolerances: Sequence[float | None] = (None,),
    directions: int | None = None,
) -> list[Run]:
    """Every run of a study; solvers apply to ``exact`` and ``sampled``, tolerances to ``exact``.

    ``hull`` runs once per grasp and norm whatever the solvers and tolerances.
    """
    from ..methods._pipeline import METHODS

    for m in methods:
        if m not in METHODS:
            raise InvalidGraspError(f"method {m!r} is unknown; choose among {', '.join(METHODS)}")
    check_solvers(solvers)
    runs = []
    for grasp_id, grasp in the_suite:
        for norm in norms:
            for method in methods:
                method_solvers = solvers if method in ("exact", "sampled") else [None]
                method_tols = tolerances if method == "exact" else [None]
                options = {"directions": directions} if method == "sampled" and directions else {}
                for solver in method_solvers:
                    for tol in method_tols:
                        runs.append(
                            Run(the_suite.name, grasp_id, grasp, norm, method, solver, tol, options)
                        )
    return runs


def _references(
    the_suite: Suite, norms: Sequence[str], reference: str, **parallel: Any
) -> dict[tuple[str, str], dict[str, Any]]:
    """Every grasp's and norm's reference row (its value and verdict)."""
    runs = [Run(the_suite.name, i, g, n, reference) for i, g in the_suite for n in norms]
    rows = parallel_map(_call, runs, **parallel)
    return {(r["grasp"], r["norm"]): r for r in rows}


def compare_with_reference(rows: list[dict[str, Any]], refs: dict[Any, dict[str, Any]]) -> None:
    """Fill each row's error and verdict columns (see the module docstring), in place."""
    certified_verdicts: dict[Any, set[bool]] = {}
    for key, ref in refs.items():
        if ref["force_closure"] is not None:
            certified_verdicts.setdefault(key, set()).add(bool(ref["force_closure"]))
    for row in rows:
        if row["certified"] and row["force_closure"] is not None:
            key = (row["grasp"], row["norm"])
            certified_verdicts.setdefault(key, set()).add(bool(row["force_closure"]))
    for row in rows:
        key = (row["grasp"], row["norm"])
        ref = refs[key]
        row["reference"], row["reference_closure"] = ref["value"], ref["force_closure"]
        row["error"] = row["value"] - ref["value"]
        row["abs_error"] = abs(row["error"])
        row["rel_error"] = row["abs_error"] / ref["value"] if ref["value"] > 0 else math.nan
        verdict = row["force_closure"]
        if verdict is None:
            row["verdict"] = "undecided"
        elif (not verdict) in certified_verdicts.get(key, set()):
            row["verdict"] = "disagrees"
        else:
            row["verdict"] = "agrees"


def run_study(
    the_suite: Suite | str,
    *,
    norms: str | Sequence[str] = ("l1",),
    methods: str | Sequence[str] = ("exact",),
    solvers: str | Sequence[str | None] | None = None,
    tolerances: Sequence[float | None] | None = None,
    directions: int | None = None,
    reference: str = "exact",
    client: Any = None,
    processes: int | None = None,
    progress: bool = False,
) -> Any:
    """Run suite × norms × methods × solvers × tolerances and return the tidy table.

    Parameters
    ----------
    the_suite : Suite or str
        A suite or its name (:func:`suite`).
    norms, methods, solvers : str (comma-separated) or sequence
        ``solvers=None`` runs each method with its default.
    tolerances : sequence of float, optional
        ``tol=`` values for the exact method (default: its own).
    directions : int, optional
        Directions of the sampled method (default: its own).
    reference : {"exact", "hull"}
        How the reference value of each grasp is computed (default solver and tolerance).
    client, processes, progress
        Run on a Dask cluster or a local pool (:func:`graspopt.parallel.parallel_map`).

    Returns
    -------
    pandas.DataFrame
        One row per run, the columns of :data:`COLUMNS`.
    """
    import pandas as pd

    s = as_suite(the_suite)
    norm_list = [str(n) for n in _split(norms)]
    runs = plan_runs(
        s,
        norms=norm_list,
        methods=[str(m) for m in _split(methods)],
        solvers=_split(solvers),
        tolerances=list(tolerances) if tolerances else [None],
        directions=directions,
    )
    parallel = {"client": client, "processes": processes}
    refs = _references(s, norm_list, reference, **parallel)
    rows = parallel_map(_call, runs, progress=progress, **parallel)
    compare_with_reference(rows, refs)
    return pd.DataFrame(rows, columns=list(COLUMNS))


# -- direction-LP studies ------------------------------------------------------------------------

LP_RTOL = SUCCESS_RTOL
"""Relative tolerance within which a direction LP counts as solved."""

LP_ATOL = SUCCESS_ATOL
"""Absolute tolerance (times the grasp's ``scale``) within which a direction LP counts as solved
whatever its relative error (an LQ of 0, along a direction outside the cone of W, has none)."""

DEFAULT_LP_DIRECTIONS = 50
"""Directions per grasp of a direction-LP study."""

LP_REFERENCE = "highs"
"""The backend whose answers are the reference (a simplex method: vertex solutions)."""

LP_COLUMNS = (*COLUMNS, "direction", "support_value", "support_error")
"""Columns of a direction-LP study table (the study columns plus the direction's index, the dual
bound :math:`h(u)` and its relative error against the closed form)."""


@dataclass(frozen=True)
class DirectionRuns:
    """Every direction LP of one grasp and norm, for each solver."""

    suite: str
    grasp_id: str
    grasp: Grasp
    norm: str
    solvers: tuple[str, ...]
    directions: int
    reference: str = LP_REFERENCE


def evaluate_directions(unit: DirectionRuns) -> list[dict[str, Any]]:
    """The rows of one :class:`DirectionRuns` (see the module docstring)."""
    from ..core._support_function import support
    from ..methods._sampled import direction_set
    from ..programs._direction import DirectionProgram

    g = unit.grasp
    D = direction_set(g.wrench_dim, unit.directions)
    grasp_columns = _grasp_columns(unit.suite, unit.grasp_id, g)
    base = {
        **grasp_columns,
        "norm": unit.norm,
        "method": "lq",
        "tol": "-",
        "force_closure": None,
        "verdict": None,
        "reference_closure": None,
    }
    floor = (
        LP_ATOL * grasp_columns["scale"] / LP_RTOL
    )  # (a support value near 0 has no relative error)
    exact = DirectionProgram(g, unit.norm, unit.reference)
    references = [exact.solve(d).value for d in D]
    rows = []
    for solver in unit.solvers:
        program = DirectionProgram(g, unit.norm, solver)
        tolerances = _solver_tolerances(solver)
        for k, (d, ref) in enumerate(zip(D, references, strict=True)):
            r = program.solve(d)
            h = math.nan
            if r.support_normal is not None:
                h = float(support(g, r.support_normal, unit.norm)[0])
            error = r.value - ref
            rows.append(
                {
                    **base,
                    "solver": solver,
                    "value": r.value,
                    "lower": r.value,
                    "upper": r.value,
                    "seconds": r.seconds,
                    "iterations": r.iterations,
                    "status": r.status,
                    "certified": r.status == "optimal",  # (the status is graspopt's check's)
                    "reference": ref,
                    "error": error,
                    "abs_error": abs(error),
                    "rel_error": abs(error) / ref if ref > 0 else math.nan,
                    "solver_tolerances": tolerances,
                    "message": "",
                    "direction": k,
                    "support_value": r.support_value,
                    "support_error": abs(r.support_value - h) / max(abs(h), floor),
                }
            )
    return rows


def run_direction_study(
    the_suite: Suite | str,
    *,
    norms: str | Sequence[str] = ("l1",),
    solvers: str | Sequence[str] = ("clarabel", "osqp"),
    directions: int = DEFAULT_LP_DIRECTIONS,
    reference: str = LP_REFERENCE,
    client: Any = None,
    processes: int | None = None,
    progress: bool = False,
) -> Any:
    """Solve every grasp's LQ program along ``directions`` directions on each solver.

    Returns a :class:`pandas.DataFrame` with the columns of :data:`LP_COLUMNS`, one row per
    program; :func:`summarize` turns it into per-solver success rates and times.

    Examples
    --------
    >>> table = run_direction_study(suite("spatial-4x8-mu0.5", count=1), directions=12)
    >>> summary = summarize(table)
    >>> summary["success_rate"].tolist(), summary.index.get_level_values("solver").tolist()
    ([100.0, 100.0], ['clarabel', 'osqp'])
    """
    import pandas as pd

    s = as_suite(the_suite)
    solver_list = tuple(str(v) for v in _split(solvers))
    check_solvers([*solver_list, reference])
    units = [
        DirectionRuns(s.name, i, g, str(n), solver_list, int(directions), reference)
        for i, g in s
        for n in _split(norms)
    ]
    chunks = parallel_map(
        evaluate_directions, units, client=client, processes=processes, progress=progress
    )
    return pd.DataFrame([row for chunk in chunks for row in chunk], columns=list(LP_COLUMNS))


# -- summary ------------------------------------------------------------------------------------


def shifted_geometric_mean(values: Sequence[float], shift: float = TIME_SHIFT) -> float:
    r"""The shifted geometric mean :math:`\bigl(\prod_k (v_k + s)\bigr)^{1/K} - s`.

    Examples
    --------
    >>> round(shifted_geometric_mean([1.0, 4.0], shift=0.0), 12)
    2.0
    """
    arr = np.asarray(values, dtype=float)
    if arr.size == 0:
        return math.nan
    return float(np.exp(np.mean(np.log(arr + shift))) - shift)


GROUP = ["norm", "method", "solver", "tol"]


def summarize(
    table: Any,
    *,
    rtol: float = SUCCESS_RTOL,
    atol: float = SUCCESS_ATOL,
    shift: float = TIME_SHIFT,
) -> Any:
    """The qpbenchmark-style summary of a study table (see the module docstring).

    Returns a DataFrame indexed by (norm, method, solver, tol) with columns ``runs``,
    ``success_rate``, ``certified_rate`` and ``agreement_rate`` (%), ``time_sgm`` (s),
    ``time_ratio``, ``time_raw`` (s), ``error_p50``, ``error_p90``, ``error_p99`` and
    ``error_max``.
    """
    import pandas as pd

    df = table.copy()
    ok = df["status"] != "error"
    close = (df["rel_error"] <= rtol) | (df["abs_error"] <= atol * df["scale"])
    df["success"] = ok & (df["verdict"] != "disagrees") & (close | df["reference"].isna())
    slowest = float(df.loc[ok, "seconds"].max()) if ok.any() else 1.0
    df["charged"] = np.where(df["success"], df["seconds"], FAIL_TIME_FACTOR * slowest)
    rows = []
    for key, group in df.groupby(GROUP, sort=True):
        errors = group.loc[group["status"] != "error", "rel_error"].to_numpy(dtype=float)
        errors = errors[np.isfinite(errors)]
        row = dict(zip(GROUP, key, strict=True))
        row["runs"] = len(group)
        row["success_rate"] = 100.0 * float(group["success"].mean())
        row["certified_rate"] = 100.0 * float(group["certified"].astype(bool).mean())
        row["agreement_rate"] = _agreement_rate(group["verdict"])
        row["time_sgm"] = shifted_geometric_mean(group["charged"].to_numpy(), shift)
        returned = group.loc[group["status"] != "error", "seconds"].to_numpy(dtype=float)
        row["time_raw"] = shifted_geometric_mean(returned, shift)
        for p in PERCENTILES:
            row[f"error_p{p}"] = float(np.percentile(errors, p)) if errors.size else math.nan
        row["error_max"] = float(errors.max()) if errors.size else math.nan
        rows.append(row)
    out = pd.DataFrame(rows)
    best = out.groupby("norm")["time_sgm"].transform("min")
    out.insert(out.columns.get_loc("time_sgm") + 1, "time_ratio", out["time_sgm"] / best)
    return out.set_index(GROUP)


def _agreement_rate(verdicts: Any) -> float:
    """The percentage of verdicts that agree (NaN for programs, which have none)."""
    judged = verdicts.dropna()
    return 100.0 * float((judged == "agrees").mean()) if len(judged) else math.nan


def format_summary(summary: Any) -> str:
    """The summary as a plain-text table (for the command line and the README)."""
    header = [
        "norm",
        "method",
        "solver",
        "tol",
        "runs",
        "success %",
        "certified %",
        "agrees %",
        "time (sgm)",
        "ratio",
        "raw time",
        "err p50",
        "err p90",
        "err p99",
    ]
    lines = []
    body = []
    for key, r in summary.iterrows():
        body.append(
            [
                *map(str, key),
                str(int(r["runs"])),
                f"{r['success_rate']:.1f}",
                f"{r['certified_rate']:.1f}",
                "-" if math.isnan(r["agreement_rate"]) else f"{r['agreement_rate']:.1f}",
                _seconds(r["time_sgm"]),
                f"{r['time_ratio']:.2f}",
                _seconds(r["time_raw"]),
                f"{r['error_p50']:.1e}",
                f"{r['error_p90']:.1e}",
                f"{r['error_p99']:.1e}",
            ]
        )
    widths = [max(len(x[k]) for x in [header, *body]) for k in range(len(header))]
    for row in [header, ["-" * w for w in widths], *body]:
        lines.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
    return "\n".join(lines)


def _seconds(t: float) -> str:
    if not math.isfinite(t):
        return "nan"
    return f"{t * 1e3:.3g} ms" if t < 1 else f"{t:.3g} s"


# -- export -------------------------------------------------------------------------------------


def check_export_path(path: str | Path) -> str:
    """The format (``"csv"`` or ``"parquet"``) of an export path, or an error saying what is wrong.

    Call it before a long study, so a bad ``--out`` fails at once.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".csv":
        return "csv"
    if suffix in (".parquet", ".pq"):
        optional_import("pyarrow", "Parquet export")
        return "parquet"
    raise InvalidGraspError(f"export to .csv or .parquet, not {suffix or 'no suffix'} ({p})")


def export(table: Any, path: str | Path) -> Path:
    """Write a study table (or a summary) to ``.csv`` or ``.parquet`` (the latter needs pyarrow).

    The CSV is plain (``pandas.read_csv`` reads it; a summary's index is its first columns). A
    path that cannot be written is an :class:`~graspopt.InvalidGraspError` naming it, before
    anything is written, and so is a failure while writing.
    """
    from ..io import check_writable

    p = Path(path)
    kind = check_export_path(p)
    check_writable(p)
    try:
        if kind == "csv":
            table.to_csv(p, index=table.index.name is not None or table.index.nlevels > 1)
        else:
            table.to_parquet(p)
    except OSError as exc:
        raise InvalidGraspError(f"{p}: the table could not be written ({exc})") from exc
    return p


__all__ = [
    "COLUMNS",
    "DEFAULT_LP_DIRECTIONS",
    "LP_ATOL",
    "LP_COLUMNS",
    "LP_REFERENCE",
    "LP_RTOL",
    "MU_VALUES",
    "PLANNER_POLYGONS",
    "SUCCESS_ATOL",
    "SUCCESS_RTOL",
    "DirectionRuns",
    "Run",
    "Suite",
    "answers_certified",
    "as_suite",
    "check_export_path",
    "check_solvers",
    "compare_with_reference",
    "evaluate_directions",
    "evaluate_run",
    "export",
    "format_summary",
    "from_file",
    "plan_runs",
    "random_family",
    "random_grasp",
    "run_direction_study",
    "run_study",
    "shifted_geometric_mean",
    "suite",
    "summarize",
]
