r"""Labels of parallel-jaw grasps on a mesh: Q1, Q∞, force closure and μ*, all exact.

The jaws of every grasp are closed by one batched ray query, the contacts modelled
(:mod:`._contact_models`), and the qualities computed by :func:`graspopt.quality_many` on the whole array
of grasps (so a compiled or parallel batch path there speeds this up too). μ* comes from the closed
form for two soft fingers, else from the friction-margin program and its certificates, else from
the certified bisection (:mod:`._critical_friction`).
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidGraspError
from ..methods import quality_many
from ._checks import instance
from ._closing import close_jaws
from ._contact_models import MeshGrasp, PerFinger, mesh_grasps
from ._critical_friction import mu_star_brackets, soft_pair_mu_star
from ._gripper import ParallelJawGripper
from ._label_arguments import check_label_arguments, numeric_pose_columns
from ._objects import MeshObject
from ._poses import GraspPoses
from ._raycast import RayCaster

if TYPE_CHECKING:
    import pandas as pd

LABEL_MAX_ITERATIONS = 100
"""Iteration cap of the exact method in labels (a two-finger grasp converges in under 75); a grasp
that reaches it is computed again at :data:`RETRY_TOL_FACTOR` times the tolerance, keeps the
narrower of the two certified brackets (their intersection) and is marked ``retried``."""
RETRY_TOL_FACTOR = 10.0
CONVERGED = ("optimal", "not_force_closure", "degenerate", "error")

POSE_COLUMNS = ["cx", "cy", "cz", "ax", "ay", "az", "angle"]
CONTACT_COLUMNS = [f"{q}{k}_{c}" for k in (1, 2) for q in ("p", "n") for c in "xyz"]


def poses_frame(poses: GraspPoses) -> pd.DataFrame:
    """The poses as a table: one row per grasp, columns ``cx cy cz ax ay az angle``.

    Parameters
    ----------
    poses : GraspPoses
        The poses.

    Returns
    -------
    pandas.DataFrame
        The centre (``cx``, ``cy``, ``cz``, metres), the unit closing axis (``ax``, ``ay``,
        ``az``) and the approach angle (``angle``, radians) of each grasp.

    Raises
    ------
    InvalidGraspError
        If ``poses`` is not a :class:`GraspPoses`.
    """
    instance(poses, GraspPoses, "poses")
    import pandas as pd

    return pd.DataFrame(
        np.column_stack([poses.centers, poses.axes, poses.angles]), columns=POSE_COLUMNS
    )


def poses_from_frame(table: pd.DataFrame) -> GraspPoses:
    """The poses of a grasp table, from its columns ``cx cy cz ax ay az angle``.

    The inverse of :func:`poses_frame`: a table of :func:`label_grasps`, also after a Parquet
    round trip (:func:`write_table`, :func:`read_table`), gives back its poses bit for bit.

    Parameters
    ----------
    table : pandas.DataFrame
        A table with the pose columns; its other columns are ignored.

    Returns
    -------
    GraspPoses
        One pose per row.

    Raises
    ------
    InvalidGraspError
        If ``table`` is not a DataFrame, a pose column is missing or not of numbers, or the
        poses are invalid (NaN or inf, an axis of zero length).
    """
    numeric_pose_columns(table, POSE_COLUMNS)
    missing = [c for c in POSE_COLUMNS if c not in table.columns]
    if missing:
        raise InvalidGraspError(f"the grasp table lacks the pose columns {', '.join(missing)}")
    values = table[POSE_COLUMNS].to_numpy(dtype=float)
    return GraspPoses(values[:, :3], values[:, 3:6], values[:, 6])


def qualities(grasps: list[Any], norm: Any, tol: float, **batch: Any) -> list[Any]:
    """:func:`quality_many` with the iteration cap, and one retry where it is hit.

    The grasps that reach :data:`LABEL_MAX_ITERATIONS` are computed again, in one batch, at
    :data:`RETRY_TOL_FACTOR` times ``tol``: each keeps the intersection of its two certified
    brackets, the retry's status if it converged, and ``details["retried_tol"]``. A grasp whose
    evaluation raises a graspopt error gets ``status="error"`` and NaN values
    (``errors="record"``); the others go on.
    """
    options = {"max_iterations": LABEL_MAX_ITERATIONS, "errors": "record", **batch}
    results = list(quality_many(grasps, norm, tol=tol, **options))
    capped = [k for k, r in enumerate(results) if r.status not in CONVERGED]
    if capped:
        retry_tol = RETRY_TOL_FACTOR * tol
        again = quality_many([grasps[k] for k in capped], norm, tol=retry_tol, **options)
        for k, r in zip(capped, again, strict=True):
            results[k] = retried(results[k], r, retry_tol)
    return results


def retried(first: Any, again: Any, retry_tol: float) -> Any:
    """The label of a grasp computed twice: the narrowest bracket both runs certify."""
    best = first if again.status == "error" else first.intersected(again)
    status = again.status if again.status in CONVERGED and again.status != "error" else first.status
    best = replace(best, status=status)
    best.details["retried_tol"] = retry_tol
    return best


def mesh_qualities(items: list[MeshGrasp], norm: str, tol: float, **batch: Any) -> list[Any]:
    """Q of each grasp, ``norm`` ``"l1"`` or ``"linf"`` (per finger for grasps with face contacts)."""
    if norm == "l1":
        return qualities([m.grasp for m in items], "l1", tol, **batch)
    out: list[Any] = [None] * len(items)
    groups: dict[tuple[int, ...] | None, list[int]] = {}
    for k, m in enumerate(items):
        groups.setdefault(None if m.is_soft_pair else m.fingers, []).append(k)
    for fingers, members in groups.items():
        force_set: str | PerFinger = "linf" if fingers is None else PerFinger(fingers)
        results = qualities([items[k].grasp for k in members], force_set, tol, **batch)
        for k, r in zip(members, results, strict=True):
            out[k] = r
    return out


def mu_star_of(items: list[MeshGrasp], cone: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(μ*, lower, upper) per grasp: the closed form for soft pairs, else the program (or bisection)."""
    n = len(items)
    mu = np.full(n, np.nan)
    lo = np.full(n, np.nan)
    hi = np.full(n, np.nan)
    pair = [i for i, m in enumerate(items) if m.is_soft_pair and cone == "exact"]
    if pair:
        g = [items[i].grasp for i in pair]
        pts = np.stack([x.points for x in g])
        nrm = np.stack([x.normals for x in g])
        tor = np.stack([np.zeros(2) if x.torsion is None else x.torsion for x in g])
        closed, solved = soft_pair_mu_star(pts, nrm, tor)
        for j, i in enumerate(pair):
            if solved[j]:
                mu[i] = lo[i] = hi[i] = closed[j]
    rest = [i for i in range(n) if np.isnan(mu[i])]
    if rest:
        lo[rest], hi[rest] = mu_star_brackets([items[i].grasp for i in rest])
        mu[rest] = hi[rest]
    return mu, lo, hi


def label_grasps(
    obj: MeshObject,
    poses: GraspPoses,
    gripper: ParallelJawGripper,
    *,
    mu: float | None = None,
    cone: str = "exact",
    edges: int = 8,
    faces: bool = True,
    tol: float = 1e-6,
    caster: RayCaster | None = None,
    **batch: Any,
) -> pd.DataFrame:
    """One row per grasp: pose, width, contacts, Q1, Q∞, force closure, μ*, and the times.

    The jaws are closed (:func:`close_jaws`), the contacts modelled (:func:`mesh_grasps`), and
    Q1 and Q∞ computed by the exact method in :func:`graspopt.quality_many` batches over the
    distinct grasps (poses that give the same contacts, such as the approach angles of one axis
    without face contacts, are evaluated once). μ* is the closed form for two soft fingers
    with exact cones, else the certified bracket of the friction-margin program (or, where it
    cannot prove one, the bisection: :mod:`._critical_friction`).

    Parameters
    ----------
    obj : MeshObject
        The object.
    poses : GraspPoses
        The grasps.
    gripper : ParallelJawGripper
        The gripper: its openings close the jaws, its ``torsion`` is the soft fingers', its pad
        (``finger_length`` by ``finger_width``) makes face contacts, and its ``mu`` is the
        default friction.
    mu : float, optional
        The friction coefficient of every contact; default ``gripper.mu``.
    cone : {"exact", "pyramid"}
        The friction cone model; default ``"exact"`` (circular cones). With ``"pyramid"``, μ*
        always comes from the program (or the bisection).
    edges : int
        The number of pyramid generators per contact, used with ``cone="pyramid"``; default 8.
    faces : bool
        Model a pad lying flush on a flat region as a face contact (the default); ``False``
        makes every contact a soft finger.
    tol : float
        The exact method's relative tolerance on Q1 and Q∞; default 1e-6. A grasp that reaches
        :data:`LABEL_MAX_ITERATIONS` iterations is computed once more at
        :data:`RETRY_TOL_FACTOR` times ``tol`` (``q1_retried``, ``qinf_retried``).
    caster : RayCaster, optional
        A ray caster built on ``obj``, to reuse; default a new one (engine ``"auto"``).
    **batch
        Passed to :func:`graspopt.quality_many` for the batches of Q1 and Q∞: ``processes``,
        ``client``, ``chunksize``, ``progress``, and the exact method's ``solver``,
        ``time_limit`` and ``kernel``; not ``tol``, ``max_iterations`` or ``errors``, which
        ``label_grasps`` sets.

    Returns
    -------
    pandas.DataFrame
        One row per pose, in the order of ``poses``, with the columns

        * ``object`` (``obj.name``), ``grasp_id`` (0 to n - 1);
        * ``cx cy cz ax ay az angle``: the pose (:func:`poses_frame`);
        * ``width``: the distance between the contacts in metres (NaN unless both jaws hit);
        * ``status``: how the jaws closed, ``"ok"``, ``"no_contact"``, ``"back_face"`` or
          ``"too_narrow"`` (:class:`JawContacts`);
        * ``p1_x`` … ``n2_z``: the contact point (metres) and inward normal of jaw 1 and of
          jaw 2 (NaN where there is none);
        * ``contact1``, ``contact2``: ``"point"`` (soft finger) or ``"face"`` for each jaw, and
          ``n_contacts``, the grasp's contact points;
        * ``mu``: the friction used;
        * ``q1``, ``q1_lower``, ``q1_upper``, ``qinf``, ``qinf_lower``, ``qinf_upper``: Q1 and
          Q∞ with their certified brackets;
        * ``force_closure``: the verdict of Q1 (False when undecided);
        * ``q1_status``, ``qinf_status``: the exact method's statuses (``"error"``, with NaN
          values, for a grasp whose evaluation raised a graspopt error);
        * ``q1_retried``, ``qinf_retried``: whether the grasp reached
          :data:`LABEL_MAX_ITERATIONS` and was computed again at :data:`RETRY_TOL_FACTOR` times
          ``tol`` (its bracket is the narrower both runs certify, its status the retry's);
        * ``mu_star``, ``mu_star_lower``, ``mu_star_upper``: μ* and its bracket (equal for the
          closed form; ``mu_star`` is the upper end of the certified bracket otherwise);
        * ``t_contacts``, ``t_q1``, ``t_qinf``, ``t_mu_star``: the seconds of each stage per
          grasp (its wall time over the number of poses).

        Where ``status`` is not ``"ok"`` the labels are NaN, ``force_closure`` False, the kinds
        and statuses empty strings and ``n_contacts`` 0.

    Raises
    ------
    InvalidGraspError
        If an argument has the wrong type or value (``mu`` negative or not finite, ``cone``
        not one of the two, ``edges`` out of 3 .. 65,536, ``faces`` not a bool, ``tol`` not in
        [0, 0.1), a ``caster`` of another mesh), or ``batch`` holds an option the labels do not
        pass on or a bad value of one (an unknown solver, say); all checked before any ray is
        cast (:func:`~._label_arguments.check_label_arguments`).
    """
    check_label_arguments(
        obj,
        poses,
        gripper,
        mu=mu,
        cone=cone,
        edges=edges,
        faces=faces,
        tol=tol,
        caster=caster,
        batch=batch,
    )
    caster = caster or RayCaster(obj.vertices, obj.faces)
    t0 = time.perf_counter()
    jaws = close_jaws(
        obj, caster, poses.centers, poses.axes, gripper.max_opening, gripper.min_opening
    )
    frames = poses.frames()
    items = mesh_grasps(obj, jaws, frames, gripper, mu=mu, cone=cone, edges=edges, faces=faces)
    t1 = time.perf_counter()
    present = {i: m for i, m in enumerate(items) if m is not None}
    # approach angles about one axis share their contacts: label each distinct grasp once
    first: dict[bytes, int] = {}
    unique: list[MeshGrasp] = []
    same = np.full(len(items), -1)
    for i, m in present.items():
        key = m.grasp.points.tobytes() + m.grasp.normals.tobytes()
        if key not in first:
            first[key] = len(unique)
            unique.append(m)
        same[i] = first[key]
    q1 = mesh_qualities(unique, "l1", tol, **batch)
    t2 = time.perf_counter()
    qinf = mesh_qualities(unique, "linf", tol, **batch)
    t3 = time.perf_counter()
    mu_u, lo_u, hi_u = mu_star_of(unique, cone)
    t4 = time.perf_counter()
    n = len(poses)
    table = poses_frame(poses)
    table.insert(0, "grasp_id", np.arange(n))
    table.insert(0, "object", obj.name)
    table["width"] = jaws.width
    table["status"] = jaws.reason
    contact = np.concatenate(
        [jaws.points[:, 0], jaws.normals[:, 0], jaws.points[:, 1], jaws.normals[:, 1]], axis=1
    )
    for j, col in enumerate(CONTACT_COLUMNS):
        table[col] = contact[:, j]
    kinds = np.full((n, 2), "", dtype=object)
    n_contacts = np.zeros(n, dtype=np.int64)
    for i, m in present.items():
        kinds[i] = m.kinds
        n_contacts[i] = m.grasp.n_contacts
    table["contact1"], table["contact2"] = kinds[:, 0], kinds[:, 1]
    table["n_contacts"] = n_contacts
    table["mu"] = float(gripper.mu if mu is None else mu)
    rows = np.flatnonzero(same >= 0)
    src = same[rows]

    def spread(values: Any, fill: Any, dtype: Any = float) -> np.ndarray:
        out = np.full(n, fill, dtype=dtype)
        out[rows] = np.asarray(values, dtype=dtype)[src] if len(rows) else fill
        return out

    for name, results in (("q1", q1), ("qinf", qinf)):
        table[name] = spread([r.value for r in results], np.nan)
        table[f"{name}_lower"] = spread([r.lower for r in results], np.nan)
        table[f"{name}_upper"] = spread([r.upper for r in results], np.nan)
    table["force_closure"] = spread([bool(r.force_closure) for r in q1], False, bool)
    table["q1_status"] = spread([r.status for r in q1], "", object)
    table["qinf_status"] = spread([r.status for r in qinf], "", object)
    table["q1_retried"] = spread(["retried_tol" in r.details for r in q1], False, bool)
    table["qinf_retried"] = spread(["retried_tol" in r.details for r in qinf], False, bool)
    table["mu_star"] = spread(mu_u, np.nan)
    table["mu_star_lower"] = spread(lo_u, np.nan)
    table["mu_star_upper"] = spread(hi_u, np.nan)
    per = 1.0 / max(n, 1)
    table["t_contacts"] = (t1 - t0) * per
    table["t_q1"] = (t2 - t1) * per
    table["t_qinf"] = (t3 - t2) * per
    table["t_mu_star"] = (t4 - t3) * per
    return table
