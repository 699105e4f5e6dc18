"""Schemas of today's behaviors that the 2009 manual does not describe: one module per behavior.

Each module defines one `Schema` (its own parameters; `ivpc.schemas.registry` adds the general
IvPBehavior ones) from what the behavior's `setParam` in today's MOOS-IvP accepts, clips or
refuses (`ivp/src/lib_behaviors-marine/`, `lib_behaviors-colregs/`, `lib_bhvutil/`), checked
against the real helm's verdicts in shared/helm-accept. A module imports only `ivpc.ir`,
`ivpc.geometry`, `ivpc.schemas`, `ivpc.schemas.kinds` and the helpers of
`ivpc.schemas.behaviors`; registering a behavior is one entry in `ivpc.schemas.registry`.
"""
