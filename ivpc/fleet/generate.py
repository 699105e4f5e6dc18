"""Expand every run of a fleet and write the targ files, guarded by a manifest.

The targ files carry no marker (they must be the bytes nsplug writes), so ivpc remembers what it
wrote in `.ivpc-targ.json` next to them: for each file name, the SHA-256 of every version ivpc
wrote. A file is overwritten only when it is absent, already holds exactly the new bytes, or its
current hash is in the manifest; anything else is someone's file and is left alone unless
`force`. As with a launch script's nsplug lines, each file stands alone: a run that fails (or a
file that is refused) is reported and not written, and the other files are still written.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from ivpc.diagnostics import Code, Diagnostic, Severity
from ivpc.fleet.model import LoadedFleet, TargetRun, resolve
from ivpc.grammar.nsplug import Expansion, NsplugOptions, expand_file
from ivpc.ioutil import write_atomic
from ivpc.ir.span import Span

MANIFEST_NAME = ".ivpc-targ.json"
MANIFEST_HISTORY = 20  # hashes kept per file: enough to recognise recent ivpc outputs

TARG_NOT_GENERATED = Code(
    "F020",
    Severity.ERROR,
    "targ file not generated: nsplug would fail on this template",
    doc="""\
## What it detects
A run of the fleet whose template nsplug cannot expand: the template or an `#include`d file is
missing, a conditional dangles, or `strict = true` meets an undefined macro. The nsplug finding
(an N-code) is reported with it.

## Why it matters
nsplug writes no file in that case; the launch would start pAntler on a stale or missing targ file.

## Example
```toml
[vehicle]
templates = ["meta_vehicel.moos"]
```

## Fix
Correct the template path in the fleet file, or the template itself (see the N-code).
""",
)

TARG_NOT_OURS = Code(
    "F021",
    Severity.ERROR,
    "refusing to overwrite a file ivpc did not write",
    doc="""\
## What it detects
An output file that exists, differs from what ivpc would write, and is not a previous ivpc output
(its hash is not in the `.ivpc-targ.json` manifest of the output folder): for example a targ file
edited by hand, or one written by nsplug before the migration.

## Why it matters
Overwriting it would lose those edits without a trace.

## Example
`targ_henry.moos` was edited by hand after the last `ivpc targ`.

## Fix
Move the edits into the templates or the fleet file, then run `ivpc targ --force` once.
""",
)

TARG_WRITE_FAILED = Code(
    "F022",
    Severity.ERROR,
    "targ file cannot be written",
    doc="""\
## What it detects
An output file or the manifest that cannot be written (missing folder, permissions, full disk).

## Why it matters
The mission would launch with old or missing files.

## Example
`ivpc targ fleet.toml --out /read-only/dir`

## Fix
Choose a writable `--out` folder or fix its permissions.
""",
)

ONLY_UNKNOWN = Code(
    "F023",
    Severity.ERROR,
    "--only names no vehicle of the fleet",
    doc="""\
## What it detects
`ivpc targ --only NAME` where NAME is not a vehicle, the shoreside, or an extra file's output.

## Why it matters
Nothing would be generated; most often the name is misspelt.

## Example
`ivpc targ fleet.toml --only hnery`

## Fix
Use one of the names listed in the message.
""",
)


@dataclass
class GeneratedFile:
    run: TargetRun
    path: str  # where the file goes
    expansion: Expansion
    status: str = "pending"  # written | unchanged | refused | failed | pending


@dataclass
class GenerateResult:
    files: list[GeneratedFile] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    written: bool = False


def nsplug_options(run: TargetRun, base: str) -> NsplugOptions:
    return NsplugOptions(
        force=True,
        strict=run.strict,
        lenient=run.lenient,
        paths=run.paths,
        tag=run.tag,
        xfile=run.xfile,
        interactive=run.interactive,
        impatient=run.impatient,
        cwd=base,
        outfile=run.output,
        infile_label=run.template,
    )


def expand_run(run: TargetRun, base: str) -> Expansion:
    """The expansion nsplug would make for this run, run from `base` with no input (a `-i`
    prompt continues, a `-I` prompt ends the run, as in a launch script run from a pipe)."""
    return expand_file(run.template, run.macros, nsplug_options(run, base), ask=lambda: "")


def select_runs(runs: list[TargetRun], only: list[str]) -> tuple[list[TargetRun], list[str]]:
    """The runs of the named communities (or extra-file outputs); also the unknown names."""
    if not only:
        return runs, []
    known = {r.community for r in runs if r.community} | {r.output for r in runs if r.role == "file"}
    unknown = [name for name in only if name not in known]
    wanted = set(only)
    return [r for r in runs if r.community in wanted or (r.role == "file" and r.output in wanted)], unknown


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def read_manifest(directory: str) -> dict[str, list[str]]:
    """file name -> hashes ivpc wrote; an unreadable or foreign manifest counts as empty."""
    try:
        with open(os.path.join(directory, MANIFEST_NAME), encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return {}
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, dict):
        return {}
    return {
        name: [h for h in hashes if isinstance(h, str)]
        for name, hashes in files.items()
        if isinstance(name, str) and isinstance(hashes, list)
    }


def _manifest_bytes(manifest: dict[str, list[str]]) -> bytes:
    body = {"version": 1, "tool": "ivpc targ", "files": {k: manifest[k] for k in sorted(manifest)}}
    return (json.dumps(body, indent=2, sort_keys=True) + "\n").encode("utf-8")


def generate(
    loaded: LoadedFleet,
    out_dir: str | None = None,
    only: list[str] | None = None,
    force: bool = False,
    dry_run: bool = False,
    overrides: Mapping[str, str] | None = None,
) -> GenerateResult:
    """Expand every (selected) run and write the targ files into `out_dir` (default: the fleet's
    folder). `overrides` (`--warp`, `-D`) are given to every run, over everything in the fleet."""
    base = loaded.base
    target_dir = os.path.abspath(out_dir) if out_dir else base
    result = GenerateResult()
    resolved = resolve(loaded.fleet, base)
    if overrides:
        resolved = [replace(run, macros={**run.macros, **overrides}) for run in resolved]
    runs, unknown = select_runs(resolved, only or [])
    if unknown:
        names = sorted({r.community for r in resolve(loaded.fleet, base) if r.community})
        result.diagnostics.append(
            ONLY_UNKNOWN(
                f"--only {', '.join(unknown)}: no such vehicle in this fleet",
                Span(file=loaded.path, line=1),
                hint=f"the fleet has: {', '.join(names) or '(nothing)'}",
            )
        )
        return result
    manifest = read_manifest(target_dir)
    for run in runs:
        expansion = expand_run(run, base)
        item = GeneratedFile(run=run, path=os.path.join(target_dir, run.output), expansion=expansion)
        result.files.append(item)
        result.diagnostics += expansion.findings
        if not expansion.ok:
            item.status = "failed"
            result.diagnostics.append(
                TARG_NOT_GENERATED(
                    f"{run.output} is not generated: nsplug fails on {run.template} (see the findings above)",
                    loaded.span(run.where),
                    hint="fix the template path or the template; with strict = true every macro must be defined",
                )
            )
            continue
        try:
            with open(item.path, "rb") as f:
                current: bytes | None = f.read()
        except FileNotFoundError:
            current = None
        except OSError:
            current = None
        if current is not None and current == expansion.output:
            item.status = "unchanged"
        elif current is not None and not force and _sha(current) not in manifest.get(run.output, []):
            item.status = "refused"
            result.diagnostics.append(
                TARG_NOT_OURS(
                    f"{item.path} exists and is not a previous ivpc output; not overwritten",
                    loaded.span(run.where),
                    hint="move hand edits into the templates or the fleet file, then use --force",
                )
            )
    if dry_run:
        return result
    try:
        os.makedirs(target_dir, exist_ok=True)
        for item in result.files:
            if item.status in ("failed", "refused"):
                continue
            digest = _sha(item.expansion.output)
            history = [h for h in manifest.get(item.run.output, []) if h != digest]
            manifest[item.run.output] = (history + [digest])[-MANIFEST_HISTORY:]
            if item.status != "unchanged":
                os.makedirs(os.path.dirname(item.path) or ".", exist_ok=True)
                write_atomic(item.path, item.expansion.output)
                item.status = "written"
        write_atomic(os.path.join(target_dir, MANIFEST_NAME), _manifest_bytes(manifest))
    except OSError as exc:
        result.diagnostics.append(
            TARG_WRITE_FAILED(
                f"cannot write into {target_dir}: {exc.strerror or exc}",
                Span(file=loaded.path, line=1),
                hint="choose a writable --out folder",
            )
        )
        return result
    result.written = True
    return result
