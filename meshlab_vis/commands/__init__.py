"""The command line's commands, one module each: ``add_arguments(parser)`` declares the
options, ``run(args) -> int`` does the work by calling the library and returns the exit
status. :mod:`meshlab_vis.cli` imports a command's module only when that command runs.

Commands are the only part of the package that uses ``data_gen`` (the built-in model,
the procedural scenes of the shadow and material studies).
"""
