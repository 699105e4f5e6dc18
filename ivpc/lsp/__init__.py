"""`ivpc lsp`: the checker in the editor (see docs/editors.md).

The server (`server.py`, on pygls) keeps the editor's texts, and a worker thread (`analysis.py`)
checks the missions an edited file belongs to exactly as `ivpc check` would, fast rules first and
the Z3 pass after, abandoning a check as soon as the text changes again. The requests (hover,
completion, definition, references, symbols, folding, links, code actions) answer from the last
check's IR (`index.py`) and from the buffer's own text (`text.py`); none of them runs Z3.
"""
