"""Which label predicts a simulated grasp's success? ROC AUC and precision at the top 10 %.

Run from the repository root (one command reproduces the tables and figures of
``docs/guide/simulation.md``)::

    .venv/bin/python benchmarks/study_sim.py                      # 100 grasps a mesh, 2 processes
    .venv/bin/python benchmarks/study_sim.py --n 30 --processes 1 # quicker

For each mesh of ``../shared/meshes`` (scaled as in ``bench_sim.py``: a largest extent of 10 cm,
the bunny and the bottle in metres), ``n`` grasps are sampled (the default gripper, μ = 0.5, the
mesh's seed its position in the folder) and labelled: Q1, Q∞, μ* (lower is better), the robust
quality under Dex-Net's perturbations (mean, 10 % quantile, P(force closure)), and GraspNet's
score (the smallest μ of 0.2, 0.4, …, 1.2 at which the two contacts pass the antipodal test;
lower is better, none counts as worst), and Dex-Net's ``ferrari_canny_L1`` in its own convention
(:mod:`graspopt.research.conventions`: soft fingers, cosine-weighted edges, the slip check, its
torque scaling). Each grasp is then simulated (graspopt.sim's default
protocol) at the label's μ and with the simulation's friction perturbed to 0.8 μ and 1.2 μ. For
each label and each friction: the ROC AUC and the precision among the 10 % best-scoring grasps
for predicting ``held``, with 95 % bootstrap intervals (1,000 resamples of the grasps, seed 0).

The grasps, their labels and outcomes are written to ``--out`` (default
``benchmarks/results/physics-study.parquet``, which notebook 07-physics reads), the figures to
``--figures`` (default ``docs/guide/img``); ``--reuse`` analyses a stored table again.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mujoco
import numpy as np
import pandas as pd

import graspopt
from graspopt.mesh import (
    ParallelJawGripper,
    antipodal_mu,
    label_grasps,
    load_object,
    robust_quality,
    sample_grasps,
)
from graspopt.parallel import parallel_map
from graspopt.sim import (
    convex_parts,
    precision_at_top,
    prediction_table,
    roc_curve,
    simulate_grasps,
)

ROOT = Path(__file__).resolve().parent.parent
MESHES = ROOT.parent / "shared" / "meshes"
IN_METRES = {"bunny.ply", "fuze.obj"}
SIZE = 0.1
SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".off")
FRICTION_FACTORS = (1.0, 0.8, 1.2)
GRASPNET_GRID = np.round(np.arange(0.2, 1.21, 0.2), 10)

LABELS = {
    "Q1": ("q1", True),
    "Q∞": ("qinf", True),
    "μ* (lower is better)": ("mu_star", False),
    "robust Q1, mean": ("robust_mean", True),
    "robust Q1, 10 % quantile": ("robust_q10", True),
    "robust P(force closure)": ("robust_p_fc", True),
    "GraspNet score (lower is better)": ("graspnet", False),
    "Dex-Net's Q (its convention)": ("dexnet_q", True),
}
"""The labels compared: ``{name: (column, higher is better)}``."""


def scale_of(path: Path) -> float:
    if path.name in IN_METRES:
        return 1.0
    return SIZE / float(np.max(load_object(path).mesh.extents))


def graspnet_score(table: pd.DataFrame) -> np.ndarray:
    """The smallest grid μ at which the antipodal test passes; inf (the worst) for none."""
    points = table[[f"p{k}_{c}" for k in (1, 2) for c in "xyz"]].to_numpy().reshape(-1, 2, 3)
    normals = table[[f"n{k}_{c}" for k in (1, 2) for c in "xyz"]].to_numpy().reshape(-1, 2, 3)
    ok = table.status.to_numpy() == "ok"
    need = np.full(len(table), np.inf)
    if ok.any():
        need[ok] = antipodal_mu(points[ok], normals[ok])
    idx = np.searchsorted(GRASPNET_GRID, need, side="left")
    return np.where(idx < len(GRASPNET_GRID), GRASPNET_GRID[np.minimum(idx, 5)], np.inf)


def dexnet_q(table: pd.DataFrame, obj: Any) -> np.ndarray:
    """Dex-Net's ``ferrari_canny_L1`` of each grasp, as graspopt models its convention.

    Its soft fingers (torsion wrenches of a 5 mm finger radius), 8 cosine-weighted edges in its
    tangent frame, the slip check of the closing directions, torques about the centre times
    1 / median of the bounding box's upper corner; NaN where the contacts were not found.
    """
    from graspopt.research.conventions import DEXNET

    out = np.full(len(table), np.nan)
    corner = np.asarray(obj.mesh.bounds[1], dtype=float).tolist()
    for k, row in enumerate(table.itertuples(index=False)):
        if row.status != "ok":
            continue
        axis = [row.ax, row.ay, row.az]
        fields = {
            "points": [[row.p1_x, row.p1_y, row.p1_z], [row.p2_x, row.p2_y, row.p2_z]],
            "normals": [[row.n1_x, row.n1_y, row.n1_z], [row.n2_x, row.n2_y, row.n2_z]],
            "normals_point": "in",
            "mu": float(row.mu),
            "norm": "l1",
            "center": obj.center.tolist(),
            "bounding_box_max": corner,
            "soft_fingers": True,
            "approach": [axis, [-x for x in axis]],
        }
        tool = DEXNET.build(DEXNET.resolve(fields))
        out[k] = DEXNET.tool_number(tool, tool.quality()).value
    return out


def study_mesh(item: tuple[int, str, int]) -> pd.DataFrame:
    """Sample, label and simulate the grasps of one mesh (a top-level function: it pickles)."""
    seed, name, n = item
    path = Path(name)
    obj = load_object(path, scale=scale_of(path))
    gripper = ParallelJawGripper()
    found = sample_grasps(obj, gripper, n, seed=seed)
    table = label_grasps(obj, found.poses, gripper)
    robust = robust_quality(obj, found.poses, gripper, seed=seed)
    table = pd.concat([table, robust], axis=1)
    for column, value in (("grasp_id", np.arange(len(table))), ("object", path.name)):
        if column not in table.columns:
            table.insert(0, column, value)
    table["graspnet"] = graspnet_score(table)
    table["dexnet_q"] = dexnet_q(table, obj)
    parts = convex_parts(obj)
    for factor in FRICTION_FACTORS:
        sim = simulate_grasps(obj, found.poses, gripper, mu=factor * gripper.mu, parts=parts)
        suffix = "" if factor == 1.0 else f"_mu{factor:g}"
        for column in ("held", "slip", "initial_contact", "t_cpu"):
            table[f"{column}{suffix}"] = sim[column].to_numpy()
    table["mass"] = sim.attrs["mass"]
    return table


def fill_missing(table: pd.DataFrame) -> pd.DataFrame:
    """Labels of grasps whose contacts were not found get the worst value of their kind."""
    out = table.copy()
    for column, higher in LABELS.values():
        values = out[column].astype(float)
        out[column] = values.fillna(-np.inf if higher else np.inf)
    return out


def markdown(result: pd.DataFrame) -> str:
    lines = [
        "| label | ROC AUC [95 % CI] | mean AUC within an object | precision at top 10 % [95 % CI] |",
        "|---|---|---|---|",
    ]
    for name, r in result.iterrows():
        lines.append(
            f"| {name} | {r.auc:.3f} [{r.auc_low:.3f}, {r.auc_high:.3f}] | "
            f"{r.auc_within:.3f} ({r.groups:.0f} objects) | {r.precision:.3f} [{r.precision_low:.3f}, {r.precision_high:.3f}] |"
        )
    return "\n".join(lines)


def figures(table: pd.DataFrame, folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    held = table.held.to_numpy()
    fig, ax = plt.subplots(figsize=(5.5, 5))
    for name, (column, higher) in LABELS.items():
        score = table[column].to_numpy(dtype=float)
        fpr, tpr = roc_curve(score if higher else -score, held)
        ax.plot(fpr, tpr, label=name)
    ax.plot([0, 1], [0, 1], "k:", lw=1)
    ax.set(xlabel="false-positive rate", ylabel="true-positive rate", title="Predicting 'held'")
    ax.legend(fontsize=7, loc="lower right")
    roc = folder / "physics-roc.png"
    fig.savefig(roc, dpi=110, bbox_inches="tight")
    plt.close(fig)
    # failures: per object, the share of each label's top 10 % that did not hold
    objects = sorted(table.object.unique())
    fig, ax = plt.subplots(figsize=(9, 3.8))
    width = 0.8 / len(LABELS)
    for k, (name, (column, higher)) in enumerate(LABELS.items()):
        rates = []
        for obj in objects:
            part = table[table.object == obj]
            score = part[column].to_numpy(dtype=float) * (1 if higher else -1)
            rates.append(1 - precision_at_top(score, part.held.to_numpy(), 0.1))
        ax.bar(np.arange(len(objects)) + k * width, rates, width, label=name)
    ax.plot(
        np.arange(len(objects)) + 0.4 - width / 2,
        [1 - table[table.object == o].held.mean() for o in objects],
        "k_",
        ms=14,
        label="all grasps",
    )
    ax.set_xticks(np.arange(len(objects)) + 0.4 - width / 2, objects, rotation=30, fontsize=7)
    ax.set(ylabel="failed among the top 10 %", title="Where the labels fail")
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fails = folder / "physics-failures.png"
    fig.savefig(fails, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return [roc, fails]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100, help="grasps a mesh")
    parser.add_argument("--meshes", type=Path, default=MESHES)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--samples", type=int, default=1000, help="bootstrap resamples")
    parser.add_argument(
        "--out", type=Path, default=ROOT / "benchmarks" / "results" / "physics-study.parquet"
    )
    parser.add_argument("--figures", type=Path, default=ROOT / "docs" / "guide" / "img")
    parser.add_argument(
        "--reuse", action="store_true", help="analyse the table of --out again, no simulation"
    )
    args = parser.parse_args()
    start = time.perf_counter()
    paths = sorted(p for p in args.meshes.iterdir() if p.suffix.lower() in SUFFIXES)
    if args.reuse:
        table = pd.read_parquet(args.out)
        if "dexnet_q" not in table.columns:  # (a table of a run before the column existed)
            by_name = {p.name: p for p in paths}
            table["dexnet_q"] = np.nan
            for name, rows in table.groupby("object").groups.items():
                path = (
                    by_name[f"{name}"]
                    if name in by_name
                    else next(p for p in paths if p.stem == name)
                )
                obj = load_object(path, scale=scale_of(path))
                table.loc[rows, "dexnet_q"] = dexnet_q(table.loc[rows], obj)
            table.to_parquet(args.out)
    else:
        items = [(k, str(p), args.n) for k, p in enumerate(paths)]
        tables = parallel_map(study_mesh, items, processes=args.processes, chunksize=1, min_items=2)
        table = pd.concat(tables, ignore_index=True)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        table.to_parquet(args.out)
    scored = fill_missing(table)
    print(
        f"{len(table)} grasps on {len(paths)} meshes, graspopt {graspopt.__version__}, MuJoCo "
        f"{mujoco.__version__}, {platform.machine()}, seeds 0..{len(paths) - 1}; held "
        f"{table.held.mean():.1%} at mu = 0.5; {time.perf_counter() - start:.0f} s"
    )
    for factor in FRICTION_FACTORS:
        outcome = "held" if factor == 1.0 else f"held_mu{factor:g}"
        result = prediction_table(
            scored, LABELS, outcome, samples=args.samples, seed=0, group="object"
        )
        print()
        print(
            f"### Simulated at mu = {0.5 * factor:g} (labels at 0.5): "
            f"{scored[outcome].mean():.1%} held"
        )
        print()
        print(markdown(result))
    everyone = np.ones(len(scored), dtype=bool)
    for column, higher in LABELS.values():
        score = scored[column].to_numpy(dtype=float) * (1 if higher else -1)
        everyone &= score >= np.quantile(score, 0.9, method="higher")  # (ties at the cut count)
    failed = scored[everyone & ~scored.held.to_numpy()]
    print()
    print(
        f"{int(everyone.sum())} grasps are in the top 10 % of every label (ties included); "
        f"{len(failed)} of them fail in the simulation: "
        f"{failed.object.value_counts().to_dict() or 'none'}"
    )
    for path in figures(scored, args.figures):
        print(f"figure -> {path}")


if __name__ == "__main__":
    main()
