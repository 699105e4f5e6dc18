"""The buffer helpers the requests rely on: UTF-16 columns, the block around a line, directives,
spans as LSP ranges."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from ivpc.ir.span import Span
from ivpc.lsp import text as tx
from ivpc.lsp.convert import span_range


@given(st.text(alphabet=st.characters(codec="utf-8", exclude_categories=["Cs"]), max_size=40), st.data())
def test_utf16_columns_round_trip(line: str, data: st.DataObject) -> None:
    col = data.draw(st.integers(0, len(line)))
    units = tx.utf16_col(line, col)
    assert units == len(line[:col].encode("utf-16-le")) // 2
    assert tx.char_col(line, units) == col


BHV = """initialize DEPLOY = false
set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE
Behavior = BHV_Waypoint
{
  name = survey   // a { in a comment
  speed = 2
  points = 0,0:10,0

}
#ifdef VNAME henry
Behavior = BHV_Loiter { name = l }
#else
// nothing
#endif
"""


def test_enclosing_block_and_what_is_set_in_it() -> None:
    lines = BHV.split("\n")
    block = tx.enclosing_block(lines, 9)
    assert block is not None and (block.kind, block.name, block.header) == ("behavior", "BHV_Waypoint", 4)
    assert block.set_names == ["name", "speed", "points"]
    mode = tx.enclosing_block(lines, 2)
    assert mode is not None and (mode.kind, mode.name, mode.value) == ("set", "MODE", "ACTIVE")
    assert tx.enclosing_block(lines, 0) is None
    assert tx.enclosing_block(lines, 4) is None  # the header line itself


def test_directive_regions_and_includes() -> None:
    lines = BHV.split("\n")
    assert tx.directive_regions(lines) == [(11, 12), (13, 15)]
    assert tx.include_at('#include "plug_a b.moos" <TAG>') == ("plug_a b.moos", 10, 23)
    assert tx.include_at("  #include plug_$(VTYPE).moos") == ("plug_$(VTYPE).moos", 11, 29)


def test_macro_under_cursor_and_macro_being_typed() -> None:
    line = "  polygon = radial:: $(LOITER_POS), label=$(VNAME)_LOITER"
    assert tx.macro_at(line, line.index("LOITER_POS") + 3) == tx.Word("LOITER_POS", 23, 33)
    assert tx.macro_at(line, 3) is None
    assert tx.open_macro("  speed = $(SPE", 15) == "SPE"
    assert tx.open_macro("  speed = $(SPEED)", 18) is None


def test_span_without_end_covers_the_line_without_indentation() -> None:
    def line_text(_path: str, _line: int) -> str:
        return "    speed = 2   "

    r = span_range(Span(file="/x.bhv", line=3), line_text)
    assert (r.start.line, r.start.character, r.end.line, r.end.character) == (2, 4, 2, 13)
    r = span_range(Span(file="/x.bhv", line=3, col=13, end_line=3, end_col=14), line_text)
    assert (r.start.character, r.end.character) == (12, 13)


def test_diagnostic_facts_are_strict_json() -> None:
    import json

    from ivpc.checker.engine import RULE_CRASHED
    from ivpc.lsp.convert import to_lsp

    d = RULE_CRASHED("x", Span(file="/x.bhv", line=1), data={"witness": {"SPEED": float("inf"), "N": float("nan")}})
    lsp = to_lsp(d, "/x.bhv", lambda _p, _l: "speed = 1")
    json.dumps(lsp.data, allow_nan=False)  # raises on inf/nan
    assert lsp.data["facts"] == {"witness": {"SPEED": "inf", "N": "nan"}}  # type: ignore[index]
