"""Fleets: one declarative `fleet.toml` instead of a launch script's nsplug boilerplate.

* `model`: the fleet file schema (pydantic), loading, and resolution into one `TargetRun` per
  targ file (template, output, the exact macro table, nsplug options);
* `generate`: expands every run with the nsplug-compatible preprocessor and writes the targ files
  atomically, guarded by a manifest of previous outputs;
* `checks`: fleet-level checks (duplicate names, port clashes, warp mismatch, macro coverage);
* `trace`: runs a launch script under bash, contained, with recording stand-ins (nsplug, pickpos,
  the MOOS-IvP programs);
* `launch`: turns a trace into the equivalent fleet file (`ivpc targ --from-launch`);
* `pickpos`: what MOOS-IvP's pickpos prints (`ivpc pickpos`, and the trace's stand-in).
"""
