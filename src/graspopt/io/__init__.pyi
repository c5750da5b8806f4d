# The names of graspopt.io, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from .grasp_files import ROW_FIELDS as ROW_FIELDS
from .grasp_files import GraspTable as GraspTable
from .grasp_files import grasp_from_record as grasp_from_record
from .grasp_files import read_grasps as read_grasps
from .grasp_files import write_grasps as write_grasps
from .rows import cell_value as cell_value
from .rows import check_output_path as check_output_path
from .rows import read_records as read_records
from .rows import table_format as table_format
from .rows import write_records as write_records
