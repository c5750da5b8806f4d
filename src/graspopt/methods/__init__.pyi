# The names of graspopt.methods, for type checkers and lazy_loader.attach_stub (each module is
# imported on first use: a worker that runs the compiled loop loads neither the programs nor qhull).
from .exact import STATUSES as STATUSES
from .exact import exact_quality as exact_quality
from .hull import HULL_POINT_LIMIT as HULL_POINT_LIMIT
from .hull import hull_quality as hull_quality
from .pipeline import DEFAULT_METHOD as DEFAULT_METHOD
from .pipeline import METHODS as METHODS
from .pipeline import force_closure as force_closure
from .pipeline import quality as quality
from .pipeline import quality_many as quality_many
from .result import QualityBatch as QualityBatch
from .result import QualityResult as QualityResult
from .sampled import sampled_quality as sampled_quality
