"""Property tests: no input makes the parsers raise. Corpus files are mutated (lines deleted,
duplicated or swapped, random characters inserted, braces dropped) and every result must be an IR
plus diagnostics whose spans point at real lines of the input."""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path

from conftest import shared_path
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.diagnostics import Diagnostic
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.grammar.load import load_file
from ivpc.grammar.moos_parser import parse_moos
from ivpc.ir.models import BehaviorFile, MoosFile


@functools.cache
def _corpus(ext: str) -> list[str]:
    root = shared_path("corpus")
    files = sorted(p for p in root.rglob(f"*.{ext}") if "nsplug-expected" not in p.parts)
    # A spread of files keeps the strategy small and the shrinking useful.
    return [p.read_text(encoding="utf-8", errors="replace") for p in files[:: max(len(files) // 12, 1)]]


_PIECES = list("{}=#/\\\"',;:$()@~ \t\r\x00\u00a0é") + ["//", "\\\n"]


@st.composite
def mutated(draw: st.DrawFn, ext: str) -> str:
    texts = _corpus(ext)
    lines = texts[draw(st.integers(0, len(texts) - 1))].split("\n")
    for _ in range(draw(st.integers(0, 6))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "insert", "drop_brace", "garbage_line"]))
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "insert":
            col = draw(st.integers(0, len(lines[i])))
            chars = "".join(draw(st.lists(st.sampled_from(_PIECES), max_size=4)))
            lines[i] = lines[i][:col] + chars + lines[i][col:]
        elif op == "drop_brace":
            lines[i] = lines[i].replace("{", "", 1) if "{" in lines[i] else lines[i].replace("}", "", 1)
        else:
            lines.insert(i, draw(st.text(max_size=30)))
    return "\n".join(lines)


def _check_spans(text: str, diags: list[Diagnostic]) -> None:
    n_lines = text.count("\n") + 1
    for d in diags:
        assert d.span is not None, d
        assert 1 <= d.span.line <= n_lines, (d, n_lines)
        assert d.span.col >= 1


_SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_SETTINGS
@given(data=st.data())
def test_mutated_moos_files_never_raise(data: st.DataObject) -> None:
    text = data.draw(mutated("moos"))
    moos, diags = parse_moos(text, path="fuzz.moos")
    assert isinstance(moos, MoosFile)
    _check_spans(text, diags)


@_SETTINGS
@given(data=st.data())
def test_mutated_bhv_files_never_raise(data: st.DataObject) -> None:
    text = data.draw(mutated("bhv"))
    bhv, diags = parse_bhv(text, path="fuzz.bhv")
    assert isinstance(bhv, BehaviorFile)
    _check_spans(text, diags)


@settings(max_examples=300, deadline=None)
@given(text=st.text(max_size=300))
def test_arbitrary_text_never_raises(text: str) -> None:
    moos, mdiags = parse_moos(text, path="x.moos")
    bhv, bdiags = parse_bhv(text, path="x.bhv")
    assert isinstance(moos, MoosFile) and isinstance(bhv, BehaviorFile)
    _check_spans(text, mdiags)
    _check_spans(text, bdiags)


def test_corpus_mutation_helper_reads_real_files() -> None:
    # The property tests above are only meaningful if the corpus sample is real mission text.
    texts = _corpus("bhv")
    assert texts and any("Behavior" in t for t in texts)
    assert Path(shared_path("corpus")).is_dir()


_DIRECTIVE_LINES = ["#ifdef VNAME henry", "#else", "#endif", "#elseifdef VNAME x", "#include plug_missing.moos",
                    "#define X 3", "<tag><a>", "$(VNAME)", "%(VNAME)", "$(X:=1)", "#ifndef Y"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), ext=st.sampled_from(["moos", "bhv"]), macros=st.dictionaries(
    st.sampled_from(["VNAME", "X", "START_POS", "WARP"]), st.text(alphabet="abc12 ,:=", max_size=5), max_size=3))
def test_mutated_templates_through_nsplug_never_raise(data: st.DataObject, ext: str, macros: dict[str, str]) -> None:
    text = data.draw(mutated(ext))
    lines = text.split("\n")
    for _ in range(data.draw(st.integers(0, 4))):
        lines.insert(data.draw(st.integers(0, len(lines))), data.draw(st.sampled_from(_DIRECTIVE_LINES)))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"meta_fuzz.{ext}"
        path.write_text("\n".join(lines), encoding="utf-8", errors="surrogatepass")
        ir, diags = load_file(str(path), macros)
    if "\x00" in "\n".join(lines):
        # A NUL byte makes it a file that is not text: one P021 error at 1:1, nothing parsed.
        assert ir is None and [(d.code, d.span.line if d.span else 0) for d in diags] == [("P021", 1)]
        return
    assert isinstance(ir, MoosFile | BehaviorFile)
    for d in diags:
        assert d.span is not None and d.span.line >= 1 and d.span.col >= 1
