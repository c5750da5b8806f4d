# The names of graspopt.programs, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._closure import CLOSURE_LP_TOL as CLOSURE_LP_TOL
from ._closure import closure_certificate as closure_certificate
from ._closure import closure_margin as closure_margin
from ._direction import DirectionProgram as DirectionProgram
from ._direction import DirectionResult as DirectionResult
from ._direction import local_quality as local_quality
from ._friction import FrictionRows as FrictionRows
from ._friction import friction_rows as friction_rows
from ._nearest_wrench import ClosureDistance as ClosureDistance
from ._nearest_wrench import closure_distance as closure_distance
from ._resistance import ResistProgram as ResistProgram
from ._resistance import ResistResult as ResistResult
from ._resistance import resist as resist
from ._support_program import SupportProgram as SupportProgram
from ._variables import ForceVariables as ForceVariables
