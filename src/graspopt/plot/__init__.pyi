# The names of graspopt.plot, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._meshes import plot_mesh_grasps as plot_mesh_grasps
from ._plans import plot_plan as plot_plan
from ._wrench_space import PARTS as PARTS
from ._wrench_space import figure1 as figure1
from ._wrench_space import plot_ball as plot_ball
from ._wrench_space import plot_contact_sets as plot_contact_sets
from ._wrench_space import plot_grasp as plot_grasp
from ._wrench_space import plot_largest_ball as plot_largest_ball
from ._wrench_space import plot_primitive_wrenches as plot_primitive_wrenches
from ._wrench_space import plot_projections as plot_projections
from ._wrench_space import plot_wrench_set as plot_wrench_set
from ._wrench_space import wrench_coordinates as wrench_coordinates
from ._wrench_space import wrench_set_points as wrench_set_points
