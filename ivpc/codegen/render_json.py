"""`ivpc modes --format json`: the mode model as JSON (schema in docs/modes.md, version 1).

The document is `{"schema_version": 1, "files": [MODEL, ...]}` with one MODEL per rendered
behavior file (per vehicle for a template). A MODEL lists `variables` (each with `nodes` and
`edges`), `behaviors` and, with `--matrix`, `matrix` rows. Keys are stable; new keys may be added
in a later version, never renamed.
"""

from __future__ import annotations

import json
from collections.abc import Sequence

from ivpc.codegen.modes import SCHEMA_VERSION, ModeModel, matrix_key


def model_document(model: ModeModel, *, matrix: bool = False) -> dict[str, object]:
    variables = []
    for variable in model.variables:
        nodes = []
        for n in variable.nodes:
            nodes.append(
                {
                    "id": n.id,
                    "value": n.value,
                    "name": n.name,
                    "parent": n.parent,
                    "depth": n.depth,
                    "declared": n.declared,
                    "line": n.line,
                    "via_else": n.via_else,
                    "conditions": list(n.conditions),
                    "status": n.status,
                    "reachable": n.reachable,
                    "leaf": n.leaf,
                    "reason": n.reason.model_dump(mode="json") if n.reason else None,
                    "witness": n.witness,
                    "witness_mode": n.witness_mode,
                    "behaviors": [b.model_dump(mode="json") for b in n.behaviors],
                }
            )
        edges = [
            {"from": f"{variable.var}={n.parent}", "to": n.id}
            for n in variable.nodes
            if n.parent is not None
        ]
        variables.append({"var": variable.var, "roots": list(variable.roots), "notes": list(variable.notes),
                          "nodes": nodes, "edges": edges})
    doc: dict[str, object] = {
        "file": model.file,
        "vehicle": model.vehicle,
        "variables": variables,
        "behaviors": [b.model_dump(mode="json") for b in model.behaviors],
    }
    if matrix:
        leaves = model.leaves()
        doc["matrix"] = {
            "leaves": [leaf.id for leaf in leaves],
            "rows": [
                {
                    "behavior": b.name,
                    "index": b.index,
                    "runs": [bool(model.matrix.get(matrix_key(b.index, leaf.var, leaf.value))) for leaf in leaves],
                }
                for b in model.behaviors
            ],
        }
    return doc


def render(models: Sequence[ModeModel], *, matrix: bool = False) -> str:
    document = {"schema_version": SCHEMA_VERSION, "files": [model_document(m, matrix=matrix) for m in models]}
    return json.dumps(document, indent=2, sort_keys=False) + "\n"
