"""The launch-script reader expands words as bash does: random scripts, bash as the oracle.

Each generated script assigns variables (literals, references, defaults, arithmetic, quoting)
and ends with an nsplug command; bash runs it with `nsplug` defined as a function that prints its
arguments, and the reader must find exactly those arguments.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.fleet.shell import run_script

pytestmark = pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash as the oracle")

LITERAL = st.text(alphabet="abcXYZ019,.:=-_/", min_size=0, max_size=6)
NAMES = ["A", "B", "C"]


@st.composite
def word(draw: st.DrawFn, defined: list[str]) -> str:
    parts = []
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        kind = draw(
            st.sampled_from(["lit", "ref", "brace", "default", "alt", "arith", "space", "strip", "case", "dirname"])
        )
        name = draw(st.sampled_from(NAMES))
        if kind == "lit":
            parts.append(draw(LITERAL))
        elif kind == "ref" and name in defined:
            parts.append(f"${name}")
        elif kind == "brace":
            parts.append(f"${{{name}}}")
        elif kind == "default":
            parts.append(f"${{{name}:-{draw(LITERAL).replace('}', '')}}}")
        elif kind == "alt":
            parts.append(f"${{{name}:+{draw(LITERAL)}}}")
        elif kind == "arith":
            parts.append(f"$((N*{draw(st.integers(min_value=-5, max_value=5))}+7/2))")
        elif kind == "space":
            parts.append(" ")
        elif kind == "strip":
            op = draw(st.sampled_from(["#", "##", "%", "%%"]))
            pattern = draw(st.sampled_from(["*,", ",*", "a*", "*=", "x", "*"]))
            parts.append(f"${{{name}{op}{pattern}}}")
        elif kind == "case":
            parts.append(f"${{{name}{draw(st.sampled_from([',,', '^^']))}}}")
        elif kind == "dirname":
            parts.append(f"$(dirname /a/b{draw(st.sampled_from(['', '/c', '/c/']))})")
    text = "".join(parts)
    quoting = draw(st.sampled_from(["none", "double", "single-literal"]))
    if quoting == "double":
        return f'"{text}"'
    if quoting == "single-literal":
        return "'" + text.replace("'", "") + "'"
    escape = "$(" not in text and draw(st.booleans())  # a backslash-space inside $( ) is another command
    return text.replace(" ", "\\ ") if escape else text


@st.composite
def script(draw: st.DrawFn) -> str:
    lines = [f"N={draw(st.integers(min_value=-3, max_value=9))}"]
    defined: list[str] = []
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        name = draw(st.sampled_from(NAMES))
        lines.append(f"{name}={draw(word(defined))}")
        defined.append(name)
    args = " ".join(f"M{i}={draw(word(defined))}" for i in range(draw(st.integers(min_value=1, max_value=3))))
    unquoted = draw(st.sampled_from(NAMES))
    if draw(st.booleans()):  # one nsplug per loop item, the item in the output name
        items = " ".join(draw(st.lists(st.sampled_from(["abe", "ben", "$A", '"$B"']), min_size=1, max_size=3)))
        lines.append(f"for V in {items}; do")
        lines.append(f"  nsplug in.moos targ_$V.moos -f VNAME=$V {args} ${unquoted}")
        lines.append("done")
    else:
        lines.append(f"nsplug in.moos out.moos -f {args} ${unquoted}")
    return "\n".join(lines) + "\n"


def _bash_args(text: str, folder: Path) -> list[str]:
    prelude = "nsplug() { for a in \"$@\"; do printf '%s\\0' \"$a\"; done; printf '<end>\\0'; }\n"
    done = subprocess.run(["bash", "-c", prelude + text], cwd=folder, capture_output=True, timeout=30, env={})
    assert done.returncode == 0, done.stderr
    return done.stdout.decode().split("\0")[:-1]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=script())
def test_reader_expands_words_as_bash_does(tmp_path: Path, text: str) -> None:
    _assert_nsplug_args_as_bash(tmp_path, text)


def _assert_nsplug_args_as_bash(tmp_path: Path, text: str) -> None:
    path = tmp_path / "launch.sh"
    path.write_text(text)
    calls = run_script(str(path)).calls
    ours = [word for call in calls for word in (*call.words, "<end>")]
    assert ours == _bash_args(text, tmp_path), text


CASE_WORDS = st.sampled_from(["abe", "ben", "a*", '""', "$A", '"$A"', '"x y"', "'a*'"])
CASE_PATTERNS = st.sampled_from(["abe", "a*", '"a*"', "'a*'", "a\\*", "*", "?en", "[ab]*", "$A", '"$A"', "ben|abe", "x*"])


@st.composite
def case_script(draw: st.DrawFn) -> str:
    lines = [f"A={draw(st.sampled_from(['abe', 'a*', 'ben', '']))}", f"case {draw(CASE_WORDS)} in"]
    for k, pattern in enumerate(draw(st.lists(CASE_PATTERNS, min_size=1, max_size=4))):
        lines.append(f"  {pattern}) V=arm{k} ;;")
    lines += ["esac", "nsplug in.moos out.moos -f V=${V:-none}"]
    return "\n".join(lines) + "\n"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=case_script())
def test_case_statement_picks_the_arm_bash_picks(tmp_path: Path, text: str) -> None:
    _assert_nsplug_args_as_bash(tmp_path, text)


@st.composite
def while_script(draw: st.DrawFn) -> str:
    start, stop = draw(st.integers(-3, 5)), draw(st.integers(-3, 8))
    step = draw(st.integers(1, 3))
    keyword, test = draw(st.sampled_from([("while", "-lt"), ("while", "-le"), ("until", "-ge"), ("until", "-gt")]))
    return (
        f"I={start}\n{keyword} [ $I {test} {stop} ]; do\n"
        f"  nsplug in.moos targ_$I.moos -f VNAME=v$I\n  I=$((I + {step}))\ndone\n"
        "nsplug in.moos last.moos -f LAST=$I\n"
    )


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=while_script())
def test_while_and_until_loops_run_as_bash_runs_them(tmp_path: Path, text: str) -> None:
    _assert_nsplug_args_as_bash(tmp_path, text)
