"""The ``graspopt sample`` and ``graspopt label`` subcommands (parallel-jaw grasps on meshes).

The table, label and robust-quality modules of :mod:`graspopt.mesh` load the programs and SciPy, so
they are imported by the commands that run them, not when the parser is built (``--help`` stays
light).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import fields
from typing import Any

from ..core._arrays import real_number
from ..core._grasp import MAX_FRICTION
from ..errors import GraspOptError, InvalidGraspError
from ..io import numeric_columns
from ..mesh._gripper import ParallelJawGripper
from ..mesh._gripper_presets import GRIPPER_PRESETS
from ..mesh._objects import load_object
from ..mesh._raycast import ENGINES, RayCaster
from ..mesh._sampler import REJECT_REASONS, sample_grasps
from ._arguments import (
    Number,
    count_up_to,
    figure_path,
    mesh_table,
    positive_integer,
    positive_number,
    seed_value,
)
from ._label_formats import (
    TABLE,
    add_format_option,
    check_format_output,
    label_output,
    read_format_grasps,
    write_acronym_labels,
)
from ._output import one_line, print_table

GRIPPER_OPTIONS = {f.name: f.default for f in fields(ParallelJawGripper)}
GRIPPER_HELP = {
    "max_opening": "the widest opening",
    "min_opening": "the narrowest opening",
    "finger_length": "the fingers' length along the approach",
    "finger_width": "the fingers' width",
    "finger_thickness": "the fingers' thickness along the closing axis",
    "palm_depth": "the palm's depth behind the fingers",
    "mu": "the friction coefficient of the fingers (of the labels, and of the sampler's cones)",
    "torsion": "the soft fingers' torsional friction coefficient (a length)",
}
"""What each gripper option is (each is a field of :class:`~graspopt.mesh.ParallelJawGripper`)."""

LARGE_OBJECT = 5.0
"""Metres: an object that keeps no grasp and is larger than this is probably not in metres."""

MAX_GRIPPER_LENGTH = 10.0
"""Metres: the largest gripper dimension the command line takes."""

MAX_SAMPLED = 100_000
"""The most grasps ``sample --n`` keeps in one table (more: run it per part, or label_objects)."""

MAX_APPROACH_ANGLES = 360
"""The most approach angles about one closing axis (one a degree)."""

MAX_ROBUST_SAMPLES = 10_000
"""The most perturbed samples ``label --samples`` draws per grasp."""

GRIPPER_TYPES = {
    name: Number(0.0, MAX_FRICTION)
    if name == "mu"
    else Number(0.0, MAX_GRIPPER_LENGTH, above=name not in ("min_opening", "torsion"))
    for name in GRIPPER_OPTIONS
}
"""The argparse type of each gripper option (metres, except mu)."""

LABEL_COLUMNS = ("q1", "qinf", "mu_star", "robust_mean", "robust_q10", "robust_p_fc")
"""The columns ``label --plot --by`` ranks by (the robust ones with ``--robust``)."""


SCALE_HELP = {
    "sample": "multiplies the mesh's coordinates into metres (0.001 for a mesh in millimetres; "
    "default 1)",
    "label": "multiplies the mesh's coordinates into metres (default: the grasp table's scale, "
    "else 1); the table's poses are in the frame of the mesh it was sampled on, so a value "
    "other than the table's is refused",
}


def _add_object_options(p: argparse.ArgumentParser, command: str) -> None:
    p.add_argument("mesh", help="an OBJ, STL, PLY or GLB file")
    p.add_argument("--scale", type=positive_number, default=None, help=SCALE_HELP[command])
    p.add_argument("--engine", choices=ENGINES, default="auto", help="the ray-casting engine")


def _add_gripper_options(p: argparse.ArgumentParser, defaults: bool) -> None:
    g = p.add_argument_group(
        "gripper (metres)",
        None
        if defaults
        else "Each defaults to the grasp table's gripper; an option given here wins over it.",
    )
    g.add_argument(
        "--gripper",
        choices=sorted(GRIPPER_PRESETS),
        default=None,
        metavar="NAME",
        help="start from this dataset's gripper: "
        + ", ".join(sorted(GRIPPER_PRESETS))
        + " (graspopt.mesh._gripper_presets; the options below win over it"
        + ("" if defaults else ", and it wins over the table's")
        + ")",
    )
    for name, default in GRIPPER_OPTIONS.items():
        shown = f"default {default}" if defaults else "default: the table's"
        g.add_argument(
            f"--{name.replace('_', '-')}",
            type=GRIPPER_TYPES[name],
            default=None,
            metavar="M" if name not in ("mu",) else "MU",
            help=f"{GRIPPER_HELP[name]} ({shown})",
        )


def _gripper_of_args(
    args: argparse.Namespace, base: ParallelJawGripper | None
) -> ParallelJawGripper:
    given = {k: getattr(args, k) for k in GRIPPER_OPTIONS if getattr(args, k) is not None}
    if getattr(args, "gripper", None):
        base = GRIPPER_PRESETS[args.gripper]
    start = {f.name: getattr(base, f.name) for f in fields(ParallelJawGripper)} if base else {}
    try:
        return ParallelJawGripper(**{**start, **given})
    except GraspOptError as exc:
        raise InvalidGraspError(f"the gripper options: {exc}") from exc


def _label_scale(given: float | None, info: dict[str, Any], path: str) -> float:
    """The scale to load the mesh at: the table's, which ``--scale`` may repeat but not change."""
    if "scale" not in info:
        return 1.0 if given is None else given
    table = real_number(info["scale"], f"{path} metadata 'scale'", positive=True)
    if given is not None and given != table:
        raise InvalidGraspError(
            f"--scale {given:g} differs from the scale {table:g} the grasp table {path} was "
            "sampled at (its poses are in the frame of the mesh at that scale): leave --scale "
            "out, or sample again at the scale you want"
        )
    return table


def _run_sample(args: argparse.Namespace) -> int:
    scale = 1.0 if args.scale is None else args.scale
    gripper = _gripper_of_args(args, None)
    obj = load_object(args.mesh, scale=scale)
    caster = RayCaster(obj.vertices, obj.faces, args.engine)
    found = sample_grasps(
        obj, gripper, args.n, seed=args.seed, approach_angles=args.approach_angles, caster=caster
    )
    from ..mesh._dataset import write_table
    from ..mesh._labels import poses_frame

    table = poses_frame(found.poses)
    table.insert(0, "grasp_id", range(len(table)))
    table.insert(0, "object", obj.name)
    table["width"] = found.width
    write_table(table, args.out, gripper=gripper, extra={"seed": args.seed, "scale": scale})
    print(
        f"{obj!r}: kept {len(table)} of {args.n} asked, from {found.candidates} candidate poses, "
        f"in {found.seconds:.2f} s ({caster.engine} rays) -> {args.out}"
    )
    rows = [(k, str(v), REJECT_REASONS.get(k, "")) for k, v in found.rejects.most_common()]
    if rows:
        print_table(("rejected", "poses", "why"), rows)
    if not len(table) and 2 * obj.length_scale > LARGE_OBJECT:
        print(
            f"note: the object is {2 * obj.length_scale:.3g} m across, against a gripper opening "
            f"of {gripper.max_opening:g} m: if the mesh is in millimetres, give --scale 0.001"
        )
    return 0 if len(table) == args.n else 1


def _robust_columns(args: argparse.Namespace, obj: Any, poses: Any, gripper: Any) -> Any:
    """The robust columns of the labels, at the labels' friction and cone model."""
    from ..mesh._robust import DEXNET, Perturbation, robust_quality

    samples = DEXNET.samples if args.samples is None else args.samples
    perturbation = Perturbation(**{**DEXNET.__dict__, "samples": samples})
    return robust_quality(
        obj,
        poses,
        gripper,
        perturbation=perturbation,
        seed=args.seed,
        mu=gripper.mu,
        cone=args.cone,
        caster=args.caster,
    )


def read_grasp_table(path: str) -> tuple[Any, Any, dict[str, Any]]:
    """A grasp table, its poses (checked: a bad table names the file and cell) and metadata."""
    from ..mesh._dataset import read_table
    from ..mesh._labels import POSE_COLUMNS, poses_from_frame

    grasps, info = read_table(path)
    if not len(grasps):
        raise InvalidGraspError(f"{path}: the grasp table has no rows")
    numeric_columns(grasps, POSE_COLUMNS, path)
    try:
        poses = poses_from_frame(grasps)
    except GraspOptError as exc:
        raise InvalidGraspError(f"{path}: {exc}") from exc
    objects = grasps["object"].astype(str).unique() if "object" in grasps.columns else []
    return grasps, poses, {**info, "objects": sorted(objects)}


def check_same_object(objects: list[str], name: str, path: str) -> None:
    """Refuse a grasp table whose ``object`` column names another object than the mesh."""
    if objects and objects != [name]:
        shown = ", ".join(repr(one_line(o)) for o in objects[:3]) + (", ..." * (len(objects) > 3))
        raise InvalidGraspError(
            f"{path}: the grasps are of {shown}, not of {name!r} (the mesh's file name): a pose "
            "is in its own object's frame, so label a table on the mesh it was sampled on (or "
            "rename its object column)"
        )


def _read_grasps(path: str) -> tuple[Any, dict[str, Any]]:
    """A grasp table's poses and metadata (:func:`read_grasp_table`)."""
    _, poses, info = read_grasp_table(path)
    return poses, info


def _run_label(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    if args.plot and args.by.startswith("robust") and not args.robust:
        raise_usage(f"--by {args.by}: the robust labels need --robust")
    check_format_output(args)
    if args.format == TABLE:
        poses, info = _read_grasps(args.grasps)
    else:
        poses, info = read_format_grasps(args)
    scale = _label_scale(args.scale, info, args.grasps)
    if args.format == TABLE and set(info) == {"gripper", "objects"} and info["gripper"] is None:
        print(
            f"graspopt: note: {one_line(args.grasps)} has no metadata (not written by graspopt "
            f"sample): the mesh is loaded at scale {scale:g} and the gripper is the options' "
            "and defaults'",
            file=sys.stderr,
        )
    gripper = _gripper_of_args(args, info["gripper"])
    obj = load_object(args.mesh, scale=scale)
    check_same_object(info.get("objects", []), obj.name, args.grasps)
    args.caster = RayCaster(obj.vertices, obj.faces, args.engine)
    from ..mesh._dataset import write_table
    from ..mesh._labels import label_grasps

    table = label_grasps(obj, poses, gripper, cone=args.cone, caster=args.caster)
    if args.robust:
        import pandas as pd

        table = pd.concat([table, _robust_columns(args, obj, poses, gripper)], axis=1)
    if str(args.out).lower().endswith((".h5", ".hdf5")):
        write_acronym_labels(info["source"], table, args.out)
    else:
        write_table(table, args.out, gripper=gripper, extra={"scale": scale})
    seconds = time.perf_counter() - start
    ok = table.status == "ok"
    print(
        f"{obj!r}: labelled {len(table)} grasps in {seconds:.2f} s "
        f"({len(table) / seconds:.0f} grasps/s) at mu = {gripper.mu:g} -> {args.out}"
    )
    print_table(
        ("contacts found", "force closure", "median Q1", "median Q-inf", "median mu*"),
        [
            (
                f"{int(ok.sum())}/{len(table)}",
                f"{int(table.force_closure.sum())}",
                f"{table.q1[ok].median():.6g}",
                f"{table.qinf[ok].median():.6g}",
                f"{table.mu_star[ok].median():.6g}",
            )
        ],
    )
    if args.plot:
        from ..plot._meshes import plot_mesh_grasps

        plot_mesh_grasps(obj, table, gripper, by=args.by, top=args.top, path=args.plot)
        print(f"figure of the best {args.top} by {args.by} -> {args.plot}")
    return 0 if bool(ok.all()) else 1


def raise_usage(message: str) -> None:
    """A usage error found after parsing (exit status 2)."""
    raise InvalidGraspError(message)


SAMPLE_EPILOG = """exit status: 0 when n grasps were kept, 1 when fewer were (the table holds those,
and the rejects say why), 2 for bad usage or an unreadable mesh."""

LABEL_EPILOG = """exit status: 0 when every grasp's contacts were found, 1 when some were not (their
rows say why), 2 for bad usage, an unreadable mesh, or a grasp table that cannot be read (empty,
not CSV or Parquet, a pose column missing or holding something other than finite numbers: the
message names the file, the column and the row), whose --scale conflicts with the table's, or
whose object column names another object than the mesh."""


def add_mesh_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``sample`` and ``label``."""
    p = sub.add_parser(
        "sample",
        help="sample antipodal parallel-jaw grasps on a mesh",
        description="Sample collision-free antipodal grasps of a parallel-jaw gripper on a mesh "
        "(points by area, closing axes in the friction cone, approach angles about each axis, "
        "de-duplicated) and write them as a grasp table; print the rejects by reason.",
        epilog=SAMPLE_EPILOG,
    )
    _add_object_options(p, "sample")
    p.add_argument("--n", type=count_up_to(MAX_SAMPLED), default=100, help="grasps to keep")
    p.add_argument(
        "--out", type=mesh_table, required=True, help="the grasp table (.parquet or .csv)"
    )
    p.add_argument("--seed", type=seed_value, default=0, help="the sampler's seed")
    p.add_argument(
        "--approach-angles",
        type=count_up_to(MAX_APPROACH_ANGLES),
        default=8,
        help="poses per closing axis",
    )
    _add_gripper_options(p, defaults=True)
    p.set_defaults(run=_run_sample)

    q = sub.add_parser(
        "label",
        help="label grasps on a mesh: Q1, Q-inf, force closure, mu*",
        description="Close the jaws of each grasp of a table on the mesh and label it: Q1 and "
        "Q-inf with their certified brackets, force closure, and mu* (the least friction at which "
        "it is force closure); with --robust also the robust quality under Dex-Net's "
        "perturbations. Every label is at the gripper's friction (--mu, default the table's).",
        epilog=LABEL_EPILOG,
    )
    _add_object_options(q, "label")
    q.add_argument(
        "grasps", help="a grasp table written by graspopt sample (or a dataset's file: --format)"
    )
    q.add_argument(
        "--out",
        type=label_output,
        required=True,
        help="the label table (.parquet or .csv; .h5: a copy of an ACRONYM file with the labels)",
    )
    add_format_option(q)
    q.add_argument(
        "--cone", choices=("exact", "pyramid"), default="exact", help="the friction-cone model"
    )
    q.add_argument(
        "--robust",
        action="store_true",
        help="add the robust quality (Dex-Net's perturbations of poses and friction)",
    )
    q.add_argument(
        "--samples",
        type=count_up_to(MAX_ROBUST_SAMPLES),
        default=None,
        help="robust samples a grasp (default: those of Dex-Net's preset, "
        "graspopt.mesh.DEXNET.samples)",
    )
    q.add_argument("--seed", type=seed_value, default=0, help="the seed of the robust samples")
    q.add_argument(
        "--plot", type=figure_path, default=None, metavar="PATH", help="a figure of the best grasps"
    )
    q.add_argument(
        "--by",
        choices=LABEL_COLUMNS,
        default="q1",
        help="the label the figure ranks and colours the grasps by (mu_star: lowest first)",
    )
    q.add_argument("--top", type=positive_integer, default=10, help="grasps in the figure")
    _add_gripper_options(q, defaults=False)
    q.set_defaults(run=_run_label)
