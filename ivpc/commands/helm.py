"""`ivpc helm FILE [--script S] [--until T] [--out F] ...`: run the helm alone against scripted mail.

FILE is a `.bhv` file (the domain comes from `--domain`, default `course:0:359:360` and
`speed:0:4:21`, and the helm starts disengaged unless `--engage` or a script post engages it) or a
`.moos` file (its pHelmIvP block gives the domain, engagement settings and behavior files). The
script is a JSON or TOML list of timed posts (see `ivpc.runtime.helm_script`); `--nav X,Y,HDG,SPD`
adds a pose post at t=0. Prints the helm's posts as JSON lines (`{"t", "var", "value",
"source"}`), or writes them to `--out FILE`. Runs are deterministic: CPU figures are 0 unless
`--cpu`.

Exit codes: 0 ran, 1 the mission or script has errors (diagnostics are printed), 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import add_define_option, parse_args


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ivpc helm", description="Run the helm alone against a scripted stream of mail.",
                                epilog="Exit codes: 0 ran, 1 errors in the input, 2 usage or I/O error.")
    p.add_argument("file", help="a .bhv file, or a .moos file with a pHelmIvP block")
    p.add_argument("--script", help="JSON or TOML list of timed posts: [{t: 0, var: DEPLOY, value: \"true\"}, ...]")
    p.add_argument("--until", type=float, default=None, help="end time in seconds (default: last post + 10 s)")
    p.add_argument("--out", help="write the posts as JSON lines to this file instead of printing them")
    p.add_argument("--domain", action="append", default=[], metavar="NAME:LOW:HIGH:POINTS",
                   help="a decision variable for a .bhv file (repeatable; file order, like domain lines)")
    p.add_argument("--nav", metavar="X,Y,HEADING,SPEED", help="post an ownship pose at t=0")
    p.add_argument("--engage", action="store_true", help="post MOOS_MANUAL_OVERIDE=false at t=0")
    p.add_argument("--var", action="append", default=[], help="print only these variables (repeatable)")
    p.add_argument("--all", action="store_true", help="include the script's own posts")
    p.add_argument("--no-ipf", action="store_true", help="do not post BHV_IPF")
    p.add_argument("--cpu", action="store_true", help="post measured CPU times (makes runs non-deterministic)")
    add_define_option(p, help="an nsplug macro for template files (repeatable)")
    return p


def run(argv: list[str]) -> int:
    outcome = parse_args(_parser(), argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if not os.path.isfile(args.file):
        print(f"ivpc helm: cannot read '{args.file}': no such file", file=sys.stderr)
        return EXIT_USAGE
    if args.script and not os.path.isfile(args.script):
        print(f"ivpc helm: cannot read script '{args.script}': no such file", file=sys.stderr)
        return EXIT_USAGE
    defines: dict[str, str] = dict(args.define)
    nav: list[float] | None = None
    if args.nav:
        try:
            nav = [float(x) for x in args.nav.split(",")]
        except ValueError:
            nav = None
        if nav is None or len(nav) not in (4, 5):
            print("ivpc helm: --nav needs X,Y,HEADING,SPEED[,DEPTH] numbers", file=sys.stderr)
            return EXIT_USAGE

    from ivpc.diagnostics import Diagnostic, has_errors
    from ivpc.grammar.moos_parser import parse_domain_value
    from ivpc.ir.span import Span
    from ivpc.report import make_console, print_diagnostics, summary_line
    from ivpc.runtime.helm import DEFAULT_DOMAIN, HelmConfig
    from ivpc.runtime.helm_script import Script, ScriptPost, load_helm, load_script, run_helm
    from ivpc.runtime.ivpfunction import DomainVar, IvPDomain

    diagnostics: list[Diagnostic] = []
    domain = DEFAULT_DOMAIN
    if args.domain:
        variables: list[DomainVar] = []
        for text in reversed(args.domain):  # the helm reads domain lines in reverse order
            parsed, problem = parse_domain_value(text, Span(file="<--domain>", line=1))
            if parsed is None:
                print(f"ivpc helm: --domain {text}: {problem}", file=sys.stderr)
                return EXIT_USAGE
            variables.append(DomainVar(parsed.name, parsed.low, parsed.high, parsed.points, parsed.optional))
        domain = IvPDomain(tuple(variables))
    config = HelmConfig(domain=domain, report_cpu=args.cpu, post_ipf=not args.no_ipf)
    helm, load_diags = load_helm(args.file, config=config, defines=defines, report_cpu=args.cpu,
                                 post_ipf=not args.no_ipf)
    diagnostics.extend(load_diags)
    script = Script()
    if args.script:
        loaded, script_diags = load_script(args.script)
        diagnostics.extend(script_diags)
        if loaded is not None:
            script = loaded
    console = make_console(sys.stderr)
    if helm is None or has_errors(diagnostics):
        print_diagnostics(console, diagnostics)
        console.print(summary_line(diagnostics))
        return EXIT_INPUT_ERRORS
    if diagnostics:
        print_diagnostics(console, diagnostics)
    extra: list[ScriptPost] = []
    if nav is not None:
        for value, var in zip(nav, ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", "NAV_DEPTH"), strict=False):
            extra.append(ScriptPost(0.0, var, value))
    if args.engage:
        extra.append(ScriptPost(0.0, "MOOS_MANUAL_OVERIDE", "false"))
    if extra:
        script = Script(tuple(sorted((*extra, *script.posts), key=lambda p: p.time)), script.until)
    result = run_helm(helm, script, args.until)
    if result.refused:
        first = result.refused[0]
        console.print(f"note: {len(result.refused)} post(s) refused by the MOOSDB because the variable already has the "
                      f"other type (first: {first.var} from {first.source} at t={first.time:g})", markup=False)
    wanted = set(args.var)
    lines = [
        json.dumps(m.as_json(), separators=(",", ":"))
        for m in result.messages
        if (args.all or m.source == helm.name) and (not wanted or m.var in wanted)
    ]
    text = "\n".join(lines) + ("\n" if lines else "")
    if args.out:
        from ivpc.ioutil import write_atomic

        try:
            write_atomic(args.out, text)
        except OSError as exc:
            print(f"ivpc helm: cannot write '{args.out}': {exc.strerror or exc}", file=sys.stderr)
            return EXIT_USAGE
    else:
        sys.stdout.write(text)
    return EXIT_OK
