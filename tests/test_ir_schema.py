"""`ivpc parse --schema` exports the IR's JSON schema, and `ivpc parse --json` output conforms to it.
Also the command's contract: exit codes 0/1/2 and never a traceback."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
from conftest import shared_path

from ivpc.cli import main


def _run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(["parse", *args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def schema() -> dict[str, object]:
    from ivpc.commands.parse import schema as make_schema

    return make_schema()


def test_schema_command_prints_a_valid_json_schema(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "--schema")
    assert code == 0
    printed = json.loads(out)
    jsonschema.Draft202012Validator.check_schema(printed)
    defs = printed["$defs"]
    for model in ("MoosFile", "BehaviorFile", "Behavior", "Param", "ProcessConfig", "ModeEntry", "Domain", "Mission"):
        assert model in defs, model
    assert {"name", "value", "span", "value_span"} <= set(defs["Param"]["properties"])


@pytest.mark.parametrize(
    ("rel", "defines"),
    [
        ("moos-ivp-minicourse/lab_henry_gilda_baseline/meta_vehicle.bhv", ["-D", "VNAME=henry"]),
        ("moos-ivp-minicourse/lab_henry_gilda_baseline/meta_vehicle.moos", ["-D", "VNAME=henry", "--mission"]),
        ("moos-ivp-minicourse/s4_alpha/alpha.moos", ["--mission"]),
        ("language-server-examples/all_behaviors.bhv", []),
    ],
)
def test_json_output_validates_against_the_schema(
    capsys: pytest.CaptureFixture[str], schema: dict[str, object], rel: str, defines: list[str]
) -> None:
    code, out, _ = _run(capsys, str(shared_path("corpus", rel)), "--json", *defines)
    assert code in (0, 1)
    document = json.loads(out)
    jsonschema.validate(document, schema, cls=jsonschema.Draft202012Validator)
    assert document["kind"] in ("moos", "bhv", "mission")


def test_schema_rejects_a_broken_document(schema: dict[str, object]) -> None:
    # The schema must say something: a Param without its span is not valid output.
    broken = {"kind": "bhv", "bhv": {"path": "x", "behaviors": [{"type": "BHV_X", "span": {"file": "x", "line": 1},
                                                                  "params": [{"name": "a", "value": "b"}]}]}}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(broken, schema, cls=jsonschema.Draft202012Validator)


def test_exit_codes(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    good = tmp_path / "good.bhv"
    good.write_text("initialize DEPLOY = false\nBehavior = BHV_Loiter\n{\n  name = a\n}\n")
    bad = tmp_path / "bad.bhv"
    bad.write_text("Behavior = BHV_Loiter\n  name = a\n}\n")
    assert _run(capsys, str(good))[0] == 0
    code, out, _ = _run(capsys, str(bad))
    assert code == 1 and "P054" in out and "bad.bhv:1:1" in out
    assert _run(capsys, str(tmp_path / "missing.bhv"))[0] == 2
    assert _run(capsys, str(tmp_path))[0] == 2  # a directory
    assert _run(capsys)[0] == 2
    assert _run(capsys, str(good), "-D", "NOEQUALS")[0] == 2


def test_error_shows_a_caret_under_the_original_column(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.moos"
    bad.write_text("ProcessConfig = pHelmIvP {\n  AppTick = 4\n}\n")
    code, out, _ = _run(capsys, str(bad))
    assert code == 1
    lines = out.splitlines()
    i = next(n for n, line in enumerate(lines) if "ProcessConfig = pHelmIvP {" in line and "|" in line)
    caret = lines[i + 1]
    source_col = lines[i].index("{")
    assert caret.index("^") == source_col


@pytest.mark.parametrize("content", [b"", b"\x00\xff\xfe{{{}}}\n", b"Behavior = \n" * 3, b"\n\n\n", "é{//}".encode()])
def test_odd_files_never_print_a_traceback(tmp_path: Path, content: bytes) -> None:
    for name in ("x.bhv", "x.moos"):
        path = tmp_path / name
        path.write_bytes(content)
        for extra in ([], ["--json"]):
            p = subprocess.run(
                [sys.executable, "-m", "ivpc", "parse", str(path), *extra], capture_output=True, text=True
            )
            assert p.returncode in (0, 1), p.stderr
            assert "Traceback" not in p.stderr and "internal error" not in p.stderr
