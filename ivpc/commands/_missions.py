"""The options and input checks of the commands that load a mission as `ivpc check` does
(`ivpc modes`, `ivpc graph`): -D, --vehicle, -I, --config, and their one-line errors. The loading
itself is `ivpc.checker.missions`."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ivpc.checker.config import CheckConfig


def add_mission_options(parser: argparse.ArgumentParser) -> None:
    """-D, --vehicle, -I and --config: how the input is expanded, as `ivpc check` expands it."""
    from ivpc.commands._options import add_define_option

    add_define_option(parser)
    parser.add_argument("--vehicle", help="only this vehicle of the configuration or fleet")
    parser.add_argument("-I", "--path", dest="include", action="append", default=[], metavar="DIR",
                        help="extra #include folder")
    parser.add_argument("--config", metavar="FILE", help="an ivpc.toml to use instead of searching for one")


def usable_input(path: str, command: str) -> bool:
    """Whether `path` is a file; otherwise (after a one-line error) False."""
    if os.path.isdir(path):
        print(f"{command}: {path} is a folder; give a .bhv, .moos or fleet file", file=sys.stderr)
        return False
    if not os.path.isfile(path):
        print(f"{command}: {path}: no such file", file=sys.stderr)
        return False
    return True


def known_vehicle(command: str, vehicle: str, names: list[str]) -> bool:
    """Whether `--vehicle` names one of `names`; otherwise (after a one-line error) False."""
    if vehicle in names:
        return True
    known = ", ".join(names) or "none configured"
    print(f"{command}: unknown vehicle '{vehicle}' (vehicles: {known})", file=sys.stderr)
    return False


def resolve_config(args: argparse.Namespace, command: str) -> CheckConfig | None:
    """`--config FILE`, else the ivpc.toml / pyproject.toml found from the input; None (after a
    one-line error) when the file has no ivpc table or `--vehicle` names no vehicle of the
    configuration (of the fleet, for a fleet file)."""
    from ivpc.checker.config import CheckConfig, find_config, load_config_file

    if args.config:
        config, _ = load_config_file(Path(args.config))
        if config is None:
            print(f"{command}: {args.config} has no [tool.ivpc] table", file=sys.stderr)
            return None
    else:
        config, _ = find_config(args.path)
    config = config or CheckConfig()
    if args.vehicle:
        from ivpc.checker.engine import vehicle_names

        if not known_vehicle(command, args.vehicle, vehicle_names(args.path, config)):
            return None
    return config
