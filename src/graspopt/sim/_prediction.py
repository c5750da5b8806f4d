r"""How well a label predicts a simulated outcome: ROC AUC, precision at the top, bootstrap CIs.

* :func:`roc_auc` is the probability that a grasp that held scores higher than one that did not
  (the Mann–Whitney statistic, ties counting a half): 1 ranks every success first, 0.5 is chance.
* :func:`precision_at_top` is the fraction of successes among the ``fraction`` best-scoring grasps
  (the grasps a planner that trusts the label would pick).
* :func:`prediction_table` gives both for several labels, each with a percentile bootstrap
  interval (grasps resampled with replacement, the same resamples for every label).

A label for which lower is better (μ\*, GraspNet's score) is negated first (``higher=False``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core._arrays import FloatArray, numeric_array, whole_number
from ..errors import InvalidGraspError
from ..mesh._checks import fraction as fraction_value
from ..mesh._checks import seed_number

if TYPE_CHECKING:
    import pandas as pd

TOP_FRACTION = 0.1
"""The share of best-scoring grasps :func:`precision_at_top` looks at by default."""


def _scores_outcomes(score: Any, outcome: Any) -> tuple[FloatArray, np.ndarray]:
    s = numeric_array(score, "score").reshape(-1)
    y = np.asarray(outcome)
    if y.dtype != bool:
        raise InvalidGraspError(f"outcome must be booleans, got dtype {y.dtype}")
    y = y.reshape(-1)
    if len(s) != len(y):
        raise InvalidGraspError(f"score has {len(s)} values and outcome {len(y)}")
    if np.isnan(s).any():
        raise InvalidGraspError("score holds NaN: drop those grasps or give them a worst value")
    return s, y


def _auc(s: FloatArray, y: np.ndarray) -> float:
    from scipy.stats import rankdata

    positives, n = int(y.sum()), len(y)
    negatives = n - positives
    if positives == 0 or negatives == 0:
        return math.nan
    ranks = rankdata(s)  # (ties get their mean rank: a tie counts one half)
    return float((ranks[y].sum() - positives * (positives + 1) / 2) / (positives * negatives))


def roc_auc(score: Any, outcome: Any) -> float:
    """The area under the ROC curve of ``score`` for predicting ``outcome``.

    Parameters
    ----------
    score : array_like of float
        One score per grasp, higher meaning more likely to succeed (±inf allowed, NaN not).
    outcome : array_like of bool
        Whether each grasp succeeded.

    Returns
    -------
    float
        P(score of a success > score of a failure) + ½ P(tie); NaN if every outcome is the same.

    Raises
    ------
    InvalidGraspError
        If the arrays differ in length, ``outcome`` is not boolean or ``score`` holds NaN.

    Examples
    --------
    >>> roc_auc([0.1, 0.4, 0.35, 0.8], [False, False, True, True])
    0.75
    """
    return _auc(*_scores_outcomes(score, outcome))


def roc_curve(score: Any, outcome: Any) -> tuple[FloatArray, FloatArray]:
    """The ROC curve: false- and true-positive rates as the threshold falls through the scores.

    Parameters
    ----------
    score, outcome
        As :func:`roc_auc`.

    Returns
    -------
    fpr, tpr : ndarray
        From (0, 0) to (1, 1), one point per distinct score; the trapezoids under it sum to
        :func:`roc_auc`.

    Raises
    ------
    InvalidGraspError
        As :func:`roc_auc`.

    Examples
    --------
    >>> fpr, tpr = roc_curve([0.1, 0.4, 0.35, 0.8], [False, False, True, True])
    >>> fpr.tolist(), tpr.tolist()
    ([0.0, 0.0, 0.5, 0.5, 1.0], [0.0, 0.5, 0.5, 1.0, 1.0])
    """
    s, y = _scores_outcomes(score, outcome)
    order = np.argsort(-s, kind="stable")
    s, y = s[order], y[order]
    # the end of each run of ties (compared, not subtracted: inf - inf is NaN, not a tie)
    last = np.r_[np.flatnonzero(s[1:] != s[:-1]), len(s) - 1]
    tp = np.cumsum(y)[last] if len(s) else np.zeros(0)
    fp = (last + 1) - tp
    positives, negatives = max(int(y.sum()), 1), max(int((~y).sum()), 1)
    return np.r_[0.0, fp / negatives], np.r_[0.0, tp / positives]


def _precision(s: FloatArray, y: np.ndarray, share: float) -> float:
    """The success rate of the k = ceil(share n) best, ties at the cut shared out evenly."""
    if not len(s):
        return math.nan
    k = max(1, math.ceil(share * len(s)))
    cut = np.partition(s, len(s) - k)[len(s) - k]  # (the k-th highest score)
    above, tied = s > cut, s == cut
    slots = k - int(above.sum())  # (filled from the tied grasps, as a random order would)
    return float((y[above].sum() + slots * y[tied].mean()) / k)


def precision_at_top(score: Any, outcome: Any, fraction: float = TOP_FRACTION) -> float:
    """The fraction of successes among the ``fraction`` of grasps that score highest.

    Parameters
    ----------
    score, outcome
        As :func:`roc_auc`.
    fraction : float
        The share of grasps, in (0, 1]; at least one grasp is taken. Default 0.1.

    Returns
    -------
    float
        The precision (NaN for no grasps). Grasps that tie at the cut fill the remaining places
        in proportion (the mean over random orders of the ties), so the answer does not depend
        on the order of the grasps: a label with few distinct values (GraspNet's grid) or none
        gets its fair precision, not that of whichever grasps come first.

    Raises
    ------
    InvalidGraspError
        As :func:`roc_auc`, and if ``fraction`` is not in (0, 1].

    Examples
    --------
    >>> precision_at_top([0.9, 0.1, 0.5, 0.7], [True, False, False, True], 0.5)
    1.0
    """
    share = fraction_value(fraction, "fraction")
    if share == 0:
        raise InvalidGraspError("fraction must be in (0, 1], got 0")
    return _precision(*_scores_outcomes(score, outcome), share)


def prediction_table(
    table: pd.DataFrame,
    labels: Mapping[str, tuple[str, bool]],
    outcome: str = "held",
    *,
    fraction: float = TOP_FRACTION,
    samples: int = 1000,
    level: float = 0.95,
    seed: int = 0,
    group: str | None = None,
) -> pd.DataFrame:
    """ROC AUC and precision at the top of several labels, with bootstrap intervals.

    Parameters
    ----------
    table : pandas.DataFrame
        One row per grasp: the label columns and the boolean ``outcome`` column.
    labels : mapping of str to (str, bool)
        ``{name: (column, higher_is_better)}``.
    outcome : str
        The outcome column; default ``"held"``.
    fraction : float
        As :func:`precision_at_top`; default 0.1.
    samples : int
        Bootstrap resamples, 0 to 100,000 (0: no intervals); default 1000.
    level : float
        The intervals' confidence, in (0, 1); default 0.95.
    seed : int
        The seed of the resamples; default 0.
    group : str, optional
        A column that groups the grasps (``"object"``): adds ``auc_within``, the mean of the
        AUCs within each group that has both outcomes. A pooled AUC also rewards a label for
        ranking the easy objects above the hard ones; the mean within objects does not.

    Returns
    -------
    pandas.DataFrame
        Indexed by label name: ``auc``, ``auc_low``, ``auc_high``, ``precision``,
        ``precision_low``, ``precision_high``, ``grasps`` and ``base_rate`` (the fraction of
        successes: the precision of a label that knows nothing), and ``auc_within`` with
        ``groups`` (the number of groups it averages) when ``group`` is given; sorted by
        ``auc``, best first.

    Raises
    ------
    InvalidGraspError
        If a column is missing, ``outcome`` is not boolean, a label holds NaN, or an option is
        out of its range.
    """
    import pandas as pd

    if not isinstance(table, pd.DataFrame):
        raise InvalidGraspError(f"table must be a DataFrame, got {type(table).__name__}")
    needed = [outcome, *(c for c, _ in labels.values()), *([group] if group is not None else [])]
    missing = [c for c in needed if c not in table.columns]
    if missing:
        raise InvalidGraspError(f"the table lacks the column(s) {', '.join(missing)}")
    n_samples = whole_number(samples, "samples", minimum=0, maximum=100_000)
    if not 0 < level < 1:
        raise InvalidGraspError(f"level must be in (0, 1), got {level!r}")
    share = fraction_value(fraction, "fraction")
    y = table[outcome].to_numpy()
    rng = np.random.default_rng(seed_number(seed))
    resamples = rng.integers(0, len(table), size=(n_samples, len(table)))
    tail = (1 - level) / 2
    rows = {}
    for name, (column, higher) in labels.items():
        s, yy = _scores_outcomes(table[column].to_numpy(dtype=float), y)
        s = s if higher else -s
        aucs = [_auc(s[r], yy[r]) for r in resamples]
        precisions = [_precision(s[r], yy[r], share) for r in resamples]
        rows[name] = {
            "auc": _auc(s, yy),
            "auc_low": float(np.nanquantile(aucs, tail)) if n_samples else math.nan,
            "auc_high": float(np.nanquantile(aucs, 1 - tail)) if n_samples else math.nan,
            "precision": _precision(s, yy, share),
            "precision_low": float(np.quantile(precisions, tail)) if n_samples else math.nan,
            "precision_high": float(np.quantile(precisions, 1 - tail)) if n_samples else math.nan,
            "grasps": len(s),
            "base_rate": float(yy.mean()) if len(yy) else math.nan,
        }
        if group is not None:
            within = [
                _auc(s[members], yy[members])
                for members in table.groupby(group, sort=True).indices.values()
                if 0 < yy[members].sum() < len(members)
            ]
            rows[name]["auc_within"] = float(np.mean(within)) if within else math.nan
            rows[name]["groups"] = len(within)
    out = pd.DataFrame.from_dict(rows, orient="index")
    return out.sort_values("auc", ascending=False)
