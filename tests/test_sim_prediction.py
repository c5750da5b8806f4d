"""graspopt.sim's prediction measures against their definitions (pair counts, sorting)."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from graspopt.errors import InvalidGraspError
from graspopt.sim import precision_at_top, prediction_table, roc_auc, roc_curve


def pair_auc(score, outcome):
    """The definition: over every (success, failure) pair, 1 if the success scores higher, ½ if
    they tie."""
    wins = [
        1.0 if a > b else 0.5 if a == b else 0.0
        for (a, ya), (b, yb) in itertools.product(zip(score, outcome, strict=True), repeat=2)
        if ya and not yb
    ]
    return float(np.mean(wins))


@pytest.mark.parametrize("seed", range(5))
def test_the_auc_is_the_pair_count(seed):
    rng = np.random.default_rng(seed)
    score = np.round(rng.normal(size=40), 1)  # (rounded: ties happen)
    outcome = rng.random(40) < 0.4
    assert roc_auc(score, outcome) == pytest.approx(pair_auc(score, outcome), abs=1e-12)
    # invariant under an increasing map, reversed by a decreasing one
    assert roc_auc(np.exp(score), outcome) == pytest.approx(roc_auc(score, outcome), abs=1e-12)
    assert roc_auc(-score, outcome) == pytest.approx(1 - roc_auc(score, outcome), abs=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_the_area_under_the_curve_is_the_auc(seed):
    rng = np.random.default_rng(seed)
    score, outcome = np.round(rng.normal(size=50), 1), rng.random(50) < 0.5
    fpr, tpr = roc_curve(score, outcome)
    assert (fpr[0], tpr[0], fpr[-1], tpr[-1]) == (0.0, 0.0, 1.0, 1.0)
    assert np.all(np.diff(fpr) >= 0) and np.all(np.diff(tpr) >= 0)
    area = float(np.sum(np.diff(fpr) * (tpr[1:] + tpr[:-1]) / 2))
    assert area == pytest.approx(roc_auc(score, outcome), abs=1e-12)


def test_tied_infinite_scores_are_one_point_of_the_curve():
    # (labels of grasps without contacts are -inf: inf - inf is NaN, which no tie test may see as
    # a difference)
    score = np.array([-np.inf, -np.inf, 0.5, np.inf, np.inf])
    outcome = np.array([True, False, True, False, True])
    fpr, tpr = roc_curve(score, outcome)
    assert len(fpr) == 4  # (the origin and one point per distinct score)
    area = float(np.sum(np.diff(fpr) * (tpr[1:] + tpr[:-1]) / 2))
    assert area == pytest.approx(pair_auc(score, outcome))


def test_extreme_scores():
    y = np.array([False, False, True, True])
    assert roc_auc([1, 2, 3, 4], y) == 1.0 and roc_auc([4, 3, 2, 1], y) == 0.0
    assert roc_auc([7, 7, 7, 7], y) == 0.5
    assert np.isnan(roc_auc([1, 2], [True, True]))
    assert roc_auc([-np.inf, 0, np.inf, 1], y) == pair_auc([-np.inf, 0, np.inf, 1], y)


@pytest.mark.parametrize("share", [0.1, 0.25, 0.5, 1.0])
def test_precision_at_top_is_the_success_rate_of_the_best(share):
    rng = np.random.default_rng(1)
    score, outcome = rng.permutation(20).astype(float), rng.random(20) < 0.5
    k = int(np.ceil(share * 20))
    best = sorted(range(20), key=lambda i: -score[i])[:k]
    assert precision_at_top(score, outcome, share) == pytest.approx(np.mean(outcome[best]))


def test_ties_at_the_cut_do_not_depend_on_the_order_of_the_grasps():
    # a label of few values (GraspNet's grid) on grasps listed object by object: the first
    # object's grasps all hold, the second's all fail; every grasp has the same score
    held = np.r_[np.ones(10, bool), np.zeros(10, bool)]
    grid = np.r_[np.full(10, 0.4), np.full(10, 0.4)]
    base = held.mean()
    assert precision_at_top(grid, held, 0.1) == pytest.approx(base)
    assert precision_at_top(grid[::-1], held[::-1], 0.1) == pytest.approx(base)
    # a strict leader counts fully, the tied rest in proportion
    score = np.r_[1.0, np.zeros(19)]
    outcome = np.r_[False, held[1:]]
    expected = (0 + 3 * outcome[1:].mean()) / 4  # (4 places: the leader and 3 of 19 tied)
    assert precision_at_top(score, outcome, 0.2) == pytest.approx(expected)
    rng = np.random.default_rng(0)
    for _ in range(5):
        order = rng.permutation(20)
        assert precision_at_top(score[order], outcome[order], 0.2) == pytest.approx(expected)


def test_the_table_ranks_labels_and_brackets_them():
    rng = np.random.default_rng(2)
    n = 300
    held = rng.random(n) < 0.5
    table = pd.DataFrame(
        {
            "held": held,
            "good": held + rng.normal(scale=0.5, size=n),
            "noise": rng.normal(size=n),
            "cost": -(held + rng.normal(scale=0.5, size=n)),  # (lower is better)
        }
    )
    labels = {"good": ("good", True), "noise": ("noise", True), "cost": ("cost", False)}
    out = prediction_table(table, labels, samples=200, seed=0)
    assert out.index[-1] == "noise"
    for name, row in out.iterrows():
        column, higher = labels[name]
        score = table[column] if higher else -table[column]
        assert row.auc == pytest.approx(roc_auc(score, held))
        assert row.auc_low <= row.auc <= row.auc_high
        assert row.precision_low <= row.precision <= row.precision_high
        assert row.base_rate == pytest.approx(held.mean())
    assert out.loc["good", "auc_low"] > out.loc["noise", "auc_high"]


def test_the_auc_within_objects_ignores_which_objects_are_easy():
    rng = np.random.default_rng(4)
    n = 200
    easy = np.r_[np.ones(n // 2, bool), np.zeros(n // 2, bool)]
    held = np.where(easy, rng.random(n) < 0.9, rng.random(n) < 0.1)
    table = pd.DataFrame(
        {
            "object": np.where(easy, "easy", "hard"),
            "held": held,
            "object_only": easy + 0.0,  # (knows the object, nothing about the grasp)
            "noisy": held + rng.normal(scale=1.0, size=n),
        }
    )
    labels = {"object_only": ("object_only", True), "noisy": ("noisy", True)}
    out = prediction_table(table, labels, samples=0, group="object")
    assert out.loc["object_only", "auc"] > 0.8
    assert out.loc["object_only", "auc_within"] == pytest.approx(0.5)
    expected = np.mean([roc_auc(part.noisy, part.held) for _, part in table.groupby("object")])
    assert out.loc["noisy", "auc_within"] == pytest.approx(expected)
    assert (out.groups == 2).all()


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: roc_auc([1, 2], [1, 0]), "outcome must be booleans"),
        (lambda: roc_auc([1, 2, 3], [True, False]), "3 values"),
        (lambda: roc_auc([np.nan, 1], [True, False]), "NaN"),
        (lambda: roc_auc("ab", [True, False]), "score"),
        (lambda: precision_at_top([1, 2], [True, False], 0), "fraction"),
        (lambda: precision_at_top([1, 2], [True, False], 1.5), "fraction"),
        (lambda: prediction_table(pd.DataFrame({"held": [True]}), {"q": ("q1", True)}), "q1"),
        (
            lambda: prediction_table(
                pd.DataFrame({"held": [True], "q": [1.0]}), {"q": ("q", True)}, samples=-1
            ),
            "samples",
        ),
    ],
)
def test_bad_input_is_a_typed_error(call, match):
    with pytest.raises(InvalidGraspError, match=match):
        call()
