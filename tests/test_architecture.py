"""The structure of the package (docs/architecture.md) that a later change must not quietly break.

The layering itself is import-linter's contract (`[tool.importlinter]` in pyproject.toml, run by
scripts/test.sh); this file holds what a contract cannot say.
"""

from __future__ import annotations

import grimp
import networkx as nx
import pytest


@pytest.fixture(scope="module")
def graph() -> grimp.ImportGraph:
    return grimp.build_graph("ivpc")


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
