"""`ivpc modes --format dot|svg|png`: the mode trees as a graphviz graph.

Like the manual's Figure 14: one cluster per mode variable, nodes of one level side by side
(`rank = same`), parent above child. Realizable nodes are filled, reachable inner nodes are
outlined, unreachable nodes are dashed and grey with the checker's reason in the label and the
tooltip. The behaviors that run in a mode are attached to it as a record (cells of its label).
Every node carries an SVG `class` (`mode realizable leaf`, `mode unreachable never-runs`, ...)
so a page can style or test it.
SVG and PNG are made by the `dot` program.
"""

from __future__ import annotations

import html
import shutil
import subprocess
from collections.abc import Sequence

from ivpc.codegen.modes import ModeModel, ModeNode, ModeVariable
from ivpc.codegen.render_tree import format_witness

DOT_MISSING = (
    "the `dot` program (graphviz) is needed for SVG and PNG: install it with `apt-get install graphviz` "
    "(Debian/Ubuntu) or `brew install graphviz` (macOS); --format dot works without it"
)

FILL = {"realizable": "#c8f0c8", "inner": "white", "unreachable": "#f2f2f2", "unknown": "#fff4c0"}
STYLE = {
    "realizable": "rounded,filled",
    "inner": "rounded,filled",
    "unreachable": "rounded,dashed,filled",
    "unknown": "rounded,dotted,filled",
}
COLOR = {"realizable": "#207020", "inner": "#206080", "unreachable": "#a0a0a0", "unknown": "#a08000"}


def quote(text: str) -> str:
    """A DOT double-quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _node_label(node: ModeNode, witness: bool) -> str:
    lines = [node.value]
    if node.conditions:
        lines += [f"{{{c}}}" for c in node.conditions]
    if not node.declared:
        lines.append("(not declared)")
    if node.status == "unreachable":
        lines.append("UNREACHABLE")
        if node.reason is not None:
            if node.reason.overwritten_by:
                lines.append("overwritten by " + ", ".join(node.reason.overwritten_by))
            else:
                lines.append(_wrap(node.reason.reason))
    elif node.status == "unknown":
        lines.append("undecided")
    if witness and node.status in ("realizable", "inner") and node.witness is not None:
        lines.append("witness: " + _wrap(format_witness(node.witness)))
    return "\n".join(lines)


def _wrap(text: str, width: int = 40) -> str:
    words, lines, current = text.split(), [], ""
    for word in words:
        if current and len(current) + 1 + len(word) > width:
            lines.append(current)
            current = word
        else:
            current = f"{current} {word}".strip()
    if current:
        lines.append(current)
    return "\n".join(lines)


def _node_class(node: ModeNode) -> str:
    klass = ["mode", node.status]
    if node.leaf:
        klass.append("leaf")
    if node.behaviors:
        klass.append("has-behaviors")
    if any(not b.runs for b in node.behaviors):
        klass.append("never-runs")
    return " ".join(klass)


def _node_table(node: ModeNode, witness: bool) -> str:
    """The node's HTML-like label: the mode and its facts, then its behaviors as an attached record
    (one framed cell each). One graph node per mode keeps each rank exactly one tree level."""
    font = ' COLOR="#707070"' if node.status == "unreachable" else ""
    rows = [
        f'<TR><TD><FONT POINT-SIZE="12"{font}><B>{html.escape(node.value)}</B></FONT></TD></TR>'
    ]
    for line in _node_label(node, witness).split("\n")[1:]:
        rows.append(f"<TR><TD><FONT{font}>{html.escape(line)}</FONT></TD></TR>")
    for ref in node.behaviors:
        mark = "" if ref.attachment == "direct" else " (inherited)"
        never = ' <FONT COLOR="#c00000">NEVER RUNS</FONT>' if not ref.runs else ""
        rows.append(
            f'<TR><TD ALIGN="LEFT" BORDER="1" COLOR="#8060a0" BGCOLOR="#f4ecff">'
            f'<FONT POINT-SIZE="10">{html.escape(ref.name)}: {html.escape(ref.type)}{mark}</FONT>{never}</TD></TR>'
        )
    return '<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="1" CELLPADDING="2">' + "".join(rows) + "</TABLE>"


def _variable(out: list[str], model_index: int, var_index: int, variable: ModeVariable, witness: bool) -> None:
    prefix = f"m{model_index}_v{var_index}"
    ids = {n.value: f"{prefix}_n{i}" for i, n in enumerate(variable.nodes)}
    out.append(f"  subgraph cluster_{prefix} {{")
    title = f"mode variable {variable.var}"
    out.append(f"    label={quote(title)}; labeljust=l; fontname=Helvetica; color=\"#c0c0c0\";")
    for node in variable.nodes:
        tooltip = node.reason.message if node.reason is not None else f"{node.var} = {node.value}: {node.status}"
        attrs = [
            f"label=<{_node_table(node, witness)}>",
            f"style={quote(STYLE[node.status])}",
            f"fillcolor={quote(FILL[node.status])}",
            f"color={quote(COLOR[node.status])}",
            f"tooltip={quote(tooltip)}",
            f"id={quote(ids[node.value])}",
            f"class={quote(_node_class(node))}",
        ]
        out.append(f"    {ids[node.value]} [{', '.join(attrs)}];")
    for node in variable.nodes:
        if node.parent is not None and node.parent in ids:
            style = "dashed" if node.status == "unreachable" else "solid"
            out.append(f"    {ids[node.parent]} -> {ids[node.value]} [style={style}, class=\"child\"];")
    for depth in sorted({n.depth for n in variable.nodes}):
        level = [ids[n.value] for n in variable.nodes if n.depth == depth]
        out.append(f"    {{ rank=same; {' '.join(i + ';' for i in level)} }}")
        # Invisible edges keep each level in declaration (depth-first) order, as the manual draws it.
        for left, right in zip(level, level[1:], strict=False):
            out.append(f"    {left} -> {right} [style=invis];")
    out.append("  }")


def render_many(models: Sequence[ModeModel], *, witness: bool = False) -> str:
    out = [
        "digraph modes {",
        '  graph [rankdir=TB, ordering=out, fontname=Helvetica, nodesep=0.3, ranksep=0.5];',
        '  node [shape=box, style=rounded, fontname=Helvetica, fontsize=11];',
        '  edge [color="#606060"];',
    ]
    for m_index, model in enumerate(models):
        if not model.variables:
            label = f"{model.file}: no mode declarations"
            out.append(f"  m{m_index}_empty [shape=plaintext, label={quote(label)}, class=\"empty\"];")
        for v_index, variable in enumerate(model.variables):
            _variable(out, m_index, v_index, variable, witness)
    out.append("}")
    return "\n".join(out) + "\n"


def render(model: ModeModel, *, witness: bool = False) -> str:
    return render_many([model], witness=witness)


def run_dot(dot_text: str, fmt: str) -> tuple[bytes | None, str]:
    """Render DOT with the `dot` program; (None, why) when it is missing or fails."""
    program = shutil.which("dot")
    if program is None:
        return None, DOT_MISSING
    try:
        done = subprocess.run(
            [program, f"-T{fmt}"], input=dot_text.encode("utf-8"), capture_output=True, timeout=120, check=False
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return None, f"dot failed: {exc}"
    if done.returncode != 0:
        return None, "dot failed: " + done.stderr.decode("utf-8", errors="replace").strip()
    return done.stdout, ""
