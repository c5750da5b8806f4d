"""Builds the optional compiled kernel of the exact method (all metadata is in pyproject.toml).

Without a C compiler the build goes on and graspopt uses the NumPy twin of the same kernel.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "graspopt.methods._polytope_step",
            sources=["src/graspopt/methods/_polytope_step.c"],
            optional=True,
        )
    ]
)
