"""`ivpc modes --format mermaid`: a Mermaid `flowchart` for Markdown pages and GitHub READMEs.

Classes `realizable`, `inner`, `unreachable`, `unknown` and `behaviors` are defined with
`classDef`, so the page shows the same picture as the SVG: realizable nodes filled green,
unreachable ones dashed grey with the reason in the label.
"""

from __future__ import annotations

from ivpc.codegen.modes import ModeModel, matrix_cell, matrix_key

CLASS_DEFS = (
    "classDef realizable fill:#c8f0c8,stroke:#207020",
    "classDef inner fill:#ffffff,stroke:#206080",
    "classDef unreachable fill:#f2f2f2,stroke:#a0a0a0,stroke-dasharray:5 5,color:#707070",
    "classDef unknown fill:#fff4c0,stroke:#a08000,stroke-dasharray:2 2",
    "classDef behaviors fill:#f4ecff,stroke:#8060a0",
)


def _text(text: str) -> str:
    """Text inside a quoted Mermaid label: `"` becomes `#quot;`, and HTML-ish brackets are escaped."""
    return text.replace('"', "#quot;").replace("<", "#lt;").replace(">", "#gt;")


def render(model: ModeModel, *, matrix: bool = False) -> str:
    out = ["flowchart TB"]
    for v_index, variable in enumerate(model.variables):
        ids = {n.value: f"v{v_index}n{i}" for i, n in enumerate(variable.nodes)}
        out.append(f'  subgraph var{v_index}["mode variable {_text(variable.var)}"]')
        out.append("    direction TB")
        for node in variable.nodes:
            lines = [f"<b>{_text(node.value)}</b>"]
            lines += [_text("{" + c + "}") for c in node.conditions]
            if node.status == "unreachable":
                reason = node.reason
                why = ""
                if reason is not None:
                    why = ": overwritten by " + ", ".join(reason.overwritten_by) if reason.overwritten_by else (
                        ": " + reason.reason
                    )
                lines.append(_text("UNREACHABLE" + why))
            out.append(f'    {ids[node.value]}["{"<br/>".join(lines)}"]:::{node.status}')
            if node.behaviors:
                rows = [
                    _text(f"{b.name}: {b.type}" + ("" if b.attachment == "direct" else " (inherited)")
                          + ("" if b.runs else " NEVER RUNS"))
                    for b in node.behaviors
                ]
                out.append(f'    {ids[node.value]}b[/"{"<br/>".join(rows)}"/]:::behaviors')
                out.append(f"    {ids[node.value]} -.- {ids[node.value]}b")
        for node in variable.nodes:
            if node.parent is not None and node.parent in ids:
                arrow = "-.->" if node.status == "unreachable" else "-->"
                out.append(f"    {ids[node.parent]} {arrow} {ids[node.value]}")
        out.append("  end")
    if not model.variables:
        out.append('  empty["no mode declarations"]')
    out += [f"  {c}" for c in CLASS_DEFS]
    text = "\n".join(out) + "\n"
    if matrix and model.variables:
        text += "\n" + matrix_markdown(model)
    return text


def matrix_markdown(model: ModeModel) -> str:
    """The behaviors x leaf modes table as a Markdown table (for the same page)."""
    leaves = model.leaves()
    header = "| behavior | " + " | ".join(leaf.value for leaf in leaves) + " |"
    rule = "|---|" + "---|" * len(leaves)
    rows = [
        f"| {b.name} | "
        + " | ".join(matrix_cell(model.matrix.get(matrix_key(b.index, leaf.var, leaf.value), False)) for leaf in leaves)
        + " |"
        for b in model.behaviors
    ]
    return "\n".join([header, rule, *rows]) + "\n"
