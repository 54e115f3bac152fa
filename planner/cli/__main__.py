"""``python -m planner.cli``: the same as the ``chamferless`` console script."""

import sys

from planner.cli.entry import main

sys.exit(main())
