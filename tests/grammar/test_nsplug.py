"""The nsplug preprocessor: semantics and quirks (shared/notes/upstream-parsing.md §1), source map,
findings (N-codes) and the command line."""

from __future__ import annotations

import io
import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.commands import nsplug as cli
from ivpc.diagnostics import CODES, Severity
from ivpc.grammar.nsplug import (
    Expansion,
    NsplugOptions,
    expand_file,
    expand_text,
    needs_expansion,
    referenced_macros,
)
from ivpc.grammar.nsplug_macros import expand_line


def write(directory: Path, name: str, text: str) -> Path:
    path = directory / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def codes_of(expansion: Expansion) -> list[str]:
    return [d.code for d in expansion.findings]


def run_cli(argv: list[str], cwd: Path, monkeypatch: pytest.MonkeyPatch, stdin: str = "\n" * 50) -> tuple[int, str]:
    monkeypatch.chdir(cwd)
    captured = io.BytesIO()
    stdout = io.TextIOWrapper(captured, encoding="utf-8")
    monkeypatch.setattr(sys, "stdout", stdout)
    monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
    code = cli.run(argv)
    stdout.flush()
    return code, captured.getvalue().decode("utf-8")


# ---- the worked examples of the notes (§1.10) ------------------------------------------------


def test_plain_expansion_and_include_with_trailing_blank_lines(tmp_path: Path) -> None:
    write(tmp_path, "meta.moos", "ServerPort = $(VPORT)\nCommunity  = $(VNAME)\n#include plug.moos\nFile = LOG_%(VNAME)\n")
    write(tmp_path, "plug.moos", "AppTick = 4\n")
    result = expand_file("meta.moos", {"VNAME": "abe", "VPORT": "9001"}, NsplugOptions(cwd=str(tmp_path)))
    assert result.ok
    assert result.lines == ["ServerPort = 9001", "Community  = abe", "AppTick = 4", "", "File = LOG_ABE", ""]
    assert result.output == b"ServerPort = 9001\nCommunity  = abe\nAppTick = 4\n\nFile = LOG_ABE\n\n"


def test_a_line_with_an_undefined_macro_stays_completely_unexpanded() -> None:
    default = expand_text("a=$(X) b=$(Y)", "t.moos", {"X": "1"})
    assert default.lines == ["a=$(X) b=$(Y)"]
    assert "> a=1 b=$(Y)" in default.console and default.ok
    lenient = expand_text("a=$(X) b=$(Y)", "t.moos", {"X": "1"}, NsplugOptions(lenient=True))
    assert lenient.lines == ["a=1 b=$(Y)"]
    strict = expand_text("a=$(X) b=$(Y)", "t.moos", {"X": "1"}, NsplugOptions(strict=True))
    assert not strict.ok and strict.exit_code == 1 and strict.output == b""
    assert [d.severity for d in strict.findings if d.code == "N001"] == [Severity.ERROR]


BRANCHES = "#ifdef XMODE SIM\nsim\n#elseifdef XMODE M300\nm300\n#endif"


@pytest.mark.parametrize(
    ("macros", "expected"),
    [({"XMODE": "SIM"}, ["sim"]), ({"XMODE": "M300"}, ["m300"]), ({}, []), ({"XMODE": ""}, ["sim"])],
)
def test_ifdef_branches_including_the_empty_value_quirk(macros: dict[str, str], expected: list[str]) -> None:
    assert expand_text(BRANCHES, "t", macros).lines == expected


def test_empty_value_match_is_reported() -> None:
    result = expand_text(BRANCHES, "meta.moos", {"XMODE": ""})
    (finding,) = [d for d in result.findings if d.code == "N012"]
    assert finding.span is not None and (finding.span.line, finding.span.col) == (1, 8)


def test_tag_sections(tmp_path: Path) -> None:
    write(
        tmp_path,
        "plugs.moos",
        "<tag><origin_warp>\nMOOSTimeWarp = $(WARP)\nLatOrigin = 43.8\n<tag><pShare>\nProcessConfig = pShare\n",
    )
    write(tmp_path, "a.moos", "#include plugs.moos <origin_warp>\n")
    write(tmp_path, "b.moos", "#include plugs.moos")
    options = NsplugOptions(cwd=str(tmp_path))
    assert expand_file("a.moos", {"WARP": "10"}, options).lines == ["MOOSTimeWarp = 10", "LatOrigin = 43.8", ""]
    assert expand_file("b.moos", {"WARP": "10"}, options).lines == [
        "MOOSTimeWarp = 10",
        "LatOrigin = 43.8",
        "ProcessConfig = pShare",
        "",
    ]


def test_dangling_else_in_a_plug_aborts_with_nsplugs_messages(tmp_path: Path) -> None:
    write(tmp_path, "meta.moos", "x\n#include plug_a.moos\n")
    write(tmp_path, "plug_a.moos", "a\nb\n#else\n")
    result = expand_file("meta.moos", {}, NsplugOptions(cwd=str(tmp_path)))
    assert not result.ok and result.exit_code == 1 and result.output == b""
    assert result.console == (
        "#  Error in file ./plug_a.moos line:3\n"
        "#  Dangling #else\n"
        "#  (Included from file meta.moos)\n"
        "#  Aborting without writing the new file.\n"
    )
    (finding,) = [d for d in result.findings if d.code == "N003"]
    assert finding.span is not None
    assert (finding.span.file, finding.span.line) == (str(tmp_path / "plug_a.moos"), 3)
    assert [(s.file, s.line) for s in finding.span.chain] == [(str(tmp_path / "meta.moos"), 2)]


# ---- macro forms -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("macros", "expected"),
    [
        ({"X": "red"}, "red|red|red|RED|RED"),
        ({"X": ""}, "||d||D"),
        ({"X": "<defined>"}, "||d||D"),
        ({}, "$(X)|d|d|%(X)|D"),
    ],
)
def test_default_value_matrix(macros: dict[str, str], expected: str) -> None:
    line = "$(X)|$(X=d)|$(X:=d)|%(X)|%(X:=d)"
    assert expand_text(line, "t", macros, NsplugOptions(lenient=True)).lines == [expected]


def test_values_expand_recursively_and_upper_case_is_ascii_only() -> None:
    assert expand_line("$(A)", {"A": "x$(B)", "B": "y"}).text == "xy"
    assert expand_line("%(V)", {"V": "straße"}).text == "STRAßE"
    assert expand_line("$(X=a=b)", {}).text == "a=b"


def test_self_reference_hits_the_cap_and_counts_as_undefined() -> None:
    result = expand_text("p = $(P)", "t", {"P": "a$(P)"})
    assert result.lines == ["p = $(P)"]
    assert {"N001", "N014"} <= set(codes_of(result))


def test_comment_lines_never_warn_but_stay_unexpanded() -> None:
    result = expand_text("// uses $(X) and $(Y)", "t", {"X": "1"})
    assert result.lines == ["// uses $(X) and $(Y)"] and result.console == "" and result.findings == []


def test_runtime_macros_are_untouched() -> None:
    assert expand_text("v = $[XPOS] $(N)", "t", {"N": "1"}).lines == ["v = $[XPOS] 1"]


# ---- conditionals ----------------------------------------------------------------------------


def test_conjunction_of_undefined_macros_with_values_is_true() -> None:
    assert expand_text("#ifdef A x && B y\nyes\n#endif", "t", {}).lines == ["yes"]


def test_disjunction_and_conjunction_disagree_on_an_empty_macro() -> None:
    assert expand_text("#ifdef A\nyes\n#endif", "t", {"A": ""}).lines == []
    assert expand_text("#ifdef A && A\nyes\n#endif", "t", {"A": ""}).lines == ["yes"]


def test_ifndef_means_none_is_set_and_else_branches() -> None:
    text = "#ifndef A B\nnone\n#else\nsome\n#endif"
    assert expand_text(text, "t", {}).lines == ["none"]
    assert expand_text(text, "t", {"B": "1"}).lines == ["some"]
    assert expand_text("#ifndef\nx\n#endif", "t", {}).lines == []


def test_ifdef_value_may_name_another_macro() -> None:
    assert expand_text("#ifdef A B\nsame\n#endif", "t", {"A": "q", "B": "q"}).lines == ["same"]


def test_second_else_is_accepted_and_unclosed_ifdef_at_eof_is_not_an_error() -> None:
    result = expand_text("#ifdef A\na\n#else\nb\n#else\nc\n#endif\n#ifdef B\nd", "t", {"A": "1"})
    assert result.ok and result.lines == ["a"]
    assert "N004" in codes_of(result)


def test_conditional_stack_is_shared_across_includes(tmp_path: Path) -> None:
    write(tmp_path, "meta.moos", "#ifdef A\n#include closer.moos\nafter\n")
    write(tmp_path, "closer.moos", "inside\n#endif")
    result = expand_file("meta.moos", {}, NsplugOptions(cwd=str(tmp_path)))
    # A is undefined: the include is skipped, so nothing closes the #ifdef and nothing is output.
    assert result.ok and result.lines == []
    result = expand_file("meta.moos", {"A": "1"}, NsplugOptions(cwd=str(tmp_path)))
    assert result.lines == ["inside", "after", ""]
    assert "N004" in codes_of(result)


def test_mixed_logic_is_false_and_fatal_when_strict() -> None:
    text = "#ifdef A 1 || B 2 && C 3\nyes\n#endif"
    relaxed = expand_text(text, "t", {"A": "1"})
    assert relaxed.lines == [] and "Since strict==false" in relaxed.console and "N007" in codes_of(relaxed)
    strict = expand_text(text, "t", {"A": "1"}, NsplugOptions(strict=True))
    assert not strict.ok and strict.exit_code == 1


def test_directives_may_be_indented_with_tabs_and_unknown_ones_pass_through() -> None:
    result = expand_text("\t#ifdef\tA\n  yes\n #endif\n#undef A\n#BUTTON_FOUR = x", "t", {"A": "1"})
    assert result.lines == ["  yes", "#undef A", "#BUTTON_FOUR = x"]


def test_define_and_redefinition_warning(tmp_path: Path) -> None:
    write(tmp_path, "meta.moos", "#define   $(GREETING)   hello   world\n#include inc.moos\n$(GREETING) $(OTHER)\n")
    write(tmp_path, "inc.moos", "#define OTHER x\n#define GREETING bye\n")
    result = expand_file("meta.moos", {}, NsplugOptions(cwd=str(tmp_path)))
    assert result.lines[-2:] == ["bye x", ""]
    assert '\033[34mWarning: "GREETING" redefined from "hello world" to "bye". Line #2 in file: ./inc.moos' in result.console
    assert "N009" in codes_of(result)


# ---- includes --------------------------------------------------------------------------------


def test_includes_resolve_against_the_cwd_then_path_not_the_including_file(tmp_path: Path) -> None:
    write(tmp_path, "sub/meta.moos", "#include plug.moos\n")
    write(tmp_path, "sub/plug.moos", "in sub\n")
    write(tmp_path, "plugs/plug.moos", "in plugs\n")
    result = expand_file("sub/meta.moos", {}, NsplugOptions(cwd=str(tmp_path)))
    assert not result.ok and "N005" in codes_of(result)
    assert '#  The #include file "plug.moos" not found.' in result.console
    found = expand_file("sub/meta.moos", {}, NsplugOptions(cwd=str(tmp_path), paths=("plugs",)))
    assert found.lines == ["in plugs", "", ""]


def test_absolute_include_fails_and_chevron_include_silently_includes_nothing(tmp_path: Path) -> None:
    plug = write(tmp_path, "plug.moos", "x\n")
    absolute = expand_text(f"#include {plug}", "t", {}, NsplugOptions(cwd=str(tmp_path)))
    assert not absolute.ok and "absolute" in (absolute.findings[0].hint or "")
    chevron = expand_text("#include <plug.moos>\nafter", "t", {}, NsplugOptions(cwd=str(tmp_path)))
    assert chevron.ok and chevron.lines == ["after"] and "N010" in codes_of(chevron)


def test_quoted_and_macro_include_names(tmp_path: Path) -> None:
    write(tmp_path, "a b.moos", "spaced")
    write(tmp_path, "plug_x.moos", "macro")
    text = '#include "a b.moos"\n#include plug_$(V).moos'
    assert expand_text(text, "t", {"V": "x"}, NsplugOptions(cwd=str(tmp_path))).lines == ["spaced", "macro"]


def test_include_loop_stops_with_an_error(tmp_path: Path) -> None:
    write(tmp_path, "a.moos", "a\n#include b.moos\n")
    write(tmp_path, "b.moos", "b\n#include a.moos\n")
    result = expand_file("a.moos", {}, NsplugOptions(cwd=str(tmp_path)))
    assert not result.ok and result.exit_code == 1
    assert "N006" in codes_of(result)
    assert "#  A #include LOOP was detected - " in result.console
    assert result.console.endswith("#  Aborting without writing the new file.\n")


def test_a_guarded_self_include_terminates_as_in_nsplug(tmp_path: Path) -> None:
    write(tmp_path, "self.moos", "#ifndef ONCE\n#define ONCE\nfirst\n#include self.moos\n#endif\nend\n")
    result = expand_file("self.moos", {}, NsplugOptions(cwd=str(tmp_path)))
    assert result.ok, result.console
    assert result.lines == ["first", "end", "", "end", ""]


@pytest.mark.parametrize(
    "plug",
    [
        "#ifdef X\n#include p.moos\n#endif\n",  # the conditional stack grows on every round
        "#endif\n#ifdef X\n#include p.moos\n",  # closes the includer's #ifdef, reopens it: same state
    ],
)
def test_loops_through_conditionals_are_detected(tmp_path: Path, plug: str) -> None:
    write(tmp_path, "p.moos", plug)
    write(tmp_path, "meta.moos", "#ifdef X\n#include p.moos\n#endif\n")
    result = expand_file("meta.moos", {"X": "1"}, NsplugOptions(cwd=str(tmp_path)))
    assert not result.ok and "N006" in codes_of(result)


def test_unbounded_include_that_is_not_provably_a_loop_hits_the_depth_limit(tmp_path: Path) -> None:
    # Each round closes one conditional of its includer and opens two: never the same state.
    write(tmp_path, "p.moos", "#endif\n#ifdef X\n#ifdef X\n#include p.moos\n")
    write(tmp_path, "meta.moos", "#ifdef X\n#include p.moos\n")
    result = expand_file("meta.moos", {"X": "1"}, NsplugOptions(cwd=str(tmp_path)))
    assert not result.ok and codes_of(result)[-1] == "N013"
    assert result.console.count("(Included from file ./p.moos)") == 99


# ---- source map ------------------------------------------------------------------------------


def test_source_map_names_the_plug_file_line_and_include_chain(tmp_path: Path) -> None:
    write(tmp_path, "meta.moos", "top = 1\n#include plug_a.moos\nbottom = 2\n")
    write(tmp_path, "plug_a.moos", "// plug\n#include plug_b.moos\n")
    write(tmp_path, "plug_b.moos", "\n\nAppTick = $(TICK)\n")
    result = expand_file("meta.moos", {"TICK": "4"}, NsplugOptions(cwd=str(tmp_path)))
    index = result.lines.index("AppTick = 4") + 1
    origin = result.source_map.origin(index)
    assert (origin.file, origin.line) == (str(tmp_path / "plug_b.moos"), 3)
    assert [(s.file, s.line) for s in origin.chain] == [
        (str(tmp_path / "meta.moos"), 2),
        (str(tmp_path / "plug_a.moos"), 2),
    ]
    assert origin.macros == ("TICK",)
    bottom = result.source_map.origin(result.lines.index("bottom = 2") + 1)
    assert (bottom.file, bottom.line, bottom.chain) == (str(tmp_path / "meta.moos"), 3, ())
    assert len(result.source_map.origins) == len(result.lines)


def test_columns_map_through_a_macro_substitution() -> None:
    source = "name = $(VNAME), port = $(PORT)"
    result = expand_text(source, "meta.moos", {"VNAME": "alexander", "PORT": "9001"})
    out = result.lines[0]
    assert out == "name = alexander, port = 9001"
    origin = result.source_map.origin(1)
    # Every column of the value maps to the macro reference; text after it maps back verbatim.
    assert origin.source_col(out.index("alexander") + 1) == source.index("$(VNAME)") + 1
    assert origin.source_col(out.index("xander") + 1) == source.index("$(VNAME)") + 1
    assert origin.source_col(out.index("port") + 1) == source.index("port") + 1
    assert origin.source_col(out.index("9001") + 1) == source.index("$(PORT)") + 1
    span = result.source_map.span(1, out.index("port") + 1)
    assert (span.file, span.line, span.col, span.macros) == ("meta.moos", 1, source.index("port") + 1, ("VNAME", "PORT"))


# ---- findings --------------------------------------------------------------------------------


def test_undefined_macro_finding_points_at_the_reference() -> None:
    result = expand_text("x\n  speed = $(SPD)", "meta.bhv", {})
    (finding,) = result.findings
    assert finding.code == "N001" and finding.span is not None
    assert (finding.span.file, finding.span.line, finding.span.col) == ("meta.bhv", 2, 11)
    assert "whole line unexpanded" in finding.message and "SPD" in (finding.hint or "")


def test_unknown_directive_with_did_you_mean() -> None:
    result = expand_text("#inlcude plug.moos\n#ifdef(X)\n#elif A\n// #inlcude fine", "t", {})
    found = [(d.code, d.span.line if d.span else 0, d.hint) for d in result.findings]
    assert found[0][:2] == ("N002", 1) and "#include" in (found[0][2] or "")
    assert found[1][:2] == ("N002", 2) and "#ifdef" in (found[1][2] or "")
    assert found[2][:2] == ("N002", 3)
    assert len(found) == 3
    assert result.lines == ["#inlcude plug.moos", "#ifdef(X)", "#elif A", "// #inlcude fine"]


@pytest.mark.parametrize("directive", ["#else", "#endif", "#elseifdef A"])
def test_dangling_directives_are_fatal(directive: str) -> None:
    result = expand_text(f"a\n{directive}\nb", "t", {})
    assert not result.ok and codes_of(result) == ["N003"]


def test_elseifdef_after_else_is_dangling() -> None:
    result = expand_text("#ifdef A\n#else\n#elseifdef B\n#endif", "t", {})
    assert not result.ok and "N003" in codes_of(result)


def test_define_without_a_name_and_trailing_comments() -> None:
    assert "N008" in codes_of(expand_text("#define", "t", {}))
    commented = expand_text("#ifdef A 1 // only when 1\nyes\n#endif", "t", {"A": "1"})
    assert commented.lines == [] and "N011" in codes_of(commented)


def test_directive_inside_an_included_tag_section(tmp_path: Path) -> None:
    write(tmp_path, "plugs.moos", "<tag><a>\n#include other.moos\nkept\n")
    result = expand_text("#include plugs.moos <a>", "t", {}, NsplugOptions(cwd=str(tmp_path)))
    assert result.ok and result.lines == ["kept", ""] and "N016" in codes_of(result)


def test_every_nsplug_code_is_documented() -> None:
    n_codes = [c for name, c in CODES.items() if name.startswith("N")]
    assert len(n_codes) >= 15
    for code in n_codes:
        for section in ("What it detects", "Why it matters", "Example", "Fix"):
            assert section in code.doc, (code.code, section)


# ---- checker mode ----------------------------------------------------------------------------


def test_checker_mode_keeps_unknown_references_and_records_them(tmp_path: Path) -> None:
    text = "a = $(KNOWN) $(UNKNOWN)\n#include missing.moos\nb = %(KNOWN)"
    options = NsplugOptions(unknown_macros=True, strict=True, cwd=str(tmp_path))
    result = expand_text(text, "meta.moos", {"KNOWN": "k"}, options)
    assert result.lines == ["a = k $(UNKNOWN)", "b = K"]
    assert result.unknown_by_line == {1: ("UNKNOWN",)}
    assert {"N001", "N005"} <= set(codes_of(result))
    assert result.source_map.origin(2).line == 3  # the line after the failed include keeps its origin
    assert not result.ok  # nsplug itself would fail (missing include, and --strict)


# ---- queries ---------------------------------------------------------------------------------


def test_referenced_macros_follow_includes(tmp_path: Path) -> None:
    write(tmp_path, "meta.moos", "#ifdef XMODE SIM || HENRY\n#endif\n#ifndef Q\n#endif\n#define D 1\n$(A) %(B:=x)\n#include plug.moos\n")
    write(tmp_path, "plug.moos", "$(C=3) $(D)")
    assert referenced_macros(tmp_path / "meta.moos") == {"XMODE", "HENRY", "Q", "A", "B", "C", "D"}
    assert referenced_macros("x = $(ONLY)") == {"ONLY"}


def test_needs_expansion() -> None:
    assert not needs_expansion("ProcessConfig = pHelmIvP\n{\n  AppTick = 4 // $[X]\n}\n")
    assert needs_expansion("a = $(X)") and needs_expansion("  #include x") and needs_expansion("<tag>a")


# ---- property tests --------------------------------------------------------------------------

TOKENS = list("ab $%()=:#<>/\t\r\"|&") + [
    "#include", "#ifdef", "#else", "#endif", "#define", "<tag>", "#elseifdef", "#ifndef", "X", "\x00", "rand.moos", " p.moos", " q.moos <t>",
]
LINE_TEXT = st.lists(st.sampled_from(TOKENS), max_size=20).map("".join)
MACROS = st.dictionaries(st.sampled_from(["X", "a", "b", "XY", ""]), st.text(alphabet="ab$()X%=", max_size=8), max_size=4)


@pytest.fixture(scope="module")
def empty_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("nsplug-hypothesis")
    # Plugs for the random #include lines: one includes itself, one has tag sections.
    write(directory, "p.moos", "#ifdef X\n#include p.moos\n#endif\np $(X) %(a)\n#else\n")
    write(directory, "q.moos", "<tag><t>\n#include p.moos\nq $(b)\n<tag>u\n#endif")
    return directory


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(lines=st.lists(LINE_TEXT, max_size=12), macros=MACROS, lenient=st.booleans(), checker=st.booleans())
def test_random_text_never_raises(
    lines: list[str], macros: dict[str, str], lenient: bool, checker: bool, empty_dir: Path
) -> None:
    options = NsplugOptions(lenient=lenient, unknown_macros=checker, cwd=str(empty_dir))
    result = expand_text("\n".join(lines), "rand.moos", macros, options)
    assert len(result.source_map.origins) == len(result.lines)
    if result.ok:
        assert result.output == "".join(line + "\n" for line in result.lines).encode("utf-8", "surrogateescape")


PLAIN = st.text(alphabet=st.characters(blacklist_characters="$%#<\n", blacklist_categories=("Cs",)), max_size=30)


@given(st.lists(PLAIN, max_size=10))
def test_text_without_directives_or_macros_is_copied_unchanged(lines: list[str]) -> None:
    lines = [line for line in lines if not line.lstrip(" \t").startswith(("#", "<tag>"))]
    result = expand_text("\n".join(lines), "t", {})
    assert result.lines == (lines or [""]) and result.findings == []


NAMES = st.sampled_from(["A", "B", "VNAME", "PORT"])
VALUES = st.text(alphabet=st.characters(blacklist_characters="$%()\n", blacklist_categories=("Cs",)), max_size=6)


@given(st.lists(st.one_of(PLAIN, NAMES.map(lambda n: f"$({n})")), max_size=8),
       st.fixed_dictionaries({"A": VALUES, "B": VALUES, "VNAME": VALUES, "PORT": VALUES}))
def test_defined_macros_substitute_like_plain_text_replacement(pieces: list[str], values: dict[str, str]) -> None:
    # Oracle: with every referenced macro defined and values free of macro syntax, nsplug's
    # repeated passes amount to replacing each reference by its value once.
    pieces = [p.replace("(", "").replace(")", "") if not p.startswith("$(") else p for p in pieces]
    line = "".join(pieces)
    expected = "".join(values[p[2:-1]] if p.startswith("$(") else p for p in pieces)
    assert expand_line(line, values).text == (line if not line.strip(" \t\r\n") else expected)
    result = expand_text(line, "t", values)
    if not line.lstrip(" \t").startswith(("#", "<tag>")) and line.strip(" \t\r\n"):
        origin = result.source_map.origin(1)
        assert all(1 <= origin.source_col(c) <= len(line) + 1 for c in range(1, len(result.lines[0]) + 2))


# ---- the command line ------------------------------------------------------------------------


def test_cli_writes_the_file_and_reports_success(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path, "meta.moos", "Community = $(VNAME)\n")
    code, printed = run_cli(["meta.moos", "targ.moos", "VNAME=abe"], tmp_path, monkeypatch)
    assert code == 0 and printed == "...successfully completed\n"
    assert (tmp_path / "targ.moos").read_bytes() == b"Community = abe\n\n"
    # A second run without -f asks; Enter declines, the file stays, and the exit status is still 0.
    code, printed = run_cli(["meta.moos", "targ.moos", "VNAME=bob"], tmp_path, monkeypatch)
    assert code == 0 and "Replace? (y/N)" in printed and "will not be created" in printed
    assert (tmp_path / "targ.moos").read_bytes() == b"Community = abe\n\n"
    code, _ = run_cli(["meta.moos", "targ.moos", "VNAME=bob"], tmp_path, monkeypatch, stdin="y")
    assert (tmp_path / "targ.moos").read_bytes() == b"Community = bob\n\n"
    code, printed = run_cli(["meta.moos", "targ.moos", "-f", "VNAME=cy"], tmp_path, monkeypatch)
    assert code == 0 and printed == "" and (tmp_path / "targ.moos").read_bytes() == b"Community = cy\n\n"


def test_cli_argument_quirks(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path, "meta.moos", "#ifdef plugs\np defined\n#endif\n#ifdef --foo\nfoo defined\n#endif\n#include x.moos\n")
    write(tmp_path, "plugs/x.moos", "from plugs")
    code, _ = run_cli(["meta.moos", "targ.moos", "-f", "-p", "plugs", "--foo"], tmp_path, monkeypatch)
    assert code == 0
    assert (tmp_path / "targ.moos").read_text() == "p defined\nfoo defined\nfrom plugs\n\n"
    code, printed = run_cli(["-f", "meta.moos", "targ.moos"], tmp_path, monkeypatch)
    assert code == 1 and printed == "Aborted: An input file must be provided.\n"
    code, printed = run_cli(["meta.moos"], tmp_path, monkeypatch)
    assert code == 1 and printed == "Aborted: An output file must be provided\n"
    code, printed = run_cli(["nothere.moos", "out.moos"], tmp_path, monkeypatch)
    assert code == 1 and printed == "Aborted: nothere.moos cannot be opened. \n"
    assert not (tmp_path / "out.moos").exists()


def test_cli_terminal_strict_and_macro_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path, "meta.moos", "a = $(A)\nb = $(B)\n")
    write(tmp_path, "m.opf", "// macros\nA=x=1\nB = \"two\"\n")
    code, printed = run_cli(["meta.moos", "t.moos", "-t", "-f", "--macros=m.opf"], tmp_path, monkeypatch)
    assert code == 0 and printed == "a = x=1\nb = two\n\n" and not (tmp_path / "t.moos").exists()
    code, printed = run_cli(["meta.moos", "t.moos", "--strict", "A=1"], tmp_path, monkeypatch)
    assert code == 1 and "may contain an undefined macro on Line: 2" in printed
    assert not (tmp_path / "t.moos").exists()
    write(tmp_path, "bad.opf", "A=1\nB=\n")
    code, printed = run_cli(["meta.moos", "t.moos", "-t", "-f", "-l", "--macros=bad.opf"], tmp_path, monkeypatch)
    assert printed.startswith("Err in macro file around line 1Line:[B=]\n")


def test_cli_interactive_no_exits_1(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path, "meta.moos", "a = $(A)\n")
    code, printed = run_cli(["meta.moos", "t.moos", "-i", "-f"], tmp_path, monkeypatch, stdin="n")
    assert code == 1 and "Continue? [Y/n]" in printed and not (tmp_path / "t.moos").exists()
    code, _ = run_cli(["meta.moos", "t.moos", "-i", "-f"], tmp_path, monkeypatch, stdin="\n")
    assert code == 0 and (tmp_path / "t.moos").read_text() == "a = $(A)\n\n"


def test_cli_include_loop_exits_nonzero(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path, "loop.moos", "x\n#include loop.moos\n")
    code, printed = run_cli(["loop.moos", "out.moos", "-f"], tmp_path, monkeypatch)
    assert code == 1 and "LOOP" in printed and not (tmp_path / "out.moos").exists()


def test_cli_json_findings_on_stderr(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    write(tmp_path, "meta.moos", "#inlcude plug.moos\n")
    code, _ = run_cli(["meta.moos", "out.moos", "-f", "--json"], tmp_path, monkeypatch)
    assert code == 0
    assert '"code": "N002"' in capfd.readouterr().err
    assert os.path.exists(tmp_path / "out.moos")


def test_findings_columns_survive_tabs_and_skipped_typos_are_reported() -> None:
    result = expand_text("#ifdef\tA\t1 // c\n#inlcude x.moos\n#endif", "t", {})
    by_code = {d.code: d for d in result.findings}
    assert by_code["N011"].span is not None and by_code["N011"].span.col == 12
    assert by_code["N002"].span is not None and by_code["N002"].span.line == 2  # inside the skipped #ifdef
    assert result.lines == []
