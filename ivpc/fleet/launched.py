"""`ivpc check launch.sh` / `ivpc run launch.sh -- 10`: trace the launch script, then check or run
what it would launch (docs/targ.md, "Checking and running a launch script").

* check: the script is traced in its "only make the files" mode, translated into a fleet file (in a
  temporary folder, pointing at the mission folder), and that fleet is checked: every template with
  the macros of each of its runs, diagnostics on the templates' own lines;
* run: the script is traced as it would be launched (its arguments as given); the `.moos` files it
  hands to pAntler (or, if it starts none, every `.moos` file its nsplug commands wrote) are run from
  the scratch copy, where the files the script made sit beside them. The copy is removed at exit.
"""

from __future__ import annotations

import atexit
import os
import shutil
import sys
import tempfile
from dataclasses import dataclass, field

from ivpc.diagnostics import Diagnostic
from ivpc.fleet.trace import NsplugCommand
from ivpc.ir.span import Span


def is_launch_script(path: str) -> bool:
    return path.endswith(".sh")


@dataclass
class Launched:
    paths: list[str]  # what the command checks or runs instead of the script
    diagnostics: list[Diagnostic] = field(default_factory=list)


def _one_script(paths: list[str], prog: str) -> str | None:
    scripts = [p for p in paths if is_launch_script(p)]
    if len(scripts) != 1 or len(paths) != 1:
        print(f"{prog}: give one launch script alone (its arguments after '--')", file=sys.stderr)
        return None
    if not os.path.isfile(scripts[0]):
        print(f"{prog}: {scripts[0]}: no such file", file=sys.stderr)
        return None
    return scripts[0]


def _beside(diagnostics: list[Diagnostic], script: str) -> list[Diagnostic]:
    """Spans of the trace's findings are relative to the script's folder: make them paths."""
    folder = os.path.dirname(script)
    return [
        d.model_copy(update={"span": d.span.model_copy(update={"file": os.path.join(folder, d.span.file)})})
        if d.span is not None and folder else d
        for d in diagnostics
    ]


def _remap(diagnostics: list[Diagnostic], fleet_path: str, script: str) -> list[Diagnostic]:
    """Findings about the temporary fleet file are about the script's runs: point at the script."""
    out = []
    for d in diagnostics:
        if d.span is not None and os.path.abspath(d.span.file) == fleet_path:
            d = d.model_copy(update={"span": Span(file=script, line=1)})
        out.append(d)
    return out


def for_check(
    paths: list[str], script_args: list[str], nsplug: NsplugCommand | None = None, prog: str = "ivpc check"
) -> Launched | int:
    """Trace and translate; the fleet file to check (removed at exit), or an exit code."""
    from ivpc.fleet.launch import translate
    from ivpc.ioutil import write_atomic

    script = _one_script(paths, prog)
    if script is None:
        return 2
    folder = tempfile.mkdtemp(prefix="ivpc-launch-")
    atexit.register(shutil.rmtree, folder, True)
    fleet_path = os.path.join(folder, "fleet.toml")
    translation = translate(script, script_args, fleet_path, nsplug=nsplug)
    diagnostics = _beside(translation.diagnostics, script)
    if translation.fleet is None:
        return Launched(paths=[], diagnostics=diagnostics)
    write_atomic(fleet_path, translation.toml)
    return Launched(paths=[fleet_path], diagnostics=diagnostics)


def remap_findings(diagnostics: list[Diagnostic], launched: Launched, script: str) -> list[Diagnostic]:
    return _remap(diagnostics, os.path.abspath(launched.paths[0]), script) if launched.paths else diagnostics


def for_run(
    paths: list[str], script_args: list[str], nsplug: NsplugCommand | None = None, prog: str = "ivpc run"
) -> Launched | int:
    """Trace the launch; the `.moos` files of the communities it would start (in the kept scratch
    copy, removed at exit), or an exit code."""
    from ivpc.fleet.launch import trace_diagnostics
    from ivpc.fleet.trace import remove_scratch, trace_script

    script = _one_script(paths, prog)
    if script is None:
        return 2
    trace = trace_script(script, script_args, add_just_make=False, keep=True, nsplug=nsplug)
    atexit.register(remove_scratch, trace)
    diagnostics = _beside(trace_diagnostics(trace), script)
    files: list[str] = []
    for call in trace.launches():
        if call.program == "pAntler":
            files += [os.path.join(call.scratch_cwd, a) for a in call.argv if a.endswith(".moos")]
    if not files:  # a script that only makes its files: every community it made
        from ivpc.fleet.launch import parse_nsplug_args

        for call in trace.nsplug_calls():
            inv, _ = parse_nsplug_args(call)
            if inv is not None and inv.output.endswith(".moos"):
                files.append(os.path.join(call.scratch_cwd, inv.output))
    files = [f for f in dict.fromkeys(os.path.normpath(f) for f in files) if os.path.isfile(f)]
    return Launched(paths=files, diagnostics=diagnostics)
