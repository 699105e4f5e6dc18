"""Stem + patch (nspatch's rules, ivpc.grammar.nspatch): what a suite's patch files do to a stem."""

from __future__ import annotations

from ivpc.grammar.nspatch import apply_patch, read_patch

STEM_MOOS = """ServerPort = 9000
Community  = alpha

ProcessConfig = ANTLER
{
  Run = MOOSDB    @ NewConsole = false
  Run = pHelmIvP  @ NewConsole = false
}

ProcessConfig = uSimMarine
{
  AppTick  = 10
  START_X  = 0
  START_Y  = 0
}
"""


def patched(stem: str, patch: str, kind: str = "moos") -> str:
    return apply_patch(stem, [read_patch(patch, kind)])


def test_a_patch_line_replaces_the_parameter_in_its_block_keeping_the_indentation() -> None:
    out = patched(STEM_MOOS, "uSimMarine::START_X = 50\nuSimMarine::start_heading = 90\n")
    assert "  START_X = 50\n" in out and "START_X  = 0" not in out
    assert "  start_heading = 90\n}" in out  # a new parameter is appended to the block
    assert "START_Y  = 0" in out


def test_a_whole_block_replaces_the_stems_block_and_a_new_one_is_appended() -> None:
    out = patched(STEM_MOOS, "ProcessConfig = uSimMarine\n{\n  START_X = 7\n}\nProcessConfig = pMissionEval\n{\n"
                             "  lead_condition = DONE = true\n}\n")
    assert "START_Y" not in out and "START_X = 7" in out
    assert out.rstrip().endswith("ProcessConfig = pMissionEval\n{\n  lead_condition = DONE = true\n}")


def test_top_level_lines_and_antler_run_lines() -> None:
    out = patched(STEM_MOOS, "Community = bravo\nANTLER::Run = pHelmIvP @ NewConsole = true\n"
                             "ANTLER::Run = pMissionEval @ NewConsole = false\n")
    assert "Community = bravo" in out and "alpha" not in out
    assert "  Run = pHelmIvP @ NewConsole = true" in out
    assert "Run = MOOSDB    @ NewConsole = false" in out
    assert "  Run = pMissionEval @ NewConsole = false\n}" in out


STEM_BHV = """initialize DEPLOY = false
initialize RETURN = false

Behavior = BHV_Waypoint
{
  name   = survey
  speed  = 2.0
  points = 0,0 : 10,10
}

Behavior = BHV_Waypoint
{
  name   = back
  speed  = 1.0
}
"""


def test_behaviors_are_patched_by_type_and_name() -> None:
    out = patched(STEM_BHV, "BHV_Waypoint@back::speed = 3\ninitialize RETURN = true\ninitialize LEG = one\n", "bhv")
    survey, back = out.split("name   = survey")[1].split("name   = back")
    assert "speed  = 2.0" in survey and "speed = 3" in back
    assert "initialize RETURN = true" in out and "initialize RETURN = false" not in out
    assert out.startswith("initialize LEG = one")


def test_patches_apply_in_turn_and_no_patch_keeps_the_stem() -> None:
    first, second = read_patch("uSimMarine::START_X = 1\n", "moos"), read_patch("uSimMarine::START_X = 2\n", "moos")
    assert "START_X = 2" in apply_patch(STEM_MOOS, [first, second])
    assert apply_patch(STEM_MOOS, []) == STEM_MOOS
