"""The one place a Z3 solver runs: `decide`, with fixed seeds and a resource limit.

Every semantic question is put as a *situation* (a formula over the encoder's inputs: "this mode
is assigned", "this behavior runs while nothing decides depth") and the claim that it never
occurs. `decide` answers with one of three values:

* `Proved`: the situation never occurs (within the encoding's model space); with the names of the
  tracked assumptions in the unsat core, when some were tracked;
* `Refuted`: it occurs, and the model shows how (`Encoder.witness` reads it);
* `Undecided`: Z3 gave up within its resource limit; the reason says why (the resource limit, or
  the wall-clock guard, which Z3 both call "canceled": the resources the query used tell them
  apart). A caller reports it as its own finding (M090) and never as either of the others.

Bounds. A query is bounded by Z3's resource limit (`rlimit`, steps of its procedures): it stops at
the same point on a quiet and on a busy machine, so the same input gets the same answer, byte for
byte, everywhere. The wall clock (`timeout_ms`) is only a last-resort guard against a query that
would run for minutes, far above what an `rlimit`-bounded query takes on a loaded machine; nothing
else in the semantic pass reads a clock.

Incremental solving. Each encoder keeps one solver per configuration (`Encoder.solvers`): the side
constraints are asserted once, each query runs in its own push/pop scope, so Z3 keeps what it
learnt about them. Queries run in the same order on every machine, so this history is the same too.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import z3

if TYPE_CHECKING:
    from ivpc.checker.smt.encode import Encoder


@dataclass(frozen=True)
class SolverConfig:
    """Per-query limits. A fixed seed makes results reproducible from run to run.

    A query is bounded by `rlimit`, Z3's resource counter (steps of its procedures): it stops at
    the same point on a quiet and on a busy machine, so the same input always gets the same
    answer. `timeout_ms` is only a last-resort guard against a query that would run for minutes;
    it is far above what any `rlimit`-bounded query needs on a machine under load.
    """

    @classmethod
    def from_settings(cls, rlimit: int | None, timeout_ms: int | None) -> SolverConfig:
        """The limits a user configured (`z3-rlimit`, `z3-timeout-ms`), the defaults elsewhere."""
        default = cls()
        return cls(rlimit=rlimit or default.rlimit, timeout_ms=timeout_ms or default.timeout_ms)

    rlimit: int = 20_000_000
    timeout_ms: int = 600_000
    seed: int = 0


@dataclass(frozen=True)
class Proved:
    """The situation never occurs. `core`: the tracked assumptions that together exclude it."""

    core: tuple[str, ...] = ()


@dataclass(frozen=True)
class Refuted:
    """The situation occurs: `model` is a Z3 model of it (read it with `Encoder.witness`)."""

    model: Any = None


@dataclass(frozen=True)
class Undecided:
    """Z3 gave no answer within its limits; `reason` is Z3's ("max. resource limit exceeded")."""

    reason: str


Answer = Proved | Refuted | Undecided

# Z3 5.x made its new sequence solver (`nseq`) the default; on this encoding's side constraints
# (numeric views of free strings) it runs out of resources where the classic `seq` solver, the
# default of every 4.x release, answers in milliseconds. The choice is explicit so that the answer
# does not depend on the installed release's default.
STRING_SOLVER = "seq"


def make_solver(config: SolverConfig | None = None) -> Any:
    """A solver with a fixed seed, the explicit string solver and the per-query limits."""
    config = config or SolverConfig()
    solver = z3.Solver()
    solver.set("string_solver", STRING_SOLVER)
    solver.set("rlimit", config.rlimit)
    solver.set("timeout", config.timeout_ms)
    solver.set("random_seed", config.seed)
    return solver


def decide(
    situation: Any,
    encoder: Encoder | None = None,
    config: SolverConfig | None = None,
    tracked: Mapping[str, Any] | None = None,
) -> Answer:
    """Prove or refute that `situation` never occurs, together with the encoder's side constraints
    (with no encoder: `situation` alone, on a fresh solver).

    `tracked` are named assumptions: a `Proved` answer names the ones in its unsat core.

    When Z3 gives up and there are few input variables, the query is retried once per combination
    of their type tags (unset / double / string), each with an eighth of the resource limit (at
    most `_MAX_SPLIT_QUERIES` of them): Z3's string solver often gives up on a disjunction over
    types that it decides at once when the types are fixed. The split covers every case, so it
    changes no answer, only whether one is found. (Not for tracked queries: their cores would not
    combine.)

    First try, when the situation reads a string as a number somewhere: the query without the
    numeric-string definitions, assuming no such string is a number. That is exact for the
    models it finds (a non-numeric string never needs its value), and without the definitions the
    problem is a relaxation, so a proof is final when the assumptions are not in its core. Only
    otherwise is the full query run; each of the two has the resource limit.
    """
    config = config or SolverConfig()
    if encoder is None:
        return _check_scoped(make_solver(config), [situation], config.rlimit, tracked)
    if encoder.numeric_views:
        assumed = {f"{_NON_NUMERIC}{i}": z3.Not(ok) for i, ok in enumerate(encoder.numeric_views)}
        relaxed = _check_scoped(
            _incremental(encoder, config, numeric=False), [situation], config.rlimit, {**(tracked or {}), **assumed}
        )
        if isinstance(relaxed, Refuted):
            return relaxed
        if isinstance(relaxed, Proved) and not any(name.startswith(_NON_NUMERIC) for name in relaxed.core):
            return relaxed
    answer = _check_scoped(_incremental(encoder, config), [situation], config.rlimit, tracked)
    if not isinstance(answer, Undecided) or tracked or not 0 < len(encoder.inputs) <= _MAX_SPLIT_INPUTS:
        return answer
    share = SolverConfig(rlimit=max(1, config.rlimit // 8), timeout_ms=config.timeout_ms, seed=config.seed)
    undecided = False
    names = sorted(encoder.inputs)
    combinations = itertools.product((_UNSET, _DOUBLE, _STRING), repeat=len(names))
    # At most three full limits' worth of shares, counted, not timed: the same answer everywhere.
    for tags in itertools.islice(combinations, _MAX_SPLIT_QUERIES):
        fixed_types = [encoder.inputs[n].tag == t for n, t in zip(names, tags, strict=True)]
        part = _check_scoped(_incremental(encoder, share), [situation, *fixed_types], share.rlimit)
        if isinstance(part, Refuted):
            return part
        undecided = undecided or isinstance(part, Undecided)
    if 3 ** len(names) > _MAX_SPLIT_QUERIES:
        return answer
    return answer if undecided else Proved()


# The type tags of ivpc.checker.smt.encode (UNSET, DOUBLE, STRING), without importing it here.
_UNSET, _DOUBLE, _STRING = 0, 1, 2
_MAX_SPLIT_INPUTS = 4
_MAX_SPLIT_QUERIES = 24
_NON_NUMERIC = "non-numeric#"


def _incremental(encoder: Encoder, config: SolverConfig, *, numeric: bool = True) -> Any:
    """The encoder's incremental solver for `config`, with every side constraint built so far
    asserted (without the numeric-string definitions unless `numeric`).

    Side constraints only define auxiliary constants, so asserting them at the base level, for
    all later queries, changes no answer.
    """
    key = (config.rlimit, config.timeout_ms, config.seed, numeric)
    if key not in encoder.solvers:
        encoder.solvers[key] = (make_solver(config), [0, 0])
    solver, asserted = encoder.solvers[key]
    groups = [encoder.constraints, encoder.numeric_definitions] if numeric else [encoder.constraints]
    for k, constraints in enumerate(groups):
        if asserted[k] < len(constraints):
            solver.add(*constraints[asserted[k] :])
            asserted[k] = len(constraints)
    return solver


def _check_scoped(
    solver: Any, formulas: Sequence[Any], rlimit: int, tracked: Mapping[str, Any] | None = None
) -> Answer:
    """Run the solver on `formulas` (and the tracked assumptions), asserted only for this query;
    `rlimit` is the resource limit the solver was made with."""
    solver.push()
    try:
        solver.add(*formulas)
        literals = []
        for name, formula in (tracked or {}).items():
            literal = z3.Bool(f"track:{name}")
            solver.add(z3.Implies(literal, formula))
            literals.append(literal)
        spent = _resources(solver)
        try:
            result = solver.check(*literals)
        except z3.Z3Exception as error:  # e.g. resource limits inside a tactic
            return Undecided(str(error))
        if result == z3.sat:
            return Refuted(solver.model())
        if result == z3.unsat:
            return Proved(tuple(str(lit).removeprefix("track:") for lit in solver.unsat_core()))
        return Undecided(_reason(solver, _resources(solver) - spent, rlimit))
    finally:
        solver.pop()


def _resources(solver: Any) -> int:
    """Z3's resource counter of this solver so far (it counts across queries)."""
    stats = solver.statistics()
    return int(stats.get_key_value("rlimit count")) if "rlimit count" in stats.keys() else 0


def _reason(solver: Any, spent: int, rlimit: int) -> str:
    """Why Z3 gave up, in words: it says "canceled" both for its resource limit and for the
    wall-clock guard, so the resources the query used tell the two apart. Only the first is an
    answer the same on every machine; the second says so."""
    reason = str(solver.reason_unknown())
    if reason not in ("canceled", "max. resource limit exceeded"):
        return reason
    if spent >= rlimit:
        return f"its resource limit, z3-rlimit = {rlimit}, was reached"
    return f"the wall-clock guard stopped it after {spent} of its {rlimit} resource units: raise z3-timeout-ms"
