"""One module per ``raycheck`` subcommand; each defines ``HELP``, ``add_arguments`` and ``run``."""
