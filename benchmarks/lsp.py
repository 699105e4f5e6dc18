"""Time `ivpc lsp` as an editor sees it, over the mission files of ../shared/corpus.

For each .moos/.bhv file (every file a user may edit: templates, plug files, behavior files,
generated targ files), the file is opened and, once checked, edited EDITS times (a comment line
inserted, then retyped). For each edit: the time from sending `didChange` to the first
diagnostics of that version (the fast set: expansion, parsing, schema and structural rules) and to
the end of its complete set (the Z3 pass included, the server's `ivpc/checked` notification).
While a complete pass runs, hover requests are sent every 20 ms and their response times kept:
the Z3 pass runs in a child process, so none should wait on it.

Usage: .venv/bin/python benchmarks/lsp.py [CORPUS_DIR] [--edits N] [--limit FILES]
Targets (issue 17): p95 under 150 ms to the fast set, under 500 ms to the complete set, no request
slower than 50 ms while Z3 runs. Per file the median of its edits; p50/p95/max over files.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from lsprotocol import types
from pygls.lsp.client import BaseLanguageClient

from ivpc.lsp.convert import to_uri
from ivpc.lsp.server import CHECKED

ROOT = Path(__file__).resolve().parent.parent
TIMEOUT_S = 120.0


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


class Bench:
    def __init__(self) -> None:
        self.client = BaseLanguageClient("ivpc-lsp-bench", "1")
        self.diagnosed: dict[tuple[str, int | None], float] = {}
        self.checked: dict[tuple[str, int | None, str], float] = {}

        @self.client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def on_diagnostics(params: types.PublishDiagnosticsParams) -> None:
            self.diagnosed.setdefault((params.uri, params.version), time.perf_counter())

        @self.client.feature(CHECKED)
        def on_checked(params: Any) -> None:
            self.checked.setdefault((params.uri, params.version, params.phase), time.perf_counter())

    async def start(self) -> None:
        await self.client.start_io(sys.executable, "-m", "ivpc", "lsp")
        await self.client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities()))
        self.client.initialized(types.InitializedParams())

    async def stop(self) -> None:
        await self.client.shutdown_async(None)
        self.client.exit(None)
        await self.client.stop()

    async def until(self, table: dict[Any, float], key: Any) -> float:
        deadline = time.perf_counter() + TIMEOUT_S
        while key not in table:
            if time.perf_counter() > deadline:
                raise TimeoutError(f"no {key} after {TIMEOUT_S} s")
            await asyncio.sleep(0.001)
        return table[key]

    async def hovers_while(self, uri: str, version: int, position: types.Position) -> list[float]:
        """Response times of hover requests sent every 20 ms until the complete set of `version`."""
        times: list[float] = []
        key = (uri, version, "complete")
        while key not in self.checked:
            sent = time.perf_counter()
            await self.client.text_document_hover_async(types.HoverParams(
                text_document=types.TextDocumentIdentifier(uri=uri), position=position))
            if key not in self.checked:  # answered while the Z3 pass was still running
                times.append(time.perf_counter() - sent)
            await asyncio.sleep(0.02)
        return times

    async def file(self, path: Path, edits: int) -> tuple[list[float], list[float], list[float]]:
        uri = to_uri(str(path))
        text = path.read_text(encoding="utf-8", errors="replace")
        lines = text.split("\n")
        self.client.text_document_did_open(types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=uri, language_id="moos", version=1, text=text)))
        await self.until(self.checked, (uri, 1, "complete"))
        at = min(5, len(lines))
        fast, complete, requests = [], [], []
        for i in range(edits):
            version = i + 2
            edited = [*lines[:at], f"// edited by benchmarks/lsp.py ({i})", *lines[at:]]
            sent = time.perf_counter()
            self.client.text_document_did_change(types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangeWholeDocument(text="\n".join(edited))]))
            fast.append(await self.until(self.diagnosed, (uri, version)) - sent)
            requests += await self.hovers_while(uri, version, types.Position(line=at + 1, character=2))
            complete.append(await self.until(self.checked, (uri, version, "complete")) - sent)
        self.client.text_document_did_close(types.DidCloseTextDocumentParams(
            text_document=types.TextDocumentIdentifier(uri=uri)))
        return fast, complete, requests


async def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("corpus", nargs="?", default=str(ROOT.parent / "shared" / "corpus"))
    parser.add_argument("--edits", type=int, default=3)
    parser.add_argument("--limit", type=int, default=0, help="only the first N files")
    args = parser.parse_args()
    corpus = Path(args.corpus)
    if not corpus.is_dir():
        sys.exit(f"benchmarks/lsp.py: {corpus} not found (pass the corpus folder)")
    files = sorted(p for p in corpus.rglob("*") if p.suffix in (".moos", ".bhv") and p.is_file())
    if args.limit:
        files = files[: args.limit]
    bench = Bench()
    await bench.start()
    fast_ms, complete_ms, request_ms = [], [], []
    slowest: list[tuple[float, str]] = []
    for path in files:
        fast, complete, requests = await bench.file(path, args.edits)
        fast_ms.append(statistics.median(fast) * 1000)
        complete_ms.append(statistics.median(complete) * 1000)
        request_ms += [r * 1000 for r in requests]
        slowest.append((complete_ms[-1], str(path.relative_to(corpus))))
    await bench.stop()
    print(f"files: {len(files)} (.moos/.bhv of {corpus}), {args.edits} edits each; per file the median edit")
    for label, values, target in (("didChange -> fast set", fast_ms, 150),
                                  ("didChange -> complete set", complete_ms, 500)):
        print(f"{label:<27} p50 {statistics.median(values):7.1f} ms   p95 {_percentile(values, 0.95):7.1f} ms   "
              f"max {max(values):7.1f} ms   (target p95 < {target} ms)")
    if request_ms:
        print(f"{'hover while Z3 runs':<27} p50 {statistics.median(request_ms):7.1f} ms   "
              f"p95 {_percentile(request_ms, 0.95):7.1f} ms   max {max(request_ms):7.1f} ms   "
              f"({len(request_ms)} requests; target max < 50 ms)")
    else:
        print("hover while Z3 runs: no request fell inside a complete pass")
    print("slowest complete sets: " + ", ".join(f"{name} {ms:.0f} ms" for ms, name in sorted(slowest)[-5:]))


if __name__ == "__main__":
    asyncio.run(main())
