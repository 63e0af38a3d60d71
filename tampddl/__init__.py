"""tampddl: task-and-motion planning problems in PDDL with path constraints."""

__version__ = "0.1.0"
