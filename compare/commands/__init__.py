"""Subcommand pieces: the options shared by every part, a part's extra options, and ``report``."""
