# The names of graspopt.cli, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._app import build_parser as build_parser
from ._app import main as main
