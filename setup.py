"""Build of the C IvP solver extension (ivpc.runtime._solver); everything else is in pyproject.toml.

The extension compiles the solver_c sources directly, so a normal `pip install .` or
`pip install -e .` builds it with the machine's C compiler; no numpy headers are needed (the glue
uses the buffer protocol).
"""

from __future__ import annotations

import sys

from setuptools import Extension, setup

if sys.platform == "win32":
    compile_args = ["/O2"]
else:
    # IEEE semantics stay strict (no -ffast-math): the optimum must not depend on the build.
    compile_args = ["-std=c11", "-O2"]

setup(
    ext_modules=[
        Extension(
            "ivpc.runtime._solver",
            sources=["ivpc/runtime/_solvermodule.c", "solver_c/src/ivp_solver.c"],
            include_dirs=["solver_c/include"],
            depends=["solver_c/include/ivp_solver.h"],
            extra_compile_args=compile_args,
        )
    ]
)
