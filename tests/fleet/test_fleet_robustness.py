"""Errors are values: no fleet file and no launch script makes ivpc targ raise (random scripts are
traced under bash, contained: `cd ..`, `exit`, broken syntax and all)."""

from __future__ import annotations

import functools
import shutil
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from ivpc.commands.nsplug import run as nsplug
from ivpc.fleet.checks import check_fleet
from ivpc.fleet.launch import dump_toml
from ivpc.fleet.launch import translate as _translate
from ivpc.fleet.model import load_fleet

SHELL_PIECES = st.sampled_from(
    [
        "X=1", "Y=$X", "Z=${X:-a}", "$(( X + ", "))", "$(", ")", "${", "}", "'", '"', "\\", "\n", ";", "&&",
        "||", "|", "&", "if", "then", "fi", "else", "for", "in", "do", "done", "while", "case", "esac", "{",
        "(", "f()", "source", "nsplug", "a.moos", "targ_$X.moos", "-f", "V=$Y", "`", "#", "[", "]", "=", "-z",
        "cd", "..", "exit", "$1", "$@", "${X#*}", "${X//a/b}", "((X++))", "for ((i=0;i<3;i++))", " ",
    ]
)

# `ivpc nsplug` in this process for the trace's nsplug stand-in, as the commands pass it
translate = functools.partial(_translate, nsplug=nsplug)



@pytest.mark.skipif(shutil.which("bash") is None, reason="the trace runs launch scripts under bash")
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pieces=st.lists(SHELL_PIECES, max_size=40))
@example(pieces=["$(", "${X#*}"])
@example(pieces=["nsplug", "a.moos", "targ_$X.moos", "-f", "V=$Y", ";", "cd", "..", ";", "exit"])
def test_any_launch_script_translates_without_raising(tmp_path: Path, pieces: list[str]) -> None:
    (tmp_path / "a.moos").write_text("v = $(V)\n")
    script = tmp_path / "launch.sh"
    script.write_text(" ".join(pieces))
    translation = translate(str(script), time_limit=5)
    if translation.fleet is not None:
        tomllib.loads(translation.toml)  # what it writes is always valid TOML
        assert translation.mismatches == []


VALUES = st.recursive(
    st.one_of(st.text(max_size=8), st.integers(), st.booleans(), st.floats(allow_nan=False, allow_infinity=False)),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=8), inner, max_size=3)),
    max_leaves=12,
)
KEYS = st.sampled_from(["version", "fleet", "nsplug", "macros", "ports", "vehicle", "vehicles", "shoreside", "files", "x"])


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.dictionaries(KEYS, VALUES, max_size=5))
def test_any_fleet_file_loads_or_reports(tmp_path: Path, data: dict[str, object]) -> None:
    path = tmp_path / "fleet.toml"
    try:
        path.write_text(dump_toml(data))  # type: ignore[arg-type]
    except (TypeError, UnicodeEncodeError):
        return  # not representable as TOML by our writer (floats): nothing to test
    loaded, diags = load_fleet(str(path))
    if loaded is None:
        assert diags and all(d.code in ("F001", "F002") for d in diags)
    else:
        check_fleet(loaded)
