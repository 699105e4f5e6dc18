"""Z3, fenced: the only package of ivpc that imports z3.

* `encode`: logic conditions and mode sets as Z3 formulas, meaning exactly what the evaluator
  (ivpc.ir.evaluate) means; inputs restricted to their value sets (ivpc.checker.writers).
* `decide`: the one function that runs a solver, with fixed seeds and Z3's resource limit
  (`rlimit`), answering `Proved` / `Refuted` (with a model) / `Undecided` (with Z3's reason).
* `witness`: models made into small, familiar assignments that replay through the evaluator.
* `analysis`: what the semantic rules and `ivpc modes` ask: the reachable-mode fixpoint
  (`ModeAnalysis`), questions about behaviors (`BehaviorQueries`), why a mode is dead, the
  behavior-by-mode matrix. Answers are plain data; the rules make the diagnostics.

Importing this package does not load z3 (so `ivpc --help` stays fast); its modules do, and the
rules import them inside their functions.
"""
