"""Checker configuration: `ivpc.toml` next to the mission, or `[tool.ivpc]` in a pyproject.toml.

The nearest file found walking up from the checked path wins (ivpc.toml before pyproject.toml in
the same folder). Keys (all optional; `-` and `_` are interchangeable):

    include-paths = ["plugs"]        # extra nsplug include folders (like nsplug -p)
    defines = { WARP = "1" }         # macros for every expansion
    external = ["DEPLOY_ALL"]        # variables written from outside the mission
    disable = ["M007"]               # codes (or prefixes such as "M0") never reported
    enable = ["M050"]                # opt-in codes
    severity = { S012 = "warning" }  # severity overrides
    fail-on = "warning"              # exit 1 on warnings too
    z3-rlimit = 10000000             # per-query Z3 resource limit of the semantic checks
    z3-timeout-ms = 600000           # wall-clock guard per query (the rlimit decides first)

    [vehicles.henry]                 # each vehicle's defines; each vehicle is checked
    VNAME = "henry"

    [[test.cases]]                   # `ivpc test`: the cases of a self-grading suite (docs/test.md)
    mission = "alpha.moos"           # a .moos or a launch script, relative to this file
    patches = ["fast.xmoos"]         # .xmoos / .xbhv overlays applied to the stem (nspatch)
    expect = "fail"                  # the grade the case must get (default pass)
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ivpc import sources
from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.ir.span import Span

BAD_CONFIG = Code(
    "C001",
    Severity.ERROR,
    "invalid ivpc configuration",
    doc="""\
## What it detects
An `ivpc.toml` (or `[tool.ivpc]` table of a `pyproject.toml`) that is not valid TOML, has an
unknown key, or a value of the wrong type.

## Why it matters
A misspelt key (`disabel = [...]`) would otherwise be ignored silently and the check would not be
configured the way you think.

## Example
```toml
disabel = ["M007"]
```

## Fix
Use the keys documented in `docs/check.md` (`include-paths`, `defines`, `external`, `disable`,
`enable`, `severity`, `fail-on`, `z3-rlimit`, `z3-timeout-ms`, `vehicles`, and `test` of
`ivpc test`, docs/test.md).
""",
)


class SuiteCase(BaseModel):
    """One case of `ivpc test` (`[[test.cases]]`): a stem mission, its patches, its expected grade."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    mission: str
    name: str | None = None
    patches: tuple[str, ...] = ()
    defines: dict[str, str] = {}
    pokes: tuple[str, ...] = ()
    args: tuple[str, ...] = ()  # a launch script's arguments
    expect: Literal["pass", "fail"] = "pass"
    seed: int = 0
    duration: float | None = Field(default=None, gt=0)
    limit: float | None = Field(default=None, gt=0)


class SuiteConfig(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    cases: tuple[SuiteCase, ...] = ()


class CheckConfig(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)

    include_paths: tuple[str, ...] = Field(default=(), alias="include-paths")
    defines: dict[str, str] = {}
    external: tuple[str, ...] = ()
    disable: tuple[str, ...] = ()
    enable: tuple[str, ...] = ()
    severity: dict[str, Severity] = {}
    fail_on: Severity = Field(default=Severity.ERROR, alias="fail-on")
    # Z3 is bounded by its resource counter, which stops at the same point on every machine; the
    # wall clock is a guard far above it, so a busy machine never changes an answer (a query that
    # uses its whole rlimit takes seconds of CPU; ten minutes is far above that even on a machine
    # shared by many jobs).
    z3_rlimit: int = Field(default=10_000_000, alias="z3-rlimit", gt=0)
    z3_timeout_ms: int = Field(default=600_000, alias="z3-timeout-ms", gt=0)
    vehicles: dict[str, dict[str, str]] = {}
    test: SuiteConfig = SuiteConfig()
    # Where the configuration came from (set by `find_config`; not a key users write).
    source: str | None = Field(default=None, exclude=True)

    def is_enabled(self, code: str, *, opt_in: bool = False) -> bool:
        if any(code.startswith(p.upper()) for p in self.disable):
            return False
        return not opt_in or any(code.startswith(p.upper()) for p in self.enable)

    def severity_of(self, code: str, default: Severity) -> Severity:
        return self.severity.get(code, default)


def _normalise(table: dict[str, Any]) -> dict[str, Any]:
    return {k.replace("_", "-") if k in ("include_paths", "fail_on", "z3_rlimit", "z3_timeout_ms") else k: v for k, v in table.items()}


def _key_line(path: Path, key: str) -> int:
    try:
        for i, line in enumerate(sources.read_text(str(path)).splitlines(), 1):
            if line.strip().startswith(key):
                return i
    except OSError:
        pass
    return 1


def load_config_file(path: Path) -> tuple[CheckConfig | None, list[Diagnostic]]:
    try:
        data = tomllib.loads(sources.read_bytes(str(path)).decode("utf-8"))
    except OSError as exc:
        return None, [BAD_CONFIG(f"cannot read {path}: {exc.strerror}", Span(file=str(path), line=1))]
    except UnicodeDecodeError as exc:
        return None, [BAD_CONFIG(f"not UTF-8 text: {exc.reason} at byte {exc.start}", Span(file=str(path), line=1),
                                 hint="save the file as UTF-8")]
    except tomllib.TOMLDecodeError as exc:
        line = getattr(exc, "lineno", 1) or 1
        return None, [BAD_CONFIG(f"not valid TOML: {exc}", Span(file=str(path), line=line), hint="fix the TOML syntax")]
    if path.name == "pyproject.toml":
        table = data.get("tool", {}).get("ivpc")
        if table is None:
            return None, []
    else:
        table = data
    try:
        config = CheckConfig.model_validate({**_normalise(table), "source": str(path)})
    except ValidationError as exc:
        diags = []
        for err in exc.errors():
            key = ".".join(str(p) for p in err["loc"])
            first = str(err["loc"][0]) if err["loc"] else ""
            # a nested key (`test.cases.0.mision`) is found by its own name when it is written
            names = [str(p) for p in err["loc"] if isinstance(p, str)]
            line = _key_line(path, names[-1]) if len(names) > 1 else 1
            diags.append(
                BAD_CONFIG(
                    f"'{key}': {err['msg']}",
                    Span(file=str(path), line=line if line > 1 else _key_line(path, first)),
                    hint="see docs/check.md for the configuration keys",
                )
            )
        return None, diags
    return config, []


def find_config(start: str) -> tuple[CheckConfig, list[Diagnostic]]:
    """The configuration that applies to `start` (a file or folder), or the defaults."""
    here = Path(os.path.abspath(start))
    if not here.is_dir():
        here = here.parent
    for folder in (here, *here.parents):
        for name in ("ivpc.toml", "pyproject.toml"):
            candidate = folder / name
            if candidate.is_file():
                config, diags = load_config_file(candidate)
                if config is not None or diags:
                    return config or CheckConfig(), diags
    return CheckConfig(), []
