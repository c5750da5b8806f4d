# The names of graspopt.methods, for type checkers and lazy_loader.attach_stub (each module is
# imported on first use: a worker that runs the compiled loop loads neither the programs nor qhull).
from .batch import QualityBatch as QualityBatch
from .batch import quality_many as quality_many
from .evaluation import DEFAULT_METHOD as DEFAULT_METHOD
from .evaluation import METHODS as METHODS
from .evaluation import force_closure as force_closure
from .evaluation import quality as quality
from .exact import STATUSES as STATUSES
from .exact import exact_quality as exact_quality
from .hull import HULL_POINT_LIMIT as HULL_POINT_LIMIT
from .hull import hull_quality as hull_quality
from .result import QualityResult as QualityResult
from .sampled import sampled_quality as sampled_quality
from .signed import signed_quality as signed_quality
