# The names of graspopt.sim, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._dataset import SimJob as SimJob
from ._dataset import run_sim_job as run_sim_job
from ._dataset import simulate_table as simulate_table
from ._decomposition import ConvexParts as ConvexParts
from ._decomposition import convex_parts as convex_parts
from ._decomposition import default_cache_dir as default_cache_dir
from ._prediction import precision_at_top as precision_at_top
from ._prediction import prediction_table as prediction_table
from ._prediction import roc_auc as roc_auc
from ._prediction import roc_curve as roc_curve
from ._settings import Physics as Physics
from ._settings import Protocol as Protocol
from ._simulate import ConvergenceCheck as ConvergenceCheck
from ._simulate import simulate_grasps as simulate_grasps
from ._simulate import timestep_check as timestep_check
from ._trial import TrialOutcome as TrialOutcome
from ._trial import TrialRunner as TrialRunner
