"""Fuzz properties of graspopt.sim that need no simulation: the settings under hostile values, and
the prediction measures' invariances (any order of the grasps, any increasing map of a score)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from graspopt.errors import GraspOptError
from graspopt.sim import Physics, Protocol, precision_at_top, roc_auc, roc_curve
from hostile import scalar_junk

pytestmark = pytest.mark.fuzz

SETTINGS = [(Physics, f.name) for f in dataclasses.fields(Physics)] + [
    (Protocol, f.name) for f in dataclasses.fields(Protocol)
]


@given(st.sampled_from(SETTINGS), scalar_junk)
def test_a_setting_is_kept_in_its_range_or_refused_naming_it(setting: Any, value: Any) -> None:
    kind, name = setting
    try:
        made = kind(**{name: value})
    except GraspOptError as exc:
        assert name in str(exc)
        return
    kept = getattr(made, name)
    assert kept == kept  # (not NaN)
    if isinstance(kept, float):
        assert np.isfinite(kept) and kept >= 0
    again = kind(**dataclasses.asdict(made))  # (a table's metadata builds the same settings)
    assert again == made


scores = hnp.arrays(
    float,
    st.integers(2, 40),
    elements=st.sampled_from([-np.inf, -1.0, 0.0, 0.25, 0.5, 1.0, 3.0, np.inf]),
)


@given(scores, st.data())
def test_the_measures_do_not_depend_on_the_order_of_the_grasps(score: Any, data: Any) -> None:
    outcome = data.draw(hnp.arrays(bool, len(score)))
    order = data.draw(st.permutations(range(len(score))))
    share = data.draw(st.sampled_from([0.1, 0.3, 1.0]))
    auc, again = roc_auc(score, outcome), roc_auc(score[order], outcome[order])
    assert (np.isnan(auc) and np.isnan(again)) or auc == pytest.approx(again, abs=1e-12)
    p = precision_at_top(score, outcome, share)
    assert p == pytest.approx(precision_at_top(score[order], outcome[order], share), abs=1e-12)
    assert 0.0 <= p <= 1.0
    if 0 < outcome.sum() < len(outcome):
        fpr, tpr = roc_curve(score, outcome)
        area = float(np.sum(np.diff(fpr) * (tpr[1:] + tpr[:-1]) / 2))
        assert area == pytest.approx(auc, abs=1e-12)
        # an increasing map keeps the ranking, hence both measures
        mapped = np.arctan(score)
        assert roc_auc(mapped, outcome) == pytest.approx(auc, abs=1e-12)
        assert precision_at_top(mapped, outcome, share) == pytest.approx(p, abs=1e-12)
