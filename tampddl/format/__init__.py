"""The canonical layout of PDDL files (layout.py), applied to one source (source.py); the
`tampddl fmt` command is tampddl/commands/fmt.py."""
