"""`ivpc sweep`: many runs of one mission (batch, Monte-Carlo), each a pure function of the
compiled plan, the factor values and a seed (docs/sweep.md).

* `spec`: the sweep file (sweep.toml) and the `--vary` command line, checked into a `SweepSpec`;
* `factors`: what a factor names in the plan (a macro, a behavior or app parameter, a poke),
  checked against the schemas, and how a value is applied to the plan;
* `design`: the design points (grid, random, Latin hypercube, Sobol, Halton) and the runs with
  their seeds, derived from one master seed;
* `metrics`: what one run measured, as a flat row;
* `execute`: one run (`run_one`), and the local worker pool that runs many;
* `results`: results.parquet, results.csv, summary.csv and the journal `--resume` reads.
"""
