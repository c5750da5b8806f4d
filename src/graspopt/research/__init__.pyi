# The names of graspopt.research, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from . import conventions as conventions
from . import hull_reference as hull_reference
from . import study as study
from . import validation as validation
