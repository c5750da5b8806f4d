"""The datasets' grippers as presets: their stated dimensions, and --gripper NAME in sample and label."""

from __future__ import annotations

from pathlib import Path

import pytest

from graspopt.cli import main
from graspopt.errors import InvalidGraspError
from graspopt.mesh import GRIPPER_PRESETS, ParallelJawGripper, gripper_preset

MESHES = Path(__file__).resolve().parents[1] / "examples" / "meshes"
BLOCK = str(MESHES / "angle_block.STL")


def test_presets_hold_their_datasets_dimensions() -> None:
    graspnet = gripper_preset("graspnet")
    # graspnetAPI collision_detection: height 0.02, finger_width 0.01, depth_base 0.02
    assert (graspnet.finger_width, graspnet.finger_thickness, graspnet.palm_depth) == (
        0.02,
        0.01,
        0.02,
    )
    franka = gripper_preset("franka")
    # ACRONYM's gripper marker: fingers at x = +-0.041, pads from z = 0.066 to 0.112
    assert franka.max_opening == pytest.approx(2 * 0.041)
    assert franka.finger_length == pytest.approx(0.11217 - 0.066, abs=5e-4)
    assert gripper_preset("dexnet").max_opening == 0.05  # (yumi_metal_spline's max_width)
    assert gripper_preset("default") == ParallelJawGripper()
    assert len({g for g in GRIPPER_PRESETS.values()}) == len(GRIPPER_PRESETS)


def test_an_unknown_preset_lists_the_known_ones() -> None:
    with pytest.raises(InvalidGraspError, match="'graspnet'"):
        gripper_preset("graspit")


def test_gripper_names_a_preset_that_options_and_label_refine(tmp_path: Path) -> None:
    pytest.importorskip("trimesh")
    from graspopt.mesh import read_table

    out = tmp_path / "g.csv"
    argv = ["sample", BLOCK, "--scale", "0.05", "--n", "4", "--gripper", "graspnet"]
    assert main([*argv, "--out", str(out)]) in (0, 1)
    _, info = read_table(out)
    assert info["gripper"] == gripper_preset("graspnet")
    again = tmp_path / "h.csv"
    assert main([*argv, "--max-opening", "0.09", "--out", str(again)]) in (0, 1)
    assert read_table(again)[1]["gripper"].max_opening == 0.09  # (an option wins)
    labels = tmp_path / "l.csv"
    argv = ["label", BLOCK, str(out), "--gripper", "dexnet", "--mu", "0.7", "--out", str(labels)]
    assert main(argv) in (0, 1)
    labelled = read_table(labels)[1]["gripper"]
    assert labelled.max_opening == 0.05 and labelled.mu == 0.7  # (the preset wins over the table)
    assert main(["sample", BLOCK, "--gripper", "nope", "--out", str(tmp_path / "x.csv")]) == 2
