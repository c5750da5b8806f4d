"""Builds the optional compiled kernel of the exact method (all metadata is in pyproject.toml).

Without a C compiler the build goes on and graspopt uses the NumPy twin of the same kernel.
"""

import sys

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "graspopt.methods._exact",
            sources=["src/graspopt/methods/_exact.c"],
            extra_compile_args=["-O3"] if sys.platform != "win32" else [],
            optional=True,
        )
    ]
)
