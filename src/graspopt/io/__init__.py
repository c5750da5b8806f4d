"""Reading and writing grasps and tables: JSON, CSV and Parquet, in one schema.

:func:`read_grasps` / :func:`write_grasps` handle grasp files (the fields of
:meth:`graspopt.Grasp.to_dict`, plus an ``id``); :func:`read_records` / :func:`write_records` any
table of records, with the text decoding and size checks every reader shares.
"""

from __future__ import annotations

from .grasp_files import ROW_FIELDS, GraspTable, grasp_from_record, read_grasps, write_grasps
from .rows import cell_value, check_output_path, read_records, table_format, write_records

__all__ = [
    "ROW_FIELDS",
    "GraspTable",
    "cell_value",
    "check_output_path",
    "grasp_from_record",
    "read_grasps",
    "read_records",
    "table_format",
    "write_grasps",
    "write_records",
]
