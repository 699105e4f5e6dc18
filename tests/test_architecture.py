"""The structure of the package (docs/architecture.md) that a later change must not quietly break.

The layering itself is import-linter's contract (`[tool.importlinter]` in pyproject.toml, run by
scripts/test.sh); this file holds what a contract cannot say.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import grimp
import networkx as nx
import pytest

import ivpc


@pytest.fixture(scope="module")
def graph() -> grimp.ImportGraph:
    # Imports under `if TYPE_CHECKING:` never run: they cannot make a cycle.
    return grimp.build_graph("ivpc", exclude_type_checking_imports=True)


def test_no_module_is_part_of_an_import_cycle(graph: grimp.ImportGraph) -> None:
    # Every import counts, those inside functions too: a function-local import that dodges a
    # cycle is still a cycle. (import-linter's acyclic_siblings contract sees cycles between
    # siblings; this also sees a module importing the package __init__ that imports it.)
    edges = nx.DiGraph()
    for module in graph.modules:
        for imported in graph.find_modules_directly_imported_by(module):
            edges.add_edge(module, imported)
    cycles = sorted((sorted(c) for c in nx.simple_cycles(edges)), key=len)
    assert cycles == [], f"import cycles: {cycles[:5]}"


# One definition each (docs/architecture.md, "Who owns which mechanism"): a function whose name
# says it is one of these readers may be defined only in its home module. A second one is how two
# readings of the same text start to disagree.
ONE_HOME = {
    r"is_num|^_?atof$": "ivpc.ir.values",  # whose number test: helm_is_number, moos_is_numeric, ...
    r"split_quot|split_outside|key_val": "ivpc.ir.values",  # quoted-comma and key=value splitters
    r"parse_.*(pshare|share_out)": "ivpc.ir.values",  # pShare `output` routes
    r"parse_event|rand_?var|read_alert|parse_alert": "ivpc.schemas.apps",  # uTimerScript, pBasicContactMgr lists
}


def _definitions() -> list[tuple[str, str]]:
    root = Path(ivpc.__file__).parent
    found: list[tuple[str, str]] = []
    for path in sorted(root.rglob("*.py")):
        module = ".".join(("ivpc", *path.relative_to(root).with_suffix("").parts)).removesuffix(".__init__")
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                found.append((module, node.name))
    return found


@pytest.mark.parametrize("pattern", sorted(ONE_HOME))
def test_each_reader_of_a_value_kind_is_defined_once(pattern: str) -> None:
    home = ONE_HOME[pattern]
    elsewhere = [f"{module}.{name}" for module, name in _definitions()
                 if re.search(pattern, name, re.IGNORECASE) and module != home]
    assert elsewhere == [], f"define these in {home} (or use its function): {elsewhere}"
    assert any(module == home and re.search(pattern, name, re.IGNORECASE) for module, name in _definitions())
