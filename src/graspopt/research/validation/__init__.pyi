# The names of graspopt.research.validation, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from .causes import CAUSES as CAUSES
from .crosscheck import SECOND_OPINION_POINTS as SECOND_OPINION_POINTS
from .crosscheck import hull_opinion as hull_opinion
from .fields import ALIASES as ALIASES
from .fields import FIELDS as FIELDS
from .hypotheses import EDGE_CANDIDATES as EDGE_CANDIDATES
from .hypotheses import explain_by_hypotheses as explain_by_hypotheses
from .report import COLUMNS as COLUMNS
from .report import STATUSES as STATUSES
from .report import Validation as Validation
from .report import counts as counts
from .report import format_report as format_report
from .report import to_frame as to_frame
from .report import validate as validate
from .report import validate_record as validate_record
from .report import write_report as write_report
from .tables import Record as Record
from .tables import read_table as read_table
from .tables import write_table as write_table
