"""The verdict per grasp and the report: :func:`validate`, :class:`Validation`, the text table."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...errors import GraspOptError
from ...parallel import parallel_map
from ..conventions import Convention
from .hypotheses import (
    ATOL,
    RTOL,
    close_enough,
    declared_settings,
    default_method,
    explain,
    graspopt_value,
    non_closure_causes,
)
from .tables import Record, read_table

# -- validation ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Validation:
    """The verdict on one grasp of a validation table.

    ``status`` is ``"match"`` (ours equals the reported value within tolerance), ``"explained"``
    (they differ and ``causes`` lists the conventions that reproduce the reported value),
    ``"unexplained"`` (they differ for no reason tried) or ``"error"`` (the row could not be
    evaluated; ``message`` says why).
    """

    id: str
    source: str
    norm: str
    reported: float
    ours: float
    force_closure: bool
    status: str
    causes: tuple[str, ...] = ()
    method: str = ""
    message: str = ""
    settings: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def difference(self) -> float:
        """``reported - ours``."""
        return self.reported - self.ours

    @property
    def relative(self) -> float:
        """``(reported - ours) / max(|ours|, tiny)``."""
        return self.difference / max(abs(self.ours), 1e-300)

    def row(self) -> dict[str, Any]:
        """A flat dict for tables (``causes`` joined with "; ")."""
        return {
            "id": self.id,
            "source": self.source,
            "norm": self.norm,
            "reported": self.reported,
            "ours": self.ours,
            "difference": self.difference if math.isfinite(self.ours) else math.nan,
            "force_closure": self.force_closure,
            "status": self.status,
            "likely_cause": "; ".join(self.causes) if self.causes else self.message,
            "method": self.method,
        }


def validate_record(
    record: Record,
    convention: str | Convention | None = None,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
    method: str | None = None,
    pairs: bool = True,
) -> Validation:
    """Compare one record's reported Q with graspopt's and explain a mismatch.

    Parameters
    ----------
    record : Record
    convention : str or Convention, optional
        Force a preset (``"graspit"``, ``"dexnet"``, ``"graspopt"``) instead of the record's
        ``source`` and convention fields.
    rtol, atol : float
        Tolerance of a match.
    method : str, optional
        graspopt method for our value (default :func:`default_method`).
    pairs : bool
        When no single change explains a mismatch, try pairs of changes.
    """
    method = method or default_method()
    try:
        s = declared_settings(record, convention)
        ours, closure = graspopt_value(record, s, method)
        described = {
            "edges": s.edges,
            "lam": s.lam,
            "torque": s.lam_label,
            "cosine_weighted": s.cosine_weighted,
        }
        base: dict[str, Any] = {
            "id": record.id,
            "source": record.source,
            "norm": record.norm,
            "reported": record.reported,
            "ours": ours,
            "force_closure": closure,
            "method": method,
            "settings": described,
        }
        if close_enough(record.reported, ours, rtol, atol):
            return Validation(status="match", **base)
        causes: list[str] = []
        if not closure:
            causes = non_closure_causes(record, s, rtol, atol)
        if not causes:
            causes = explain(record, s, rtol, atol, method, pairs)
        return Validation(
            status="explained" if causes else "unexplained", causes=tuple(causes), **base
        )
    except GraspOptError as exc:
        return Validation(
            id=record.id,
            source=record.source,
            norm=record.norm,
            reported=record.reported,
            ours=math.nan,
            force_closure=False,
            status="error",
            method=method,
            message=str(exc),
        )


@dataclass(frozen=True)
class _Task:
    """A picklable unit of work for :func:`parallel_map`."""

    convention: str | Convention | None
    rtol: float
    atol: float
    method: str | None
    pairs: bool

    def __call__(self, record: Record) -> Validation:
        return validate_record(
            record,
            self.convention,
            rtol=self.rtol,
            atol=self.atol,
            method=self.method,
            pairs=self.pairs,
        )


def validate(
    table: str | Path | Iterable[Record],
    convention: str | Convention | None = None,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
    method: str | None = None,
    pairs: bool = True,
    client: Any = None,
    processes: int | None = None,
    progress: bool = False,
) -> list[Validation]:
    """Validate every grasp of a table (a path or records); see :func:`validate_record`.

    ``client``/``processes`` run the rows on a Dask cluster or a local pool
    (:func:`graspopt.parallel.parallel_map`).
    """
    records = read_table(table) if isinstance(table, (str, Path)) else list(table)
    task = _Task(convention, rtol, atol, method, pairs)
    return parallel_map(task, records, client=client, processes=processes, progress=progress)


def to_frame(validations: Sequence[Validation]) -> Any:
    """A pandas DataFrame with one row per grasp (:meth:`Validation.row`)."""
    import pandas as pd

    return pd.DataFrame([v.row() for v in validations])


def format_report(validations: Sequence[Validation]) -> str:
    """A plain-text table of the validation, one grasp per line, then a count per status."""
    header = ("id", "source", "norm", "reported", "ours", "difference", "status", "likely cause")
    rows = []
    for v in validations:
        r = v.row()
        rows.append(
            (
                r["id"],
                r["source"],
                r["norm"],
                f"{v.reported:.6g}",
                f"{v.ours:.6g}",
                f"{r['difference']:+.3g}",
                v.status,
                r["likely_cause"],
            )
        )
    widths = [max(len(str(x[k])) for x in [header, *rows]) for k in range(len(header) - 1)]
    lines = []
    for row in [header, (*("-" * w for w in widths), "-" * 12), *rows]:
        cells = [str(c).ljust(w) for c, w in zip(row[:-1], widths, strict=True)]
        lines.append("  ".join([*cells, str(row[-1])]).rstrip())
    counts: dict[str, int] = {}
    for v in validations:
        counts[v.status] = counts.get(v.status, 0) + 1
    lines.append("")
    lines.append(", ".join(f"{n} {status}" for status, n in sorted(counts.items())))
    return "\n".join(lines)
