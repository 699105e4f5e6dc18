"""Tests of the runtime behaviors (a package, so its conftest does not shadow tests/conftest.py)."""
