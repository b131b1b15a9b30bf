"""Entry point of `python -m production`."""

import sys

from production.cli import main

sys.exit(main())
