"""One module per user command, above the engines: each adds its arguments to the command
line (`add_parser`) and runs it (`run`), turning files into an exit status. The engines
(`tampddl.solve`) take problems and limits, never arguments or output paths."""
