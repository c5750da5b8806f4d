"""Reading and writing grasps and tables: JSON, CSV and Parquet, in one schema.

:func:`read_grasps` / :func:`write_grasps` handle grasp files (the fields of
:meth:`graspopt.Grasp.to_dict`, plus an ``id``); :func:`read_records` / :func:`write_records` any
table of records, with the text decoding and size checks every reader shares;
:func:`read_frame` / :func:`write_frame` pandas tables with their metadata (the mesh grasp tables
of ``graspopt sample`` and ``graspopt label``), in CSV as in Parquet. Numbers in files are plain
ASCII notation (:func:`number_value`), JSON is written as standard JSON (:func:`json_text`), and
:func:`check_writable` checks an output path before the work that fills it.
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
