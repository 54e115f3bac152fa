"""The ``chamferless`` command line: one module per sub-command, the entry point in
:mod:`planner.cli.entry`."""

from planner.cli.entry import build_parser, main

__all__ = ["build_parser", "main"]
