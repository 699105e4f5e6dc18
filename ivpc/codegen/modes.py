"""The mode-tree model behind `ivpc modes`: one tree per mode variable, built from the IR plus the
facts the checker proved (passed in as data, so codegen never imports the checker).

A node is one full mode string (`ACTIVE:SURVEYING`). Its parent is the mode string before the last
`:`. Every value a set block declares (its value or its else value) is a node; a prefix that no
block declares (a typo in a parent condition) becomes a node too, marked `declared = False`, so
the picture shows where the dangling children hang.

Status of a node, from the reachable-mode fixpoint:
* `realizable`: the mode variable can end an iteration with exactly this value;
* `inner`: never the final value itself, but a mode below it is (ACTIVE in Bravo): reachable;
* `unreachable`: neither it nor anything below it is ever the mode;
* `unknown`: the solver gave up; nothing is claimed.

Behaviors are attached to a node when their conditions on that mode variable hold for the node's
value (evaluated with THE evaluator, `ivpc.ir.evaluate`): `direct` when a relation names the node
itself (`MODE == Echo`, `MODE = Alpha:Echo`), `inherited` when it names an ancestor (`MODE == Alpha`
also holds in `Alpha:Echo`, through `==`'s component match).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ivpc.ir.condition import Condition, StrLit, relations
from ivpc.ir.evaluate import component_match, holds
from ivpc.ir.models import Behavior, BehaviorFile
from ivpc.ir.modes import ModeEntry

SCHEMA_VERSION = 1

NodeStatus = Literal["realizable", "inner", "unreachable", "unknown"]
Attachment = Literal["direct", "inherited"]
Witness = dict[str, object]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True)


# ---------------------------------------------------------------------------------------------
# What the checker proved (input)
# ---------------------------------------------------------------------------------------------


class NodeReason(_Frozen):
    """Why a mode value is unreachable: the checker's finding about it."""

    code: str  # M001 unreachable, M002 overwritten, M003 shadowed
    reason: str  # short, for a label or a tree line
    message: str  # the checker's full message (tooltip, JSON)
    overwritten_by: tuple[str, ...] = ()  # `set MODE = Bravo (line 33)` labels of the entries that overwrite it


class ModeFacts(_Frozen):
    """The analysis results `build_mode_model` needs, as plain data."""

    reachable: dict[str, dict[str, Witness]] = Field(default_factory=dict)
    unknown: tuple[tuple[str, str], ...] = ()
    reasons: dict[str, dict[str, NodeReason]] = Field(default_factory=dict)
    # One per behavior of the file, in order: an assignment under which it runs, None = never runs.
    behavior_witnesses: tuple[Witness | None, ...] = ()
    # Notes about a mode variable as a whole (e.g. M011 "`Mode` is not `MODE`").
    variable_notes: dict[str, tuple[str, ...]] = Field(default_factory=dict)
    # (behavior index, var, leaf value) -> whether the behavior can run while the mode is that leaf:
    # True, False, or None when the solver gave no answer (undecided: nothing is claimed).
    matrix: dict[str, bool | None] = Field(default_factory=dict)


def matrix_key(behavior_index: int, var: str, value: str) -> str:
    """The key of one matrix cell in `ModeFacts.matrix` (a string, so the facts serialise as JSON)."""
    return f"{behavior_index}|{var}|{value}"


def matrix_cell(cell: bool | None) -> str:
    """How every renderer names a matrix cell: `runs`, `never`, or `undecided` (no answer)."""
    return "undecided" if cell is None else "runs" if cell else "never"


# ---------------------------------------------------------------------------------------------
# The model (output)
# ---------------------------------------------------------------------------------------------


class BehaviorRef(_Frozen):
    index: int  # position of the behavior in the file
    name: str
    type: str
    attachment: Attachment
    condition: str  # the condition line(s) on this mode variable, as written
    runs: bool  # the behavior can run at all (proved); False stands out


class ModeNode(_Frozen):
    id: str  # "MODE=ACTIVE:SURVEYING": unique over all variables
    var: str
    value: str  # the full mode string
    name: str  # the last component
    parent: str | None  # full mode string of the parent node
    depth: int  # 1 for a top-level value
    declared: bool = True
    line: int | None = None  # line of the set block that declares it
    file: str | None = None
    via_else: bool = False  # declared as a block's else value
    conditions: tuple[str, ...] = ()  # its own conditions (the parent condition left out)
    status: NodeStatus
    reason: NodeReason | None = None
    witness: Witness | None = None  # reaches this node (realizable) or a mode below it (inner)
    witness_mode: str | None = None  # the mode the witness reaches (differs for inner nodes)
    behaviors: tuple[BehaviorRef, ...] = ()
    children: tuple[str, ...] = ()  # full mode strings

    @property
    def reachable(self) -> bool:
        return self.status != "unreachable"

    @property
    def leaf(self) -> bool:
        return not self.children


class ModeVariable(_Frozen):
    var: str
    roots: tuple[str, ...]
    nodes: tuple[ModeNode, ...]
    notes: tuple[str, ...] = ()

    def node(self, value: str) -> ModeNode:
        return next(n for n in self.nodes if n.value == value)


class BehaviorSummary(_Frozen):
    index: int
    name: str
    type: str
    line: int | None
    conditions: tuple[str, ...]
    runs: bool
    witness: Witness | None = None
    modes: tuple[str, ...] = ()  # node ids it is attached to


class ModeModel(_Frozen):
    schema_version: int = SCHEMA_VERSION
    file: str
    vehicle: str | None = None
    variables: tuple[ModeVariable, ...] = ()
    behaviors: tuple[BehaviorSummary, ...] = ()
    matrix: dict[str, bool | None] = Field(default_factory=dict)

    def leaves(self) -> list[ModeNode]:
        return [n for v in self.variables for n in v.nodes if n.leaf]


# ---------------------------------------------------------------------------------------------
# Building it
# ---------------------------------------------------------------------------------------------


def node_id(var: str, value: str) -> str:
    return f"{var}={value}"


def parent_of(value: str) -> str | None:
    return value.rsplit(":", 1)[0] if ":" in value else None




def _mode_conditions(behavior: Behavior, var: str) -> list[Condition]:
    """The behavior's condition lines that read only `var` (and name it with a string literal)."""
    out = []
    for condition in behavior.conditions:
        found = list(relations(condition.root))
        if found and all(r.var == var and r.nested_left is None for r in found):
            if any(isinstance(r.right, StrLit) and r.op in ("=", "==") for r in found):
                out.append(condition)
    return out


def _names_node(conditions: Sequence[Condition], value: str) -> bool:
    """Whether a positive relation names this very node (not one of its ancestors)."""
    name = value.rsplit(":", 1)[-1]
    for condition in conditions:
        for rel in relations(condition.root):
            if not isinstance(rel.right, StrLit):
                continue
            literal = rel.right.value
            if rel.op == "=" and literal == value:
                return True
            if rel.op == "==" and component_match(value, literal) and literal.rsplit(":", 1)[-1] == name:
                return True
    return False


def _own_conditions(entry: ModeEntry, else_branch: bool) -> tuple[str, ...]:
    own = [c.text for i, c in enumerate(entry.conditions) if i not in entry.modevar_conditions]
    if not else_branch:
        return tuple(own)
    if not own:
        return ("otherwise",)
    joined = " and ".join(own)
    return (f"not ({joined})",) if len(own) > 1 else (f"not {joined}",)


def build_mode_model(bhv: BehaviorFile, facts: ModeFacts, vehicle: str | None = None) -> ModeModel:
    """The mode trees of one behavior file with the checker's facts attached."""
    declared: dict[str, dict[str, tuple[ModeEntry, bool]]] = {}
    for entry in bhv.modes:
        per_var = declared.setdefault(entry.var, {})
        for value, else_branch in ((entry.full_value, False), (entry.full_else_value, True)):
            if value and value not in per_var:
                per_var[value] = (entry, else_branch)
    runs = [
        (facts.behavior_witnesses[i] is not None) if i < len(facts.behavior_witnesses) else True
        for i in range(len(bhv.behaviors))
    ]
    attached_to: dict[int, list[str]] = {i: [] for i in range(len(bhv.behaviors))}
    variables: list[ModeVariable] = []
    for var, values in declared.items():
        all_values = dict.fromkeys(values)
        for value in list(values):  # undeclared ancestors become nodes as well
            parent = parent_of(value)
            while parent is not None:
                all_values.setdefault(parent)
                parent = parent_of(parent)
        ordered = _tree_order(list(all_values))
        reach = facts.reachable.get(var, {})
        unknown = {value for v, value in facts.unknown if v == var}
        nodes: list[ModeNode] = []
        for value in ordered:
            children = tuple(v for v in ordered if parent_of(v) == value)
            below = [r for r in reach if r.startswith(value + ":")]
            status: NodeStatus
            if value in unknown:
                status = "unknown"
            elif value in reach:
                status = "realizable"
            elif below:
                status = "inner"
            else:
                status = "unreachable"
            witness_mode = value if value in reach else (below[0] if below else None)
            witness = reach.get(witness_mode) if witness_mode is not None else None
            refs = []
            for index, behavior in enumerate(bhv.behaviors):
                mode_conditions = _mode_conditions(behavior, var)
                if not mode_conditions or not all(holds(c, {var: value}) for c in mode_conditions):
                    continue
                attachment: Attachment = "direct" if _names_node(mode_conditions, value) else "inherited"
                refs.append(
                    BehaviorRef(
                        index=index,
                        name=behavior.name or behavior.type,
                        type=behavior.type,
                        attachment=attachment,
                        condition=" and ".join(c.text for c in mode_conditions),
                        runs=runs[index],
                    )
                )
                attached_to[index].append(node_id(var, value))
            source = values.get(value)
            declaring: ModeEntry | None = source[0] if source else None
            else_branch = source[1] if source else False
            reason = facts.reasons.get(var, {}).get(value)
            if reason is None and status == "unreachable":
                reason = _inherited_reason(value, var, facts, values)
            nodes.append(
                ModeNode(
                    id=node_id(var, value),
                    var=var,
                    value=value,
                    name=value.rsplit(":", 1)[-1],
                    parent=parent_of(value),
                    depth=value.count(":") + 1,
                    declared=source is not None,
                    line=declaring.span.line if declaring is not None and declaring.span else None,
                    file=declaring.span.file if declaring is not None and declaring.span else None,
                    via_else=else_branch,
                    conditions=_own_conditions(declaring, else_branch) if declaring is not None else (),
                    status=status,
                    reason=reason,
                    witness=dict(witness) if witness is not None else None,
                    witness_mode=witness_mode,
                    behaviors=tuple(refs),
                    children=children,
                )
            )
        roots = tuple(v for v in ordered if parent_of(v) is None)
        variables.append(
            ModeVariable(var=var, roots=roots, nodes=tuple(nodes), notes=facts.variable_notes.get(var, ()))
        )
    behaviors = tuple(
        BehaviorSummary(
            index=i,
            name=b.name or b.type,
            type=b.type,
            line=b.span.line,
            conditions=tuple(c.text for c in b.conditions),
            runs=runs[i],
            witness=dict(w) if i < len(facts.behavior_witnesses) and (w := facts.behavior_witnesses[i]) else None,
            modes=tuple(attached_to[i]),
        )
        for i, b in enumerate(bhv.behaviors)
    )
    return ModeModel(
        file=bhv.path, vehicle=vehicle, variables=tuple(variables), behaviors=behaviors, matrix=dict(facts.matrix)
    )


def _inherited_reason(
    value: str, var: str, facts: ModeFacts, declared: Mapping[str, tuple[ModeEntry, bool]]
) -> NodeReason:
    """An unreachable node without a finding of its own: say which ancestor (or omission) explains it."""
    parent = parent_of(value)
    while parent is not None:
        own = facts.reasons.get(var, {}).get(parent)
        if own is not None:
            return NodeReason(
                code=own.code,
                reason=f"below {parent}, which is unreachable",
                message=f"{var} = `{value}` is below `{parent}`: {own.message}",
            )
        parent = parent_of(parent)
    if value not in declared:
        return NodeReason(
            code="M010",
            reason="no set block declares this value",
            message=f"{var} = `{value}` is named as a parent but no set block assigns it",
        )
    return NodeReason(code="M001", reason="never assigned", message=f"{var} = `{value}` is never the mode")


def _tree_order(values: list[str]) -> list[str]:
    """Depth-first order, siblings in declaration order (how the manual lists a tree)."""
    position = {v: i for i, v in enumerate(values)}
    out: list[str] = []

    def visit(parent: str | None) -> None:
        for child in sorted((v for v in values if parent_of(v) == parent), key=position.__getitem__):
            out.append(child)
            visit(child)

    visit(None)
    return out
