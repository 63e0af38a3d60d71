"""The task planner's problem, below both the lowerings and the engines: a UP problem with its
motion constraints hidden and refinements added (`problem`), grounded (`grounding`), the
refinements learned from failed motions (`refinements`), and a plan's motions grounded in the
states where they start (`simulate`)."""
