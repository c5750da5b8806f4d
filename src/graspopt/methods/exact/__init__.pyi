# The names of graspopt.methods.exact, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._compiled import Outcomes as Outcomes
from ._compiled import StackJob as StackJob
from ._compiled import handles as handles
from ._compiled import job_members as job_members
from ._compiled import results_of as results_of
from ._compiled import run_stack_job as run_stack_job
from ._compiled import stack_job as stack_job
from ._loop import CLOSURE_CHECK_AFTER as CLOSURE_CHECK_AFTER
from ._loop import exact_quality as exact_quality
from ._settings import MAX_ITERATIONS as MAX_ITERATIONS
from ._settings import POLYHEDRAL_TOL as POLYHEDRAL_TOL
from ._settings import SMOOTH_TOL as SMOOTH_TOL
from ._settings import STATUSES as STATUSES
from ._settings import TIME_LIMIT as TIME_LIMIT
from ._settings import LoopSettings as LoopSettings
from ._settings import check_exact_options as check_exact_options
from ._step import DEFAULT_KERNEL as DEFAULT_KERNEL
from ._step import KERNELS as KERNELS
