"""What the test-mission apps share: their `VAR=value` postings, `$[MACRO]` expansion, and the
way today's apps print doubles.

* `Posting(var, value)`: one configured post, typed as today's `VarDataPair(var, val, "auto")`
  types it: a value the helm's `isNumber` accepts is a double, a quoted value a string without
  its quotes, anything else a string (`auto_typed`). pMissionEval's `result_flag`, pAutoPoke's
  `flag` and uFldCollisionDetect's `*_flag` lines are postings.
* `macros_in(text)`: the `$[NAME]` macros of a text, in order, as `getMacrosFromString` finds
  them; `expand(text, name, repl)` replaces `$[NAME]` and `$(NAME)` (`macroExpand`).
* `double_to_string(v, digits)` and `double_to_string_x(v, digits)`: `doubleToString` (fixed
  digits) and `doubleToStringX` (fixed digits, then trailing zeros and a trailing point removed,
  `-0` printed as `0`), the forms values take in today's posts and report lines.
"""

from __future__ import annotations

from dataclasses import dataclass

from ivpc.ir.condition import unquote
from ivpc.ir.values import atof, helm_is_number
from ivpc.runtime.moosdb import MoosApp, Value


@dataclass(frozen=True)
class Posting:
    """One configured post: `var = value` (a double or a string)."""

    var: str
    value: Value

    @property
    def is_string(self) -> bool:
        return isinstance(self.value, str)


def auto_typed(text: str) -> Value:
    """`VarDataPair`'s "auto" typing of a configured value (blanks at the ends removed)."""
    data = text.strip()
    if helm_is_number(data):
        return atof(data)
    return unquote(data)


def posting(var: str, value: str) -> Posting:
    return Posting(var.strip(), auto_typed(value))


def parse_var_data_pair(text: str) -> Posting | None:
    """A `VAR=value` configuration line as `setVarDataPairOnString` reads it (an `[if] ...`
    condition at the end is cut off and not modelled); None when either side is empty."""
    data = text.strip()
    if "[if]" in data:
        data = data.split("[if]", 1)[0]
    var, eq, value = data.partition("=")
    if not eq or not var.strip() or not value.strip():
        return None
    return posting(var, value)


def post(app: MoosApp, item: Posting, value: Value | None = None) -> None:
    """Publish a posting (or, for a string posting, `value` in place of its text)."""
    app.notify(item.var, item.value if value is None else value)


def macros_in(text: str) -> list[str]:
    """The names of the `$[NAME]` macros in `text`, in order (repeats kept), as
    `getMacrosFromString`: after each `$`, a `[` and the text up to the next `]`."""
    found: list[str] = []
    rest = text
    while "$" in rest:
        rest = rest.split("$", 1)[1]
        if len(rest) > 2 and rest[0] == "[" and "]" in rest:
            name, _, rest = rest[1:].partition("]")
            if name:
                found.append(name)
    return found


def expand(text: str, name: str, repl: str) -> str:
    """`macroExpand`: every `$(NAME)` and `$[NAME]` replaced by `repl`."""
    return text.replace(f"$({name})", repl).replace(f"$[{name}]", repl)


def double_to_string(value: float, digits: int) -> str:
    """`doubleToString`: fixed `digits` decimals."""
    return f"{value:.{max(digits, 0)}f}"


def double_to_string_x(value: float, digits: int = 5) -> str:
    """`doubleToStringX`: fixed `digits` decimals, then trailing zeros (and a bare point) removed."""
    text = double_to_string(value, digits)
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text
