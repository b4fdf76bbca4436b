"""``python -m analytic``: see :mod:`analytic.cli`."""

import sys

from .cli import main

sys.exit(main())
