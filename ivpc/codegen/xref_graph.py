"""`ivpc graph`: the variable read/write cross-reference as a networkx graph, and its renderers.

The graph is bipartite: a node per MOOS variable (`var:NAME`) and a node per source (`src:LABEL`:
an initialization, a behavior, a set block, an app, the helm). A write is an edge source -> variable,
a read an edge variable -> source. The accesses come from `ivpc.ir.xref` (the same table the
checker's "nothing writes this variable" rule uses).

Two marks on variables:
* `read_never_written`: a condition, `updates` or an app reads it and nothing in the mission
  writes it (an operator or a process ivpc does not model must post it);
* `written_never_read`: the mission itself posts it (an initialization, a flag, a mode, a constant
  from a viewer button or a timer script) and nothing reads it. The status variables every app and
  behavior publishes by default are not marked: nobody is expected to read them.
"""

from __future__ import annotations

import html
import json
from collections.abc import Iterable, Sequence

import networkx as nx  # type: ignore[import-untyped]  # no stubs in the venv (types-networkx)

from ivpc.ir.xref import Access, is_written, written_by

# Writers whose posts are the mission author's own choice (see the module doc).
_AUTHORED = ("initialize", "flag", "mode")


def var_node(name: str) -> str:
    return f"var:{name}"


def source_node(label: str) -> str:
    return f"src:{label}"


def build_graph(accesses: Iterable[Access]) -> nx.DiGraph:
    """The cross-reference graph (see the module doc); edge attributes `kind` and `lines`."""
    graph = nx.DiGraph()
    items = list(accesses)
    writers = written_by(items)
    for a in items:
        v, s = var_node(a.var), source_node(a.source)
        graph.add_node(v, kind="var", name=a.var)
        graph.add_node(s, kind="source", name=a.source, category=a.category)
        edge = (s, v) if a.kind == "write" else (v, s)
        data = graph.get_edge_data(*edge)
        line = f"{a.span.file}:{a.span.line}" if a.span is not None else None
        if data is None:
            graph.add_edge(*edge, kind=a.kind, lines=[line] if line else [], values=[a.value] if a.value else [])
        else:
            if line and line not in data["lines"]:
                data["lines"].append(line)
            if a.value and a.value not in data["values"]:
                data["values"].append(a.value)
    for node, attrs in graph.nodes(data=True):
        if attrs["kind"] != "var":
            continue
        name = attrs["name"]
        readers = list(graph.successors(node))
        authored = any(
            graph.nodes[w]["category"] in _AUTHORED or (graph.nodes[w]["category"] == "app" and graph.edges[w, node]["values"])
            for w in graph.predecessors(node)
        )
        attrs["read_never_written"] = bool(readers) and not is_written(name, writers)
        attrs["written_never_read"] = not readers and authored
    return graph


def neighbourhood(graph: nx.DiGraph, var: str) -> nx.DiGraph | None:
    """One variable with its writers and readers; None when the mission never mentions it."""
    node = var_node(var)
    if node not in graph:
        return None
    keep = {node, *graph.predecessors(node), *graph.successors(node)}
    return graph.subgraph(keep).copy()


def variables(graph: nx.DiGraph) -> list[str]:
    return sorted(n for n, d in graph.nodes(data=True) if d["kind"] == "var")


def _sources(graph: nx.DiGraph, node: str, direction: str) -> list[tuple[str, list[str], list[str]]]:
    edges = graph.in_edges(node, data=True) if direction == "in" else graph.out_edges(node, data=True)
    out = []
    for a, b, data in edges:
        other = a if direction == "in" else b
        out.append((graph.nodes[other]["name"], list(data["lines"]), list(data["values"])))
    return sorted(out)


def graph_document(graph: nx.DiGraph) -> dict[str, object]:
    """`{"variables": [{name, written_by, read_by, marks}], "sources": [...]}` (see `render_json`)."""
    doc_vars = []
    for node in variables(graph):
        attrs = graph.nodes[node]
        doc_vars.append(
            {
                "name": attrs["name"],
                "written_by": [{"source": s, "at": lines, "values": values} for s, lines, values in _sources(graph, node, "in")],
                "read_by": [{"source": s, "at": lines} for s, lines, _ in _sources(graph, node, "out")],
                "read_never_written": attrs["read_never_written"],
                "written_never_read": attrs["written_never_read"],
            }
        )
    sources = sorted(
        ({"name": d["name"], "category": d["category"]} for _, d in graph.nodes(data=True) if d["kind"] == "source"),
        key=lambda s: (s["category"], s["name"]),
    )
    return {"variables": doc_vars, "sources": sources}


def render_json(graphs: Sequence[tuple[str | None, nx.DiGraph]]) -> str:
    """One mission: `{"schema_version": 1, "variables": [...], "sources": [...]}`. Several vehicles:
    `{"schema_version": 1, "vehicles": [{"vehicle": NAME, "variables": [...], "sources": [...]}]}`."""
    if len(graphs) == 1:
        document: dict[str, object] = {"schema_version": 1, **graph_document(graphs[0][1])}
    else:
        document = {
            "schema_version": 1,
            "vehicles": [{"vehicle": vehicle, **graph_document(graph)} for vehicle, graph in graphs],
        }
    return json.dumps(document, indent=2) + "\n"


def render_tree(graph: nx.DiGraph, *, only_marked: bool = False) -> str:
    """Plain text, one block per variable: who writes it, who reads it, and its marks."""
    lines: list[str] = []
    for node in variables(graph):
        attrs = graph.nodes[node]
        marks = []
        if attrs["read_never_written"]:
            marks.append("READ BUT NEVER WRITTEN")
        if attrs["written_never_read"]:
            marks.append("WRITTEN BUT NEVER READ")
        if only_marked and not marks:
            continue
        lines.append(attrs["name"] + (f"  [{'; '.join(marks)}]" if marks else ""))
        for label, direction in (("written by", "in"), ("read by", "out")):
            for source, at, values in _sources(graph, node, direction):
                where = f"  ({', '.join(at)})" if at else ""
                posted = f" = {', '.join(values)}" if values and not source.endswith(f"= {values[0]}") else ""
                lines.append(f"  {label}: {source}{posted}{where}")
    return "\n".join(lines) + ("\n" if lines else "")


def render_trees(graphs: Sequence[tuple[str | None, nx.DiGraph]], *, only_marked: bool = False) -> str:
    """`render_tree` of one mission, or of each vehicle under a `== vehicle NAME ==` heading."""
    if len(graphs) == 1:
        return render_tree(graphs[0][1], only_marked=only_marked)
    parts = [f"== vehicle {vehicle} ==\n" + render_tree(graph, only_marked=only_marked) for vehicle, graph in graphs]
    return "\n".join(parts)


_CATEGORY_COLOR = {
    "initialize": "#fff0c0",
    "flag": "#ffe0d0",
    "behavior": "#f4ecff",
    "mode": "#d8ecff",
    "condition": "#e8e8e8",
    "updates": "#e8e8e8",
    "app": "#e0f4e0",
    "helm": "#f0f0f0",
    "moosdb": "#f0f0f0",
}


def render_dot(graphs: Sequence[tuple[str | None, nx.DiGraph]]) -> str:
    """Variables as ellipses (red when read but never written, orange when written but never read),
    sources as boxes coloured by category; writes and reads as arrows. Several vehicles: one
    cluster each (each vehicle is its own MOOS community)."""
    out = [
        "digraph xref {",
        "  graph [rankdir=LR, fontname=Helvetica];",
        "  node [fontname=Helvetica, fontsize=10];",
    ]
    if len(graphs) == 1:
        out += _dot_body(graphs[0][1], "n", "  ", "")
    else:
        for index, (vehicle, graph) in enumerate(graphs):
            out.append(f"  subgraph cluster_{index} {{")
            out.append(f"    label={_quote(f'vehicle {vehicle}')};")
            out += _dot_body(graph, f"v{index}n", "    ", f"{vehicle}/")
            out.append("  }")
    out.append("}")
    return "\n".join(out) + "\n"


def _dot_body(graph: nx.DiGraph, prefix: str, indent: str, id_prefix: str) -> list[str]:
    """Node and edge lines; `prefix` keeps node names apart, `id_prefix` the SVG element ids."""
    ids = {n: f"{prefix}{i}" for i, n in enumerate(sorted(graph.nodes))}
    out = []
    for node in sorted(graph.nodes):
        attrs = graph.nodes[node]
        label = _quote(attrs["name"])
        if attrs["kind"] == "var":
            klass = "var"
            color = "black"
            if attrs["read_never_written"]:
                klass, color = "var read-never-written", "#c00000"
            elif attrs["written_never_read"]:
                klass, color = "var written-never-read", "#d07000"
            out.append(
                f"{indent}{ids[node]} [shape=ellipse, label={label}, color=\"{color}\", fontcolor=\"{color}\", "
                f"class=\"{klass}\", id=\"{html.escape(id_prefix + node, quote=True)}\"];"
            )
        else:
            fill = _CATEGORY_COLOR.get(attrs["category"], "white")
            out.append(
                f"{indent}{ids[node]} [shape=box, style=\"rounded,filled\", fillcolor=\"{fill}\", label={label}, "
                f"class=\"source {attrs['category']}\"];"
            )
    for a, b, data in sorted(graph.edges(data=True)):
        style = "solid" if data["kind"] == "write" else "dashed"
        out.append(f"{indent}{ids[a]} -> {ids[b]} [style={style}, class=\"{data['kind']}\"];")
    return out


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'
