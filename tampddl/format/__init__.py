"""`tampddl fmt`: the canonical layout of PDDL files (layout.py) and its command (command.py)."""
