# The names of graspopt.programs, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from .closure import CLOSURE_LP_TOL as CLOSURE_LP_TOL
from .closure import closure_certificate as closure_certificate
from .closure import closure_margin as closure_margin
from .direction import DirectionProgram as DirectionProgram
from .direction import DirectionResult as DirectionResult
from .direction import local_quality as local_quality
from .friction import FrictionRows as FrictionRows
from .friction import friction_rows as friction_rows
from .nearest_wrench import ClosureDistance as ClosureDistance
from .nearest_wrench import closure_distance as closure_distance
from .resistance import ResistProgram as ResistProgram
from .resistance import ResistResult as ResistResult
from .resistance import resist as resist
from .support_program import SupportProgram as SupportProgram
from .variables import ForceVariables as ForceVariables
