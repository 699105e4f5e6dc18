"""`ivpc rules` (the code table) and `ivpc explain CODE` (one code's documentation)."""

from __future__ import annotations

import argparse
import json
import sys

from ivpc.checker.registry import family_title, load_all_codes, lookup


def run_rules(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="ivpc rules", description="List every diagnostic code.")
    parser.add_argument("--format", choices=("text", "json"), default="text")
    parser.add_argument("prefix", nargs="?", default="", help="only codes starting with this (e.g. M or S0)")
    args = parser.parse_args(argv)
    codes = [c for c in load_all_codes() if c.code.startswith(args.prefix.upper())]
    if args.format == "json":
        print(json.dumps([{"code": c.code, "severity": "removed" if c.removed else c.severity.value, "title": c.title}
                          for c in codes], indent=2))
        return 0
    family = ""
    for c in codes:
        if c.family != family:
            family = c.family
            print(f"\n{family}: {family_title(family)}")
        print(f"  {c.code}  {'removed' if c.removed else c.severity.value:<7}  {c.title}")
    return 0


def run_explain(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="ivpc explain", description="Print the documentation of a code.")
    parser.add_argument("code")
    args = parser.parse_args(argv)
    code = lookup(args.code)
    if code is None:
        from difflib import get_close_matches

        near = get_close_matches(args.code.upper(), [c.code for c in load_all_codes()], n=3)
        hint = f"; did you mean {', '.join(near)}?" if near else "; run 'ivpc rules' for the list"
        print(f"ivpc explain: unknown code '{args.code}'{hint}", file=sys.stderr)
        return 2
    from rich.console import Console
    from rich.markdown import Markdown

    from ivpc.checker.rule_docs import rule_page

    Console(highlight=False, emoji=False).print(Markdown(rule_page(code)))
    return 0
