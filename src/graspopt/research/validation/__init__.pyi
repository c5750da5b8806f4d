# The names of graspopt.research.validation, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._causes import CAUSES as CAUSES
from ._crosscheck import SECOND_OPINION_POINTS as SECOND_OPINION_POINTS
from ._crosscheck import hull_opinion as hull_opinion
from ._fields import ALIASES as ALIASES
from ._fields import FIELDS as FIELDS
from ._graspnet_audit import MeshScores as MeshScores
from ._graspnet_audit import audit_causes as audit_causes
from ._graspnet_audit import graspnet_mesh as graspnet_mesh
from ._graspnet_audit import mesh_scores as mesh_scores
from ._graspnet_table import validate_graspnet as validate_graspnet
from ._hypotheses import EDGE_CANDIDATES as EDGE_CANDIDATES
from ._hypotheses import explain_by_hypotheses as explain_by_hypotheses
from ._report import COLUMNS as COLUMNS
from ._report import STATUSES as STATUSES
from ._report import Validation as Validation
from ._report import counts as counts
from ._report import format_report as format_report
from ._report import to_frame as to_frame
from ._report import validate as validate
from ._report import validate_record as validate_record
from ._report import write_report as write_report
from ._tables import Record as Record
from ._tables import read_table as read_table
from ._tables import write_table as write_table
