"""Builds the optional compiled kernel of the exact method (all metadata is in pyproject.toml).

The kernel's C sources are in ``src/graspopt/methods/exact/kernel`` (``kernel.h`` lists what each
file holds). Without a C compiler the build goes on and graspopt uses the NumPy twin of the same
kernel.
"""

import sys
from pathlib import Path

from setuptools import Extension, setup

KERNEL = Path("src/graspopt/methods/exact/kernel")

setup(
    ext_modules=[
        Extension(
            "graspopt.methods.exact._kernel",
            sources=sorted(str(path) for path in KERNEL.glob("*.c")),
            depends=sorted(str(path) for path in KERNEL.glob("*.h")),
            include_dirs=[str(KERNEL)],
            extra_compile_args=["-O3", "-fvisibility=hidden"] if sys.platform != "win32" else [],
            optional=True,
        )
    ]
)
