"""ivpc: a declarative mission compiler and verification tool for MOOS-IvP."""

__version__ = "0.1.0"
