"""The verdict per row and the report: :func:`validate`, :class:`Validation`, tables and files.

For each row: the preset (``--convention``, else the row's ``source``, else ``graspopt``) resolves
the row's fields and builds the tool's wrench set; graspopt's exact method gives its Q
(``ours``); the preset's :meth:`~graspopt.research.conventions.Convention.tool_number` is what
the tool would print under the stated conventions (``tool_value``). Then:

``match``
    the report equals ``ours`` within the tolerance, on the same side of 0;
``explained``
    it does not, and ``cause`` names what reproduces it: a rule of the tool (−1, a slip, a
    distance reported as Q), its documented inaccuracy, or — tried only then — a convention the
    table did not state (:mod:`._hypotheses`); several fitting explanations are all listed;
``unexplained``
    nothing tried reproduces it;
``unreadable``
    the row cannot be read or lacks what its preset needs (``message`` says what); the others
    still run;
``error``
    the evaluation failed (``message``).

``hull`` is the second opinion (:mod:`._crosscheck`): an independent hull of the tool's own wrench
list, for every row where it is small and, where a tool is found off by its known error, up to
:data:`~._crosscheck.ACCURACY_OPINION_POINTS` points.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...errors import GraspOptError
from ...io import write_records
from ...parallel import parallel_map
from ..conventions import MATCH, Convention, Tolerance, get_convention, preset_name
from ._causes import CAUSES, cause_kinds
from ._crosscheck import ACCURACY_OPINION_POINTS, SECOND_OPINION_POINTS, agrees, hull_opinion
from ._hypotheses import explain_by_hypotheses
from ._tables import Record, read_table

STATUSES = ("match", "explained", "unexplained", "unreadable", "error")
"""The statuses of a row, in report order."""

COLUMNS = (
    "id",
    "row",
    "source",
    "convention",
    "norm",
    "reported",
    "ours",
    "tool_value",
    "explained_value",
    "hull",
    "difference",
    "force_closure",
    "status",
    "cause",
    "verdict",
    "explanation",
    "second_opinion",
    "filled",
    "ignored",
    "aliases",
    "message",
    "method",
    "seconds",
)
"""The columns of :meth:`Validation.row` (and of ``--out`` files)."""

TOOL_WRONG = ("tool-inaccurate", "tool-bug")
"""Verdicts that call the tool's number wrong: the second opinion is their evidence (a larger
hull is computed for them), and a hull that disagrees with graspopt makes them ``unsure``."""


@dataclass(frozen=True)
class Validation:
    """The verdict on one row (see the module docstring for ``status``).

    ``verdict`` sums it up: ``agree`` (match), ``tool-rule`` (the tool's own rule around Q),
    ``tool-inaccurate`` (the tool is off by its known error; graspopt and the hull agree),
    ``tool-bug`` (a defect of the tool's code, modelled, reproduces its number; graspopt and the
    hull agree),
    ``convention`` (a choice the table did not state), ``unexplained``, ``unreadable``, ``error``.
    """

    id: str
    row: int
    source: str
    convention: str
    norm: str
    reported: float
    ours: float = math.nan
    tool_value: float = math.nan
    explained_value: float = math.nan
    hull: float = math.nan
    force_closure: bool = False
    status: str = "error"
    cause: str = ""
    verdict: str = ""
    explanation: str = ""
    second_opinion: str = ""
    filled: tuple[str, ...] = ()
    ignored: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()
    message: str = ""
    method: str = ""
    seconds: float = 0.0
    causes: tuple[str, ...] = field(default=(), compare=False)

    @property
    def difference(self) -> float:
        """``reported - ours``."""
        return self.reported - self.ours

    def row_dict(self) -> dict[str, Any]:
        """A flat JSON-ready dict with the :data:`COLUMNS` (lists joined with ``;``)."""
        out: dict[str, Any] = {}
        for name in COLUMNS:
            value = self.difference if name == "difference" else getattr(self, name)
            if isinstance(value, tuple):
                value = ";".join(value)
            if isinstance(value, float) and math.isnan(value):
                value = None
            out[name] = value
        return out


def _verdict(cause: str) -> str:
    kinds = cause_kinds(cause)
    if "convention" in kinds:
        return "convention"
    if "bug" in kinds:
        return "tool-bug"
    if "accuracy" in kinds:
        return "tool-inaccurate"
    return "tool-rule"


def _describe(cause: str) -> str:
    parts = [CAUSES[c].description for c in cause.split("+") if c in CAUSES]
    return "; ".join(parts)


def _preset_of(record: Record, convention: str | Convention | None) -> Convention:
    return get_convention(convention or preset_name(record.source) or "graspopt")


def validate_record(
    record: Record,
    convention: str | Convention | None = None,
    *,
    tol: Tolerance = MATCH,
    method: str = "exact",
    hypotheses: bool = True,
    pairs: bool = True,
    second_opinion: int = SECOND_OPINION_POINTS,
) -> Validation:
    """The verdict on one row (see the module docstring).

    Parameters
    ----------
    record : Record
    convention : str or Convention, optional
        A preset for the row instead of the one of its ``source``.
    tol : Tolerance
        When a report matches (default :data:`~graspopt.research.conventions.MATCH`).
    method : str
        graspopt's method for ``ours``.
    hypotheses, pairs : bool
        Try convention hypotheses (and pairs of them) where no tool rule explains a mismatch.
    second_opinion : int
        Largest hull computed for the second opinion on every row (0: none).
    """
    start = time.perf_counter()
    preset = _preset_of(record, convention)
    base: dict[str, Any] = {
        "id": record.id,
        "row": record.index,
        "source": record.source,
        "convention": preset.name,
        "norm": str(record.fields.get("norm", "")),
        "reported": record.reported,
        "ignored": tuple(record.extra),
        "aliases": tuple(f"{k}->{v}" for k, v in record.aliases.items()),
        "method": method,
    }
    if record.error is not None:
        return Validation(**base, status="unreadable", verdict="unreadable", message=record.error)
    try:
        spec = preset.resolve(record.fields)
        tool = preset.build(spec)
    except GraspOptError as exc:
        message = f"row {record.index} (id {record.id!r}): {exc}"
        return Validation(**base, status="unreadable", verdict="unreadable", message=message)
    base.update(norm=spec.norm, filled=spec.filled)
    try:
        return _judge(
            record, preset, tool, base, tol, method, hypotheses, pairs, second_opinion, start
        )
    except GraspOptError as exc:
        return Validation(
            **base,
            status="error",
            verdict="error",
            message=str(exc),
            seconds=time.perf_counter() - start,
        )


def _judge(
    record: Record,
    preset: Convention,
    tool: Any,
    base: dict[str, Any],
    tol: Tolerance,
    method: str,
    hypotheses: bool,
    pairs: bool,
    second_opinion: int,
    start: float,
) -> Validation:
    result = tool.quality(method)
    ours, reported = float(result.value), record.reported
    number = preset.tool_number(tool, result)
    status, cause, verdict, explanation, predicted = "match", "", "agree", "", ours
    if not (tol.close(reported, ours) and (reported > 0) == (ours > 0)):
        fits = preset.explain(reported, tool, result, tol)
        causes = [f.cause for f in fits]
        texts = [_describe(f.cause) for f in fits]
        values = [f.value for f in fits]
        if hypotheses and (not fits or all(_verdict(f.cause) == "tool-inaccurate" for f in fits)):
            # (a number the tool's known error explains may still be a convention, exactly)
            findings = explain_by_hypotheses(
                preset, tool.spec, reported, tol, pairs=pairs and not fits
            )
            if fits:
                findings = [
                    f
                    for f in findings
                    if _verdict(f.cause) == "convention"
                    and "accuracy"
                    not in {CAUSES[c].kind for c in f.cause.split("+") if c in CAUSES}
                ]
            causes += [f.cause for f in findings]
            texts += [
                f.text + (f" ({_describe(f.cause)})" if "+" in f.cause else "") for f in findings
            ]
            values += [f.value for f in findings]
        if causes:
            status, cause = "explained", "|".join(dict.fromkeys(causes))
            verdict = _verdict(cause)
            predicted = values[0]
            explanation = " | ".join(dict.fromkeys(texts))
            if len(set(causes)) > 1:
                explanation = f"{len(set(causes))} explanations fit: {explanation}"
        else:
            status, verdict, predicted = "unexplained", "unexplained", math.nan
    limit = second_opinion
    if verdict in TOOL_WRONG:
        limit = max(limit, ACCURACY_OPINION_POINTS)
    hull = hull_opinion(tool, limit) if limit > 0 else None
    if hull is None:
        opinion = f"skipped ({tool.hull_size():,} hull points)" if limit > 0 else ""
    else:
        opinion = "agrees" if agrees(ours, hull) else "disagrees"
        if opinion == "disagrees" and verdict in TOOL_WRONG:
            verdict = "unsure"
    return Validation(
        **base,
        ours=ours,
        tool_value=number.value,
        explained_value=predicted,
        hull=math.nan if hull is None else hull,
        force_closure=bool(result.force_closure),
        status=status,
        cause=cause,
        verdict=verdict,
        explanation=explanation,
        second_opinion=opinion,
        seconds=time.perf_counter() - start,
        causes=tuple(cause.split("|")) if cause else (),
    )


@dataclass(frozen=True)
class _Task:
    """A picklable unit of work for :func:`~graspopt.parallel.parallel_map`."""

    convention: str | None
    tol: Tolerance
    method: str
    hypotheses: bool
    pairs: bool
    second_opinion: int

    def __call__(self, record: Record) -> Validation:
        return validate_record(
            record,
            self.convention,
            tol=self.tol,
            method=self.method,
            hypotheses=self.hypotheses,
            pairs=self.pairs,
            second_opinion=self.second_opinion,
        )


def as_records(table: str | Path | Iterable[Record | Mapping[str, Any]]) -> list[Record]:
    """Records from a table path, records, or row mappings."""
    if isinstance(table, (str, Path)):
        return read_table(table)
    return [r if isinstance(r, Record) else Record.from_mapping(r, k) for k, r in enumerate(table)]


def validate(
    table: str | Path | Iterable[Record | Mapping[str, Any]],
    convention: str | None = None,
    *,
    rtol: float = MATCH.rtol,
    atol: float = MATCH.atol,
    method: str = "exact",
    hypotheses: bool = True,
    pairs: bool = True,
    second_opinion: int = SECOND_OPINION_POINTS,
    client: Any = None,
    processes: int | None = None,
    progress: bool = False,
) -> list[Validation]:
    """Validate every row of a table (a path, records or row mappings); see :func:`validate_record`.

    ``client`` / ``processes`` spread the rows over a Dask cluster or a local pool.

    Examples
    --------
    >>> rows = [{"id": "pair", "points": [[1, 0], [-1, 0]], "normals": [[-1, 0], [1, 0]],
    ...          "mu": 0.5, "reported_q": 0.3333333333}]
    >>> v = validate(rows)[0]
    >>> v.status, round(v.ours, 6)
    ('match', 0.333333)
    """
    if convention is not None:
        get_convention(convention)
    task = _Task(convention, Tolerance(rtol, atol), method, hypotheses, pairs, second_opinion)
    return parallel_map(
        task, as_records(table), client=client, processes=processes, progress=progress
    )


def to_frame(validations: Sequence[Validation]) -> Any:
    """A pandas DataFrame with one row per grasp and the :data:`COLUMNS`."""
    import pandas as pd

    return pd.DataFrame([v.row_dict() for v in validations], columns=list(COLUMNS))


def write_report(validations: Sequence[Validation], path: str | Path) -> Path:
    """Write the report as ``.csv``, ``.json`` or ``.parquet`` (the :data:`COLUMNS`)."""
    return write_records([v.row_dict() for v in validations], path)


def counts(validations: Sequence[Validation]) -> dict[str, int]:
    """Rows per status, in :data:`STATUSES` order."""
    tally = Counter(v.status for v in validations)
    return {s: tally[s] for s in STATUSES if tally[s]}


def _cell(x: float) -> str:
    return "" if math.isnan(x) else f"{x:.6g}"


def format_report(validations: Sequence[Validation]) -> str:
    """A plain-text table, one row per grasp, then the counts per status and per cause."""
    header = ("id", "norm", "reported", "ours", "hull", "status", "cause")
    rows = [
        (
            v.id,
            v.norm,
            _cell(v.reported),
            _cell(v.ours),
            _cell(v.hull),
            v.status,
            v.cause or v.message,
        )
        for v in validations
    ]
    widths = [max(len(str(r[k])) for r in [header, *rows]) for k in range(len(header) - 1)]
    lines = []
    for row in [header, (*("-" * w for w in widths), "-----"), *rows]:
        cells = [str(c).ljust(w) for c, w in zip(row[:-1], widths, strict=True)]
        lines.append("  ".join([*cells, str(row[-1])]).rstrip())
    lines.append("")
    lines.append(", ".join(f"{n} {status}" for status, n in counts(validations).items()))
    causes = Counter(v.cause for v in validations if v.cause)
    if causes:
        lines.append("causes: " + ", ".join(f"{c} {n}" for c, n in causes.most_common()))
    ignored = sorted({k for v in validations for k in v.ignored})
    if ignored:
        lines.append(f"fields not in the schema (kept, not used): {', '.join(ignored)}")
    return "\n".join(lines)


__all__ = [
    "COLUMNS",
    "STATUSES",
    "Validation",
    "as_records",
    "counts",
    "format_report",
    "to_frame",
    "validate",
    "validate_record",
    "write_report",
]
