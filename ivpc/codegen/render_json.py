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
                    # null: the solver gave no answer for that cell (undecided).
                    "runs": [model.matrix.get(matrix_key(b.index, leaf.var, leaf.value), False) for leaf in leaves],
                }
                for b in model.behaviors
            ],
        }
    return doc


def render(models: Sequence[ModeModel], *, matrix: bool = False) -> str:
    document = {"schema_version": SCHEMA_VERSION, "files": [model_document(m, matrix=matrix) for m in models]}
    return json.dumps(document, indent=2, sort_keys=False) + "\n"


_WITNESS: dict[str, object] = {"type": ["object", "null"]}
_REASON: dict[str, object] = {
    "type": ["object", "null"],
    "required": ["code", "reason", "message", "overwritten_by"],
    "properties": {
        "code": {"type": "string"},
        "reason": {"type": "string"},
        "message": {"type": "string"},
        "overwritten_by": {"type": "array", "items": {"type": "string"}},
    },
}
_NODE_BEHAVIOR: dict[str, object] = {
    "type": "object",
    "required": ["index", "name", "type", "attachment", "condition", "runs"],
    "properties": {
        "index": {"type": "integer"},
        "name": {"type": "string"},
        "type": {"type": "string"},
        "attachment": {"enum": ["direct", "inherited"]},
        "condition": {"type": "string"},
        "runs": {"type": "boolean"},
    },
}
_NODE: dict[str, object] = {
    "type": "object",
    "required": [
        "id", "value", "name", "parent", "depth", "declared", "line", "via_else", "conditions", "status",
        "reachable", "leaf", "reason", "witness", "witness_mode", "behaviors",
    ],
    "properties": {
        "id": {"type": "string"},
        "value": {"type": "string"},
        "name": {"type": "string"},
        "parent": {"type": ["string", "null"]},
        "depth": {"type": "integer", "minimum": 1},
        "declared": {"type": "boolean"},
        "line": {"type": ["integer", "null"]},
        "via_else": {"type": "boolean"},
        "conditions": {"type": "array", "items": {"type": "string"}},
        "status": {"enum": ["realizable", "inner", "unreachable", "unknown"]},
        "reachable": {"type": "boolean"},
        "leaf": {"type": "boolean"},
        "reason": _REASON,
        "witness": _WITNESS,
        "witness_mode": {"type": ["string", "null"]},
        "behaviors": {"type": "array", "items": _NODE_BEHAVIOR},
    },
}
JSON_SCHEMA: dict[str, object] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "ivpc modes --format json",
    "type": "object",
    "required": ["schema_version", "files"],
    "properties": {
        "schema_version": {"const": SCHEMA_VERSION},
        "files": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["file", "vehicle", "variables", "behaviors"],
                "properties": {
                    "file": {"type": "string"},
                    "vehicle": {"type": ["string", "null"]},
                    "variables": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "required": ["var", "roots", "notes", "nodes", "edges"],
                            "properties": {
                                "var": {"type": "string"},
                                "roots": {"type": "array", "items": {"type": "string"}},
                                "notes": {"type": "array", "items": {"type": "string"}},
                                "nodes": {"type": "array", "items": _NODE},
                                "edges": {
                                    "type": "array",
                                    "items": {
                                        "type": "object",
                                        "required": ["from", "to"],
                                        "properties": {"from": {"type": "string"}, "to": {"type": "string"}},
                                    },
                                },
                            },
                        },
                    },
                    "behaviors": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "required": ["index", "name", "type", "line", "conditions", "runs", "witness", "modes"],
                            "properties": {
                                "index": {"type": "integer"},
                                "name": {"type": "string"},
                                "type": {"type": "string"},
                                "line": {"type": ["integer", "null"]},
                                "conditions": {"type": "array", "items": {"type": "string"}},
                                "runs": {"type": "boolean"},
                                "witness": _WITNESS,
                                "modes": {"type": "array", "items": {"type": "string"}},
                            },
                        },
                    },
                    "matrix": {
                        "type": "object",
                        "required": ["leaves", "rows"],
                        "properties": {
                            "leaves": {"type": "array", "items": {"type": "string"}},
                            "rows": {
                                "type": "array",
                                "items": {
                                    "type": "object",
                                    "required": ["behavior", "index", "runs"],
                                    "properties": {
                                        "behavior": {"type": "string"},
                                        "index": {"type": "integer"},
                                        "runs": {"type": "array", "items": {"type": ["boolean", "null"]}},
                                    },
                                },
                            },
                        },
                    },
                },
            },
        },
    },
}
