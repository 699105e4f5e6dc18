"""Mission evaluation: the grade a self-grading mission gives itself, as a value.

A mission grades itself with pMissionEval (ivpc.runtime.apps.mission_eval): lead conditions say
*when* to evaluate, pass and fail conditions say *how it went*. This module is the API the rest of
ivpc reads the outcome through, the same in `ivpc run`, `ivpc test` and anything built on a run
(a sweep, a view of the results):

* `Evaluation`: one evaluator's outcome: `grade` (`pass`, `fail`, or `pending` when the run ended
  before the lead conditions held), the `decision` (which condition decided it, of which aspect,
  at what mission time), the report columns with their macros expanded, the report line and what
  the app writes to its report file;
* `Evaluator`: what the runner asks of an app that evaluates (`evaluation()`, `evaluated`);
* `overall_grade(evaluations)`: one grade for a run: `fail` if any evaluator failed, `pass` if
  every one passed, else `pending`; None when the run has no evaluator;
* `run_evaluation(evaluations)`: the run's outcome as one plain value (`RunEvaluation`: grade,
  evaluations, numeric metrics): what `ivpc run`, `ivpc test` and a sweep read
  (`run_evaluation(result.evaluations)` for a `RunResult`).

Everything here is plain data (frozen dataclasses of str/float/tuples), so an outcome crosses a
process boundary (`ivpc test` runs missions in worker processes) and serialises with `as_json()`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

from ivpc.ir.values import is_number_literal

Grade = Literal["pass", "fail", "pending"]
GRADES: tuple[Grade, ...] = ("pass", "fail", "pending")
# Which condition decided: the lead condition that triggered a passing evaluation, the pass
# condition that did not hold, the fail condition that held; or, while pending, the lead
# condition still waited for.
DecisionKind = Literal["lead", "pass", "fail", "waiting"]


@dataclass(frozen=True)
class Decision:
    """The condition that decided the grade, as the app reports it.

    `kind`: `lead` (the evaluation passed once this lead condition held), `pass` (this pass
    condition did not hold), `fail` (this fail condition held), `waiting` (pending: this lead
    condition never held). `condition` is its text as the app received it (MOOS removes every
    blank of a configuration line); `aspect` the index of the lead/pass/fail group it belongs to
    (a block can chain several, each starting at a `lead_condition` after pass/fail lines).
    `status` is the app's MISSION_LCHECK_STAT text (`pass`, `met_fail_cond: [...]`,
    `unmet_pass_cond: [...]`, `unmet_lead_cond: [...]`)."""

    kind: DecisionKind
    condition: str
    aspect: int
    status: str

    def describe(self) -> str:
        """One phrase for a terminal: `fail condition IVPHELM_STATE=MALCONFIG held`."""
        where = f" (aspect {self.aspect})" if self.aspect else ""
        if self.kind == "lead":
            return f"all pass conditions held when the lead condition {self.condition} held{where}"
        if self.kind == "pass":
            return f"the pass condition {self.condition} did not hold when evaluated{where}"
        if self.kind == "fail":
            return f"the fail condition {self.condition} held when evaluated{where}"
        return f"the lead condition {self.condition} never held{where}"


@dataclass(frozen=True)
class ReportWrite:
    """Text the app appends to its report file at mission time `time` (the pre-report part, then
    the report line; see ivpc.runtime.apps.mission_eval)."""

    time: float
    file: str
    text: str


@dataclass(frozen=True)
class Evaluation:
    """One evaluator's outcome (see the module docstring)."""

    community: str
    app: str
    grade: Grade
    decision: Decision | None
    time: float | None
    report_columns: tuple[str, ...] = ()
    report_line: str | None = None
    report_file: str | None = None
    writes: tuple[ReportWrite, ...] = ()

    @property
    def evaluated(self) -> bool:
        return self.grade != "pending"

    def as_json(self) -> dict[str, object]:
        decision = self.decision
        return {
            "app": self.app,
            "grade": self.grade,
            "time": None if self.time is None else round(self.time, 3),
            "deciding_condition": None if decision is None else {
                "kind": decision.kind, "condition": decision.condition, "aspect": decision.aspect,
                "status": decision.status},
            "report_columns": list(self.report_columns),
            "report_line": self.report_line,
            "report_file": self.report_file,
        }

    def describe(self) -> str:
        """`pass at 445.8 s: all pass conditions held when the lead condition MISSION=complete held`."""
        when = "" if self.time is None else f" at {self.time:.1f} s"
        why = "" if self.decision is None else f": {self.decision.describe()}"
        return f"{self.grade}{when}{why}"


@runtime_checkable
class Evaluator(Protocol):
    """An app that grades the mission (pMissionEval). `evaluated` turns true once, when the
    grade is decided; `evaluation()` may be asked at any time (pending before that)."""

    @property
    def evaluated(self) -> bool: ...

    def evaluation(self) -> Evaluation: ...

    def reads(self) -> frozenset[str]:
        """Every variable the grade or the report reads (conditions and `$[VAR]` macros)."""
        ...


def overall_grade(evaluations: Sequence[Evaluation]) -> Grade | None:
    """One grade for a run: `fail` if any evaluator failed, `pass` if all passed, else `pending`;
    None without evaluators."""
    if not evaluations:
        return None
    grades = {e.grade for e in evaluations}
    if "fail" in grades:
        return "fail"
    if grades == {"pass"}:
        return "pass"
    return "pending"


@dataclass(frozen=True)
class RunEvaluation:
    """A run's outcome as one plain value (`run_evaluation`): the overall grade (None without an
    evaluator), each evaluator's `Evaluation`, and `metrics`, numbers a sweep can tabulate:
    `passed` (1.0 when the grade is pass, else 0.0), `evaluated_at` (the mission time of the
    last evaluation) and every report column of the form `key=number`, as `<community>.<key>`."""

    grade: Grade | None
    evaluations: tuple[Evaluation, ...]
    metrics: dict[str, float]

    @property
    def passed(self) -> bool:
        return self.grade == "pass"

    def as_json(self) -> dict[str, object]:
        return {"grade": self.grade, "metrics": dict(self.metrics),
                "evaluations": [e.as_json() | {"community": e.community} for e in self.evaluations]}


def run_evaluation(evaluations: Sequence[Evaluation]) -> RunEvaluation:
    """The run's evaluation (see `RunEvaluation`); give it `RunResult.evaluations`."""
    grade = overall_grade(evaluations)
    metrics: dict[str, float] = {}
    if grade is not None:
        metrics["passed"] = 1.0 if grade == "pass" else 0.0
        times = [e.time for e in evaluations if e.time is not None]
        if times:
            metrics["evaluated_at"] = max(times)
    for evaluation in evaluations:
        for column in evaluation.report_columns:
            key, eq, text = column.partition("=")
            if eq and key.strip() and is_number_literal(text):
                metrics.setdefault(f"{evaluation.community}.{key.strip()}", float(text))
    return RunEvaluation(grade, tuple(evaluations), metrics)
