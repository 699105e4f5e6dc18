from __future__ import annotations

from pathlib import Path

from ivpc.checker.config import find_config
from ivpc.checker.suppress import apply_suppressions
from ivpc.diagnostics import Code, Severity
from ivpc.ir.span import Span

RULE_A = Code("T901", Severity.WARNING, "demo A")
RULE_B = Code("T902", Severity.WARNING, "demo B")


def _file(tmp_path: Path, text: str) -> str:
    p = tmp_path / "m.bhv"
    p.write_text(text)
    return str(p)


def test_same_line_and_line_above(tmp_path: Path) -> None:
    f = _file(tmp_path, "a = 1   // ivpc: ignore[T901]\n// ivpc: ignore[T902]\nb = 2\nc = 3\n")
    diags = [RULE_A("x", Span(file=f, line=1)), RULE_B("y", Span(file=f, line=3)), RULE_B("z", Span(file=f, line=4))]
    kept = apply_suppressions(diags, [f])
    assert [(d.code, d.span.line if d.span else 0) for d in kept] == [("T902", 4)]


def test_wrong_code_is_kept_and_unused_suppression_reported(tmp_path: Path) -> None:
    f = _file(tmp_path, "a = 1   // ivpc: ignore[T902]\n")
    kept = apply_suppressions([RULE_A("x", Span(file=f, line=1))], [f])
    assert sorted(d.code for d in kept) == ["C002", "T901"]


def test_ignore_file_and_prefix(tmp_path: Path) -> None:
    f = _file(tmp_path, "// ivpc: ignore-file[T90]\na = 1\n")
    kept = apply_suppressions([RULE_A("x", Span(file=f, line=2)), RULE_B("y", Span(file=f, line=2))], [f])
    assert kept == []


def test_config_from_ivpc_toml_and_pyproject(tmp_path: Path) -> None:
    (tmp_path / "pyproject.toml").write_text('[tool.ivpc]\ndisable = ["M0"]\n[tool.ivpc.vehicles.henry]\nVNAME = "henry"\n')
    sub = tmp_path / "mission"
    sub.mkdir()
    config, diags = find_config(str(sub))
    assert diags == [] and config.vehicles == {"henry": {"VNAME": "henry"}}
    assert not config.is_enabled("M003") and config.is_enabled("S001")
    (sub / "ivpc.toml").write_text('fail-on = "warning"\nexternal = ["DEPLOY_ALL"]\n')
    config, _ = find_config(str(sub / "x.bhv"))
    assert config.fail_on == Severity.WARNING and config.external == ("DEPLOY_ALL",)


def test_bad_config_is_a_diagnostic_with_line(tmp_path: Path) -> None:
    (tmp_path / "ivpc.toml").write_text('external = []\ndisabel = ["M007"]\n')
    _, diags = find_config(str(tmp_path))
    assert [d.code for d in diags] == ["C001"]
    assert diags[0].span is not None and diags[0].span.line == 2 and "disabel" in diags[0].message
