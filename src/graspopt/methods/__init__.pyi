# The names of graspopt.methods, for type checkers and lazy_loader.attach_stub (each module is
# imported on first use: a worker that runs the compiled loop loads neither the programs nor qhull).
from ._gradient_result import GRADIENT_STATUSES as GRADIENT_STATUSES
from ._gradient_result import ContactGradient as ContactGradient
from ._gradient_result import QualityGradient as QualityGradient
from ._hull import HULL_POINT_LIMIT as HULL_POINT_LIMIT
from ._hull import hull_quality as hull_quality
from ._pipeline import DEFAULT_METHOD as DEFAULT_METHOD
from ._pipeline import METHODS as METHODS
from ._pipeline import force_closure as force_closure
from ._pipeline import quality as quality
from ._pipeline import quality_many as quality_many
from ._result import QualityBatch as QualityBatch
from ._result import QualityResult as QualityResult
from ._sampled import sampled_quality as sampled_quality
from .exact import STATUSES as STATUSES
from .exact import exact_quality as exact_quality
