# The names of graspopt.io, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._frames import numeric_columns as numeric_columns
from ._frames import read_frame as read_frame
from ._frames import write_frame as write_frame
from ._grasp_files import ROW_FIELDS as ROW_FIELDS
from ._grasp_files import GraspTable as GraspTable
from ._grasp_files import grasp_from_record as grasp_from_record
from ._grasp_files import read_grasps as read_grasps
from ._grasp_files import write_grasps as write_grasps
from ._paths import check_writable as check_writable
from ._rows import cell_value as cell_value
from ._rows import check_output_path as check_output_path
from ._rows import read_records as read_records
from ._rows import table_format as table_format
from ._rows import write_records as write_records
from ._sdf_files import SdfGrid as SdfGrid
from ._sdf_files import read_sdf as read_sdf
from ._sdf_files import write_sdf as write_sdf
from ._text import json_text as json_text
from ._text import number_value as number_value
