"""The helm engine: today's pHelmIvP iterate loop, as an in-process MOOS app in simulated time.

One module per job: `config` (the pHelmIvP block: domain, engagement, AppTick), `settings` (the
generic IvPBehavior settings of each behavior: conditions, flags, updates, duration, ...),
`engine` (startup, mail, the iteration, solving, spawning) and `publish` (the outbox and its
duplication filter, the all-stop, the summary).

Facts implemented (shared/notes/upstream-runtime.md §5, seed-platform.md §9-§10,
seed-behaviors.md §1-§8, upstream-parsing.md §3.4-§3.6, §5, §6); where the manual and today's
helm differ, this follows today's helm (DESIGN.md, "Semantics policy"):

* Startup: `initialize` pairs are posted (to the DB and the info buffer); `initialize_` pairs are
  deferred until the helm has seen its own first IVPHELM_ENGAGED post, then posted only when the
  variable is still unknown. IVPHELM_DOMAIN (reverse file order, as today's helm iterates its
  block) and IVPHELM_MODESET are posted once.
* Each tick: IVPHELM_STATE, IVPHELM_ENGAGED (on change or once a second); hold until NAV_X/Y/
  HEADING/SPEED (and NAV_DEPTH when depth is decided) are known; deferred initialization;
  disengaged -> all-stop `ManualOverride` and no behavior runs; no decision in the first second.
* An iteration: spawn requests, the mode set (`ivpc.ir.evaluate.evaluate_modes`, the evaluator
  the checker's Z3 encoding is held equal to), every behavior in configuration order (updates,
  duration reset, run state, hooks, flags as today's helm posts them: idle/inactive flags on
  entering idle, runflags on entering running, runxflags every running iteration, activeflags on
  becoming active, inactiveflags on leaving active, endflags at completion), then the C solver
  over the sub-domain the functions use, in behavior-name order, seeded with the last decision.
* Publication: behavior posts through `post_mapping` and the duplication filter (flags,
  warnings and errors are posted repeatable, as today), removal of completed behaviors and life
  events, mode variables on change, IVPHELM_SUMMARY (journaled), IVPHELM_IPF_CNT, the all-stop
  decision (`BehaviorError`, `NothingToDo`, `MissingDecVars:<vars>`, first one tolerated for an
  iteration) or DESIRED_* (course as DESIRED_HEADING, never filtered), CREATE_CPU and LOOP_CPU.

CPU figures are measured but posted as 0 unless `HelmConfig.report_cpu`, so runs are
deterministic by default (the same inputs give the same posts, byte for byte).
"""


from ivpc.runtime.helm.config import DEFAULT_DOMAIN, HelmConfig, helm_config_from_moos
from ivpc.runtime.helm.engine import Helm, HelmStats, Registry

__all__ = ["DEFAULT_DOMAIN", "Helm", "HelmConfig", "HelmStats", "Registry", "helm_config_from_moos"]
