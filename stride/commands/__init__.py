"""Subcommands of the stride command line, one module each."""
