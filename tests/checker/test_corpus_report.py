from __future__ import annotations

from checker.corpus_snapshot import current_report, read_snapshot
from conftest import shared_path


def test_corpus_report_matches_the_reviewed_snapshot() -> None:
    corpus = shared_path("corpus")
    report = current_report(corpus)
    snapshot = read_snapshot()
    added = sorted(set(report) - set(snapshot))
    gone = sorted(set(snapshot) - set(report))
    assert (added, gone) == ([], []), "corpus report changed: run python tests/checker/corpus_snapshot.py and review"


def test_every_corpus_error_is_justified() -> None:
    shared_path("corpus")
    unjustified = [line for line, why in read_snapshot().items() if line.startswith("error") and not why]
    assert unjustified == []
