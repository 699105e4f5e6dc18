"""The runtime: in-process MOOS, helm, behaviors, IvP functions and solver binding, simulator."""
