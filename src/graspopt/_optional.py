"""Optional dependencies, imported when a function first needs them, with the pip command that adds them."""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import MissingDependencyError

EXTRAS = {
    "pyarrow": 'pip install pyarrow (or "graspopt[parquet]")',
    "dask.distributed": 'pip install "graspopt[dask]"',
    "trimesh": 'pip install "graspopt[mesh]"',
    "fcl": 'pip install "graspopt[mesh]"',
    "nbclient": 'pip install "graspopt[notebooks]"',
    "h5py": 'pip install "graspopt[datasets]"',
    "yaml": 'pip install "graspopt[datasets]"',
    "mujoco": 'pip install "graspopt[sim]"',
    "coacd": 'pip install "graspopt[sim]"',
}
"""The install hint of each optional module; core dependencies get ``pip install <module>``."""


def optional_import(module: str, purpose: str) -> ModuleType:
    """Import ``module``, or raise :class:`~graspopt.MissingDependencyError` saying what needs it.

    Examples
    --------
    >>> optional_import("json", "reading tables").__name__
    'json'
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        hint = EXTRAS.get(module, f"pip install {module.split('.')[0]}")
        raise MissingDependencyError(f"{purpose} needs {module}: {hint}") from exc


__all__ = ["EXTRAS", "optional_import"]
