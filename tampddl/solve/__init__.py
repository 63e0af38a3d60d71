"""Solving: the meta-engine over any task planner. Importing this package registers the
`tamp` meta-engine with UP's factory, so `OneshotPlanner(name="tamp[enhsp]")` works."""

from tampddl.solve.up_engine import register, register_kairos

register()
register_kairos()
