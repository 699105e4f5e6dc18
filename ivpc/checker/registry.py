"""The catalogue of every diagnostic code, gathered from the modules that declare them.

Codes are declared next to the code that reports them (`Code(...)` in ivpc.diagnostics registers
itself). To list them all we import every module of the packages that declare codes; this is
cheap (z3 is imported lazily inside the semantic checks, never at module import).
"""

from __future__ import annotations

import importlib
import pkgutil

from ivpc.diagnostics import CODES, Code

_PACKAGES = ("ivpc.grammar", "ivpc.ir", "ivpc.schemas", "ivpc.checker", "ivpc.fleet", "ivpc.runtime")
_FAMILIES = {
    "N": "nsplug (template expansion)",
    "P": "parse",
    "S": "schema (behavior and app parameters)",
    "M": "modes and semantics (Z3)",
    "C": "configuration and suppression",
    "F": "fleet files",
    "R": "runtime",
}


def family_title(family: str) -> str:
    return _FAMILIES.get(family, family)


def load_all_codes() -> list[Code]:
    for package_name in _PACKAGES:
        try:
            package = importlib.import_module(package_name)
        except ModuleNotFoundError:
            continue
        for info in pkgutil.walk_packages(package.__path__, prefix=package_name + "."):
            importlib.import_module(info.name)
    return sorted(CODES.values(), key=lambda c: (c.code[:1], c.code))


def lookup(code: str) -> Code | None:
    load_all_codes()
    return CODES.get(code.upper())
