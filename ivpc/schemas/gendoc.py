"""Generate docs/behaviors.md, the parameter reference, from the schema tables.

    python -m ivpc.schemas.gendoc            # rewrite docs/behaviors.md
    python -m ivpc.schemas.gendoc --check    # exit 1 if it is out of date

The document is a pure function of the tables, so a test keeps it in sync.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from pathlib import Path

from ivpc.ioutil import write_atomic
from ivpc.schemas import ParamSpec, Schema
from ivpc.schemas.apps import APPS, GLOBALS
from ivpc.schemas.behaviors import CONTACT, CONTACT_BEHAVIORS, GENERAL, KNOWN_UNMODELLED, MODELLED, TODAYS

DOC_PATH = Path(__file__).resolve().parents[2] / "docs" / "behaviors.md"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _names(spec: ParamSpec) -> str:
    parts = [f"`{spec.name}`"]
    parts += [f"`{a}`" for a in spec.aliases]
    parts += [f"`{d}` (old)" for d in spec.deprecated]
    return ", ".join(parts)


def _helm(spec: ParamSpec) -> str:
    """What today's tool does with the values: the kind's rule, then the parameter's own facts."""
    parts = [p for p in (spec.kind.helm(), spec.helm) if p]
    if spec.domain_var:
        parts.append(f"checked against the helm's `{spec.domain_var}` domain (M102)")
    return "; ".join(parts)


def _table(specs: Iterable[ParamSpec], *, helm: bool = False) -> list[str]:
    """The parameter table; `helm` adds the column of what today's helm accepts, clips or refuses."""
    head = "| Parameter | Value | Default | Today's helm | Notes | Seed |" if helm else "| Parameter | Value | Default | Notes | Seed |"
    rows = [head, "|---|---|---|---|---|---|" if helm else "|---|---|---|---|---|"]
    for spec in specs:
        notes = spec.doc
        if spec.mandatory:
            notes += f" **Required** ({spec.mandatory})."
        if spec.repeatable:
            notes += " May be repeated."
        default = f"`{spec.default}`" if spec.default is not None else ""
        middle = f" {_cell(_helm(spec))} |" if helm else ""
        rows.append(f"| {_cell(_names(spec))} | {_cell(spec.kind.describe())} | {_cell(default)} |{middle} "
                    f"{_cell(notes)} | {_cell(spec.seed)} |")
    return rows


def _schema_section(schema: Schema, skip: set[str], level: str = "###", *, helm: bool = False) -> list[str]:
    out = [f"{level} {schema.name}", ""]
    if schema.doc:
        out += [schema.doc + (f" (seed {schema.seed})" if schema.seed else ""), ""]
    out += _table((spec for spec in schema.params if spec.name not in skip), helm=helm)
    if schema.retired:
        out += ["", f"Names of {schema.retired_from} that today's helm refuses (S001, an error):", ""]
        out += [f"- `{old}`: {instead}" for old, instead in schema.retired]
    rules = [c.doc for c in schema.constraints if c.doc]
    if rules:
        out += ["", "Checks across parameters:", ""] + [f"- {rule}" for rule in rules]
    out.append("")
    return out


def render() -> str:
    general = {spec.name for spec in GENERAL}
    contact = {spec.name for spec in CONTACT}
    out = [
        "# Behavior and app parameter reference",
        "",
        "Generated from `ivpc/schemas/` by `python -m ivpc.schemas.gendoc`; do not edit by hand.",
        "Parameter names are case-insensitive (one leading `_` is ignored in behavior blocks); values keep",
        "their case. \"Seed\" cites lines of the IvP Helm manual (shared/seed). Names marked (old) are",
        "accepted by today's helm, whose source marks them deprecated (S005, a warning). `condition`",
        "values are checked by the logic rules.",
        "",
        "\"Today's helm\" says what the `setParam` code of today's MOOS-IvP does with a value, as audited",
        "against the source (ivp/src/lib_behaviors*/) and the real pHelmIvP's verdicts in",
        "shared/helm-accept: what it refuses is an error (the helm goes MALCONFIG), what it clips or",
        "ignores is a warning that says what the helm does instead. \"A plain number\" is what the helm's",
        "`isNumber` takes: digits with at most one `.`, a leading `+` or `-`, no exponent (`1e2` is",
        "refused), no unit, no quotes; C atof readers take any text (`abc` is 0, `5m` is 5).",
        "",
        "## General behavior parameters",
        "",
        "Every behavior accepts these (IvPBehavior, seed L3399-3494, Table 6).",
        "",
        *_table(GENERAL, helm=True),
        "",
        "## Contact behavior parameters",
        "",
        "Accepted by " + ", ".join(sorted(CONTACT_BEHAVIORS)) + " (IvPContactBehavior, seed L5520-5625).",
        "",
        *_table(CONTACT, helm=True),
        "",
        "## Behaviors",
        "",
    ]
    for schema in MODELLED:
        out += _schema_section(schema, general | (contact if schema.name in CONTACT_BEHAVIORS else set()), helm=True)
    out += [
        "## Behaviors of today's MOOS-IvP not in the manual",
        "",
        "Modelled from today's source (`ivp/src/lib_behaviors-marine/`, `lib_behaviors-colregs/`, `lib_bhvutil/`),",
        "one module each in `ivpc/schemas/bhv/`; what they do at run time is in docs/behaviors-runtime.md.",
        "",
    ]
    for schema in TODAYS:
        out += _schema_section(schema, general | (contact if schema.name in CONTACT_BEHAVIORS else set()), helm=True)
    out += [
        "## Behaviors of today's MOOS-IvP not modelled yet",
        "",
        "Known types whose parameters ivpc does not check (info S002):",
        "",
        ", ".join(f"`{name}`" for name in sorted(KNOWN_UNMODELLED)),
        "",
        "## Apps",
        "",
        "Unknown parameters of these apps are warnings (S100); other apps are not checked. Every app",
        "also takes the AppCasting parameters (AppTick, CommsTick, APP_LOGGING, ...).",
        "",
    ]
    common = {"AppTick", "CommsTick", "MaxAppTick", "IterateMode", "APP_LOGGING", "TERM_REPORT_INTERVAL",
              "MAX_APPCAST_EVENTS", "MAX_APPCAST_RUN_WARNINGS", "COMMS_POLICY", "DEPRECATED_OK"}
    for app in APPS:
        section = _schema_section(app, common)
        if app.aliases:
            section.insert(2, "Also matches: " + ", ".join(f"`{a}`" for a in app.aliases) + ".\n")
        out += section
    out += ["## Mission globals", "", *_table(GLOBALS.params), ""]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    text = render()
    if "--check" in args:
        current = DOC_PATH.read_text(encoding="utf-8") if DOC_PATH.exists() else ""
        if current != text:
            print(f"{DOC_PATH} is out of date: run python -m ivpc.schemas.gendoc", file=sys.stderr)
            return 1
        return 0
    write_atomic(str(DOC_PATH), text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
