"""The motion layer: collision checking against the fixed workspace and movable obstacles,
OMPL motion planning, and explanations of failed queries (the paper's section 3)."""
