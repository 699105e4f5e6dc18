"""Fleets: one declarative `fleet.toml` instead of a launch script's nsplug boilerplate.

* `model`: the fleet file schema (pydantic), loading, and resolution into one `TargetRun` per
  targ file (template, output, the exact macro table, nsplug options);
* `generate`: expands every run with the nsplug-compatible preprocessor and writes the targ files
  atomically, guarded by a manifest of previous outputs;
* `checks`: fleet-level checks (duplicate names, port clashes, warp mismatch, macro coverage);
* `launch`: reads an existing `launch.sh` and writes the equivalent fleet file.
"""
