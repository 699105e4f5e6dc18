"""Hover, completion, definition, references, symbols, folding and links through the protocol, on
the example missions (Alpha: one vehicle; Berta: a fleet of templates, plug files and modes)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from lsprotocol import types

from ivpc.lsp.convert import to_uri
from lsp.session import ROOT, Session

pytestmark = pytest.mark.asyncio(loop_scope="module")

ALPHA = ROOT / "missions" / "alpha"


@pytest.fixture(scope="module")
def berta(mission_copy: Callable[[Path], Path]) -> Path:
    return mission_copy(ROOT / "missions" / "berta")


async def _hover(lsp: Session, uri: str, needle: str, offset: int = 0, occurrence: int = 0) -> str:
    result = await lsp.client.text_document_hover_async(types.HoverParams(
        text_document=lsp.doc(uri), position=lsp.position(uri, needle, offset, occurrence)))
    assert result is not None, f"no hover on {needle!r}"
    assert isinstance(result.contents, types.MarkupContent)
    return result.contents.value


async def _complete(lsp: Session, uri: str, position: types.Position) -> dict[str, types.CompletionItem]:
    result = await lsp.client.text_document_completion_async(types.CompletionParams(
        text_document=lsp.doc(uri), position=position))
    items = result.items if isinstance(result, types.CompletionList) else (result or [])
    return {item.label: item for item in items}


async def _definition(lsp: Session, uri: str, needle: str, offset: int = 0) -> list[tuple[str, int]]:
    result = await lsp.client.text_document_definition_async(types.DefinitionParams(
        text_document=lsp.doc(uri), position=lsp.position(uri, needle, offset)))
    locations = result if isinstance(result, list) else [result] if result else []
    return [(Path(loc.uri).name if hasattr(loc, "uri") else "", loc.range.start.line)  # type: ignore[union-attr]
            for loc in locations]


def _end_of(lsp: Session, uri: str, line: int) -> types.Position:
    return types.Position(line=line, character=len(lsp.texts[uri].split("\n")[line]))


# ---- hover --------------------------------------------------------------------------------------
async def test_hover_parameter_from_its_schema(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    text = await _hover(lsp, uri, "speed = 2.0", 2)
    assert text.startswith("**speed** · BHV_Waypoint")
    assert "value: " in text and "m/s" in text


async def test_hover_behavior_kind(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    assert (await _hover(lsp, uri, "BHV_Waypoint", 4)).startswith("**BHV_Waypoint** · behavior")


async def test_hover_variable_writers_and_readers(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    await lsp.wait(uri, "fast")
    text = await _hover(lsp, uri, "condition = RETURN", 13)
    written, read = text.split("Read by")
    assert "initialize RETURN = false" in written
    assert "behavior waypt_survey (endflag) = `true`" in written
    assert "behavior waypt_return (condition)" in read


async def test_hover_rule_code_explains_it(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    version = lsp.change(uri, lsp.texts[uri].replace("condition = RETURN = false",
                                                     "condition = RETURN = false  // ivpc: ignore[S205]"))
    await lsp.wait(uri, "fast", version)
    text = await _hover(lsp, uri, "S205", 1)
    assert text.startswith("# S205:")
    assert "## Fix" in text


async def test_hover_macro_value_per_vehicle(lsp: Session, berta: Path) -> None:
    uri = lsp.open(berta / "meta_vehicle.moos")
    await lsp.wait(uri, "fast")
    text = await _hover(lsp, uri, "$(VNAME)", 3)
    assert "| henry | `henry` |" in text and "| gilda | `gilda` |" in text


async def test_hover_mode_value_witness(lsp: Session, berta: Path) -> None:
    uri = lsp.open(berta / "meta_vehicle.bhv")
    await lsp.wait(uri, "complete")
    text = await _hover(lsp, uri, "MODE==LOITERING", 8)
    assert text.startswith("**MODE = ACTIVE:LOITERING** · mode value")
    witness = text.split("Reached, for example, when:")[1]
    assert "DEPLOY = true" in witness and "LOITER = true" in witness
    assert "set at meta_vehicle.bhv:36" in text


# ---- completion -----------------------------------------------------------------------------------
async def test_complete_parameters_not_yet_set(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    line = lsp.position(uri, "point = 0,0").line
    version = lsp.edit(uri, lambda lines: [*lines[:line + 1], "  ", *lines[line + 1:]])
    await lsp.wait(uri, "fast", version)
    items = await _complete(lsp, uri, types.Position(line=line + 1, character=2))
    assert {"lead", "lead_damper", "repeat"} <= set(items)
    assert not {"speed", "point"} & set(items)  # already set in this block
    assert "capture_radius" not in items  # set as `radius`, one of its names
    assert "condition" in items  # repeatable
    assert items["lead"].insert_text == "lead = "


async def test_complete_behavior_kinds_and_apps(lsp: Session, berta: Path) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    version = lsp.change(uri, lsp.texts[uri] + "\nBehavior = ")
    await lsp.wait(uri, "fast", version)
    last = len(lsp.texts[uri].split("\n")) - 1
    items = await _complete(lsp, uri, _end_of(lsp, uri, last))
    assert {"BHV_Waypoint", "BHV_Loiter", "BHV_AvoidCollision"} <= set(items)
    moos = lsp.open(berta / "meta_vehicle.moos")
    version = lsp.change(moos, lsp.texts[moos] + "\nProcessConfig = ")
    await lsp.wait(moos, "fast", version)
    last = len(lsp.texts[moos].split("\n")) - 1
    assert {"pHelmIvP", "uSimMarine", "pMarinePID"} <= set(await _complete(lsp, moos, _end_of(lsp, moos, last)))
    line = lsp.position(moos, "Run = pShare").line
    version = lsp.edit(moos, lambda lines: [*lines[:line + 1], "  Run = ", *lines[line + 1:]])
    await lsp.wait(moos, "fast", version)
    assert {"pHelmIvP", "uSimMarine"} <= set(await _complete(lsp, moos, _end_of(lsp, moos, line + 1)))


async def test_complete_variables_in_conditions_and_flags(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    line = lsp.position(uri, "point = 0,0").line
    version = lsp.edit(uri, lambda lines: [*lines[:line + 1], "  condition = ", "  endflag = ", *lines[line + 1:]])
    await lsp.wait(uri, "fast", version)
    for row in (line + 1, line + 2):
        items = await _complete(lsp, uri, _end_of(lsp, uri, row))
        assert {"DEPLOY", "RETURN"} <= set(items)
        assert items["RETURN"].kind == types.CompletionItemKind.Variable


async def test_complete_value_words_from_the_schema(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    line = lsp.position(uri, "point = 0,0").line
    version = lsp.edit(uri, lambda lines: [*lines[:line + 1], "  capture_line = ", "  repeat = ", *lines[line + 1:]])
    await lsp.wait(uri, "fast", version)
    assert {"true", "false", "absolute"} <= set(await _complete(lsp, uri, _end_of(lsp, uri, line + 1)))
    assert "forever" in await _complete(lsp, uri, _end_of(lsp, uri, line + 2))


async def test_complete_mode_values_and_macros(lsp: Session, berta: Path) -> None:
    uri = lsp.open(berta / "meta_vehicle.bhv")
    line = lsp.position(uri, "condition = MODE==LOITERING").line
    version = lsp.edit(uri, lambda lines: [*lines[:line + 1], "  condition = MODE == ", "  speed = $(",
                                           *lines[line + 1:]])
    await lsp.wait(uri, "fast", version)
    items = await _complete(lsp, uri, _end_of(lsp, uri, line + 1))
    assert {"ACTIVE", "INACTIVE", "ACTIVE:LOITERING", "ACTIVE:RETURNING", "ACTIVE:STATION-KEEPING"} <= set(items)
    edit = items["ACTIVE:LOITERING"].text_edit
    assert isinstance(edit, types.TextEdit) and edit.new_text == "ACTIVE:LOITERING"
    macros = await _complete(lsp, uri, _end_of(lsp, uri, line + 2))
    assert {"VNAME", "LOITER_POS", "START_POS"} <= set(macros)
    assert "henry: x=125,y=-50" in (macros["LOITER_POS"].detail or "")
    edit = macros["VNAME"].text_edit
    assert isinstance(edit, types.TextEdit) and edit.new_text == "VNAME)"


# ---- definition, references, links ------------------------------------------------------------------
async def test_definition_of_includes_behavior_files_and_macros(lsp: Session, berta: Path) -> None:
    moos = lsp.open(berta / "meta_vehicle.moos")
    await lsp.wait(moos, "fast")
    assert await _definition(lsp, moos, "plug_pShare.moos", 3) == [("plug_pShare.moos", 0)]
    plug = lsp.open(berta / "plug_pHelmIvP.moos")
    await lsp.wait(plug, "fast")
    # `Behaviors = targ_$(VNAME).bhv`: the generated file is made from the folder's meta_vehicle.bhv.
    assert await _definition(lsp, plug, "targ_$(VNAME)", 2) == [("meta_vehicle.bhv", 0)]
    bhv = lsp.open(berta / "meta_vehicle.bhv")
    await lsp.wait(bhv, "fast")
    fleet_lines = (berta / "fleet.toml").read_text().split("\n")
    expected = [("fleet.toml", i) for i, text in enumerate(fleet_lines) if text.startswith("LOITER_POS")]
    assert len(expected) == 2
    assert await _definition(lsp, bhv, "$(LOITER_POS)", 3) == expected


async def test_definition_of_variables_and_mode_values(lsp: Session, berta: Path) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    await lsp.wait(uri, "fast")
    writers = await _definition(lsp, uri, "condition = RETURN = false", 13)
    # initialize, the two endflags, and pMarineViewer's buttons in alpha.moos
    assert sorted(writers) == [("alpha.bhv", 13), ("alpha.bhv", 22), ("alpha.bhv", 42),
                               ("alpha.moos", 125), ("alpha.moos", 126)]
    bhv = lsp.open(berta / "meta_vehicle.bhv")
    await lsp.wait(bhv, "fast")
    assert await _definition(lsp, bhv, "MODE==LOITERING", 8) == [("meta_vehicle.bhv", 35)]


async def test_references_of_a_variable(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    await lsp.wait(uri, "fast")
    result = await lsp.client.text_document_references_async(types.ReferenceParams(
        text_document=lsp.doc(uri), position=lsp.position(uri, "DEPLOY = true", 1),
        context=types.ReferenceContext(include_declaration=True)))
    lines = sorted(loc.range.start.line for loc in result or [] if loc.uri == uri)
    assert lines == [12, 21, 40, 43]  # initialize, two conditions, one endflag
    reads = await lsp.client.text_document_references_async(types.ReferenceParams(
        text_document=lsp.doc(uri), position=lsp.position(uri, "DEPLOY = true", 1),
        context=types.ReferenceContext(include_declaration=False)))
    assert sorted(loc.range.start.line for loc in reads or []) == [21, 40]


async def test_document_links(lsp: Session, berta: Path) -> None:
    moos = lsp.open(berta / "meta_vehicle.moos")
    await lsp.wait(moos, "fast")
    links = await lsp.client.text_document_document_link_async(types.DocumentLinkParams(text_document=lsp.doc(moos)))
    targets = sorted(Path(link.target or "").name for link in links or [])
    assert targets == sorted(["plug_origin_warp.moos", "plug_uSimMarine.moos", "plug_pLogger.moos",
                              "plug_pNodeReporter.moos", "plug_pMarinePID.moos", "plug_pHelmIvP.moos",
                              "plug_pBasicContactMgr.moos", "plug_pShare.moos"])
    plug = lsp.open(berta / "plug_pHelmIvP.moos")
    links = await lsp.client.text_document_document_link_async(types.DocumentLinkParams(text_document=lsp.doc(plug)))
    assert [Path(link.target or "").name for link in links or []] == ["meta_vehicle.bhv"]


# ---- symbols and folding ----------------------------------------------------------------------------------
async def test_document_symbols(lsp: Session, berta: Path) -> None:
    uri = lsp.open(berta / "meta_vehicle.bhv")
    await lsp.wait(uri, "fast")
    symbols = await lsp.client.text_document_document_symbol_async(
        types.DocumentSymbolParams(text_document=lsp.doc(uri)))
    names = [(s.name, s.range.start.line) for s in symbols or [] if isinstance(s, types.DocumentSymbol)]
    assert names[:5] == [("MODE = ACTIVE", 21), ("MODE = ACTIVE:STATION-KEEPING", 25),
                         ("MODE = ACTIVE:RETURNING", 30), ("MODE = ACTIVE:LOITERING", 35), ("loiter", 41)]
    plug = lsp.open(berta / "plug_pHelmIvP.moos")
    await lsp.wait(plug, "fast")
    symbols = await lsp.client.text_document_document_symbol_async(
        types.DocumentSymbolParams(text_document=lsp.doc(plug)))
    assert [(s.name, s.range.start.line, s.range.end.line) for s in symbols or []
            if isinstance(s, types.DocumentSymbol)] == [("pHelmIvP", 3, 12)]


async def test_folding_ranges(lsp: Session) -> None:
    uri = lsp.open(ALPHA / "alpha.bhv")
    await lsp.wait(uri, "fast")
    ranges = await lsp.client.text_document_folding_range_async(types.FoldingRangeParams(text_document=lsp.doc(uri)))
    spans = [(r.start_line, r.end_line) for r in ranges or []]
    assert (16, 32) in spans and (35, 49) in spans


async def test_server_ignores_other_files(lsp: Session) -> None:
    readme = ALPHA / "README.md"
    uri = lsp.open(readme)
    result = await lsp.client.text_document_hover_async(types.HoverParams(
        text_document=lsp.doc(uri), position=types.Position(line=0, character=1)))
    assert result is None
    assert to_uri(str(readme)) not in lsp.client.diagnostics
