"""`ivpc modes --format tree`: the mode trees in the terminal (rich), and the `--matrix` table."""

from __future__ import annotations

import io
import os
from collections.abc import Sequence

from rich.console import Console
from rich.table import Table
from rich.tree import Tree

from ivpc.codegen.modes import (
    BehaviorSummary,
    ModeModel,
    ModeNode,
    ModeVariable,
    Witness,
    matrix_cell,
    matrix_key,
)
from ivpc.report import escape

STATUS_STYLE = {
    "realizable": ("green", "reachable"),
    "inner": ("cyan", "reachable below"),
    "unreachable": ("bold red", "UNREACHABLE"),
    "unknown": ("yellow", "undecided (solver gave up)"),
}


def format_witness(witness: Witness | None) -> str:
    if witness is None:
        return "none"
    if not witness:
        return "any values (nothing needs to be posted)"
    return ", ".join(f"{k}={v}" for k, v in sorted(witness.items()))


def _node_label(node: ModeNode, witness: bool) -> str:
    style, word = STATUS_STYLE[node.status]
    parts = [f"[bold]{escape(node.value)}[/bold]"]
    if node.conditions:
        parts.append(f"[dim]{{{escape('; '.join(node.conditions))}}}[/dim]")
    if not node.declared:
        parts.append("[dim](not declared by any set block)[/dim]")
    parts.append(f"[{style}]{word}[/{style}]")
    if node.line is not None:
        parts.append(f"[dim]line {node.line}[/dim]")
    label = "  ".join(parts)
    if node.status == "unreachable" and node.reason is not None:
        # On its own line: the reason is a sentence, and the node line stays scannable.
        label += f"\n[red]why: {escape(node.reason.reason)}[/red]"
    if witness and node.status in ("realizable", "inner"):
        via = f" (reaches {escape(node.witness_mode)})" if node.witness_mode and node.witness_mode != node.value else ""
        label += f"\n[dim]witness{via}:[/dim] {escape(format_witness(node.witness))}"
    return label


def _behavior_label(node: ModeNode, index: int) -> str:
    ref = node.behaviors[index]
    how = "" if ref.attachment == "direct" else " [dim](inherited)[/dim]"
    name = f"[magenta]{escape(ref.name)}[/magenta]" if ref.runs else f"[bold red]{escape(ref.name)}[/bold red]"
    never = "" if ref.runs else " [bold red]never runs[/bold red]"
    return f"▸ {name} [dim]{escape(ref.type)}[/dim]{how}{never}  [dim]{escape(ref.condition)}[/dim]"


def _variable_tree(variable: ModeVariable, witness: bool) -> Tree:
    tree = Tree(f"[bold underline]{escape(variable.var)}[/bold underline]")
    for note in variable.notes:
        tree.add(f"[yellow]note: {escape(note)}[/yellow]")

    def add(parent: Tree, node: ModeNode) -> None:
        branch = parent.add(_node_label(node, witness))
        for i in range(len(node.behaviors)):
            branch.add(_behavior_label(node, i))
        for child in node.children:
            add(branch, variable.node(child))

    for root in variable.roots:
        add(tree, variable.node(root))
    return tree


def _behavior_notes(behaviors: Sequence[BehaviorSummary]) -> list[str]:
    lines = []
    never = [b for b in behaviors if not b.runs]
    if never:
        names = ", ".join(f"{b.name} (line {b.line})" for b in never)
        lines.append(f"[bold red]never run:[/bold red] {escape(names)}")
    unbound = [b for b in behaviors if not b.modes and b.runs]
    if unbound:
        names = ", ".join(b.name for b in unbound)
        lines.append(f"[dim]not tied to a mode (run whenever their conditions hold):[/dim] {escape(names)}")
    return lines


def matrix_table(model: ModeModel) -> Table:
    """Behaviors x leaf modes: `runs` where the behavior can run while the mode is that leaf,
    `undecided` where the solver gave no answer."""
    leaves = model.leaves()
    table = Table(title="behaviors x leaf modes", title_justify="left")
    table.add_column("behavior")
    for leaf in leaves:
        header = leaf.value if len(model.variables) == 1 else f"{leaf.var}={leaf.value}"
        table.add_column(escape(header), justify="center")
    for behavior in model.behaviors:
        row = [escape(behavior.name)]
        for leaf in leaves:
            cell = matrix_cell(model.matrix.get(matrix_key(behavior.index, leaf.var, leaf.value), False))
            row.append({"runs": "[green]runs[/green]", "never": "[dim]never[/dim]"}.get(cell, f"[yellow]{cell}[/yellow]"))
        table.add_row(*row)
    return table


def render(
    models: Sequence[ModeModel], *, witness: bool = False, matrix: bool = False, color: bool = False,
    width: int | None = None,
) -> str:
    buffer = io.StringIO()
    columns = width or (os.get_terminal_size().columns if color and _is_tty() else 120)
    console = Console(
        file=buffer, width=columns, color_system="standard" if color else None, force_terminal=color,
        highlight=False, emoji=False, soft_wrap=False,
    )
    for model in models:
        title = os.path.basename(model.file) + (f" (vehicle {model.vehicle})" if model.vehicle else "")
        console.print(f"[bold]{escape(title)}[/bold]")
        if not model.variables:
            console.print("[dim]no mode declarations (no `set` blocks)[/dim]")
        for variable in model.variables:
            console.print(_variable_tree(variable, witness))
        for line in _behavior_notes(model.behaviors):
            console.print(line)
        if matrix and model.variables:
            console.print(matrix_table(model))
        console.print()
    return buffer.getvalue()


def _is_tty() -> bool:
    try:
        os.get_terminal_size()
    except OSError:
        return False
    return True
