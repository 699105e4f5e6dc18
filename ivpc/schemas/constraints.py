"""Rules over several parameters of one behavior block that many schemas share: an ordered pair,
a parameter a block needs, the contact a contact behavior needs.
"""

from __future__ import annotations

from collections.abc import Callable

from ivpc.schemas import Constraint, Values


def num_value(v: Values, name: str) -> float | None:
    value = v.get(name)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)


def fmt_number(x: float) -> str:
    return str(int(x)) if x.is_integer() else str(x)


def at_most(low: str, high: str, why: str, *, severity: str = "error", kind: str = "order") -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        a, b = num_value(v, low), num_value(v, high)
        if a is None or b is None or a <= b:
            return None
        a_note = "" if low in configured else ", the default"
        b_note = "" if high in configured else ", the default"
        return f"`{low}` ({fmt_number(a)}{a_note}) is larger than `{high}` ({fmt_number(b)}{b_note}): {why}"

    return Constraint(kind, check, anchor=low, hint=f"make {low} <= {high}", severity=severity,
                      doc=f"`{low}` <= `{high}`: {why}")


def needs(name: str, why: str, *, unless: Callable[[Values, frozenset[str]], bool] | None = None,
          anchor: str = "name") -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        if name in configured or (unless is not None and unless(v, configured)):
            return None
        return f"no `{name}` is set: {why}"

    return Constraint("missing", check, anchor=anchor, hint=f"set `{name}`", doc=f"`{name}` should be set: {why}")


def _spawned(v: Values, _configured: frozenset[str]) -> bool:
    return v.get("templating") in ("spawn", "clone") or "updates" in _configured


def contact_needed() -> Constraint:
    return needs("contact", "the behavior has no contact to act on and is neither a spawn template nor updatable",
                 unless=_spawned)


def pair_adjusts(low: str, high: str) -> Constraint:
    """`setMinPartOfPairOnString` / `setMaxPartOfPairOnString`: each of the pair moves the other so
    that low <= high, the line read last winning."""
    return at_most(low, high, "today's helm moves the one set first to match the one set last", severity="warning")
