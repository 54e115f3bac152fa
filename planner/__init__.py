"""chamferless planner: configuration graphs, strategies, reports and the CLI.

Uses :mod:`contacts` (the mechanics layer); never the other way round.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("chamferless")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0+source"
